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

}  // namespace srm

#endif  // SRMESH_REACH_HPP
