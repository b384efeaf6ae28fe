// geometry_bvh.cpp - SurfaceIndex: a flat AABB tree over the triangles of a
// mesh, for closest-point and line queries.
//
// Splits minimise the surface area heuristic over 16 centroid bins per axis:
// tighter boxes prune more, and on a 100k-face scan that makes queries about
// a fifth faster than median splits. Below a fixed depth, or where every
// centroid is the same, splits are at the object median instead, which
// halves the count; so the depth stays bounded whatever the input and a
// fixed traversal stack is enough. Each leaf's triangles are stored
// contiguously, as the mesh's floats (half the bytes of doubles, and the
// same values once converted), so a query reads memory in order.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "geometry_internal.hpp"
#include "geometry_triangle.hpp"

namespace srm {

using geom::Vec;

namespace {

const uint32_t kLeafSize = 4;
const int kBins = 16;
// Median splits from this depth on add at most 32 levels (2^32 faces), and
// each level leaves at most one entry behind on the traversal stack.
const uint32_t kSahDepth = 40;
const int kStackSize = kSahDepth + 40;
const double kInf = std::numeric_limits<double>::infinity();
const float kInfF = std::numeric_limits<float>::infinity();

bool finite3(const double p[3]) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

// In SSE2 where there is one, as maxsd: the compiler turns std::max's
// comparison into a branch that mispredicts as often as a triangle's box
// holds the point on an axis. The same value: the two differ only in the
// sign of a zero, which squaring drops.
inline double box_dist2(const double lo[3], const double hi[3], const double p[3]) {
#if defined(__SSE2__)
    __m128d d2 = _mm_setzero_pd();
    for (int k = 0; k < 3; ++k) {
        const __m128d q = _mm_load_sd(p + k);
        const __m128d below = _mm_sub_sd(_mm_load_sd(lo + k), q), above = _mm_sub_sd(q, _mm_load_sd(hi + k));
        const __m128d d = _mm_max_sd(_mm_max_sd(below, above), _mm_setzero_pd());
        d2 = _mm_add_sd(d2, _mm_mul_sd(d, d));
    }
    return _mm_cvtsd_f64(d2);
#else
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
        const double d = std::max(std::max(lo[k] - p[k], p[k] - hi[k]), 0.0);
        d2 += d * d;
    }
    return d2;
#endif
}

// box_dist2 of both children at once, the same values bit for bit (each
// lane does the scalar's operations in its order): the walk spends most of
// its time here, and the scalar form's branches on max(d, 0) mispredict.
template <class Children>
inline void children_dist2(const Children &c, const double p[3], double d2[2]) {
#if defined(__SSE2__)
    __m128d sum = _mm_setzero_pd();
    for (int k = 0; k < 3; ++k) {
        const __m128d q = _mm_set1_pd(p[k]);
        const __m128d below = _mm_sub_pd(_mm_loadu_pd(c.lo[k]), q), above = _mm_sub_pd(q, _mm_loadu_pd(c.hi[k]));
        const __m128d d = _mm_max_pd(_mm_max_pd(below, above), _mm_setzero_pd());
        sum = _mm_add_pd(sum, _mm_mul_pd(d, d));
    }
    _mm_storeu_pd(d2, sum);
#else
    for (int j = 0; j < 2; ++j) {
        d2[j] = 0;
        for (int k = 0; k < 3; ++k) {
            const double d = std::max(std::max(c.lo[k][j] - p[k], p[k] - c.hi[k][j]), 0.0);
            d2[j] += d * d;
        }
    }
#endif
}

// The point of an index's triangle (SurfaceIndex::Triangle) nearest to q:
// by its Voronoi regions where it is proper, else as a thin one.
template <class Triangle>
inline geom::OnTriangle nearest_on(const Triangle &t, const Vec &q) {
    const Vec a = geom::load(t.v[0]), b = geom::load(t.v[1]), c = geom::load(t.v[2]);
    return t.proper ? geom::ericson(q, a, b, c) : geom::closest_on_thin(q, a, b, c);
}

// A face as the build reads it: its box, exact in float since its corners
// are the mesh's floats (the fourth lane is padding), and its centroid, in
// double as the bins need it. One record a face, so that a node's pass
// reads each face's data from one place.
struct BuildFace {
    float lo[4], hi[4];
    double c[3];
};

// The union of boxes of BuildFace; min and max are exact, so the union is
// the same whatever the order and however it is computed.
struct Box4 {
#if defined(__SSE2__)
    __m128 lo = _mm_set1_ps(kInfF), hi = _mm_set1_ps(-kInfF);
    void add(const BuildFace &f) {
        lo = _mm_min_ps(lo, _mm_loadu_ps(f.lo));
        hi = _mm_max_ps(hi, _mm_loadu_ps(f.hi));
    }
    void add(const Box4 &b) {
        lo = _mm_min_ps(lo, b.lo);
        hi = _mm_max_ps(hi, b.hi);
    }
    void get(double l[3], double h[3]) const {
        float a[4], b[4];
        _mm_storeu_ps(a, lo);
        _mm_storeu_ps(b, hi);
        for (int k = 0; k < 3; ++k) l[k] = a[k], h[k] = b[k];
    }
    // The half area (xy + yz + zx) of get()'s box, the same value: the
    // extents in double from the floats, two a lane.
    double half_area() const {
        const __m128d e01 = _mm_sub_pd(_mm_cvtps_pd(hi), _mm_cvtps_pd(lo));
        const __m128d e2 =
            _mm_sub_sd(_mm_cvtss_sd(_mm_setzero_pd(), _mm_movehl_ps(hi, hi)), _mm_cvtss_sd(_mm_setzero_pd(), _mm_movehl_ps(lo, lo)));
        const double dx = _mm_cvtsd_f64(e01), dy = _mm_cvtsd_f64(_mm_unpackhi_pd(e01, e01)), dz = _mm_cvtsd_f64(e2);
        return dx * dy + dy * dz + dz * dx;
    }
#else
    float lo[4] = {kInfF, kInfF, kInfF, kInfF}, hi[4] = {-kInfF, -kInfF, -kInfF, -kInfF};
    void add(const BuildFace &f) {
        for (int k = 0; k < 4; ++k) lo[k] = std::min(lo[k], f.lo[k]), hi[k] = std::max(hi[k], f.hi[k]);
    }
    void add(const Box4 &b) {
        for (int k = 0; k < 4; ++k) lo[k] = std::min(lo[k], b.lo[k]), hi[k] = std::max(hi[k], b.hi[k]);
    }
    void get(double l[3], double h[3]) const {
        for (int k = 0; k < 3; ++k) l[k] = lo[k], h[k] = hi[k];
    }
    double half_area() const {
        const double dx = double(hi[0]) - lo[0], dy = double(hi[1]) - lo[1], dz = double(hi[2]) - lo[2];
        return dx * dy + dy * dz + dz * dx;
    }
#endif
};

// Reorders ids[begin, end) into two sides of the cheapest bin boundary and
// returns where the second starts; begin if no boundary separates anything.
uint32_t sah_split(std::vector<uint32_t> &ids, uint32_t begin, uint32_t end, const std::vector<BuildFace> &faces,
                   const double clo[3], const double chi[3]) {
    // Every axis's bins in one pass over the faces.
    bool active[3];
    double scale[3];
    uint32_t count[3][kBins] = {{0}};
    Box4 bin[3][kBins];
    for (int axis = 0; axis < 3; ++axis) {
        const double extent = chi[axis] - clo[axis];
        active[axis] = extent > 0;
        scale[axis] = active[axis] ? kBins / extent : 0;
    }
    auto bin_of = [&](const BuildFace &f, int axis) {
        return std::min(kBins - 1, static_cast<int>((f.c[axis] - clo[axis]) * scale[axis]));
    };
    for (uint32_t i = begin; i < end; ++i) {
        const BuildFace &f = faces[ids[i]];
        for (int axis = 0; axis < 3; ++axis) {
            if (!active[axis]) continue;
            const int b = bin_of(f, axis);
            ++count[axis][b];
            bin[axis][b].add(f);
        }
    }
    double best_cost = kInf;
    int best_axis = -1, best_bin = 0;
    for (int axis = 0; axis < 3; ++axis) {
        if (!active[axis]) continue;
        // Sweep from the right for the cost of every right side, then from
        // the left; a boundary after bin b puts bins 0..b on the left.
        // An empty bin changes neither side: its right side's area is the
        // one after it, and the boundary after it costs what the boundary
        // before it does, which comes first and so wins the tie. Skipping
        // them gives the same split; most bins of the small nodes near the
        // leaves are empty.
        double right_area[kBins];
        uint32_t right_count[kBins];
        Box4 side;
        uint32_t n = 0;
        for (int b = kBins - 1; b > 0; --b) {
            if (count[axis][b] == 0 && b + 1 < kBins) {
                right_count[b] = right_count[b + 1];
                right_area[b] = right_area[b + 1];
                continue;
            }
            side.add(bin[axis][b]);
            n += count[axis][b];
            right_count[b] = n;
            right_area[b] = n ? side.half_area() : 0;
        }
        side = Box4();
        n = 0;
        for (int b = 0; b + 1 < kBins; ++b) {
            if (count[axis][b] == 0) continue;
            side.add(bin[axis][b]);
            n += count[axis][b];
            if (right_count[b + 1] == 0) continue;
            const double cost = n * side.half_area() + right_count[b + 1] * right_area[b + 1];
            if (cost < best_cost) {
                best_cost = cost;
                best_axis = axis;
                best_bin = b;
            }
        }
    }
    if (best_axis < 0) return begin;
    auto left = [&](uint32_t f) { return bin_of(faces[f], best_axis) <= best_bin; };
    return static_cast<uint32_t>(std::partition(ids.begin() + begin, ids.begin() + end, left) - ids.begin());
}

}  // namespace

