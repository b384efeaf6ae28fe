// geometry.hpp - surface queries, topology, cleaning and surface distance for
// the host encoder.
//
// Fitting a coarse mesh to the original asks for the original surface's
// point nearest to a coarse one, or where a line through it meets the
// surface; rating the fit asks how far apart the two surfaces are. Both go
// through SurfaceIndex. clean() gives the later stages what they assume: a
// welded, edge- and vertex-manifold, consistently oriented mesh without
// degenerate or repeated faces.
#ifndef SRMESH_GEOMETRY_HPP
#define SRMESH_GEOMETRY_HPP

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "../srmesh_encoder.hpp"

namespace srm {

// Closest-point and line queries against a triangle mesh: a flat AABB tree
// over a copy of the triangles, so the mesh need not outlive the index.
// Built once; const queries keep no state and are safe from many threads.
class SurfaceIndex {
public:
    // Throws srm::Error on an out-of-range index or a non-finite coordinate.
    explicit SurfaceIndex(const Mesh &m);

    // The index of m in the tree of `like`, an index of a mesh with as many
    // faces: the same nodes over m's triangles, their boxes refitted (each
    // box the one a build of that tree would give), at a small part of the
    // cost of a build. Queries give what SurfaceIndex(m)'s give, bit for
    // bit; they are as fast where m's faces lie much as like's do (the
    // prefixes of one container, which share their faces). Throws as the
    // constructor above, and srm::Error when the face counts differ.
    SurfaceIndex(const Mesh &m, const SurfaceIndex &like);
    // The same in place: this index becomes m's, in its own tree, without
    // a second copy of it (for meshes too large to hold two).
    void refit(const Mesh &m);

    // A point on the surface: `face` is the index of the face in the mesh
    // given to the constructor and `bary` its weights for that face's three
    // vertices in their order in Mesh::indices. dist2 is the squared
    // distance from the query point (closest) or from the line's origin
    // (intersect_line).
    struct Hit {
        double point[3] = {0, 0, 0};
        uint32_t face = 0;
        double bary[3] = {0, 0, 0};
        double dist2 = 0;
    };

    // The exact closest point on the surface (degenerate faces count as
    // their segments or points). Throws srm::Error when the mesh has no
    // faces or p is not finite.
    Hit closest(const double p[3]) const;
    // The same Hit bit for bit, searched from a guess as closest_dist2's
    // is (a hint of num_faces() or more is none): queries near each other,
    // each with the last one's hint, are faster.
    Hit closest(const double p[3], uint32_t *hint) const;

    // The squared distance of closest(p), the same value bit for bit,
    // searched from a guess: *hint names a triangle (any value will do;
    // 0 to start) whose distance bounds the search, and is set to the one
    // found. Queries in spatial order, each with the last one's hint,
    // prune most of the tree before the first leaf.
    double closest_dist2(const double p[3], uint32_t *hint) const;

    // The intersection of the line origin + t*dir, |t| <= max_t (both signs
    // of t, t in units of |dir|), with the smallest |t|; false if none.
    // Zero-area faces are never hit. Throws srm::Error when dir is zero or
    // an input is not finite.
    bool intersect_line(const double origin[3], const double dir[3], double max_t, Hit *hit) const;

    size_t num_faces() const { return face_ids_.size(); }

private:
    // Inner nodes have count 0 and their children at index and index + 1;
    // leaves hold triangles [index, index + count). A node's first child
    // has an odd number, so the pair of children of an inner node is pair
    // index / 2 of children_.
    struct Node {
        double lo[3], hi[3];
        uint32_t index, count;
    };
    // The boxes of both children of an inner node side by side, by axis
    // and then by child, as the nearest-first walk reads them: one visit
    // loads both and computes both distances in one go.
    struct Children {
        double lo[3][2], hi[3][2];
        uint32_t index[2], count[2];
    };
    // Corners as the mesh's floats (each converts to the same double), and
    // whether closest_on_triangle takes the plain regions (proper_triangle).
    struct Triangle {
        float v[3][3];
        uint32_t proper;
    };
    double triangle_box_dist2(const Triangle &t, const double p[3]) const;
    static double padding_of(const Mesh &m);
    void fill_triangles(const Mesh &m);
    void link_children();
    template <class Keep, class Visit>
    void walk_nearest(const double p[3], Keep keep, Visit visit) const;

