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

bool finite3(const double p[3]) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

inline double box_dist2(const double lo[3], const double hi[3], const double p[3]) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
        const double d = std::max(std::max(lo[k] - p[k], p[k] - hi[k]), 0.0);
        d2 += d * d;
    }
    return d2;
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
        const __m128d d = _mm_max_pd(_mm_max_pd(_mm_sub_pd(_mm_loadu_pd(c.lo[k]), q), _mm_sub_pd(q, _mm_loadu_pd(c.hi[k]))),
                                     _mm_setzero_pd());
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

double half_area(const double lo[3], const double hi[3]) {
    const double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    return dx * dy + dy * dz + dz * dx;
}

// Faces by number: centroid[3f..], box[6f..] (lo then hi).
struct BuildFaces {
    std::vector<double> centroid, box;
};

// Reorders ids[begin, end) into two sides of the cheapest bin boundary and
// returns where the second starts; begin if no boundary separates anything.
uint32_t sah_split(std::vector<uint32_t> &ids, uint32_t begin, uint32_t end, const BuildFaces &faces,
                   const double clo[3], const double chi[3]) {
    double best_cost = kInf;
    int best_axis = -1, best_bin = 0;
    for (int axis = 0; axis < 3; ++axis) {
        const double extent = chi[axis] - clo[axis];
        if (!(extent > 0)) continue;
        const double scale = kBins / extent;
        uint32_t count[kBins] = {0};
        double lo[kBins][3], hi[kBins][3];
        for (int b = 0; b < kBins; ++b)
            for (int k = 0; k < 3; ++k) lo[b][k] = kInf, hi[b][k] = -kInf;
        for (uint32_t i = begin; i < end; ++i) {
            const uint32_t f = ids[i];
            const int b = std::min(kBins - 1, static_cast<int>((faces.centroid[3 * f + axis] - clo[axis]) * scale));
            ++count[b];
            for (int k = 0; k < 3; ++k) {
                lo[b][k] = std::min(lo[b][k], faces.box[6 * f + k]);
                hi[b][k] = std::max(hi[b][k], faces.box[6 * f + 3 + k]);
            }
        }
        // Sweep from the right for the cost of every right side, then from
        // the left; a boundary after bin b puts bins 0..b on the left.
        double right_area[kBins];
        uint32_t right_count[kBins];
        double l[3] = {kInf, kInf, kInf}, h[3] = {-kInf, -kInf, -kInf};
        uint32_t n = 0;
        for (int b = kBins - 1; b > 0; --b) {
            for (int k = 0; k < 3; ++k) l[k] = std::min(l[k], lo[b][k]), h[k] = std::max(h[k], hi[b][k]);
            n += count[b];
            right_count[b] = n;
            right_area[b] = n ? half_area(l, h) : 0;
        }
        for (int k = 0; k < 3; ++k) l[k] = kInf, h[k] = -kInf;
        n = 0;
        for (int b = 0; b + 1 < kBins; ++b) {
            for (int k = 0; k < 3; ++k) l[k] = std::min(l[k], lo[b][k]), h[k] = std::max(h[k], hi[b][k]);
            n += count[b];
            if (n == 0 || right_count[b + 1] == 0) continue;
            const double cost = n * half_area(l, h) + right_count[b + 1] * right_area[b + 1];
            if (cost < best_cost) {
                best_cost = cost;
                best_axis = axis;
                best_bin = b;
            }
        }
    }
    if (best_axis < 0) return begin;
    const double scale = kBins / (chi[best_axis] - clo[best_axis]);
    auto left = [&](uint32_t f) {
        return std::min(kBins - 1, static_cast<int>((faces.centroid[3 * f + best_axis] - clo[best_axis]) * scale)) <=
               best_bin;
    };
    return static_cast<uint32_t>(std::partition(ids.begin() + begin, ids.begin() + end, left) - ids.begin());
}

}  // namespace