// How much m's boxes are grown: a little, so that rounding in the slab test
// cannot cull a triangle lying in a box's face (an axis-aligned face does).
// Throws on a non-finite coordinate of a used vertex.
double SurfaceIndex::padding_of(const Mesh &m) {
    double scale = 0;  // largest coordinate magnitude
    for (uint32_t i : m.indices)
        for (int k = 0; k < 3; ++k) {
            const double x = m.positions[3 * i + k];
            if (!std::isfinite(x))
                throw Error("surface index: vertex " + std::to_string(i) + " has a non-finite coordinate");
            scale = std::max(scale, std::abs(x));
        }
    return 1e-10 * scale + std::numeric_limits<double>::min();
}

// tris_ from m's faces in leaf order (face_ids_).
void SurfaceIndex::fill_triangles(const Mesh &m) {
    tris_.resize(face_ids_.size());
    for (size_t i = 0; i < tris_.size(); ++i) {
        Triangle &t = tris_[i];
        const uint32_t f = face_ids_[i];
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) t.v[j][k] = m.positions[3 * m.indices[3 * f + j] + k];
        t.proper = geom::proper_triangle(geom::load(t.v[0]), geom::load(t.v[1]), geom::load(t.v[2]));
    }
}

// children_ from nodes_.
void SurfaceIndex::link_children() {
    children_.assign(nodes_.size() / 2, Children());
    for (const Node &n : nodes_) {
        if (n.count) continue;
        Children &c = children_[n.index / 2];
        for (int j = 0; j < 2; ++j) {
            const Node &child = nodes_[n.index + j];
            for (int k = 0; k < 3; ++k) {
                c.lo[k][j] = child.lo[k];
                c.hi[k][j] = child.hi[k];
            }
            c.index[j] = child.index;
            c.count[j] = child.count;
        }
    }
}