    double pad_ = 0;  // how much the boxes are grown (the constructor says why)
    std::vector<Node> nodes_;
    std::vector<Children> children_;  // of each inner node, by pair
    std::vector<Triangle> tris_;      // in leaf order
    std::vector<uint32_t> face_ids_;  // mesh face of each entry of tris_
};

// Counts over the mesh as given (weld first to count by position). A face
// side from a vertex to itself is not an edge.
struct Topology {
    size_t vertices_used = 0, faces = 0, edges = 0, boundary_edges = 0, boundary_loops = 0, components = 0,
           nonmanifold_edges = 0, nonmanifold_vertices = 0;
    long euler = 0;        // vertices_used - edges + faces
    // (2 * components - boundary_loops - euler) / 2 when no edge is used by
    // more than two faces and no vertex joins two fans; -1 otherwise, and
    // also -1 when that numerator is odd (no orientable surface has it).
    long genus = -1;
    // Every edge used by two or more faces is used by exactly two, once in
    // each direction.
    bool oriented = true;
};
// Components are joined through shared vertices; boundary loops are the
// connected pieces of the boundary edges (exact on vertex-manifold meshes).
// Throws srm::Error on an out-of-range index.
Topology topology(const Mesh &m);

// What clean() changed, in counts of the input's vertices and faces.
struct CleanReport {
    size_t welded_vertices = 0;   // merged into an earlier vertex at the bit-identical position
    size_t degenerate_faces = 0;  // removed: a vertex used twice (after welding) or zero area
    size_t duplicate_faces = 0;   // removed: same three vertices as an earlier face, in any order
    size_t unused_vertices = 0;   // removed: no remaining face uses them
    size_t flipped_faces = 0;     // reversed to agree with the first face of their component
    size_t split_vertices = 0;    // joined several fans; now one vertex per fan (k fans: k - 1 copies)
};
// Welds bit-identical positions, removes degenerate then duplicate faces,
// repairs vertices where fans meet by giving each further fan its own copy
// (appended after the other vertices), orients every edge-connected
// component like its first face, and removes unused vertices; faces and
// vertices otherwise keep their order. Throws srm::Error, naming the count
// and an example, when an edge is used by more than two faces or a
// component is one-sided (Moebius-like). `report` may be null.
Mesh clean(const Mesh &m, CleanReport *report);

// Sampled symmetric distance between two surfaces.
struct SurfaceDistance {
    double rms_ab = 0, rms_ba = 0, rms = 0, hausdorff = 0, diag = 0, psnr_rms = 0, psnr_hausdorff = 0;
    size_t samples = 0;  // the RMS pools, on both meshes together
};
// What a measure samples on each surface: every vertex a face uses and
// points spread uniformly by area (vertices_and_area), those points alone
// (area), or both with the RMS over the points alone and the maximum over
// all (area_with_vertex_max). In an RMS the vertices weigh the detail
// where a mesh is dense (an input's features; a finely subdivided mesh's
// vertices, most of its samples, where its area samples are already);
// by area alone the RMS is an unbiased estimate of the RMS over both
// surfaces, whatever the meshes' sampling. Far points are often at
// vertices (an input's tips, a fitted mesh's corners), so a maximum over
// them as well comes nearer the Hausdorff distance.
enum class Sampling { vertices_and_area, area, area_with_vertex_max };
// Samples each mesh at every vertex a face uses (unless `sampling` is
// area and the mesh has a face of non-zero area) plus `samples_per_mesh`
// points spread uniformly by area (the same for the same seed on every
// platform), and measures each sample's distance to the other surface.
// Distances below 1e-12 of the largest coordinate magnitude are rounding in
// the sampling and count as 0, so that a mesh is at distance 0 from itself.
// rms = sqrt((sum_ab + sum_ba) / (n_a + n_b)) over the samples the RMS
// pools (for area_with_vertex_max, the area points); hausdorff is the
// larger one-sided maximum, over every sample; diag is bbox_diagonal(a); psnr_x = 20 log10(diag / x),
// +infinity when x is 0. Throws srm::Error when either mesh has no faces.
// The queries run on up to `threads` threads; the result is the same for
// any count. index_a, if given, must be SurfaceIndex(a) (saves building it).
SurfaceDistance surface_distance(const Mesh &a, const Mesh &b, size_t samples_per_mesh, uint32_t seed,
                                 int threads = 1, const SurfaceIndex *index_a = nullptr,
                                 Sampling sampling = Sampling::vertices_and_area);

// surface_distance from one mesh `a` to many others (the encoder measures
// every prefix it weighs against the input): a's samples, put in query
// order, are drawn once. `a`, and index_a if given (SurfaceIndex(a); built
// here otherwise), must outlive it. to() is const and safe from many
// threads.
class DistanceFrom {
public:
    // Throws srm::Error on an out-of-range index in a.
    DistanceFrom(const Mesh &a, size_t samples_per_mesh, uint32_t seed, const SurfaceIndex *index_a = nullptr,
                 Sampling sampling = Sampling::vertices_and_area);
    ~DistanceFrom();
    // surface_distance(a, b, samples_per_mesh, seed, threads, nullptr, sampling), the same
    // value bit for bit; throws as it does.
    SurfaceDistance to(const Mesh &b, int threads = 1) const;
    // The same with index_b, an index of b (SurfaceIndex(b), or one
    // refitted to b), which it need not build.
    SurfaceDistance to(const Mesh &b, const SurfaceIndex &index_b, int threads = 1) const;

private:
    struct Samples;
    const Mesh &a_;
    size_t count_;
    Sampling sampling_;
    std::unique_ptr<Samples> samples_;
    std::unique_ptr<SurfaceIndex> own_index_;
    const SurfaceIndex *index_ = nullptr;
    double scale_ = 0, diag_ = 0;  // a's largest coordinate magnitude, its bbox_diagonal
};

// Length of the diagonal of the bounding box of every vertex; 0 when empty.
double bbox_diagonal(const Mesh &m);

}  // namespace srm

#endif  // SRMESH_GEOMETRY_HPP
