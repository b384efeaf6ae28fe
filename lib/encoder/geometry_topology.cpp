// geometry_topology.cpp - counting vertices, edges, faces, boundaries and
// components, and from them the genus.
#include "geometry_internal.hpp"

namespace srm {

Topology topology(const Mesh &m) {
    geom::check_mesh(m, "topology");
    const std::vector<uint32_t> &idx = m.indices;
    const size_t nv = m.num_vertices();
    Topology t;
    t.faces = m.num_faces();

    std::vector<uint8_t> used(nv, 0);
    geom::UnionFind parts(nv);
    for (size_t c = 0; c < idx.size(); ++c) {
        used[idx[c]] = 1;
        if (c % 3) parts.unite(idx[c - 1], idx[c]);
    }

    const std::vector<geom::Side> sides = geom::sorted_sides(idx);
    geom::UnionFind loops(nv);
    std::vector<uint8_t> on_boundary(nv, 0);
    for (size_t i = 0; i < sides.size();) {
        size_t j = i + 1;
        while (j < sides.size() && sides[j].key == sides[i].key) ++j;
        ++t.edges;
        const uint32_t a = static_cast<uint32_t>(sides[i].key >> 32), b = static_cast<uint32_t>(sides[i].key);
        if (j - i == 1) {
            ++t.boundary_edges;
            loops.unite(a, b);
            on_boundary[a] = on_boundary[b] = 1;
        } else if (j - i == 2) {
            if (geom::forward(idx, sides[i].corner) == geom::forward(idx, sides[i + 1].corner)) t.oriented = false;
        } else {
            ++t.nonmanifold_edges;
            t.oriented = false;
        }
        i = j;
    }

    for (uint32_t v = 0; v < nv; ++v) {
        if (used[v]) ++t.vertices_used;
        if (used[v] && parts.find(v) == v) ++t.components;
        if (on_boundary[v] && loops.find(v) == v) ++t.boundary_loops;
    }

    geom::UnionFind fans = geom::corner_fans(idx, sides);
    t.nonmanifold_vertices = geom::split_fans(idx, fans, nv, nullptr, nullptr);

    t.euler = static_cast<long>(t.vertices_used) - static_cast<long>(t.edges) + static_cast<long>(t.faces);
    const long twice = 2 * static_cast<long>(t.components) - static_cast<long>(t.boundary_loops) - t.euler;
    if (t.nonmanifold_edges == 0 && t.nonmanifold_vertices == 0 && twice % 2 == 0) t.genus = twice / 2;
    return t;
}

}  // namespace srm