SurfaceIndex::SurfaceIndex(const Mesh &m, const SurfaceIndex &like) : nodes_(like.nodes_), face_ids_(like.face_ids_) {
    refit(m);  // which checks m, and its faces against like's
}

void SurfaceIndex::refit(const Mesh &m) {
    geom::check_mesh(m, "surface index");
    if (m.num_faces() != num_faces())
        throw Error("surface index: " + std::to_string(m.num_faces()) + " faces refitted to a tree of " +
                    std::to_string(num_faces()));
    pad_ = padding_of(m);
    fill_triangles(m);
    // A node's children come after it, so a pass from the back has them
    // before it. A build's box is the union of its faces' float boxes, less
    // and plus the pad; a union of children's boxes so grown is the same
    // value, subtracting a constant being monotonic in rounding.
    for (size_t r = nodes_.size(); r-- > 0;) {
        Node &n = nodes_[r];
        if (n.count) {
            float lo[3] = {kInfF, kInfF, kInfF}, hi[3] = {-kInfF, -kInfF, -kInfF};
            for (uint32_t i = n.index; i < n.index + n.count; ++i)
                for (int j = 0; j < 3; ++j)
                    for (int k = 0; k < 3; ++k) {
                        lo[k] = std::min(lo[k], tris_[i].v[j][k]);
                        hi[k] = std::max(hi[k], tris_[i].v[j][k]);
                    }
            for (int k = 0; k < 3; ++k) {
                n.lo[k] = double(lo[k]) - pad_;
                n.hi[k] = double(hi[k]) + pad_;
            }
        } else {
            const Node &a = nodes_[n.index], &b = nodes_[n.index + 1];
            for (int k = 0; k < 3; ++k) {
                n.lo[k] = std::min(a.lo[k], b.lo[k]);
                n.hi[k] = std::max(a.hi[k], b.hi[k]);
            }
        }
    }
    link_children();
}

