// fitter.cpp - a fit's set-up (the base matched, every lattice point through
// the map, adjacency, normals) and the surface queries its stages share.
#include "fitter.hpp"

#include <algorithm>
#include <cmath>

namespace srm {
namespace fit {

void Fitter::match_base() {
    if (map.base.num_faces() != topo.num_faces)
        throw Error("internal: the decoded base mesh differs from the simplified one");
    to_map = match_base_vertices(x.data(), V0, map);
}

}  // namespace fit

std::vector<uint32_t> match_base_vertices(const double *xyz, uint32_t V0, const SurfaceMap &map) {
    if (map.base.num_vertices() != V0) throw Error("internal: the decoded base mesh differs from the simplified one");
    std::vector<uint32_t> to_map(V0, 0);
    std::vector<uint8_t> taken(V0, 0);
    for (uint32_t v = 0; v < V0; ++v) {
        double best = 1e300;
        for (uint32_t w = 0; w < V0; ++w) {
            if (taken[w]) continue;
            double d = 0;
            for (int c = 0; c < 3; ++c) {
                const double e = xyz[3 * v + c] - double(map.base.positions[3 * w + c]);
                d += e * e;
            }
            if (d < best) {
                best = d;
                to_map[v] = w;
            }
        }
        taken[to_map[v]] = 1;
    }
    return to_map;
}

std::vector<uint8_t> crease_edges_of(const srm_topo &topo, const std::vector<uint32_t> &to_map, const SurfaceMap &map) {
    std::vector<uint8_t> out(topo.num_edges, 0);
    if (map.crease_edges.empty()) return out;
    std::map<std::pair<uint32_t, uint32_t>, int> creased;
    for (const auto &e : map.crease_edges) creased[{std::min(e[0], e[1]), std::max(e[0], e[1])}] = 1;
    for (uint32_t e = 0; e < topo.num_edges; ++e) {
        const uint32_t a = to_map[srm_he_tail(&topo, topo.edge_he[e])], b = to_map[srm_he_head(&topo, topo.edge_he[e])];
        out[e] = uint8_t(creased.count({std::min(a, b), std::max(a, b)}));
    }
    return out;
}

namespace fit {

void Fitter::place() {
    std::map<std::array<uint32_t, 3>, uint32_t> face_of;
    auto rotate_min = [](std::array<uint32_t, 3> k) {
        while (k[0] > k[1] || k[0] > k[2]) k = {k[1], k[2], k[0]};
        return k;
    };
    for (uint32_t g = 0; g < map.base.num_faces(); ++g)
        face_of[rotate_min({map.base.indices[3 * g], map.base.indices[3 * g + 1], map.base.indices[3 * g + 2]})] = g;
    std::vector<uint8_t> done(V, 0);
    frame_face.assign(topo.num_faces, 0);
    on_crease.assign(V, 0);
    const std::vector<uint8_t> creased = crease_edges_of(topo, to_map, map);
    for (uint32_t e = 0; e < topo.num_edges; ++e)
        if (creased[e])
            for (uint32_t i = 1; i < n; ++i) on_crease[V0 + e * (n - 1) + i - 1] = 1;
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

void Fitter::build_adjacency() {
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

bool Fitter::surface_at(const Chart &ch, const V2 &q, double X[3], uint32_t *face) const {
    MapPoint mp;
    return locator.from_chart(ch, q, mp) && (locator.point(mp, X, face) || locator.point(mp, X, face, true));
}

bool Fitter::in_chart(const Chart &ch, uint32_t v, V2 &out) const {
    return v < V0 ? locator.vertex_to_chart(ch, to_map[v], out) : locator.to_chart(ch, param[v], out);
}

const Chart &Fitter::chart(uint32_t v, int i) const {
    const MapPoint &p = param[v];
    return i == 0 ? locator.face_chart(p.face) : locator.vertex_chart(map.base.indices[3 * size_t(p.face) + size_t(i - 1)]);
}

void Fitter::vertex_normals(const Mesh &in) {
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

V3 Fitter::normal_at(const double X[3], uint32_t face) const {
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

double Fitter::midpoint_error(const uint32_t *nb, size_t count, const double X[3], bool *sharp, double above) const {
    double e = 0;
    uint32_t hint = UINT32_MAX;  // the midpoints lie around X: each starts from the last one's face
    for (size_t i = 0; i < count; ++i) {
        const double *q = &x[3 * size_t(nb[i])];
        const double m[3] = {0.5 * (X[0] + q[0]), 0.5 * (X[1] + q[1]), 0.5 * (X[2] + q[2])};
        const SurfaceIndex::Hit hit = surface.closest(m, &hint);
        e += hit.dist2;
        if (sharp) {
            *sharp = *sharp || near_crease[hit.face];
            // The terms are not negative: the full sum exceeds it too.
            if (*sharp && e > above) return e;
        }
    }
    return e;
}

double Fitter::midpoint_error(uint32_t v, const double X[3]) const {
    return midpoint_error(&adj[adj_start[v]], adj_start[v + 1] - adj_start[v], X);
}

V3 Fitter::patch_normal(uint32_t t, uint32_t v, const V3 *nv) const {
    V3 n = {0, 0, 0};
    for (int j = 0; j < 3; ++j) {
        const uint32_t q = tri[3 * size_t(t) + size_t(j)];
        const V3 &m = q == v && nv ? *nv : vnormal[q];
        for (int a = 0; a < 3; ++a) n[a] += m[a];
    }
    return n;
}

std::vector<double> Fitter::stands_for() const {
    std::vector<double> r(tri.size(), 0.0);
    for (size_t t = 0; t < tri.size() / 3; ++t) {
        const V3 n = patch_normal(uint32_t(t));
        std::copy(n.begin(), n.end(), &r[3 * t]);
    }
    return r;
}

bool Fitter::neighbourhood(uint32_t v, Neighbourhood &nb) const {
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

bool Fitter::turned(uint32_t t, uint32_t v, const double X[3]) const {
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

std::vector<uint32_t> Fitter::turned_corners() const {
    std::vector<uint32_t> r;
    for (size_t t = 0; t < tri.size() / 3; ++t)
        if (turned(uint32_t(t), UINT32_MAX, nullptr))
            for (int j = 0; j < 3; ++j) r.push_back(tri[3 * t + j]);
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
    return r;
}

bool Fitter::in_chart_from(const Chart &ch, uint32_t v, uint32_t F, V2 &out) const {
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

const Chart *Fitter::common_chart(const uint32_t *vs, size_t count, uint32_t F) const {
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

void Fitter::normals_of(const Mesh &in) {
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

}  // namespace fit
}  // namespace srm
