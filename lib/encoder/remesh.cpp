// remesh.cpp - fitting the semi-regular mesh to the input surface.
//
// Every vertex of the semi-regular mesh is a point of a base face, and the
// surface map of the simplification (parameterize.hpp) sends it to the
// input surface. The decoded base mesh is the map's base mesh renumbered by
// Draco, so its vertices are matched to the map's by position first.
//
// The vertices are then placed level by level as in normal meshes (Guskov
// et al. 2000): each new vertex moves from its parents' midpoint in the
// parameter domain to where the surface meets the normal through its
// butterfly prediction, so that its wavelet lies across the surface, where
// it carries shape, rather than along it (place_normal below); near input
// creases the move may not take its edges further from the surface. Where
// that leaves faces turned over, the base faces there are placed again at
// midpoints.
//
// Relaxation (off by default: it undoes the normal placement and makes the
// files larger) evens out the map's stretch in the parameter domain: each
// vertex moves towards the centroid of its neighbours there, to where the
// map sends it closest to the centroid of their surface points, as long as
// no lattice triangle around it turns over in the parameter plane, no more
// face against the surface, and the midpoints of its edges stay near the
// surface (within half the fidelity target, or no further than before: on
// creases and flat faces the even spread would cut corners).
#include "remesh.hpp"
#include "reach.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "parameterize.hpp"