SurfaceIndex::SurfaceIndex(const Mesh &m) {
    geom::check_mesh(m, "surface index");
    const uint32_t nf = static_cast<uint32_t>(m.num_faces());
    const double pad = padding_of(m);
    pad_ = pad;

    std::vector<BuildFace> faces(nf);
    for (uint32_t f = 0; f < nf; ++f) {
        for (int k = 0; k < 3; ++k) {
            const float *p = m.positions.data();
            const float a = p[3 * m.indices[3 * f] + k], b = p[3 * m.indices[3 * f + 1] + k],
                        c = p[3 * m.indices[3 * f + 2] + k];
            faces[f].c[k] = (double(a) + double(b) + double(c)) / 3;
            faces[f].lo[k] = std::min({a, b, c});
            faces[f].hi[k] = std::max({a, b, c});
        }
        faces[f].lo[3] = faces[f].hi[3] = 0;
    }
    face_ids_.resize(nf);
    std::iota(face_ids_.begin(), face_ids_.end(), 0u);
    if (nf == 0) return;

    struct Work {
        uint32_t node, begin, end, depth;
    };
    std::vector<Work> work = {{0, 0, nf, 0}};
    nodes_.reserve(2 * (nf / kLeafSize) + 1);
    nodes_.push_back(Node());
    while (!work.empty()) {
        const Work w = work.back();
        work.pop_back();
        Box4 box;
        double clo[3] = {kInf, kInf, kInf}, chi[3] = {-kInf, -kInf, -kInf};
        for (uint32_t i = w.begin; i < w.end; ++i) {
            const BuildFace &f = faces[face_ids_[i]];
            box.add(f);
            for (int k = 0; k < 3; ++k) {
                clo[k] = std::min(clo[k], f.c[k]);
                chi[k] = std::max(chi[k], f.c[k]);
            }
        }
        double lo[3], hi[3];
        box.get(lo, hi);
        Node n;
        for (int k = 0; k < 3; ++k) {
            n.lo[k] = lo[k] - pad;
            n.hi[k] = hi[k] + pad;
        }
        if (w.end - w.begin <= kLeafSize) {
            n.index = w.begin;
            n.count = w.end - w.begin;
            nodes_[w.node] = n;
            continue;
        }
        uint32_t mid = w.depth < kSahDepth ? sah_split(face_ids_, w.begin, w.end, faces, clo, chi) : w.begin;
        if (mid == w.begin) {
            int axis = 0;
            for (int k = 1; k < 3; ++k)
                if (chi[k] - clo[k] > chi[axis] - clo[axis]) axis = k;
            mid = w.begin + (w.end - w.begin) / 2;
            // Ties broken by face number: the same mesh always gives the same tree.
            std::nth_element(face_ids_.begin() + w.begin, face_ids_.begin() + mid, face_ids_.begin() + w.end,
                             [&](uint32_t a, uint32_t b) {
                                 const double ca = faces[a].c[axis], cb = faces[b].c[axis];
                                 return ca != cb ? ca < cb : a < b;
                             });
        }
        n.index = static_cast<uint32_t>(nodes_.size());
        n.count = 0;
        nodes_[w.node] = n;
        nodes_.push_back(Node());
        nodes_.push_back(Node());
        work.push_back({n.index + 1, mid, w.end, w.depth + 1});
        work.push_back({n.index, w.begin, mid, w.depth + 1});
    }
    fill_triangles(m);
    link_children();
}

