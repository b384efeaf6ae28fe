// remesh.hpp - fitting the semi-regular mesh to the input surface.
#ifndef SRMESH_REMESH_HPP
#define SRMESH_REMESH_HPP

#include <array>
#include <cmath>
#include <vector>

#include "codec_internal.hpp"
#include "geometry.hpp"
#include "parameterize.hpp"

namespace srm {

struct FitOptions {
    int repair_passes = 20;  // most passes that move vertices of flipped faces
    int relax_passes = 0;    // passes of relaxation in the parameter domain
    bool normal_placement = true;  // new vertices where the normal through their prediction meets the surface
    int reach_passes = 0;    // passes moving the last two levels' vertices across towards the input (reach.hpp)
    // Input vertices farther than this from the fitted mesh (and among its
    // farthest hundredth) take one of those vertices onto them or towards
    // them, where nothing around ends up farther (reach_tips); 0: none.
    double tip_tolerance = 0;
    // Relaxation moves a vertex only where the midpoints of its edges stay
    // this close to the input surface, or no further than before.
    double relax_tolerance = 0;
    int threads = 1;  // for the charts, normal placement and the reach (the result is the same for any count)
    // Stage "placing": levels `done` of `total` placed (0 as it begins);
    // "repair pass": pass `done` of at most `total` finished.
    void (*progress)(void *ctx, const char *stage, uint32_t done, uint32_t total) = nullptr;
    void *progress_ctx = nullptr;
};

struct FitStats {
    size_t mapped = 0;    // placed through the surface map
    size_t unmapped = 0;  // the map had no triangle there: closest point of the flat base face
    size_t moved = 0;     // repair moves, over all passes
    size_t relaxed = 0;   // relaxation moves, over all passes
    size_t normal_moves = 0;  // vertices moved from their parents' midpoint towards the normal through their prediction
    size_t plain_faces = 0;   // base faces left at midpoint placement, around faces it turned over
    size_t returned = 0;  // repaired vertices off the surface moved back onto it (or towards it)
    size_t untangled = 0; // moves off the surface that turned the last flipped faces
    size_t turned = 0;    // lattice faces still facing against the surface they stand for, after every stage
    size_t reached = 0;   // moves across the surface towards the input, over all reach passes
    size_t tips = 0;      // moves onto (or towards) input vertices the fit left far (reach_tips)
};

// The lattice's vertices as normal placement leaves them, before the
// repair (a fit with no base face at midpoints): a level's placement reads
// only coarser levels, so a fit of more levels over the same base, map and
// options starts from these and places the levels below alone.
struct Placement {
    uint32_t levels = 0;
    std::vector<double> x;        // 3 per vertex of the level-`levels` lattice
    std::vector<MapPoint> param;  // per vertex
    size_t normal_moves = 0;
};

struct FitResult {
    std::vector<double> targets;  // 3 per vertex of the level-L mesh, base vertices included
    std::vector<uint8_t> on_crease;  // per vertex: on a base edge along an input crease
    std::vector<uint8_t> pinned;     // per vertex: moved by reach_tips, so the coder does not slide it
    // Per face of the level-L mesh (srm_lattice_triangles order), 3 each:
    // the mean normal of the part of the input surface it stands for (its
    // region in the parameter domain), or zero if unknown.
    std::vector<double> surface_normal;
    FitStats stats;
};

// Target positions for every vertex of the level-`levels` lattice over the
// decoded base mesh (topo, base_grid on `grid`), which is `map`'s base mesh
// coded and decoded, on the surface of `input`.
// The length of one grid step (srm_grid_to_float's step, in double).
inline double grid_step(const srm_grid &g) {
    return std::ldexp(double(g.range) / double((1u << (g.bits - g.shift)) - 1), -int(g.shift));
}

// With `from` (a Placement of fewer levels over the same base, map and
// options) its levels are taken as they are; `placed`, if given, receives
// this fit's. The result is the same either way.
FitResult fit_semiregular(const srm_topo &topo, uint32_t levels, const int32_t *base_grid, const srm_grid &grid,
                          const Mesh &input, const SurfaceIndex &surface, const SurfaceMap &map,
                          const FitOptions &o, const Placement *from = nullptr, Placement *placed = nullptr);

// Per input face: unit normal (3 each; zero for no area), and whether it
// lies by a crease (an edge whose faces turn by 30 degrees or more): an edge
// on one (by_edge), or a corner.
std::vector<double> face_unit_normals(const Mesh &in);
std::vector<uint8_t> faces_near_creases(const Mesh &in, const std::vector<double> &unit_normals, bool by_edge);

// Decoded base vertex -> the map's (xyz: the decoded positions, 3 each):
// the nearest, one to one.
std::vector<uint32_t> match_base_vertices(const double *xyz, uint32_t V0, const SurfaceMap &map);

// Per edge of the decoded base (topo; to_map from match_base_vertices()),
// 1 where the map's base has a crease edge (SurfaceMap::crease_edges).
std::vector<uint8_t> crease_edges_of(const srm_topo &topo, const std::vector<uint32_t> &to_map, const SurfaceMap &map);

// The input's crease lines (creases.cpp): per input vertex, its neighbours
// along them, sorted; every list empty when the mesh has none.
std::vector<std::vector<uint32_t>> crease_graph(const Mesh &in);

// Faces of a semi-regular mesh whose normal opposes the mean normal of the
// part of the input they stand for (stands_for, 3 per face, as
// FitResult::surface_normal; where it is empty or zero, the normal of the
// input face nearest the face's centre), faces against their base face
// (face f lies in base face f / per_base; base may be null) and faces of
// (almost) no area.
struct FaceChecks {
    size_t flipped = 0, flipped_base = 0, degenerate = 0;
};
FaceChecks check_faces(const Mesh &sr, const std::vector<double> &stands_for, const SurfaceIndex &surface,
                       const Mesh &input, size_t per_base, const Mesh *base);

}  // namespace srm

#endif
