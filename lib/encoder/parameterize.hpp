// parameterize.hpp - a base mesh and a map of the input surface onto it
// (MAPS, Lee et al. 1998, with half-edge collapses).
//
// The base mesh comes from simplifying the input by collapses that keep one
// endpoint, so its vertices are input vertices. Each collapse flattens the
// removed vertex's neighbourhood conformally and carries every input vertex
// mapped into that neighbourhood to its place in the new triangles. At the
// end every input vertex has a base face and barycentric coordinates: a
// bijection between the input surface and the base mesh. A semi-regular
// vertex, a point of a base face, then goes where the map sends it, on the
// sheet of the surface it stands for, instead of the nearest surface point,
// which jumps across thin parts and folds in concave ones.
#ifndef SRMESH_PARAMETERIZE_HPP
#define SRMESH_PARAMETERIZE_HPP

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "../srmesh_encoder.hpp"

namespace srm {

struct SurfaceMap {
    Mesh base;                             // positions copied from the input vertices
    std::vector<uint32_t> base_input;      // per base vertex: its input vertex
    // Per input vertex: the base vertex it is (or -1), else the base face it
    // lies in and its barycentric weights on that face's corners.
    std::vector<int32_t> base_vertex;
    std::vector<uint32_t> face;
    std::vector<std::array<double, 3>> bary;
    // Base edges that follow the input's creases (MapOptions::creases), as
    // pairs of base vertices: the map sends each onto its crease line.
    std::vector<std::array<uint32_t, 2>> crease_edges;
    size_t clamped = 0;   // vertices that fell outside every new triangle by rounding
    size_t refused_folds = 0;  // collapses undone because the map would have folded
    int stage = 0;        // how far the shape limits had to be eased (0: not at all)
};

struct MapOptions {
    size_t target_faces = 0;
    // Per input vertex, its neighbours along crease lines (crease_graph()),
    // or empty: the collapses keep the lines as chains of base edges, move
    // crease vertices only along their line and never remove its corners.
    std::vector<std::vector<uint32_t>> creases;
    void (*progress)(void *ctx, size_t faces, size_t target) = nullptr;
    void *progress_ctx = nullptr;
    int threads = 1;  // for the collapses' searches (the map is the same for any count)
};

// Simplifies a clean mesh (geometry.hpp) to at most target_faces faces where
// its topology allows (genus, boundary loops and components stay), keeping
// the map. Throws srm::Error when the mesh is not an oriented manifold.
SurfaceMap simplify_with_map(const Mesh &input, const MapOptions &o);

// The collapses a run made, in order (what simplify_with_maps fills in if
// asked): a run to any target from where this one ended up makes the same
// collapses until its count first reaches the target, and one that ran out
// (`ran_out`: no collapse left at the loosest limits) ends where this one
// did, whatever its target below that.
struct SimplifyLog {
    struct Step {
        uint32_t v, u;  // v collapsed into u
        int stage;      // the limits' stage it was made at
        size_t folds;   // collapses refused until then (SurfaceMap::refused_folds)
    };
    std::vector<Step> steps;
    size_t end_faces = 0;  // the count it ended at
    bool ran_out = false;
    int end_stage = 0;     // and the stage and refusals it ended with
    size_t end_folds = 0;
};

// The maps of simplifications to each of `targets` (o.target_faces aside),
// from one run: the collapses come in an order no target has a part in, a
// target only stops them at the first count at or below it, so each map is
// the run's state at that count (or at its end, where the collapses run
// out above it). The run's collapses go into log if given.
std::vector<SurfaceMap> simplify_with_maps(const Mesh &input, const MapOptions &o, const std::vector<size_t> &targets,
                                           SimplifyLog *log = nullptr);
// simplify_with_maps(input, o, targets)'s maps, the same in every field,
// by making the logged collapses again without the search for them (a
// small part of a run's time). `log` is of a run over the same input and
// creases; each target is at least its end count, or it ran out. Throws
// srm::Error otherwise, or where a logged collapse does not apply.
std::vector<SurfaceMap> replay_with_maps(const Mesh &input, const MapOptions &o, const SimplifyLog &log,
                                         const std::vector<size_t> &targets);

// A point of the base mesh: a face and barycentric weights on its corners.
struct MapPoint {
    uint32_t face = 0;
    std::array<double, 3> b = {{1, 0, 0}};
};

struct V2 {
    double x = 0, y = 0;
};

// Base faces laid out in one plane (a face with the faces across its edges,
// unfolded; or a vertex star, flattened), with the input triangles whose
// three vertices the map puts on them, binned for point location.
struct Chart {
    std::vector<uint32_t> faces;
    std::vector<std::array<V2, 3>> corners;
    std::vector<std::array<V2, 3>> tri;
    std::vector<uint32_t> tri_face;  // input face of each entry of tri
    std::vector<double> tri_area;    // orient() of each entry of tri (> 0), which its weights divide by
    double lo[2] = {0, 0}, cell = 1;
    int bins = 0;
    std::vector<uint32_t> bin_start, bin_tri;
};

// Point location through the map: from a point of the base mesh to the
// input surface.
//
// An input face whose vertices lie in more than one base face is straight
// in no one plane: charts that lay its base faces out differently would put
// it in different places. So every input face has a home: the base face
// holding all its vertices, or else a base vertex whose star holds them
// (the simplification keeps one for every face), and it is looked for only
// in its home's chart. The map is then one function, whichever chart a
// caller works in.
class MapLocator {
public:
    MapLocator(const SurfaceMap &map, const Mesh &input);