// The triangle's own box, grown as the nodes' are, bounds its distance from
// below just as theirs do, at a third of the work of the distance.
// In SSE2, two axes a lane and the third alone, the same value as the
// scalar form: each lane does its operations in its order, the sum is the
// scalar's ((0 + x^2) + y^2) + z^2, and a zero of either sign that the
// minimum or maximum picks gives the same corner once the pad is added.
// The fourth float of a corner's load is the next corner's (or `proper`)
// and is never converted (a denormal would cost a microcode assist).
inline double SurfaceIndex::triangle_box_dist2(const Triangle &t, const double p[3]) const {
#if defined(__SSE2__)
    const __m128 a = _mm_loadu_ps(t.v[0]), b = _mm_loadu_ps(t.v[1]), c = _mm_loadu_ps(t.v[2]);
    const __m128 lo = _mm_min_ps(_mm_min_ps(a, b), c), hi = _mm_max_ps(_mm_max_ps(a, b), c);
    const __m128d pad = _mm_set1_pd(pad_), zero = _mm_setzero_pd();
    // Axes 0 and 1.
    const __m128d q01 = _mm_loadu_pd(p);
    const __m128d below01 = _mm_sub_pd(_mm_sub_pd(_mm_cvtps_pd(lo), pad), q01),
                  above01 = _mm_sub_pd(q01, _mm_add_pd(_mm_cvtps_pd(hi), pad));
    const __m128d d01 = _mm_max_pd(_mm_max_pd(below01, above01), zero);
    const __m128d sq01 = _mm_mul_pd(d01, d01);
    // Axis 2.
    const __m128d q2 = _mm_load_sd(p + 2);
    const __m128d below2 = _mm_sub_sd(_mm_sub_sd(_mm_cvtss_sd(zero, _mm_movehl_ps(lo, lo)), pad), q2),
                  above2 = _mm_sub_sd(q2, _mm_add_sd(_mm_cvtss_sd(zero, _mm_movehl_ps(hi, hi)), pad));
    const __m128d d2 = _mm_max_sd(_mm_max_sd(below2, above2), zero);
    const __m128d sum = _mm_add_sd(_mm_add_sd(sq01, _mm_unpackhi_pd(sq01, sq01)), _mm_mul_sd(d2, d2));
    return _mm_cvtsd_f64(sum);
#else
    double lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
        lo[k] = double(std::min({t.v[0][k], t.v[1][k], t.v[2][k]})) - pad_;
        hi[k] = double(std::max({t.v[0][k], t.v[1][k], t.v[2][k]})) + pad_;
    }
    return box_dist2(lo, hi, p);
#endif
}