SurfaceIndex::SurfaceIndex(const Mesh &m) {
    geom::check_mesh(m, "surface index");
    const uint32_t nf = static_cast<uint32_t>(m.num_faces());
    double scale = 0;  // largest coordinate magnitude, for the box padding
    for (uint32_t i : m.indices)
        for (int k = 0; k < 3; ++k) {
            const double x = m.positions[3 * i + k];
            if (!std::isfinite(x))
                throw Error("surface index: vertex " + std::to_string(i) + " has a non-finite coordinate");
            scale = std::max(scale, std::abs(x));
        }
    // Boxes are grown a little so that rounding in the slab test cannot cull
    // a triangle lying in a box's face (an axis-aligned face does).
    const double pad = 1e-10 * scale + std::numeric_limits<double>::min();

    std::vector<Triangle> tri(nf);
    BuildFaces faces;
    faces.centroid.resize(3 * static_cast<size_t>(nf));
    faces.box.resize(6 * static_cast<size_t>(nf));
    for (uint32_t f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k) {
            for (int j = 0; j < 3; ++j) tri[f].v[j][k] = m.positions[3 * m.indices[3 * f + j] + k];
            const double a = tri[f].v[0][k], b = tri[f].v[1][k], c = tri[f].v[2][k];
            faces.centroid[3 * f + k] = (a + b + c) / 3;
            faces.box[6 * f + k] = std::min({a, b, c});
            faces.box[6 * f + 3 + k] = std::max({a, b, c});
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
        double lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
        double clo[3] = {kInf, kInf, kInf}, chi[3] = {-kInf, -kInf, -kInf};
        for (uint32_t i = w.begin; i < w.end; ++i) {
            const uint32_t f = face_ids_[i];
            for (int k = 0; k < 3; ++k) {
                lo[k] = std::min(lo[k], faces.box[6 * f + k]);
                hi[k] = std::max(hi[k], faces.box[6 * f + 3 + k]);
                clo[k] = std::min(clo[k], faces.centroid[3 * f + k]);
                chi[k] = std::max(chi[k], faces.centroid[3 * f + k]);
            }
        }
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
                                 const double ca = faces.centroid[3 * a + axis], cb = faces.centroid[3 * b + axis];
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
    tris_.resize(nf);
    for (uint32_t i = 0; i < nf; ++i) {
        Triangle &t = tris_[i];
        t = tri[face_ids_[i]];
        t.proper = geom::proper_triangle(geom::load(t.v[0]), geom::load(t.v[1]), geom::load(t.v[2]));
    }
    children_.resize(nodes_.size() / 2);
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

// The nearest-first walk both closest-point queries share: a box is
// searched only if it may hold something strictly nearer than `best` (the
// squared distance so far, which `visit(i)` lowers when triangle i of
// tris_ is nearer), the nearer child first, so that its result prunes the
// other.
template <class Visit>
void SurfaceIndex::walk_nearest(const double p[3], const double &best, Visit visit) const {
    // A node as its parent describes it: its first triangle or child, its
    // count (0 for an inner node) and the distance to its box.
    struct Entry {
        uint32_t index, count;
        double d2;
    };
    Entry stack[kStackSize];
    int top = 0;
    const Node &root = nodes_[0];
    const double root_d2 = box_dist2(root.lo, root.hi, p);
    if (root_d2 < best) stack[top++] = {root.index, root.count, root_d2};
    while (top > 0) {
        const Entry e = stack[--top];
        if (e.d2 >= best) continue;  // found something nearer since it was pushed
        if (e.count) {
            for (uint32_t i = e.index; i < e.index + e.count; ++i) visit(i);
            continue;
        }
        const Children &c = children_[e.index / 2];
        double d2[2];
        children_dist2(c, p, d2);
        const int near = d2[1] < d2[0] ? 1 : 0, far = 1 - near;
        if (d2[far] < best) stack[top++] = {c.index[far], c.count[far], d2[far]};
        if (d2[near] < best) stack[top++] = {c.index[near], c.count[near], d2[near]};
    }
}

SurfaceIndex::Hit SurfaceIndex::closest(const double p[3]) const {
    if (tris_.empty()) throw Error("closest point on a surface: the mesh has no faces");
    if (!finite3(p)) throw Error("closest point on a surface: the query point is not finite");
    const Vec q = geom::load(p);
    geom::OnTriangle best{{0, 0, 0}, {0, 0, 0}, kInf};
    uint32_t best_tri = 0;
    walk_nearest(p, best.dist2, [&](uint32_t i) {
        const Triangle &t = tris_[i];
        const Vec a = geom::load(t.v[0]), b = geom::load(t.v[1]), cc = geom::load(t.v[2]);
        const geom::OnTriangle c = t.proper ? geom::ericson(q, a, b, cc) : geom::closest_on_thin(q, a, b, cc);
        if (c.dist2 < best.dist2) {
            best = c;
            best_tri = i;
        }
    });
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
    auto dist2_to = [&](uint32_t i) {
        const Triangle &t = tris_[i];
        const Vec a = geom::load(t.v[0]), b = geom::load(t.v[1]), c = geom::load(t.v[2]);
        return t.proper ? geom::ericson(q, a, b, c).dist2 : geom::closest_on_thin(q, a, b, c).dist2;
    };
    // The guess bounds the walk; the minimum over the triangles is the same,
    // whichever of equally near ones is found.
    uint32_t best_tri = *hint < tris_.size() ? *hint : 0;
    double best = dist2_to(best_tri);
    walk_nearest(p, best, [&](uint32_t i) {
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