namespace srm {
namespace {

using V3 = std::array<double, 3>;

// Two unit vectors that make a right-handed frame with unit normal n.
void tangent_frame(const V3 &n, V3 &t1, V3 &t2) {
    const V3 h = std::fabs(n[0]) < 0.9 ? V3{1, 0, 0} : V3{0, 1, 0};
    t1 = {n[1] * h[2] - n[2] * h[1], n[2] * h[0] - n[0] * h[2], n[0] * h[1] - n[1] * h[0]};
    const double l = std::sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
    for (double &a : t1) a /= l;
    t2 = {n[1] * t1[2] - n[2] * t1[1], n[2] * t1[0] - n[0] * t1[2], n[0] * t1[1] - n[1] * t1[0]};
}

double orient(const V2 &a, const V2 &b, const V2 &c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

struct Fitter {
    const srm_topo &topo;
    const Mesh &input_;
    const SurfaceMap &map;
    const SurfaceIndex &surface;
    const MapLocator locator;
    const srm_grid grid;
    const double step;
    const uint32_t n, V0;
    uint32_t V = 0;
    std::vector<double> x;          // targets, 3 per vertex
    std::vector<MapPoint> param;    // per vertex from V0 on: its point of the base mesh
    std::vector<uint32_t> to_map;   // decoded base vertex -> the map's
    std::vector<uint32_t> frame_face;  // decoded base face -> the map's
    std::vector<uint8_t> on_boundary;
    std::vector<uint32_t> tri, adj_start, adj, tri_start, tri_of;
    FitStats stats;

    Fitter(const srm_topo &t, uint32_t levels, const Mesh &in, const SurfaceIndex &s, const SurfaceMap &m,
           const srm_grid &g)
        : topo(t), input_(in), map(m), surface(s), locator(m, in), grid(g), step(double(g.range) / double((1u << g.bits) - 1)),
          n(1u << levels), V0(t.num_vertices) {}

    // Decoded base vertex -> the map's: the nearest, one to one.
    void match_base() {
        if (map.base.num_vertices() != V0 || map.base.num_faces() != topo.num_faces)
            throw Error("internal: the decoded base mesh differs from the simplified one");
        to_map.assign(V0, 0);
        std::vector<uint8_t> taken(V0, 0);
        for (uint32_t v = 0; v < V0; ++v) {
            double best = 1e300;
            for (uint32_t w = 0; w < V0; ++w) {
                if (taken[w]) continue;
                double d = 0;
                for (int c = 0; c < 3; ++c) {
                    const double e = x[3 * v + c] - double(map.base.positions[3 * w + c]);
                    d += e * e;
                }
                if (d < best) {
                    best = d;
                    to_map[v] = w;
                }
            }
            taken[to_map[v]] = 1;
        }
    }

    // Every lattice point through the map.
    void place() {
        std::map<std::array<uint32_t, 3>, uint32_t> face_of;
        auto rotate_min = [](std::array<uint32_t, 3> k) {
            while (k[0] > k[1] || k[0] > k[2]) k = {k[1], k[2], k[0]};
            return k;
        };
        for (uint32_t g = 0; g < map.base.num_faces(); ++g)
            face_of[rotate_min({map.base.indices[3 * g], map.base.indices[3 * g + 1], map.base.indices[3 * g + 2]})] = g;
        std::vector<uint8_t> done(V, 0);
        frame_face.assign(topo.num_faces, 0);
        std::vector<std::array<double, 3>> bary;
        std::vector<uint32_t> vids;
        std::vector<double> out;
        std::vector<uint8_t> found;
        for (uint32_t fd = 0; fd < topo.num_faces; ++fd) {
            const std::array<uint32_t, 3> m = {to_map[topo.faces[3 * fd]], to_map[topo.faces[3 * fd + 1]],
                                               to_map[topo.faces[3 * fd + 2]]};
            const auto it = face_of.find(rotate_min(m));
            if (it == face_of.end()) throw Error("internal: a decoded base face is not in the simplified mesh");
            const uint32_t g = it->second;
            frame_face[fd] = g;
            int corner[3] = {0, 0, 0};  // decoded corner c is corner[c] of the map's face
            for (int c = 0; c < 3; ++c)
                for (int j = 0; j < 3; ++j)
                    if (map.base.indices[3 * g + j] == m[c]) corner[c] = j;
            bary.clear();
            vids.clear();
            for (int32_t b0 = 0; b0 <= int32_t(n); ++b0)
                for (int32_t b1 = 0; b0 + b1 <= int32_t(n); ++b1) {
                    const srm_pt p = {fd, {b0, b1, int32_t(n) - b0 - b1}};
                    const uint32_t vid = srm_pt_vid(&topo, n, &p);
                    if (vid < V0 || done[vid]) continue;
                    done[vid] = 1;
                    std::array<double, 3> w = {0, 0, 0};
                    for (int c = 0; c < 3; ++c) w[corner[c]] = double(p.b[c]) / double(n);
                    bary.push_back(w);
                    vids.push_back(vid);
                }
            locator.locate(g, bary, out, found);
            for (size_t i = 0; i < vids.size(); ++i) {
                if (found[i]) {
                    ++stats.mapped;
                } else {  // the closest surface point to the flat base point
                    ++stats.unmapped;
                    const SurfaceIndex::Hit h = surface.closest(&out[3 * i]);
                    std::copy(h.point, h.point + 3, &out[3 * i]);
                }
                std::copy(&out[3 * i], &out[3 * i] + 3, &x[3 * size_t(vids[i])]);
                param[vids[i]].face = g;
                param[vids[i]].b = bary[i];
            }
        }
    }

    void build_adjacency() {
        tri.resize(3 * size_t(topo.num_faces) * n * n);
        srm_lattice_triangles(&topo, n, tri.data());
        std::map<std::pair<uint32_t, uint32_t>, int> edges;
        for (size_t f = 0; f < tri.size() / 3; ++f)
            for (int j = 0; j < 3; ++j) {
                uint32_t a = tri[3 * f + j], b = tri[3 * f + (j + 1) % 3];
                if (a > b) std::swap(a, b);
                ++edges[{a, b}];
            }
        std::vector<std::vector<uint32_t>> nb(V);
        on_boundary.assign(V, 0);
        for (const auto &e : edges) {
            nb[e.first.first].push_back(e.first.second);
            nb[e.first.second].push_back(e.first.first);
            if (e.second == 1) on_boundary[e.first.first] = on_boundary[e.first.second] = 1;
        }
        adj_start.assign(V + 1, 0);
        for (uint32_t v = 0; v < V; ++v) adj_start[v + 1] = adj_start[v] + uint32_t(nb[v].size());
        adj.clear();
        for (auto &l : nb) adj.insert(adj.end(), l.begin(), l.end());
        tri_start.assign(V + 1, 0);
        for (uint32_t v : tri) ++tri_start[v + 1];
        for (uint32_t v = 0; v < V; ++v) tri_start[v + 1] += tri_start[v];
        tri_of.assign(tri.size(), 0);
        std::vector<uint32_t> fill(tri_start.begin(), tri_start.end() - 1);
        for (uint32_t i = 0; i < tri.size(); ++i) tri_of[fill[tri[i]]++] = i / 3;
    }

    // The surface point at chart point q (through the base point there;
    // in a gap between homes, the plane of the nearest input face).
    bool surface_at(const Chart &ch, const V2 &q, double X[3], uint32_t *face = nullptr) const {
        MapPoint mp;
        return locator.from_chart(ch, q, mp) && (locator.point(mp, X, face) || locator.point(mp, X, face, true));
    }

    bool in_chart(const Chart &ch, uint32_t v, V2 &out) const {
        return v < V0 ? locator.vertex_to_chart(ch, to_map[v], out) : locator.to_chart(ch, param[v], out);
    }

    // The charts that may hold a neighbourhood of non-base vertex v: the
    // face chart of its face, then the stars of that face's corners.
    const Chart &chart(uint32_t v, int i) const {
        const MapPoint &p = param[v];
        return i == 0 ? locator.face_chart(p.face) : locator.vertex_chart(map.base.indices[3 * size_t(p.face) + size_t(i - 1)]);
    }

    // Per lattice vertex, the normal of the input surface where it lies:
    // the input face's at its base point, or for a base vertex, the input
    // vertex's (area-weighted over its faces).
    std::vector<V3> vnormal;
    std::vector<V3> at_input;                       // per input vertex: area-weighted normal
    std::unordered_map<uint64_t, uint32_t> across;  // directed input edge -> its face
    void vertex_normals(const Mesh &in) {
        vnormal.assign(V, V3{0, 0, 0});
        at_input.assign(in.num_vertices(), V3{0, 0, 0});
        for (size_t f = 0; f < in.num_faces(); ++f)
            for (int j = 0; j < 3; ++j)
                for (int a = 0; a < 3; ++a) at_input[in.indices[3 * f + size_t(j)]][a] += input_area2[f] * input_normal[3 * f + size_t(a)];
        for (uint32_t v = 0; v < V0; ++v) vnormal[v] = at_input[map.base_input[to_map[v]]];
        across.clear();
        for (size_t f = 0; f < in.num_faces(); ++f)
            for (int j = 0; j < 3; ++j)
                across[uint64_t(in.indices[3 * f + size_t(j)]) << 32 | in.indices[3 * f + size_t((j + 1) % 3)]] = uint32_t(f);
        for (uint32_t v = V0; v < V; ++v) {
            double X[3];
            uint32_t face;
            if (locator.point(param[v], X, &face) || locator.point(param[v], X, &face, true)) vnormal[v] = normal_at(X, face);
        }
    }

    // The surface normal at X on input face `face`. A point on an input
    // edge or at an input vertex takes the normals of every face there: on
    // a crease, either side alone would make the lattice faces of the
    // other side look flipped.
    V3 normal_at(const double X[3], uint32_t face) const {
        const uint32_t *k = &input_.indices[3 * size_t(face)];
        const float *P[3] = {&input_.positions[3 * size_t(k[0])], &input_.positions[3 * size_t(k[1])],
                             &input_.positions[3 * size_t(k[2])]};
        // Barycentric weights of X on the face, from sub-triangle areas
        // against the face's normal.
        const double *fn = &input_normal[3 * size_t(face)];
        double b[3], sum = 0;
        for (int j = 0; j < 3; ++j) {
            const float *A = P[(j + 1) % 3], *B = P[(j + 2) % 3];
            const double u[3] = {A[0] - X[0], A[1] - X[1], A[2] - X[2]}, w[3] = {B[0] - X[0], B[1] - X[1], B[2] - X[2]};
            b[j] = fn[0] * (u[1] * w[2] - u[2] * w[1]) + fn[1] * (u[2] * w[0] - u[0] * w[2]) + fn[2] * (u[0] * w[1] - u[1] * w[0]);
            sum += b[j];
        }
        int on = 0, corner = -1;
        for (int j = 0; j < 3; ++j) {
            b[j] = sum > 0 ? b[j] / sum : 1.0 / 3;
            if (b[j] < 1e-7) ++on;
            else corner = j;
        }
        if (on >= 2) return at_input[k[corner]];  // at the input vertex `corner`
        V3 n = {fn[0], fn[1], fn[2]};
        for (int j = 0; j < 3 && on == 1; ++j) {
            if (b[j] >= 1e-7) continue;
            const auto t = across.find(uint64_t(k[(j + 2) % 3]) << 32 | k[(j + 1) % 3]);
            if (t == across.end()) continue;
            for (int a = 0; a < 3; ++a) n[a] += input_normal[3 * size_t(t->second) + size_t(a)];
        }
        return n;
    }

    // Relaxation: v moves in the parameter domain, towards the centroid of
    // its neighbours there, to where the map sends it closest to the
    // centroid of their surface points, as long as its triangles keep their
    // orientation in the parameter plane and no more of them face against
    // the surface. True if it moved.
    bool relax_vertex(uint32_t v) {
        Neighbourhood nb;
        if (!neighbourhood(v, nb)) return false;
        V2 pc = {0, 0};
        double c[3] = {0, 0, 0};
        const uint32_t na = adj_start[v + 1] - adj_start[v];
        if (!na) return false;
        for (uint32_t i = adj_start[v]; i < adj_start[v + 1]; ++i) {
            V2 w;
            if (!in_chart(*nb.chart, adj[i], w)) return false;
            pc.x += w.x / na, pc.y += w.y / na;
            for (int a = 0; a < 3; ++a) c[a] += x[3 * size_t(adj[i]) + size_t(a)] / na;
        }
        const double *now = &x[3 * size_t(v)];
        auto dist2 = [&](const double *X) {
            return (X[0] - c[0]) * (X[0] - c[0]) + (X[1] - c[1]) * (X[1] - c[1]) + (X[2] - c[2]) * (X[2] - c[2]);
        };
        int now_flips;
        if (badness_at(v, nb, nb.u, now, vnormal[v], &now_flips) < 0) return false;
        double best = dist2(now), best_x[3];
        V2 best_w;
        V3 best_n;
        bool found = false;
        for (double s : {1.0, 0.5, 0.25}) {
            const V2 w = {nb.u.x + s * (pc.x - nb.u.x), nb.u.y + s * (pc.y - nb.u.y)};
            double X[3];
            uint32_t face;
            if (!surface_at(*nb.chart, w, X, &face)) continue;
            const V3 nv = normal_at(X, face);
            int flips;
            if (badness_at(v, nb, w, X, nv, &flips) < 0 || flips > now_flips) continue;
            const double d = dist2(X);
            if (d < best) {
                best = d;
                best_w = w;
                best_n = nv;
                std::copy(X, X + 3, best_x);
                found = true;
            }
        }
        // Kept only where the edges around v do not leave the surface more:
        // on a crease or a flat face the map's best point can pull a
        // vertex off the line that carries the shape.
        if (!found) return false;
        const double e_new = midpoint_error(v, best_x);
        if (e_new > tolerance2 * na && e_new > midpoint_error(v, now) * (1 + 1e-9)) return false;
        MapPoint np;
        if (!locator.from_chart(*nb.chart, best_w, np)) return false;
        param[v] = np;
        vnormal[v] = best_n;
        std::copy(best_x, best_x + 3, &x[3 * size_t(v)]);
        return true;
    }

    double tolerance2 = 0;  // squared distance from the surface a relaxed edge may reach anyway

    // Sum of squared distances to the input surface from the midpoints of
    // the edges from X to the vertices nb[0..count); sets *sharp if one of
    // them is nearest a face by a crease.
    double midpoint_error(const uint32_t *nb, size_t count, const double X[3], bool *sharp = nullptr) const {
        double e = 0;
        for (size_t i = 0; i < count; ++i) {
            const double *q = &x[3 * size_t(nb[i])];
            const double m[3] = {0.5 * (X[0] + q[0]), 0.5 * (X[1] + q[1]), 0.5 * (X[2] + q[2])};
            const SurfaceIndex::Hit hit = surface.closest(m);
            e += hit.dist2;
            if (sharp) *sharp = *sharp || near_crease[hit.face];
        }
        return e;
    }
    // ... for the edges of lattice vertex v (at X).
    double midpoint_error(uint32_t v, const double X[3]) const {
        return midpoint_error(&adj[adj_start[v]], adj_start[v + 1] - adj_start[v], X);
    }

    // The mean normal of the part of the surface a lattice triangle stands
    // for, sampled where its corners lie (chart-free: the same whichever
    // chart a caller works in); corner `v` may be given another normal.
    V3 patch_normal(uint32_t t, uint32_t v = UINT32_MAX, const V3 *nv = nullptr) const {
        V3 n = {0, 0, 0};
        for (int j = 0; j < 3; ++j) {
            const uint32_t q = tri[3 * size_t(t) + size_t(j)];
            const V3 &m = q == v && nv ? *nv : vnormal[q];
            for (int a = 0; a < 3; ++a) n[a] += m[a];
        }
        return n;
    }

    // Per lattice triangle, the mean normal of the surface it stands for
    // (3 per triangle).
    std::vector<double> stands_for() const {
        std::vector<double> r(tri.size(), 0.0);
        for (size_t t = 0; t < tri.size() / 3; ++t) {
            const V3 n = patch_normal(uint32_t(t));
            std::copy(n.begin(), n.end(), &r[3 * t]);
        }
        return r;
    }

    // Vertex v's triangles laid out in one chart.
    struct Neighbourhood {
        const Chart *chart = nullptr;
        V2 u;
        std::vector<uint32_t> tris;
        std::vector<std::array<V2, 3>> flat;
        std::vector<int> self;  // v's corner in each
        double mean_area2 = 0;  // mean of twice their areas (on the surface)
    };
    bool neighbourhood(uint32_t v, Neighbourhood &nb) const {
        for (int ci = 0; ci < 4; ++ci) {
            const Chart &ch = chart(v, ci);
            if (!in_chart(ch, v, nb.u)) continue;
            nb.chart = &ch;
            nb.tris.clear();
            nb.flat.clear();
            nb.self.clear();
            bool ok = true;
            for (uint32_t i = tri_start[v]; i < tri_start[v + 1] && ok; ++i) {
                const uint32_t t = tri_of[i];
                std::array<V2, 3> k2;
                int at = 0;
                for (int j = 0; j < 3 && ok; ++j) {
                    if (tri[3 * t + j] == v) at = j;
                    ok = in_chart(ch, tri[3 * t + j], k2[size_t(j)]);
                }
                nb.tris.push_back(t);
                nb.flat.push_back(k2);
                nb.self.push_back(at);
                V3 P[3];
                for (int j = 0; j < 3; ++j)
                    for (int a = 0; a < 3; ++a) P[j][a] = x[3 * size_t(tri[3 * t + j]) + a];
                const V3 e1 = {P[1][0] - P[0][0], P[1][1] - P[0][1], P[1][2] - P[0][2]};
                const V3 e2 = {P[2][0] - P[0][0], P[2][1] - P[0][1], P[2][2] - P[0][2]};
                const V3 n = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
                nb.mean_area2 += std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            }
            nb.mean_area2 /= double(std::max<size_t>(1, nb.tris.size()));
            if (ok) return true;
        }
        return false;
    }

    // How badly the triangles around v face against the surface they stand
    // for with v at chart point w and surface point X: the sum over them of
    // max(0, 0.25 - cos) of the angle between their normal and the input
    // face's; flips counts those at 90 degrees or more. Negative if w folds
    // the lattice in the parameter plane or lies off the map.
    double badness_at(uint32_t v, const Neighbourhood &nb, const V2 &w, const double X[3], const V3 &nv,
                      int *flips) const {
        double bad = 0;
        *flips = 0;
        for (size_t i = 0; i < nb.tris.size(); ++i) {
            std::array<V2, 3> k2 = nb.flat[i];
            k2[size_t(nb.self[i])] = w;
            if (!(orient(k2[0], k2[1], k2[2]) > 0)) return -1;
            const V3 pn = patch_normal(nb.tris[i], v, &nv);
            V3 P[3];
            for (int j = 0; j < 3; ++j) {
                const uint32_t q = tri[3 * size_t(nb.tris[i]) + size_t(j)];
                const double *src = q == v ? X : &x[3 * size_t(q)];
                P[j] = {src[0], src[1], src[2]};
            }
            const V3 e1 = {P[1][0] - P[0][0], P[1][1] - P[0][1], P[1][2] - P[0][2]};
            const V3 e2 = {P[2][0] - P[0][0], P[2][1] - P[0][1], P[2][2] - P[0][2]};
            const V3 nrm = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
            const double l = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
            const double pl = std::sqrt(pn[0] * pn[0] + pn[1] * pn[1] + pn[2] * pn[2]);
            // A sliver (below a hundredth of the mean area around v now)
            // counts as turned over: its normal means nothing.
            const double cosine = l > 0.01 * nb.mean_area2 && pl > 0
                                      ? (nrm[0] * pn[0] + nrm[1] * pn[1] + nrm[2] * pn[2]) / (l * pl)
                                      : -1;
            if (cosine <= 0) ++*flips;
            bad += std::max(0.0, 0.25 - cosine);
        }
        return bad;
    }

    // Moves v in the parameter domain (towards the centroid of its
    // neighbours there, towards one of them, or to a point of a grid over
    // them) where its triangles face the surface better, and no more of
    // them against it. True if it moved.
    bool unflip_vertex(uint32_t v) {
        Neighbourhood nb;
        if (!neighbourhood(v, nb)) return false;
        int now_flips;
        const double now = badness_at(v, nb, nb.u, &x[3 * size_t(v)], vnormal[v], &now_flips);
        if (now <= 0) return false;
        std::vector<V2> ring;
        V2 c = {0, 0};
        for (uint32_t i = adj_start[v]; i < adj_start[v + 1]; ++i) {
            V2 w;
            if (!in_chart(*nb.chart, adj[i], w)) return false;
            ring.push_back(w);
            c.x += w.x, c.y += w.y;
        }
        c.x /= double(ring.size()), c.y /= double(ring.size());
        std::vector<V2> tries;
        for (double s : {1.0, 0.5, 0.25}) tries.push_back({nb.u.x + s * (c.x - nb.u.x), nb.u.y + s * (c.y - nb.u.y)});
        for (const V2 &w : ring)
            for (double s : {0.5, 0.25}) tries.push_back({nb.u.x + s * (w.x - nb.u.x), nb.u.y + s * (w.y - nb.u.y)});
        // And a grid over the ring's bounding box, for what no straight
        // move reaches.
        double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
        for (const V2 &w : ring) {
            lo[0] = std::min(lo[0], w.x), lo[1] = std::min(lo[1], w.y);
            hi[0] = std::max(hi[0], w.x), hi[1] = std::max(hi[1], w.y);
        }
        const int G = 12;
        for (int i = 1; i < G; ++i)
            for (int j = 1; j < G; ++j)
                tries.push_back({lo[0] + (hi[0] - lo[0]) * i / G, lo[1] + (hi[1] - lo[1]) * j / G});
        double best = now;
        V2 best_w;
        double best_x[3];
        V3 best_n = vnormal[v];
        for (const V2 &w : tries) {
            double X[3];
            uint32_t face;
            int flips;
            if (!surface_at(*nb.chart, w, X, &face)) continue;
            const V3 nv = {input_normal[3 * size_t(face)], input_normal[3 * size_t(face) + 1], input_normal[3 * size_t(face) + 2]};
            const double b = badness_at(v, nb, w, X, nv, &flips);
            if (b >= 0 && b < best - 1e-9 && flips <= now_flips) {
                best = b;
                best_w = w;
                best_n = nv;
                std::copy(X, X + 3, best_x);
            }
        }
        MapPoint np;
        if (best == now || !locator.from_chart(*nb.chart, best_w, np)) return false;
        param[v] = np;
        vnormal[v] = best_n;
        std::copy(best_x, best_x + 3, &x[3 * size_t(v)]);
        return true;
    }

    // Whether triangle t, with v at X (if v is one of its corners), faces
    // against the surface it stands for (or has no area).
    bool turned(uint32_t t, uint32_t v, const double X[3]) const {
        V3 P[3];
        for (int j = 0; j < 3; ++j) {
            const uint32_t q = tri[3 * size_t(t) + size_t(j)];
            const double *src = q == v ? X : &x[3 * size_t(q)];
            P[j] = {src[0], src[1], src[2]};
        }
        const V3 e1 = {P[1][0] - P[0][0], P[1][1] - P[0][1], P[1][2] - P[0][2]};
        const V3 e2 = {P[2][0] - P[0][0], P[2][1] - P[0][1], P[2][2] - P[0][2]};
        const V3 nrm = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        const V3 pn = patch_normal(t);
        return !(nrm[0] * pn[0] + nrm[1] * pn[1] + nrm[2] * pn[2] > 0);
    }

    // A fold at a base vertex, which no move of one vertex undoes when the
    // map turns its lattice neighbours the wrong way round: lay the ring out
    // again in the tangent plane, in the triangles' cyclic order at even
    // angles (rotated to the best fit of the present ones), each at its
    // present distance and height. True if fewer faces around the ring are
    // turned after it; otherwise nothing changes.
    bool relayout_ring(uint32_t b) {
        // The ring in cyclic order: triangle (b, p, q) gives the step p -> q.
        std::map<uint32_t, uint32_t> next;
        for (uint32_t i = tri_start[b]; i < tri_start[b + 1]; ++i) {
            const uint32_t t = tri_of[i];
            int j = 0;
            while (tri[3 * size_t(t) + size_t(j)] != b) ++j;
            next[tri[3 * size_t(t) + size_t((j + 1) % 3)]] = tri[3 * size_t(t) + size_t((j + 2) % 3)];
        }
        if (next.size() < 3 || on_boundary[b]) return false;
        std::vector<uint32_t> ring = {next.begin()->first};
        while (ring.size() <= next.size()) {
            const auto it = next.find(ring.back());
            if (it == next.end()) return false;
            if (it->second == ring.front()) break;
            ring.push_back(it->second);
        }
        if (ring.size() != next.size()) return false;
        for (uint32_t r : ring)
            if (r < V0 || on_boundary[r]) return false;
        const V3 &nb = vnormal[b];
        const double nl = std::sqrt(nb[0] * nb[0] + nb[1] * nb[1] + nb[2] * nb[2]);
        if (!(nl > 0)) return false;
        const V3 n = {nb[0] / nl, nb[1] / nl, nb[2] / nl};
        V3 t1, t2;
        tangent_frame(n, t1, t2);
        const double *c = &x[3 * size_t(b)];
        const size_t m = ring.size();
        const double two_pi = 2 * 3.14159265358979323846;
        std::vector<double> rho(m), height(m), phi(m);
        double sx = 0, sy = 0;
        for (size_t i = 0; i < m; ++i) {
            const double *q = &x[3 * size_t(ring[i])];
            const double d[3] = {q[0] - c[0], q[1] - c[1], q[2] - c[2]};
            const double u = d[0] * t1[0] + d[1] * t1[1] + d[2] * t1[2], w = d[0] * t2[0] + d[1] * t2[1] + d[2] * t2[2];
            height[i] = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
            rho[i] = std::sqrt(u * u + w * w);
            phi[i] = std::atan2(w, u);
            sx += std::cos(phi[i] - two_pi * double(i) / double(m));
            sy += std::sin(phi[i] - two_pi * double(i) / double(m));
        }
        const double theta0 = std::atan2(sy, sx);
        std::vector<uint32_t> faces;
        for (uint32_t r : ring)
            for (uint32_t i = tri_start[r]; i < tri_start[r + 1]; ++i) faces.push_back(tri_of[i]);
        std::sort(faces.begin(), faces.end());
        faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
        auto count = [&] {
            size_t k = 0;
            for (uint32_t t : faces) k += turned(t, UINT32_MAX, nullptr);
            return k;
        };
        const size_t before = count();
        std::vector<double> saved;
        for (uint32_t r : ring) saved.insert(saved.end(), &x[3 * size_t(r)], &x[3 * size_t(r)] + 3);
        for (size_t i = 0; i < m; ++i) {
            const double a = theta0 + two_pi * double(i) / double(m);
            for (int k = 0; k < 3; ++k)
                x[3 * size_t(ring[i]) + size_t(k)] =
                    c[k] + rho[i] * (std::cos(a) * t1[size_t(k)] + std::sin(a) * t2[size_t(k)]) + height[i] * n[size_t(k)];
        }
        if (count() < before) return true;
        for (size_t i = 0; i < m; ++i) std::copy(&saved[3 * i], &saved[3 * i] + 3, &x[3 * size_t(ring[i])]);
        return false;
    }

    // The corners of every triangle turned against its surface, sorted.
    std::vector<uint32_t> turned_corners() const {
        std::vector<uint32_t> r;
        for (size_t t = 0; t < tri.size() / 3; ++t)
            if (turned(uint32_t(t), UINT32_MAX, nullptr))
                for (int j = 0; j < 3; ++j) r.push_back(tri[3 * t + j]);
        std::sort(r.begin(), r.end());
        r.erase(std::unique(r.begin(), r.end()), r.end());
        return r;
    }

    // The last resort for a vertex of faces still turned over after the
    // repair in the parameter domain (slivers at base vertices on tips,
    // where no point of the surface in reach serves): the shortest step in
    // space that turns its first turned face the right way (along the
    // gradient of that face's normal against the surface's) or a step
    // towards the centroid of its neighbours, whichever turns every face
    // around it the right way. The step leaves the surface by a fraction of
    // an edge, for a handful of vertices. True if it moved.
    bool untangle_vertex(uint32_t v) {
        const double *now = &x[3 * size_t(v)];
        std::vector<std::array<double, 3>> steps;
        for (uint32_t i = tri_start[v]; i < tri_start[v + 1]; ++i) {
            const uint32_t t = tri_of[i];
            if (!turned(t, v, now)) continue;
            int j = 0;
            V3 P[3];
            for (int k = 0; k < 3; ++k) {
                const uint32_t q = tri[3 * size_t(t) + size_t(k)];
                if (q == v) j = k;
                P[k] = {x[3 * size_t(q)], x[3 * size_t(q) + 1], x[3 * size_t(q) + 2]};
            }
            const V3 pn = patch_normal(t);
            const V3 &A = P[(j + 2) % 3], &B = P[(j + 1) % 3];
            const V3 d = {A[0] - B[0], A[1] - B[1], A[2] - B[2]};
            // d/dP_j of ((P1 - P0) x (P2 - P0)) . pn is pn x (P_(j+2) - P_(j+1)).
            const V3 g = {pn[1] * d[2] - pn[2] * d[1], pn[2] * d[0] - pn[0] * d[2], pn[0] * d[1] - pn[1] * d[0]};
            const V3 e1 = {P[1][0] - P[0][0], P[1][1] - P[0][1], P[1][2] - P[0][2]};
            const V3 e2 = {P[2][0] - P[0][0], P[2][1] - P[0][1], P[2][2] - P[0][2]};
            const V3 nrm = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
            const double gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
            const double need = -(nrm[0] * pn[0] + nrm[1] * pn[1] + nrm[2] * pn[2]);
            if (gg > 0)
                for (double k : {1.5, 3.0, 6.0, 12.0}) {
                    const double s = k * std::max(need, 1e-12 * gg) / gg;
                    steps.push_back({s * g[0], s * g[1], s * g[2]});
                }
            break;
        }
        double c[3] = {0, 0, 0};
        const uint32_t na = adj_start[v + 1] - adj_start[v];
        for (uint32_t i = adj_start[v]; i < adj_start[v + 1]; ++i)
            for (int a = 0; a < 3; ++a) c[a] += x[3 * size_t(adj[i]) + size_t(a)] / na;
        if (na)
            for (double s : {0.1, 0.25, 0.5, 1.0}) steps.push_back({s * (c[0] - now[0]), s * (c[1] - now[1]), s * (c[2] - now[2])});
        // And a ring of steps in the tangent plane, out to the mean edge.
        const V3 &nv = vnormal[v];
        const double nl = std::sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
        double mean_edge = 0;
        for (uint32_t i = adj_start[v]; i < adj_start[v + 1]; ++i) {
            const double *q = &x[3 * size_t(adj[i])];
            mean_edge += std::sqrt((q[0] - now[0]) * (q[0] - now[0]) + (q[1] - now[1]) * (q[1] - now[1]) +
                                   (q[2] - now[2]) * (q[2] - now[2])) / na;
        }
        if (nl > 0 && mean_edge > 0) {
            const V3 n = {nv[0] / nl, nv[1] / nl, nv[2] / nl};
            V3 t1, t2;
            tangent_frame(n, t1, t2);
            for (double r : {0.05, 0.15, 0.3, 0.5})
                for (int k = 0; k < 16; ++k) {
                    const double a = 2 * 3.14159265358979 * k / 16, cs = r * mean_edge * std::cos(a), sn = r * mean_edge * std::sin(a);
                    steps.push_back({cs * t1[0] + sn * t2[0], cs * t1[1] + sn * t2[1], cs * t1[2] + sn * t2[2]});
                }
        }
        // In a fold of several faces no single vertex turns all of them:
        // the step that leaves the fewest turned, if fewer than now.
        int before = 0;
        for (uint32_t i = tri_start[v]; i < tri_start[v + 1]; ++i) before += turned(tri_of[i], v, now);
        int best = before;
        double best_x[3];
        for (const auto &st : steps) {
            const double X[3] = {now[0] + st[0], now[1] + st[1], now[2] + st[2]};
            int after = 0;
            for (uint32_t i = tri_start[v]; i < tri_start[v + 1]; ++i) after += turned(tri_of[i], v, X);
            if (after < best) {
                best = after;
                std::copy(X, X + 3, best_x);
                if (!after) break;
            }
        }
        if (best == before) return false;
        std::copy(best_x, best_x + 3, &x[3 * size_t(v)]);
        return true;
    }

    // Vertex v in chart ch, its base point taken in face F where it lies on
    // F's boundary: a point on an edge belongs to both faces there, and a
    // chart that lays the two out apart (a face chart's neighbours) would
    // put it in two places.
    bool in_chart_from(const Chart &ch, uint32_t v, uint32_t F, V2 &out) const {
        if (v < V0) return locator.vertex_to_chart(ch, to_map[v], out);
        MapPoint p = param[v];
        if (p.face != F) {
            const uint32_t *pc = &map.base.indices[3 * size_t(p.face)], *fc = &map.base.indices[3 * size_t(F)];
            std::array<double, 3> b = {0, 0, 0};
            bool in_f = true;
            for (int c = 0; c < 3 && in_f; ++c) {
                if (!(p.b[size_t(c)] > 1e-12)) continue;
                int k = 0;
                while (k < 3 && fc[k] != pc[c]) ++k;
                if (k == 3) in_f = false;
                else b[size_t(k)] = p.b[size_t(c)];
            }
            if (in_f) p = {F, b};
        }
        return locator.to_chart(ch, p, out);
    }

    // A chart that holds every vertex of vs, seen from face F: F's face
    // chart, the stars of its corners, or those of the first vertex.
    const Chart *common_chart(const uint32_t *vs, size_t count, uint32_t F) const {
        std::vector<const Chart *> cand = {&locator.face_chart(F)};
        for (int c = 0; c < 3; ++c) cand.push_back(&locator.vertex_chart(map.base.indices[3 * size_t(F) + size_t(c)]));
        if (vs[0] >= V0)
            for (int ci = 0; ci < 4; ++ci) cand.push_back(&chart(vs[0], ci));
        for (const Chart *ch : cand) {
            V2 w;
            size_t i = 0;
            while (i < count && in_chart_from(*ch, vs[i], F, w)) ++i;
            if (i == count) return ch;
        }
        return nullptr;
    }

    // Normal-mesh placement (after Guskov et al., "Normal meshes", 2000),
    // level by level: a new vertex starts at the midpoint of its parents in
    // the parameter domain and moves there, within the triangles its level
    // makes around it, to where the surface point lies on the line through
    // its butterfly prediction along the coarse surface's normal. The
    // wavelet, that point minus the prediction, then has (almost) no
    // tangential part, which carries no shape and costs bits: with
    // midpoint placement it is 70 to 80 % of the wavelet energy at every
    // level. Finer levels start from the midpoints of the moved vertices,
    // so that a coarse vertex carries its patch along. Prediction is the
    // decoder's (srm_predict) on the grid.
    struct EdgeItem {
        srm_pt p, q;  // an edge of the coarser level, in the frame of the face on its left
        uint32_t vid; // its midpoint
    };
    void place_normal() {
        uint32_t L = 0;
        while ((1u << L) < n) ++L;
        std::vector<int32_t> gpos(3 * size_t(V));
        for (uint32_t l = 1; l <= L; ++l) {
            for (size_t i = 0; i < gpos.size(); ++i)
                gpos[i] = int32_t(std::floor((x[i] - grid.origin[i % 3]) / step + 0.5));
            std::vector<EdgeItem> items;
            srm_for_each_edge(&topo, n, 1u << (L - l + 1),
                              [](void *ctx, const srm_pt *p, const srm_pt *q, uint32_t vid) {
                                  static_cast<std::vector<EdgeItem> *>(ctx)->push_back({*p, *q, vid});
                              },
                              &items);
            const int32_t h = int32_t(1u << (L - l));
            // Parents' midpoints first: the start of every vertex of the level.
            for (const EdgeItem &it : items) {
                const uint32_t pq[2] = {srm_pt_vid(&topo, n, &it.p), srm_pt_vid(&topo, n, &it.q)};
                const uint32_t F = frame_face[it.p.f];
                const Chart *ch = common_chart(pq, 2, F);
                V2 a, b;
                MapPoint mp;
                double X[3];
                if (!ch || !in_chart_from(*ch, pq[0], F, a) || !in_chart_from(*ch, pq[1], F, b)) continue;
                const V2 mid = {0.5 * (a.x + b.x), 0.5 * (a.y + b.y)};
                if (!locator.from_chart(*ch, mid, mp) || !surface_at(*ch, mid, X)) continue;
                param[it.vid] = mp;
                std::copy(X, X + 3, &x[3 * size_t(it.vid)]);
            }
            for (const EdgeItem &it : items)
                if (!(*plain)[frame_face[it.p.f]] && move_to_normal(it, h, gpos)) ++stats.normal_moves;
        }
    }

    // Moves the midpoint of edge it (spacing 2h) towards the normal through
    // its prediction (from the coarser vertices' grid positions gpos). True
    // if it moved.
    bool move_to_normal(const EdgeItem &it, int32_t h, const std::vector<int32_t> &gpos) {
        const int32_t sp = 2 * h;
        const int dir = srm_pt_dir(&it.p, &it.q, sp);
        if (dir < 0) return false;
        // The level's neighbours of the new vertex, counter-clockwise,
        // and the coarse triangles on either side of its edge.
        srm_pt m = it.p;
        srm_pt_step(&m, dir, h);
        uint32_t ring[6];
        bool all = true;
        for (int k = 0; k < 6 && all; ++k) {
            srm_pt r = m;
            srm_pt_step(&r, dir + k, h);
            all = srm_pt_normalize(&topo, &r) != 0;
            if (all) ring[k] = srm_pt_vid(&topo, n, &r);
        }
        if (!all) return false;  // on the boundary: it stays at the midpoint
        srm_pt ol = it.p, orr = it.p;
        srm_pt_step(&ol, dir + 1, sp);
        srm_pt_step(&orr, dir + 5, sp);
        if (!srm_pt_normalize(&topo, &ol) || !srm_pt_normalize(&topo, &orr)) return false;
        const uint32_t vp = srm_pt_vid(&topo, n, &it.p), vq = srm_pt_vid(&topo, n, &it.q),
                       vl = srm_pt_vid(&topo, n, &ol), vr = srm_pt_vid(&topo, n, &orr);
        uint32_t vs[7] = {it.vid, ring[0], ring[1], ring[2], ring[3], ring[4], ring[5]};
        const uint32_t F = frame_face[it.p.f];
        const Chart *ch = common_chart(vs, 7, F);
        if (!ch) return false;
        V2 w, k2[6];
        in_chart_from(*ch, it.vid, F, w);
        for (int k = 0; k < 6; ++k) in_chart_from(*ch, ring[k], F, k2[k]);
        double area0[6];
        for (int k = 0; k < 6; ++k) area0[k] = orient(w, k2[k], k2[(k + 1) % 6]);
        // In the parameter domain the level's triangles around it keep
        // their orientation and 30 % of their area, and it keeps half
        // its distance to each neighbour: finer levels start from
        // these triangles' midpoints.
        const V2 w0 = w;
        auto valid = [&](const V2 &c) {
            for (int k = 0; k < 6; ++k) {
                if (!(orient(c, k2[k], k2[(k + 1) % 6]) > 0.3 * std::max(0.0, area0[k]))) return false;
                if (std::hypot(c.x - k2[k].x, c.y - k2[k].y) < 0.5 * std::hypot(w0.x - k2[k].x, w0.y - k2[k].y)) return false;
            }
            return true;
        };
        int32_t pred[3];
        srm_predict(&topo, n, gpos.data(), &it.p, &it.q, pred);
        const V3 P = {grid.origin[0] + pred[0] * step, grid.origin[1] + pred[1] * step, grid.origin[2] + pred[2] * step};
        auto at = [&](uint32_t v) { return V3{x[3 * size_t(v)], x[3 * size_t(v) + 1], x[3 * size_t(v) + 2]}; };
        const V3 A = at(vp), B = at(vq), C = at(vl), D = at(vr);
        const V3 e = {B[0] - A[0], B[1] - A[1], B[2] - A[2]};
        const V3 cl = {C[0] - A[0], C[1] - A[1], C[2] - A[2]}, dr = {D[0] - A[0], D[1] - A[1], D[2] - A[2]};
        V3 N = {e[1] * cl[2] - e[2] * cl[1] + dr[1] * e[2] - dr[2] * e[1],
                e[2] * cl[0] - e[0] * cl[2] + dr[2] * e[0] - dr[0] * e[2],
                e[0] * cl[1] - e[1] * cl[0] + dr[0] * e[1] - dr[1] * e[0]};
        const double nl = std::sqrt(N[0] * N[0] + N[1] * N[1] + N[2] * N[2]);
        if (!(nl > 0) || !valid(w)) return false;
        for (double &c : N) c /= nl;
        // Tangential offset from the prediction, and a little of the
        // normal one so that the search has one minimum.
        auto residual = [&](const double X[3], double r[3]) {
            const double d[3] = {X[0] - P[0], X[1] - P[1], X[2] - P[2]};
            const double dn = d[0] * N[0] + d[1] * N[1] + d[2] * N[2];
            for (int c = 0; c < 3; ++c) r[c] = d[c] - 0.9 * dn * N[c];
        };
        auto cost = [&](const double r[3]) { return r[0] * r[0] + r[1] * r[1] + r[2] * r[2]; };
        double X[3], r[3];
        uint32_t xface;
        if (!surface_at(*ch, w, X, &xface)) return false;
        residual(X, r);
        double now = cost(r);
        // In space, the level's triangles around it keep to the surface:
        // no more of them than at the start turn 80 degrees or more from
        // the input face under it, and none shrinks below a third.
        auto faces = [&](const double Y[3], uint32_t yface, double *area, int *bad) {
            const double *sn = &input_normal[3 * size_t(yface)];
            *bad = 0;
            for (int k = 0; k < 6; ++k) {
                const double *B = &x[3 * size_t(ring[k])], *C = &x[3 * size_t(ring[(k + 1) % 6])];
                const double u[3] = {B[0] - Y[0], B[1] - Y[1], B[2] - Y[2]}, v[3] = {C[0] - Y[0], C[1] - Y[1], C[2] - Y[2]};
                const double t[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
                area[k] = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
                *bad += !(t[0] * sn[0] + t[1] * sn[1] + t[2] * sn[2] > 0.17 * area[k]);
            }
        };
        double area_start[6], area_c[6];
        int bad_start, bad_c;
        faces(X, xface, area_start, &bad_start);
        // And the midpoints of its edges to the level's neighbours get no
        // further from the surface than at the start near a crease of the
        // input (faces at 30 degrees or more) or where its faces are large at
        // the level's scale (twice its triangles or more): there the
        // normal's point would cut the corner (and lose the exact fit of a
        // mesh whose base is its own faces). Elsewhere the surface is smooth
        // at the level's scale and they may go where the normal says.
        double mean_area = 0;
        for (double a : area_start) mean_area += a / 6;
        bool sharp = near_crease[xface] || input_area2[xface] >= 2 * mean_area;
        const double edge_start = midpoint_error(ring, 6, X, &sharp) * (1 + 1e-9);
        // Never further from the prediction than the midpoint is:
        // the wavelet does not grow, and the search does not cross
        // to another sheet of the surface.
        auto dist2 = [&](const double Y[3]) {
            return (Y[0] - P[0]) * (Y[0] - P[0]) + (Y[1] - P[1]) * (Y[1] - P[1]) + (Y[2] - P[2]) * (Y[2] - P[2]);
        };
        const double start2 = dist2(X);
        V2 pa, pb;
        in_chart_from(*ch, vp, F, pa);
        in_chart_from(*ch, vq, F, pb);
        const double dstep = 0.05 * std::hypot(pb.x - pa.x, pb.y - pa.y);
        bool moved = false;
        for (int iter = 0; iter < 4 && dstep > 0; ++iter) {
            // Gauss-Newton on the residual, derivatives by differences.
            double Xu[3], Xv[3], ru[3], rv[3];
            if (!surface_at(*ch, {w.x + dstep, w.y}, Xu) || !surface_at(*ch, {w.x, w.y + dstep}, Xv)) break;
            residual(Xu, ru);
            residual(Xv, rv);
            double ju[3], jv[3];
            for (int c = 0; c < 3; ++c) ju[c] = (ru[c] - r[c]) / dstep, jv[c] = (rv[c] - r[c]) / dstep;
            const double a11 = ju[0] * ju[0] + ju[1] * ju[1] + ju[2] * ju[2], a12 = ju[0] * jv[0] + ju[1] * jv[1] + ju[2] * jv[2],
                         a22 = jv[0] * jv[0] + jv[1] * jv[1] + jv[2] * jv[2];
            const double b1 = -(ju[0] * r[0] + ju[1] * r[1] + ju[2] * r[2]), b2 = -(jv[0] * r[0] + jv[1] * r[1] + jv[2] * r[2]);
            const double det = a11 * a22 - a12 * a12;
            if (!(det > 1e-12 * (a11 * a22) && det > 0)) break;
            const V2 delta = {(b1 * a22 - b2 * a12) / det, (a11 * b2 - a12 * b1) / det};
            bool better = false;
            for (double s : {1.0, 0.5, 0.25}) {
                const V2 c = {w.x + s * delta.x, w.y + s * delta.y};
                double Xc[3], rc[3];
                uint32_t cface;
                if (!valid(c) || !surface_at(*ch, c, Xc, &cface) || dist2(Xc) > start2) continue;
                faces(Xc, cface, area_c, &bad_c);
                bool shrinks = bad_c > bad_start;
                for (int k = 0; k < 6; ++k) shrinks = shrinks || area_c[k] < area_start[k] / 3;
                if (shrinks) continue;
                residual(Xc, rc);
                if (!(cost(rc) < now)) continue;
                bool sharp_c = sharp || near_crease[cface];
                const double e = midpoint_error(ring, 6, Xc, &sharp_c);
                if (sharp_c && e > edge_start) continue;
                w = c;
                now = cost(rc);
                std::copy(Xc, Xc + 3, X);
                std::copy(rc, rc + 3, r);
                better = moved = true;
                break;
            }
            if (!better) break;
        }
        MapPoint mp;
        if (!moved || !locator.from_chart(*ch, w, mp)) return false;
        param[it.vid] = mp;
        std::copy(X, X + 3, &x[3 * size_t(it.vid)]);
        return true;
    }

    const std::vector<uint8_t> *plain = nullptr;  // per map base face: its vertices stay at midpoints

    std::vector<double> input_normal, input_area2;  // per input face: unit normal, twice the area
    std::vector<uint8_t> near_crease;               // per input face: a corner on a crease
    void normals_of(const Mesh &in) {
        input_normal.assign(3 * in.num_faces(), 0.0);
        input_area2.assign(in.num_faces(), 0.0);
        for (size_t f = 0; f < in.num_faces(); ++f) {
            V3 P[3];
            for (int j = 0; j < 3; ++j)
                for (int a = 0; a < 3; ++a) P[j][a] = in.positions[3 * size_t(in.indices[3 * f + j]) + a];
            const V3 e1 = {P[1][0] - P[0][0], P[1][1] - P[0][1], P[1][2] - P[0][2]};
            const V3 e2 = {P[2][0] - P[0][0], P[2][1] - P[0][1], P[2][2] - P[0][2]};
            const V3 n = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
            const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            for (int a = 0; a < 3; ++a) input_normal[3 * f + size_t(a)] = l > 0 ? n[a] / l : 0;
            input_area2[f] = l;
        }
        near_crease = faces_near_creases(in, input_normal, false);
    }
};

}  // namespace

namespace {

}  // namespace

std::vector<uint8_t> faces_near_creases(const Mesh &in, const std::vector<double> &unit_normals, bool by_edge) {
    // An edge whose faces turn by 30 degrees or more is a crease.
    std::unordered_map<uint64_t, uint32_t> half;
    for (size_t f = 0; f < in.num_faces(); ++f)
        for (int j = 0; j < 3; ++j)
            half[uint64_t(in.indices[3 * f + size_t(j)]) << 32 | in.indices[3 * f + size_t((j + 1) % 3)]] = uint32_t(f);
    std::vector<uint8_t> sharp(in.num_vertices(), 0), near(in.num_faces(), 0);
    for (const auto &e : half) {
        const auto t = half.find(e.first << 32 | e.first >> 32);
        if (t == half.end()) continue;
        const double *a = &unit_normals[3 * size_t(e.second)], *b = &unit_normals[3 * size_t(t->second)];
        if (!(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] < 0.866)) continue;
        sharp[e.first >> 32] = sharp[e.first & 0xffffffffu] = 1;
        near[e.second] = near[t->second] = 1;
    }
    if (!by_edge)
        for (size_t f = 0; f < in.num_faces(); ++f)
            for (int j = 0; j < 3; ++j) near[f] = near[f] || sharp[in.indices[3 * f + size_t(j)]];
    return near;
}

std::vector<double> face_unit_normals(const Mesh &in) {
    std::vector<double> out(3 * in.num_faces(), 0.0);
    for (size_t f = 0; f < in.num_faces(); ++f) {
        const float *P[3];
        for (int j = 0; j < 3; ++j) P[j] = &in.positions[3 * size_t(in.indices[3 * f + size_t(j)])];
        const double e1[3] = {double(P[1][0]) - P[0][0], double(P[1][1]) - P[0][1], double(P[1][2]) - P[0][2]};
        const double e2[3] = {double(P[2][0]) - P[0][0], double(P[2][1]) - P[0][1], double(P[2][2]) - P[0][2]};
        const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int a = 0; a < 3; ++a) out[3 * f + size_t(a)] = l > 0 ? n[a] / l : 0;
    }
    return out;
}

namespace {

// One fit; `plain` marks the map's base faces whose vertices stay at their
// parents' midpoints. Sets `near_flips` to the base faces around the faces
// still turned over at the end (empty if none is).
FitResult fit_once(const srm_topo &topo, uint32_t levels, const int32_t *base_grid, const srm_grid &grid,
                   const Mesh &input, const SurfaceIndex &surface, const SurfaceMap &map, const FitOptions &o,
                   const std::vector<uint8_t> &plain, std::vector<uint32_t> &near_flips) {
    Fitter f(topo, levels, input, surface, map, grid);
    f.plain = &plain;
    f.V = srm_lattice_vertex_count(&topo, f.n);
    if (f.V == 0) throw Error("the semi-regular mesh would have more than 2^31 vertices; use fewer levels");
    f.x.assign(3 * size_t(f.V), 0.0);
    f.param.assign(f.V, MapPoint());
    for (uint32_t v = 0; v < f.V0; ++v)
        for (int c = 0; c < 3; ++c) f.x[3 * v + c] = grid.origin[c] + double(base_grid[3 * v + c]) * f.step;
    f.match_base();
    // Base vertices sit at their input positions (the decoded ones are
    // these, quantized); the rest go through the map.
    for (uint32_t v = 0; v < f.V0; ++v)
        for (int c = 0; c < 3; ++c) f.x[3 * v + c] = map.base.positions[3 * f.to_map[v] + c];
    f.place();
    f.normals_of(input);
    f.tolerance2 = o.relax_tolerance * o.relax_tolerance;
    if (o.normal_placement) f.place_normal();
    // Untangle: vertices of triangles that face against the surface move
    // until none does or no move helps.
    f.build_adjacency();
    f.vertex_normals(input);
    for (int pass = 0; pass < o.relax_passes; ++pass) {
        size_t moved = 0;
        for (uint32_t v = f.V0; v < f.V; ++v)
            if (!f.on_boundary[v] && f.relax_vertex(v)) ++moved;
        f.stats.relaxed += moved;
        if (!moved) break;
    }
    for (int pass = 0; pass < o.repair_passes; ++pass) {
        const std::vector<double> sf = f.stands_for();
        std::vector<uint32_t> bad;
        for (size_t t = 0; t < sf.size() / 3; ++t) {
            V3 P[3];
            for (int j = 0; j < 3; ++j)
                for (int a = 0; a < 3; ++a) P[j][a] = f.x[3 * size_t(f.tri[3 * t + j]) + a];
            const V3 e1 = {P[1][0] - P[0][0], P[1][1] - P[0][1], P[1][2] - P[0][2]};
            const V3 e2 = {P[2][0] - P[0][0], P[2][1] - P[0][1], P[2][2] - P[0][2]};
            const V3 nrm = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
            const double *in = &sf[3 * t];
            if ((in[0] != 0 || in[1] != 0 || in[2] != 0) && nrm[0] * in[0] + nrm[1] * in[1] + nrm[2] * in[2] <= 0)
                for (int j = 0; j < 3; ++j) bad.push_back(f.tri[3 * t + j]);
        }
        std::sort(bad.begin(), bad.end());
        bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
        size_t moved = 0;
        for (uint32_t v : bad)
            if (v >= f.V0 && !f.on_boundary[v] && f.unflip_vertex(v)) ++moved;
        f.stats.moved += moved;
        if (o.progress) o.progress(o.progress_ctx, uint32_t(pass + 1), uint32_t(o.repair_passes));
        if (!moved) break;
    }
    // The last resorts, in rounds while they still turn faces right: moves
    // of one vertex, rings of base vertices laid out again, smoothing
    // around folds (each can leave a fold the others undo).
    for (int round = 0; round < 4; ++round) {
        const size_t untangled = f.stats.untangled;
        for (int pass = 0; pass < 10; ++pass) {
            size_t moved = 0;
            const std::vector<uint32_t> bad = f.turned_corners();
            for (uint32_t v : bad)
                if (v >= f.V0 && f.untangle_vertex(v)) ++moved;
            f.stats.untangled += moved;
            if (!moved) break;
        }
        // Folds at base vertices: their rings laid out again.
        for (uint32_t v : f.turned_corners())
            if (v < f.V0 && f.relayout_ring(v)) f.stats.untangled += f.tri_start[v + 1] - f.tri_start[v];
        // Folds no single vertex undoes: smooth the vertices around what is
        // still turned (one, two or three rings; base vertices fixed) in
        // space, up to 20 half steps towards their neighbours' centroid, and
        // keep the state that leaves the fewest turned faces.
        for (int pass = 0; pass < 3; ++pass) {
            const std::vector<uint32_t> seed = f.turned_corners();
            if (seed.empty()) break;
            long best_gain = 0;
            std::vector<uint32_t> best_region;
            std::vector<double> best_x;
            std::vector<uint32_t> region = seed;
            for (int ring = 1; ring <= 3; ++ring) {
                const size_t n0 = region.size();
                for (size_t i = 0; i < n0; ++i)
                    for (uint32_t a = f.adj_start[region[i]]; a < f.adj_start[region[i] + 1]; ++a) region.push_back(f.adj[a]);
                std::sort(region.begin(), region.end());
                region.erase(std::unique(region.begin(), region.end()), region.end());
                std::vector<uint32_t> faces;
                for (uint32_t v : region)
                    for (uint32_t i = f.tri_start[v]; i < f.tri_start[v + 1]; ++i) faces.push_back(f.tri_of[i]);
                std::sort(faces.begin(), faces.end());
                faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
                auto count = [&] {
                    long c = 0;
                    for (uint32_t t : faces) c += f.turned(t, UINT32_MAX, nullptr);
                    return c;
                };
                std::vector<double> saved;
                for (uint32_t v : region) saved.insert(saved.end(), &f.x[3 * size_t(v)], &f.x[3 * size_t(v)] + 3);
                const long before = count();
                for (int it = 0; it < 20; ++it) {
                    std::vector<double> next;
                    for (uint32_t v : region) {
                        // A boundary vertex moves along the boundary: towards
                        // its neighbours on it.
                        double c[3] = {0, 0, 0};
                        uint32_t na = 0;
                        for (uint32_t a = f.adj_start[v]; a < f.adj_start[v + 1]; ++a)
                            if (!f.on_boundary[v] || f.on_boundary[f.adj[a]]) {
                                for (int k = 0; k < 3; ++k) c[k] += f.x[3 * size_t(f.adj[a]) + size_t(k)];
                                ++na;
                            }
                        for (double &ck : c) ck /= na ? na : 1;
                        for (int k = 0; k < 3; ++k) {
                            const double now = f.x[3 * size_t(v) + size_t(k)];
                            next.push_back(v < f.V0 || !na ? now : 0.5 * now + 0.5 * c[k]);
                        }
                    }
                    for (size_t i = 0; i < region.size(); ++i)
                        std::copy(&next[3 * i], &next[3 * i] + 3, &f.x[3 * size_t(region[i])]);
                    const long gain = before - count();
                    if (gain > best_gain) {
                        best_gain = gain;
                        best_region = region;
                        best_x = next;
                    }
                    if (gain == before) break;
                }
                for (size_t i = 0; i < region.size(); ++i)
                    std::copy(&saved[3 * i], &saved[3 * i] + 3, &f.x[3 * size_t(region[i])]);
            }
            if (!best_gain) break;
            for (size_t i = 0; i < best_region.size(); ++i)
                std::copy(&best_x[3 * i], &best_x[3 * i] + 3, &f.x[3 * size_t(best_region[i])]);
            f.stats.untangled += best_region.size();
        }
        if (f.stats.untangled == untangled || f.turned_corners().empty()) break;
    }
    near_flips.clear();
    for (uint32_t v : f.turned_corners()) {
        if (v >= f.V0) {
            near_flips.push_back(f.param[v].face);
            continue;
        }
        const uint32_t b = f.to_map[v];
        for (uint32_t g = 0; g < map.base.num_faces(); ++g)
            for (int c = 0; c < 3; ++c)
                if (map.base.indices[3 * g + c] == b) near_flips.push_back(g);
    }
    std::sort(near_flips.begin(), near_flips.end());
    near_flips.erase(std::unique(near_flips.begin(), near_flips.end()), near_flips.end());
    FitResult r;
    r.surface_normal = f.stands_for();
    r.targets = std::move(f.x);
    r.stats = f.stats;
    return r;
}

}  // namespace

FitResult fit_semiregular(const srm_topo &topo, uint32_t levels, const int32_t *base_grid, const srm_grid &grid,
                          const Mesh &input, const SurfaceIndex &surface, const SurfaceMap &map,
                          const FitOptions &o) {
    std::vector<uint8_t> plain(map.base.num_faces(), 0);
    std::vector<uint32_t> near;
    FitResult r = fit_once(topo, levels, base_grid, grid, input, surface, map, o, plain, near);
    // Where faces are still turned over, normal placement can have pulled
    // vertices together where the map is already tight: again with the base
    // faces there, and those around their corners, placed at midpoints (which
    // the repair untangles on every shared mesh), while that leaves fewer.
    for (int round = 0; round < 3 && o.normal_placement && !near.empty(); ++round) {
        std::vector<uint8_t> corner(map.base.num_vertices(), 0);
        for (uint32_t g : near)
            for (int c = 0; c < 3; ++c) corner[map.base.indices[3 * g + c]] = 1;
        std::vector<uint8_t> next = plain;
        for (uint32_t g = 0; g < map.base.num_faces(); ++g)
            for (int c = 0; c < 3; ++c) next[g] = next[g] || corner[map.base.indices[3 * g + c]];
        std::vector<uint32_t> near2;
        FitResult r2 = fit_once(topo, levels, base_grid, grid, input, surface, map, o, next, near2);
        r2.stats.plain_faces = size_t(std::count(next.begin(), next.end(), uint8_t(1)));
        if (near2.size() >= near.size() && !near2.empty()) break;
        r = std::move(r2);
        near = std::move(near2);
        plain = std::move(next);
    }
    if (o.reach_passes > 0) {
        // The vertices of the last two levels (midpoints of the lattice edges
        // of spacing 2 and 4): the finest triangles are where the surface is
        // cut across; coarser vertices stay where the coarse approximations
        // a low rate shows want them, on the surface.
        const uint32_t n = 1u << levels;
        std::vector<uint32_t> indices(3 * size_t(topo.num_faces) * n * n);
        srm_lattice_triangles(&topo, n, indices.data());
        std::vector<uint8_t> movable(r.targets.size() / 3, 0);
        struct Mark {
            static void fn(void *ctx, const srm_pt *, const srm_pt *, uint32_t vid) {
                (*static_cast<std::vector<uint8_t> *>(ctx))[vid] = 1;
            }
        };
        for (uint32_t l = 1; l <= 2 && l <= levels; ++l) srm_for_each_edge(&topo, n, 1u << l, Mark::fn, &movable);
        r.stats.reached = reach_input(input, surface, indices, r.surface_normal, movable, o.reach_passes, r.targets);
    }
    return r;
}

}  // namespace srm