// The nearest-first walk the closest-point queries share: a box is
// searched only if keep(its squared distance) says it may hold something
// nearer than found so far (which `visit(i)` changes when triangle i of
// tris_ is nearer), the nearer child first, so that its result prunes the
// other. Which boxes come first depends on the point alone.
template <class Keep, class Visit>
void SurfaceIndex::walk_nearest(const double p[3], Keep keep, Visit visit) const {
    // A node as its parent describes it: its first triangle or child, its
    // count (0 for an inner node) and the distance to its box.
    struct Entry {
        uint32_t index, count;
        double d2;
    };
    Entry stack[kStackSize];
    int top = 0;
    const Node &root = nodes_[0];
    if (!keep(box_dist2(root.lo, root.hi, p))) return;
    // The node in hand: the nearer child goes on at once, without the
    // stack (the order and the pruning are those of pushing it last and
    // popping it next, since nothing lowers best in between).
    uint32_t index = root.index, count = root.count;
    for (;;) {
        if (count) {
            for (uint32_t i = index; i < index + count; ++i) visit(i);
        } else {
            const Children &c = children_[index / 2];
            double d2[2];
            children_dist2(c, p, d2);
            const int near = d2[1] < d2[0] ? 1 : 0, far = 1 - near;
            // keep() is monotone: the farther child is kept only if the
            // nearer one is.
            if (keep(d2[near])) {
                if (keep(d2[far])) stack[top++] = {c.index[far], c.count[far], d2[far]};
                index = c.index[near];
                count = c.count[near];
                continue;
            }
        }
        // The next node on the stack that may still hold something nearer.
        for (;;) {
            if (top == 0) return;
            const Entry &e = stack[--top];
            if (keep(e.d2)) {
                index = e.index;
                count = e.count;
                break;
            }
        }
    }
}

SurfaceIndex::Hit SurfaceIndex::closest(const double p[3]) const { return closest(p, nullptr); }

// With a hint, its triangle's distance bounds the walk, but it is not taken
// as found: until a triangle is, one at exactly that distance is kept and
// taken, so the answer is still the first nearest triangle in the walk's
// order, as without a hint (every box around it is at most as far, and is
// searched). After that, as without a hint, only strictly nearer ones.
SurfaceIndex::Hit SurfaceIndex::closest(const double p[3], uint32_t *hint) const {
    if (tris_.empty()) throw Error("closest point on a surface: the mesh has no faces");
    if (!finite3(p)) throw Error("closest point on a surface: the query point is not finite");
    const Vec q = geom::load(p);
    auto on = [&](uint32_t i) { return nearest_on(tris_[i], q); };
    geom::OnTriangle best{{0, 0, 0}, {0, 0, 0}, kInf};
    uint32_t best_tri = 0;
    bool found = false;
    if (hint && *hint < tris_.size()) best.dist2 = on(*hint).dist2;
    auto keep = [&](double d2) { return d2 < best.dist2 || (d2 == best.dist2 && !found); };
    walk_nearest(p, keep, [&](uint32_t i) {
        if (!keep(triangle_box_dist2(tris_[i], p))) return;  // could not be nearer
        const geom::OnTriangle c = on(i);
        if (keep(c.dist2)) {
            best = c;
            best_tri = i;
            found = true;
        }
    });
    if (hint) *hint = best_tri;
    Hit h;
    h.point[0] = best.point.x;
    h.point[1] = best.point.y;
    h.point[2] = best.point.z;
    h.face = face_ids_[best_tri];
    for (int k = 0; k < 3; ++k) h.bary[k] = best.bary[k];
    h.dist2 = best.dist2;
    return h;
}

double SurfaceIndex::closest_dist2(const double p[3], uint32_t *hint) const {
    if (tris_.empty()) throw Error("closest point on a surface: the mesh has no faces");
    if (!finite3(p)) throw Error("closest point on a surface: the query point is not finite");
    const Vec q = geom::load(p);
    auto dist2_to = [&](uint32_t i) { return nearest_on(tris_[i], q).dist2; };
    // The guess bounds the walk; the minimum over the triangles is the same,
    // whichever of equally near ones is found.
    uint32_t best_tri = *hint < tris_.size() ? *hint : 0;
    double best = dist2_to(best_tri);
    auto keep = [&](double d2) { return d2 < best; };
    walk_nearest(p, keep, [&](uint32_t i) {
        if (!keep(triangle_box_dist2(tris_[i], p))) return;
        const double d2 = dist2_to(i);
        if (d2 < best) {
            best = d2;
            best_tri = i;
        }
    });
    *hint = best_tri;
    return best;
}