    // The surface point of base point p, and the input face it lies on
    // (may be null). Where no face covers p (a gap between faces homed in
    // different charts), the plane of the nearest one, if `nearest`. False
    // if none.
    bool point(const MapPoint &p, double out[3], uint32_t *face = nullptr, bool nearest = false) const;

    // For each weight triple of `bary` in base face f, the surface point in
    // out (3 per query); found[i] is 0 where the map has no triangle there
    // (out is then the point of the flat base face).
    void locate(uint32_t f, const std::vector<std::array<double, 3>> &bary, std::vector<double> &out,
                std::vector<uint8_t> &found) const;

    // Charts, built on first use and kept: a face with the faces across its
    // edges (holding the input faces homed in that face), or a base
    // vertex's star (holding those homed at the vertex).
    const Chart &face_chart(uint32_t f) const;
    const Chart &vertex_chart(uint32_t v) const;
    // Every chart at once, on up to `threads` threads: after this the two
    // above only read, and may be called from several threads.
    void build_charts(int threads) const;

    // A base point (or base vertex) in a chart's plane; false if the chart
    // does not hold it.
    bool to_chart(const Chart &c, const MapPoint &p, V2 &out) const;
    bool vertex_to_chart(const Chart &c, uint32_t v, V2 &out) const;
    // The base point at q, which must lie on a face of the chart.
    bool from_chart(const Chart &c, const V2 &q, MapPoint &out) const;

    size_t homeless() const { return homeless_; }  // input faces without a home (0 when the map is sound)

private:
    // The input face of c's triangles that holds q best: its index in c.tri
    // (c.tri.size() if none) and its weights; `nearest` also looks in the
    // bins around and accepts weights down to -0.25.
    size_t find(const Chart &c, const V2 &q, double l[3], bool nearest) const;
    void fill(Chart &c, const std::vector<uint32_t> &faces) const;
    const SurfaceMap &map_;
    const Mesh &input_;
    std::vector<std::vector<uint32_t>> in_face_, at_vertex_;  // input faces homed in each base face, at each base vertex
    std::vector<std::vector<uint32_t>> vfaces_;    // per base vertex: base faces around it
    std::vector<int32_t> across_;                  // per base half-edge 3f+j: the face across, or -1
    size_t homeless_ = 0;
    mutable std::vector<std::unique_ptr<Chart>> face_charts_, vertex_charts_;
};

}  // namespace srm

#endif
