// geometry_edges.cpp - edges and fans by sorting face sides, shared by
// topology() and clean(). Sorting keeps memory at a few words per corner and
// needs no hash table, which matters on meshes of millions of faces.
#include <algorithm>
#include <string>

#include "geometry_internal.hpp"
#include "mesh_internal.hpp"

namespace srm {
namespace geom {

void check_mesh(const Mesh &m, const char *where) {
    if (m.positions.size() % 3 != 0)
        throw Error(std::string(where) + ": " + std::to_string(m.positions.size()) +
                    " position values is not a whole number of xyz triples");
    if (m.indices.size() % 3 != 0)
        throw Error(std::string(where) + ": " + std::to_string(m.indices.size()) +
                    " indices is not a whole number of triangles");
    if (m.num_vertices() > UINT32_MAX || m.indices.size() > UINT32_MAX)
        throw Error(std::string(where) + ": the mesh is too large for 32-bit corner numbers");
    check_indices(m, where);
}

UnionFind::UnionFind(size_t n) : parent(n) {
    for (size_t i = 0; i < n; ++i) parent[i] = static_cast<uint32_t>(i);
}

uint32_t UnionFind::find(uint32_t x) {
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];  // path halving keeps later finds short
        x = parent[x];
    }
    return x;
}

void UnionFind::unite(uint32_t a, uint32_t b) {
    a = find(a);
    b = find(b);
    // The smaller root wins so that the result does not depend on the order
    // of the calls.
    if (a < b) parent[b] = a;
    else if (b < a) parent[a] = b;
}

std::vector<Side> sorted_sides(const std::vector<uint32_t> &indices) {
    std::vector<Side> sides;
    sides.reserve(indices.size());
    for (uint32_t c = 0; c < indices.size(); ++c) {
        const uint64_t a = indices[c], b = indices[next_corner(c)];
        if (a == b) continue;
        sides.push_back({std::min(a, b) << 32 | std::max(a, b), c});
    }
    std::sort(sides.begin(), sides.end(),
              [](const Side &x, const Side &y) { return x.key != y.key ? x.key < y.key : x.corner < y.corner; });
    return sides;
}

UnionFind corner_fans(const std::vector<uint32_t> &indices, const std::vector<Side> &sides) {
    UnionFind fans(indices.size());
    for (size_t i = 0; i < sides.size();) {
        size_t j = i + 1;
        while (j < sides.size() && sides[j].key == sides[i].key) ++j;
        // The corners at the edge's smaller vertex and at its larger one.
        auto low = [&](const Side &s) { return forward(indices, s.corner) ? s.corner : next_corner(s.corner); };
        auto high = [&](const Side &s) { return forward(indices, s.corner) ? next_corner(s.corner) : s.corner; };
        for (size_t k = i + 1; k < j; ++k) {
            fans.unite(low(sides[i]), low(sides[k]));
            fans.unite(high(sides[i]), high(sides[k]));
        }
        i = j;
    }
    for (uint32_t f = 0; 3 * f < indices.size(); ++f)
        for (uint32_t k = 0; k < 3; ++k)
            if (indices[3 * f + k] == indices[3 * f + (k + 1) % 3]) fans.unite(3 * f + k, 3 * f + (k + 1) % 3);
    return fans;
}

size_t split_fans(const std::vector<uint32_t> &indices, UnionFind &fans, size_t num_vertices,
                  std::vector<uint32_t> *corner_vertex, std::vector<uint32_t> *copied_from) {
    const uint32_t unset = UINT32_MAX;
    std::vector<uint32_t> fan_vertex(indices.size(), unset);  // by the fan's root corner
    std::vector<uint8_t> claimed(num_vertices, 0), split(num_vertices, 0);
    uint32_t next = static_cast<uint32_t>(num_vertices);
    size_t num_split = 0;
    if (corner_vertex) corner_vertex->resize(indices.size());
    if (copied_from) copied_from->clear();
    for (uint32_t c = 0; c < indices.size(); ++c) {
        const uint32_t v = indices[c], root = fans.find(c);
        if (fan_vertex[root] == unset) {
            if (!claimed[v]) {
                claimed[v] = 1;
                fan_vertex[root] = v;
            } else {
                if (!split[v]) ++num_split;
                split[v] = 1;
                fan_vertex[root] = next++;
                if (copied_from) copied_from->push_back(v);
            }
        }
        if (corner_vertex) (*corner_vertex)[c] = fan_vertex[root];
    }
    return num_split;
}

}  // namespace geom
}  // namespace srm