bool SurfaceIndex::intersect_line(const double origin[3], const double dir[3], double max_t, Hit *hit) const {
    if (!finite3(origin) || !finite3(dir) || std::isnan(max_t))
        throw Error("line intersection: the origin, direction or range is not finite");
    if (dir[0] == 0 && dir[1] == 0 && dir[2] == 0) throw Error("line intersection: the direction is zero");
    if (tris_.empty() || max_t < 0) return false;
    // Axes where 1/dir overflows are treated as parallel to the slabs.
    double inv[3];
    bool parallel[3];
    for (int k = 0; k < 3; ++k) {
        inv[k] = 1 / dir[k];
        parallel[k] = !std::isfinite(inv[k]);
    }
    // The smallest |t| of the line inside a box, within the range; infinity
    // if the line misses it.
    auto box_t = [&](const Node &n) {
        double t0 = -max_t, t1 = max_t;
        for (int k = 0; k < 3; ++k) {
            if (parallel[k]) {
                if (origin[k] < n.lo[k] || origin[k] > n.hi[k]) return kInf;
                continue;
            }
            double a = (n.lo[k] - origin[k]) * inv[k], b = (n.hi[k] - origin[k]) * inv[k];
            if (a > b) std::swap(a, b);
            t0 = std::max(t0, a);
            t1 = std::min(t1, b);
            if (t0 > t1) return kInf;
        }
        return t0 > 0 ? t0 : t1 < 0 ? -t1 : 0.0;
    };
    struct Entry {
        uint32_t node;
        double t;
    };
    Entry stack[kStackSize];
    int top = 0;
    stack[top++] = {0, box_t(nodes_[0])};
    const Vec o = geom::load(origin), d = geom::load(dir);
    double best_abs = kInf, best_t = 0, best_u = 0, best_v = 0;
    uint32_t best_tri = 0;
    while (top > 0) {
        const Entry e = stack[--top];
        if (e.t >= best_abs) continue;
        const Node &n = nodes_[e.node];
        if (n.count) {
            for (uint32_t i = n.index; i < n.index + n.count; ++i) {
                const Triangle &tr = tris_[i];
                double t, u, v;
                if (!geom::line_triangle(o, d, geom::load(tr.v[0]), geom::load(tr.v[1]), geom::load(tr.v[2]), &t, &u, &v))
                    continue;
                if (std::abs(t) <= max_t && std::abs(t) < best_abs) {
                    best_abs = std::abs(t);
                    best_t = t;
                    best_u = u;
                    best_v = v;
                    best_tri = i;
                }
            }
            continue;
        }
        Entry near = {n.index, box_t(nodes_[n.index])};
        Entry far = {n.index + 1, box_t(nodes_[n.index + 1])};
        if (far.t < near.t) std::swap(near, far);
        if (far.t < best_abs) stack[top++] = far;
        if (near.t < best_abs) stack[top++] = near;
    }
    if (best_abs == kInf) return false;
    if (hit) {
        // The tolerance in the triangle test may put u, v a hair outside.
        const double u = std::min(std::max(best_u, 0.0), 1.0), v = std::min(std::max(best_v, 0.0), 1.0 - u);
        for (int k = 0; k < 3; ++k) hit->point[k] = origin[k] + best_t * dir[k];
        hit->face = face_ids_[best_tri];
        hit->bary[0] = 1 - u - v;
        hit->bary[1] = u;
        hit->bary[2] = v;
        hit->dist2 = best_t * best_t * geom::dot(d, d);
    }
    return true;
}

}  // namespace srm
