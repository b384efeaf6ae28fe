// creases.cpp - the input's crease lines, which the base mesh keeps as
// edges (parameterize.cpp).
//
// A sharp edge is an interior edge whose faces turn by 30 degrees or more.
// Sharp edges meet in chains: paths through vertices with exactly two sharp
// edges, from one vertex with another count to the next, or closed loops. A
// CAD part's creases are long chains and almost all its sharp edges lie in
// them; a scan's sharp edges are noise, short chains scattered over the
// surface. So a chain of at least 8 edges is a crease, and the mesh has
// creases only if its creases hold three quarters of its sharp edges:
// otherwise the few long chains of a scan would pin base vertices to noise.
#include "remesh.hpp"

#include <algorithm>
#include <unordered_map>

namespace srm {

std::vector<std::vector<uint32_t>> crease_graph(const Mesh &in) {
    const size_t nv = in.num_vertices(), nf = in.num_faces();
    const std::vector<double> nrm = face_unit_normals(in);
    std::unordered_map<uint64_t, uint32_t> half;
    for (size_t f = 0; f < nf; ++f)
        for (int j = 0; j < 3; ++j)
            half[uint64_t(in.indices[3 * f + size_t(j)]) << 32 | in.indices[3 * f + size_t((j + 1) % 3)]] = uint32_t(f);
    std::vector<std::vector<uint32_t>> sharp(nv);
    size_t sharp_edges = 0;
    for (const auto &e : half) {
        const uint32_t a = uint32_t(e.first >> 32), b = uint32_t(e.first);
        if (a > b) continue;
        const auto t = half.find(uint64_t(b) << 32 | a);
        if (t == half.end()) continue;
        const double *p = &nrm[3 * size_t(e.second)], *q = &nrm[3 * size_t(t->second)];
        if (!(p[0] * q[0] + p[1] * q[1] + p[2] * q[2] < 0.866)) continue;
        sharp[a].push_back(b);
        sharp[b].push_back(a);
        ++sharp_edges;
    }
    // Walk every chain once: from each vertex that does not continue one
    // (not two sharp edges), then the closed loops that are left.
    std::vector<std::vector<uint32_t>> out(nv);
    std::unordered_map<uint64_t, uint8_t> seen;
    auto key = [](uint32_t a, uint32_t b) { return a < b ? uint64_t(a) << 32 | b : uint64_t(b) << 32 | a; };
    size_t kept = 0;
    std::vector<uint32_t> chain;
    auto walk = [&](uint32_t a, uint32_t b) {
        chain.assign(1, a);
        while (true) {
            seen[key(a, b)] = 1;
            chain.push_back(b);
            if (sharp[b].size() != 2) break;
            const uint32_t c = sharp[b][0] == a ? sharp[b][1] : sharp[b][0];
            if (seen.count(key(b, c))) break;
            a = b;
            b = c;
        }
        if (chain.size() < 9) return;
        for (size_t i = 0; i + 1 < chain.size(); ++i) {
            out[chain[i]].push_back(chain[i + 1]);
            out[chain[i + 1]].push_back(chain[i]);
        }
        kept += chain.size() - 1;
    };
    for (uint32_t v = 0; v < nv; ++v)
        if (sharp[v].size() != 2)
            for (uint32_t w : sharp[v])
                if (!seen.count(key(v, w))) walk(v, w);
    for (uint32_t v = 0; v < nv; ++v)
        for (uint32_t w : sharp[v])
            if (!seen.count(key(v, w))) walk(v, w);
    if (sharp_edges == 0 || 4 * kept < 3 * sharp_edges) return std::vector<std::vector<uint32_t>>(nv);
    for (auto &l : out) std::sort(l.begin(), l.end());
    return out;
}

}  // namespace srm
