// fitter.hpp - one fit of the semi-regular mesh to the input (remesh.cpp
// runs it): the lattice's vertices and their points in the parameter domain,
// and the stages that move them, each in a file of its own: set-up and the
// surface queries the stages share (fitter.cpp), normal-mesh placement
// (fit_normal.cpp), relaxation (fit_relax.cpp), the repair of faces turned
// against the surface (fit_repair.cpp) and the last resort off the surface
// (fit_untangle.cpp). The reach towards the input (reach.cpp) works on the
// finished targets.
#ifndef SRMESH_FITTER_HPP
#define SRMESH_FITTER_HPP

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <unordered_map>
#include <vector>

#include "parameterize.hpp"
#include "remesh.hpp"

namespace srm {
namespace fit {

using V3 = std::array<double, 3>;

// Two unit vectors that make a right-handed frame with unit normal n.
inline void tangent_frame(const V3 &n, V3 &t1, V3 &t2) {
    const V3 h = std::fabs(n[0]) < 0.9 ? V3{1, 0, 0} : V3{0, 1, 0};
    t1 = {n[1] * h[2] - n[2] * h[1], n[2] * h[0] - n[0] * h[2], n[0] * h[1] - n[1] * h[0]};
    const double l = std::sqrt(t1[0] * t1[0] + t1[1] * t1[1] + t1[2] * t1[2]);
    for (double &a : t1) a /= l;
    t2 = {n[1] * t1[2] - n[2] * t1[1], n[2] * t1[0] - n[0] * t1[2], n[0] * t1[1] - n[1] * t1[0]};
}

inline double orient(const V2 &a, const V2 &b, const V2 &c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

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
    // Per vertex: on a base edge along an input crease (SurfaceMap::
    // crease_edges). The map puts it on the crease line, and no stage moves
    // it off: the lattice's edges there stay on the crease.
    std::vector<uint8_t> on_crease;
    std::vector<uint32_t> tri, adj_start, adj, tri_start, tri_of;
    FitStats stats;
    const FitOptions *options = nullptr;  // for its progress callback, if any

    Fitter(const srm_topo &t, uint32_t levels, const Mesh &in, const SurfaceIndex &s, const SurfaceMap &m,
           const srm_grid &g)
        : topo(t), input_(in), map(m), surface(s), locator(m, in), grid(g), step(grid_step(g)),
          n(1u << levels), V0(t.num_vertices) {}

    // Decoded base vertex -> the map's: the nearest, one to one.
    void match_base();

    // Every lattice point through the map.
    void place();

    void build_adjacency();

    // The surface point at chart point q (through the base point there;
    // in a gap between homes, the plane of the nearest input face).
    bool surface_at(const Chart &ch, const V2 &q, double X[3], uint32_t *face = nullptr) const;

    bool in_chart(const Chart &ch, uint32_t v, V2 &out) const;

    // The charts that may hold a neighbourhood of non-base vertex v: the
    // face chart of its face, then the stars of that face's corners.
    const Chart &chart(uint32_t v, int i) const;

    // Per lattice vertex, the normal of the input surface where it lies:
    // the input face's at its base point, or for a base vertex, the input
    // vertex's (area-weighted over its faces).
    std::vector<V3> vnormal;
    std::vector<V3> at_input;                       // per input vertex: area-weighted normal
    std::unordered_map<uint64_t, uint32_t> across;  // directed input edge -> its face
    void vertex_normals(const Mesh &in);

    // The surface normal at X on input face `face`. A point on an input
    // edge or at an input vertex takes the normals of every face there: on
    // a crease, either side alone would make the lattice faces of the
    // other side look flipped.
    V3 normal_at(const double X[3], uint32_t face) const;

    // Relaxation: v moves in the parameter domain, towards the centroid of
    // its neighbours there, to where the map sends it closest to the
    // centroid of their surface points, as long as its triangles keep their
    // orientation in the parameter plane and no more of them face against
    // the surface. True if it moved.
    bool relax_vertex(uint32_t v);

    double tolerance2 = 0;  // squared distance from the surface a relaxed edge may reach anyway

    // Sum of squared distances to the input surface from the midpoints of
    // the edges from X to the vertices nb[0..count); sets *sharp if one of
    // them is nearest a face by a crease. Once *sharp is set and the sum so
    // far exceeds `above`, returns it without the midpoints left: a caller
    // that refuses a sharp point whose sum exceeds `above` refuses it anyway.
    double midpoint_error(const uint32_t *nb, size_t count, const double X[3], bool *sharp = nullptr,
                          double above = HUGE_VAL) const;
    // ... for the edges of lattice vertex v (at X).
    double midpoint_error(uint32_t v, const double X[3]) const;

    // The mean normal of the part of the surface a lattice triangle stands
    // for, sampled where its corners lie (chart-free: the same whichever
    // chart a caller works in); corner `v` may be given another normal.
    V3 patch_normal(uint32_t t, uint32_t v = UINT32_MAX, const V3 *nv = nullptr) const;

    // Per lattice triangle, the mean normal of the surface it stands for
    // (3 per triangle).
    std::vector<double> stands_for() const;

    // Vertex v's triangles laid out in one chart.
    struct Neighbourhood {
        const Chart *chart = nullptr;
        V2 u;
        std::vector<uint32_t> tris;
        std::vector<std::array<V2, 3>> flat;
        std::vector<int> self;  // v's corner in each
        double mean_area2 = 0;  // mean of twice their areas (on the surface)
    };
    bool neighbourhood(uint32_t v, Neighbourhood &nb) const;

    // How badly the triangles around v face against the surface they stand
    // for with v at chart point w and surface point X: the sum over them of
    // max(0, 0.25 - cos) of the angle between their normal and the input
    // face's; flips counts those at 90 degrees or more. Negative if w folds
    // the lattice in the parameter plane or lies off the map.
    double badness_at(uint32_t v, const Neighbourhood &nb, const V2 &w, const double X[3], const V3 &nv,
                      int *flips) const;

    // Moves v in the parameter domain (towards the centroid of its
    // neighbours there, towards one of them, or to a point of a grid over
    // them) where its triangles face the surface better, and no more of
    // them against it. True if it moved.
    bool unflip_vertex(uint32_t v);

    // Whether triangle t, with v at X (if v is one of its corners), faces
    // against the surface it stands for (or has no area).
    bool turned(uint32_t t, uint32_t v, const double X[3]) const;

    // A fold at a base vertex, which no move of one vertex undoes when the
    // map turns its lattice neighbours the wrong way round: lay the ring out
    // again in the tangent plane, in the triangles' cyclic order at even
    // angles (rotated to the best fit of the present ones), each at its
    // present distance and height. True if fewer faces around the ring are
    // turned after it; otherwise nothing changes.
    bool relayout_ring(uint32_t b);

    // The corners of every triangle turned against its surface, sorted.
    std::vector<uint32_t> turned_corners() const;

    // The last resort for a vertex of faces still turned over after the
    // repair in the parameter domain (slivers at base vertices on tips,
    // where no point of the surface in reach serves): the shortest step in
    // space that turns its first turned face the right way (along the
    // gradient of that face's normal against the surface's) or a step
    // towards the centroid of its neighbours, whichever turns every face
    // around it the right way. The step leaves the surface by a fraction of
    // an edge, for a handful of vertices. True if it moved.
    bool untangle_vertex(uint32_t v);

    // Vertex v in chart ch, its base point taken in face F where it lies on
    // F's boundary: a point on an edge belongs to both faces there, and a
    // chart that lays the two out apart (a face chart's neighbours) would
    // put it in two places.
    bool in_chart_from(const Chart &ch, uint32_t v, uint32_t F, V2 &out) const;

    // A chart that holds every vertex of vs, seen from face F: F's face
    // chart, the stars of its corners, or those of the first vertex.
    const Chart *common_chart(const uint32_t *vs, size_t count, uint32_t F) const;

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
    void place_normal(uint32_t first_level = 1);

    // Moves the midpoint of edge it (spacing 2h) towards the normal through
    // its prediction (from the coarser vertices' grid positions gpos). True
    // if it moved.
    bool move_to_normal(const EdgeItem &it, int32_t h, const std::vector<int32_t> &gpos);

    // The six neighbours of edge it's midpoint at spacing h, counter-
    // clockwise from the edge's direction; false on the boundary.
    bool level_ring(const EdgeItem &it, int32_t h, uint32_t ring[6]) const;

    const std::vector<uint8_t> *plain = nullptr;  // per map base face: its vertices stay at midpoints

    std::vector<double> input_normal, input_area2;  // per input face: unit normal, twice the area
    std::vector<uint8_t> near_crease;               // per input face: a corner on a crease
    void normals_of(const Mesh &in);
};

}  // namespace fit
}  // namespace srm

#endif  // SRMESH_FITTER_HPP
