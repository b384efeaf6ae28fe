// remesh.cpp - fitting the semi-regular mesh to the input surface.
//
// Every vertex of the semi-regular mesh is a point of a base face, and the
// surface map of the simplification (parameterize.hpp) sends it to the
// input surface. The decoded base mesh is the map's base mesh renumbered by
// Draco, so its vertices are matched to the map's by position first.
//
// The lattice is regular in the base faces, but the map stretches them
// unevenly (a narrow part of the input squeezed into a corner of a face
// gets few vertices). Relaxation evens this out in the parameter domain:
// each vertex moves to where the map's tangent plane comes closest to the
// centroid of its neighbours on the surface, as long as no lattice triangle
// around it turns over in the parameter plane. The lattice thus stays a
// bijection onto the surface while its vertices spread evenly on it.
#include "remesh.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "parameterize.hpp"

namespace srm {
namespace {

using V3 = std::array<double, 3>;

double orient(const V2 &a, const V2 &b, const V2 &c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

struct Fitter {
    const srm_topo &topo;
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
    std::vector<uint8_t> on_boundary;
    std::vector<uint32_t> tri, adj_start, adj, tri_start, tri_of;
    FitStats stats;

    Fitter(const srm_topo &t, uint32_t levels, const Mesh &in, const SurfaceIndex &s, const SurfaceMap &m,
           const srm_grid &g)
        : topo(t), map(m), surface(s), locator(m, in), grid(g), step(double(g.range) / double((1u << g.bits) - 1)),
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

    bool in_chart(const Chart &ch, uint32_t v, V2 &out) const {
        return v < V0 ? locator.vertex_to_chart(ch, to_map[v], out) : locator.to_chart(ch, param[v], out);
    }

    // The charts that may hold a neighbourhood of non-base vertex v: the
    // face chart of its face, then the stars of that face's corners.
    const Chart &chart(uint32_t v, int i) const {
        const MapPoint &p = param[v];
        return i == 0 ? locator.face_chart(p.face) : locator.vertex_chart(map.base.indices[3 * size_t(p.face) + size_t(i - 1)]);
    }

    // Per lattice triangle, the input face at its centroid in the
    // parameter domain: the part of the surface it stands for.
    std::vector<uint32_t> stands_for() const {
        std::vector<uint32_t> r(tri.size() / 3, UINT32_MAX);
        for (size_t t = 0; t < r.size(); ++t) {
            const uint32_t *k = &tri[3 * t];
            const uint32_t v = std::max(k[0], std::max(k[1], k[2]));  // not a base vertex
            if (v < V0) continue;
            for (int ci = 0; ci < 4 && r[t] == UINT32_MAX; ++ci) {
                const Chart &ch = chart(v, ci);
                V2 p[3];
                if (!in_chart(ch, k[0], p[0]) || !in_chart(ch, k[1], p[1]) || !in_chart(ch, k[2], p[2])) continue;
                const V2 c = {(p[0].x + p[1].x + p[2].x) / 3, (p[0].y + p[1].y + p[2].y) / 3};
                double X[3];
                uint32_t face;
                if (locator.surface(ch, c, X, nullptr, &face)) r[t] = face;
            }
        }
        return r;
    }

    // One relaxation step of vertex v; false if it stays.
    bool relax_vertex(uint32_t v) {
        for (int ci = 0; ci < 4; ++ci) {
            const Chart &ch = chart(v, ci);
            V2 u;
            if (!in_chart(ch, v, u)) continue;
            // The centroid of the neighbours on the surface.
            V3 c = {0, 0, 0};
            for (uint32_t i = adj_start[v]; i < adj_start[v + 1]; ++i)
                for (int a = 0; a < 3; ++a) c[a] += x[3 * size_t(adj[i]) + a];
            const double k = double(adj_start[v + 1] - adj_start[v]);
            for (double &e : c) e /= k;
            // Neighbour triangles in this chart.
            std::vector<std::array<V2, 3>> around;
            std::vector<int> self;
            bool ok = true;
            for (uint32_t i = tri_start[v]; i < tri_start[v + 1] && ok; ++i) {
                const uint32_t t = tri_of[i];
                std::array<V2, 3> k2;
                int at = 0;
                for (int j = 0; j < 3 && ok; ++j) {
                    if (tri[3 * t + j] == v) at = j;
                    ok = in_chart(ch, tri[3 * t + j], k2[size_t(j)]);
                }
                around.push_back(k2);
                self.push_back(at);
            }
            if (!ok) continue;
            double X[3], J[6];
            if (!locator.surface(ch, u, X, J)) continue;
            // du minimizing |X + J du - c|.
            const double a00 = J[0] * J[0] + J[1] * J[1] + J[2] * J[2], a01 = J[0] * J[3] + J[1] * J[4] + J[2] * J[5],
                         a11 = J[3] * J[3] + J[4] * J[4] + J[5] * J[5];
            const double r[3] = {c[0] - X[0], c[1] - X[1], c[2] - X[2]};
            const double b0 = J[0] * r[0] + J[1] * r[1] + J[2] * r[2], b1 = J[3] * r[0] + J[4] * r[1] + J[5] * r[2];
            const double det = a00 * a11 - a01 * a01;
            if (!(det > 0)) return false;
            V2 du = {(a11 * b0 - a01 * b1) / det, (a00 * b1 - a01 * b0) / det};
            for (int tries = 0; tries < 4; ++tries, du.x *= 0.5, du.y *= 0.5) {
                const V2 w = {u.x + du.x, u.y + du.y};
                bool flips = false;
                for (size_t i = 0; i < around.size() && !flips; ++i) {
                    std::array<V2, 3> k2 = around[i];
                    k2[size_t(self[i])] = w;
                    flips = !(orient(k2[0], k2[1], k2[2]) > 0);
                }
                if (flips) continue;
                MapPoint np;
                double nx[3];
                if (!locator.from_chart(ch, w, np) || !locator.surface(ch, w, nx, nullptr)) continue;
                param[v] = np;
                std::copy(nx, nx + 3, &x[3 * size_t(v)]);
                return true;
            }
            return false;
        }
        return false;
    }
};

}  // namespace

FitResult fit_semiregular(const srm_topo &topo, uint32_t levels, const int32_t *base_grid, const srm_grid &grid,
                          const Mesh &input, const SurfaceIndex &surface, const SurfaceMap &map,
                          const FitOptions &o) {
    Fitter f(topo, levels, input, surface, map, grid);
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
    if (o.progress) o.progress(o.progress_ctx, 0, uint32_t(o.relax_iterations));
    if (o.relax_iterations > 0) {
        f.build_adjacency();
        for (int it = 0; it < o.relax_iterations; ++it) {
            for (uint32_t v = f.V0; v < f.V; ++v)
                if (!f.on_boundary[v] && f.relax_vertex(v)) ++f.stats.moved;
            if (o.progress) o.progress(o.progress_ctx, uint32_t(it + 1), uint32_t(o.relax_iterations));
        }
    }
    if (f.tri.empty()) f.build_adjacency();
    FitResult r;
    r.input_face = f.stands_for();
    r.targets = std::move(f.x);
    r.stats = f.stats;
    return r;
}

}  // namespace srm
