// geometry_internal.hpp - the edge and fan analysis that topology() and
// clean() share.
#ifndef SRMESH_GEOMETRY_INTERNAL_HPP
#define SRMESH_GEOMETRY_INTERNAL_HPP

#include <cstdint>
#include <vector>

#include "geometry.hpp"

namespace srm {
namespace geom {

// Throws srm::Error, starting with `where`, unless positions come in threes
// and indices in threes and in range.
void check_mesh(const Mesh &m, const char *where);

struct UnionFind {
    std::vector<uint32_t> parent;
    explicit UnionFind(size_t n);
    uint32_t find(uint32_t x);
    void unite(uint32_t a, uint32_t b);
};

// A corner is 3 * face + k; its side runs from that corner's vertex to the
// next corner's.
inline uint32_t next_corner(uint32_t c) { return c % 3 == 2 ? c - 2 : c + 1; }

// One face side, keyed by its edge (smaller vertex in the high half) so that
// sorting puts the sides of one edge next to each other.
struct Side {
    uint64_t key;
    uint32_t corner;
};
// Every side of every face, sorted by edge, then by corner; sides from a
// vertex to itself are left out.
std::vector<Side> sorted_sides(const std::vector<uint32_t> &indices);
// True if the side of `corner` runs from its edge's smaller vertex to the
// larger one.
inline bool forward(const std::vector<uint32_t> &indices, uint32_t corner) {
    return indices[corner] < indices[next_corner(corner)];
}

// The corners around each vertex grouped into fans: corners of one vertex
// are joined when their faces share an edge at that vertex (or, in a face
// that repeats the vertex, when they are in the same face).
UnionFind corner_fans(const std::vector<uint32_t> &indices, const std::vector<Side> &sides);

// A vertex for every corner such that each fan has its own: the fan of a
// vertex's first corner keeps the vertex, further fans get new numbers from
// num_vertices up. Returns the number of vertices that had more than one fan.
size_t split_fans(const std::vector<uint32_t> &indices, UnionFind &fans, size_t num_vertices,
                  std::vector<uint32_t> *corner_vertex, std::vector<uint32_t> *copied_from);

}  // namespace geom
}  // namespace srm

#endif
