// reach.hpp - moving the fitted vertices towards the input parts their
// triangles cut across (see reach.cpp).
#ifndef SRMESH_REACH_HPP
#define SRMESH_REACH_HPP

#include <cstdint>
#include <vector>

#include "geometry.hpp"

namespace srm {

// `passes` least-squares steps on x (3 per vertex of the mesh `indices`
// index), moving only the vertices marked `movable`, and none so that a
// face turns against `reference` (3 per face: the normal of the input it
// stands for, zero where unknown); `surface` indexes `input`. Returns the
// number of vertex moves. The closest-point queries run on up to `threads`
// threads; the result is the same for any count.
size_t reach_input(const Mesh &input, const SurfaceIndex &surface, const std::vector<uint32_t> &indices,
                   const std::vector<double> &reference, const std::vector<uint8_t> &movable, int passes,
                   std::vector<double> &x, int threads = 1);

// The input's far points the least-squares steps leave out (a tip or a
// spike narrower than the triangles around it, whose pull is averaged
// away). Far: an input vertex farther from the mesh than `tolerance` and
// than all but a hundredth of the input's vertices (outliers; on a coarse
// input many vertices lie off a finer lattice by about as much, corners its
// triangles cut, and moving them all costs more bytes than it buys). Each
// far vertex, farthest first, takes a movable corner of its nearest face,
// nearest first, onto it, or else half or a quarter of the way, where that
// brings the mesh nearer it and no face around the corner turns against
// `reference` or collapses, no point of those faces (the corner, edge
// midpoints, centroid) lies as far from the input as the vertex was, and no input
// vertex whose nearest face was one of them ends up farther from them than
// both the tolerance and where it was. Moved corners are marked in
// `pinned`. Up to `passes` passes, each over the mesh as the last left it.
// Returns the number of moves; the same for any thread count.
size_t reach_tips(const Mesh &input, const SurfaceIndex &surface, const std::vector<uint32_t> &indices,
                  const std::vector<double> &reference, const std::vector<uint8_t> &movable, double tolerance,
                  int passes, std::vector<double> &x, std::vector<uint8_t> &pinned, int threads = 1);

}  // namespace srm

#endif  // SRMESH_REACH_HPP
