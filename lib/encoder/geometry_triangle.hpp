// geometry_triangle.hpp - closest point on a triangle and line-triangle
// intersection, inline because the tree's inner loops call them per leaf.
#ifndef SRMESH_GEOMETRY_TRIANGLE_HPP
#define SRMESH_GEOMETRY_TRIANGLE_HPP

#include <algorithm>

// The tree's inner loops want ericson inlined, which the compiler does not
// do by itself for a function this long.
#if defined(__GNUC__)
#define SRM_TRIANGLE_INLINE inline __attribute__((always_inline))
#else
#define SRM_TRIANGLE_INLINE inline
#endif

namespace srm {
namespace geom {

struct Vec {
    double x, y, z;
};
inline Vec load(const double *p) { return {p[0], p[1], p[2]}; }
inline Vec load(const float *p) { return {double(p[0]), double(p[1]), double(p[2])}; }
inline Vec operator-(Vec a, Vec b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec operator+(Vec a, Vec b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec operator*(double s, Vec a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(Vec a, Vec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec cross(Vec a, Vec b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

// A point u*a + v*b + w*c of a triangle and its squared distance to the query.
struct OnTriangle {
    Vec point;
    double bary[3];
    double dist2;
};

inline OnTriangle on_triangle(Vec p, Vec a, Vec b, Vec c, double u, double v, double w) {
    // Weights, not a + v*(b - a) + ..., so that a corner comes out exactly.
    OnTriangle r{u * a + v * b + w * c, {u, v, w}, 0};
    const Vec d = p - r.point;
    r.dist2 = dot(d, d);
    return r;
}

// t in [0, 1] of the closest point to p on a + t (b - a); 0 if a == b.
inline double on_segment(Vec p, Vec a, Vec b) {
    const Vec ab = b - a;
    const double len2 = dot(ab, ab);
    return len2 > 0 ? std::min(std::max(dot(p - a, ab) / len2, 0.0), 1.0) : 0.0;
}

// n / d for a weight along an edge; d is a squared length, 0 only when the
// edge is a point, and then any weight gives the same point.
inline double edge_ratio(double n, double d) { return d > 0 ? std::min(std::max(n / d, 0.0), 1.0) : 0.0; }

// Ericson, Real-Time Collision Detection, 5.1.5: the Voronoi region of p
// decides between a corner, an edge and the interior. The regions assume a
// proper triangle; weights are clamped so the point is on the triangle
// whatever rounding does.
SRM_TRIANGLE_INLINE OnTriangle ericson(Vec p, Vec a, Vec b, Vec c) {
    const Vec ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return on_triangle(p, a, b, c, 1, 0, 0);
    const Vec bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return on_triangle(p, a, b, c, 0, 1, 0);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        const double t = edge_ratio(d1, d1 - d3);
        return on_triangle(p, a, b, c, 1 - t, t, 0);
    }
    const Vec cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return on_triangle(p, a, b, c, 0, 0, 1);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        const double t = edge_ratio(d2, d2 - d6);
        return on_triangle(p, a, b, c, 1 - t, 0, t);
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
        const double t = edge_ratio(d4 - d3, (d4 - d3) + (d5 - d6));
        return on_triangle(p, a, b, c, 0, 1 - t, t);
    }
    const double sum = va + vb + vc;  // |ab x ac|^2 in exact arithmetic
    double v = sum > 0 ? vb / sum : 0, w = sum > 0 ? vc / sum : 0;
    v = std::min(std::max(v, 0.0), 1.0);
    w = std::min(std::max(w, 0.0), 1.0 - v);
    return on_triangle(p, a, b, c, 1 - v - w, v, w);
}

// The closest point of the triangle to p. A zero-area triangle is the union
// of its edges, where the regions above would pick a wrong corner. On a
// needle or sliver (area small against the longest edge squared) the
// regions' weights lose precision in proportion; there the edges are within
// the triangle's tiny width of every point of it. So such triangles take the
// nearest of the edge points and the regions' answer, all on the triangle.
// Which case a triangle is depends on it alone, so an index decides it once
// (proper_triangle) and calls ericson or closest_on_thin itself.
inline bool proper_triangle(Vec a, Vec b, Vec c) {
    const Vec ab = b - a, ac = c - a, bc = c - b;
    const Vec n = cross(ab, ac);
    const double longest2 = std::max({dot(ab, ab), dot(ac, ac), dot(bc, bc)});
    return dot(n, n) > 1e-10 * longest2 * longest2;
}

inline OnTriangle closest_on_thin(Vec p, Vec a, Vec b, Vec c) {
    const Vec n = cross(b - a, c - a);
    const double tab = on_segment(p, a, b), tbc = on_segment(p, b, c), tca = on_segment(p, c, a);
    OnTriangle best = on_triangle(p, a, b, c, 1 - tab, tab, 0);
    const OnTriangle others[3] = {on_triangle(p, a, b, c, 0, 1 - tbc, tbc), on_triangle(p, a, b, c, tca, 0, 1 - tca),
                                  dot(n, n) > 0 ? ericson(p, a, b, c) : best};
    for (const OnTriangle &o : others)
        if (o.dist2 < best.dist2) best = o;
    return best;
}

inline OnTriangle closest_on_triangle(Vec p, Vec a, Vec b, Vec c) {
    return proper_triangle(a, b, c) ? ericson(p, a, b, c) : closest_on_thin(p, a, b, c);
}

// Moeller-Trumbore for the whole line o + t d. Barycentric tests allow a
// hair outside the triangle so that a line through an edge shared by two
// faces cannot slip between them; zero-area triangles are never hit.
inline bool line_triangle(Vec o, Vec d, Vec a, Vec b, Vec c, double *t, double *u, double *v) {
    const Vec e1 = b - a, e2 = c - a;
    const Vec n = cross(e1, e2);
    if (n.x == 0 && n.y == 0 && n.z == 0) return false;
    const double det = -dot(d, n);  // = dot(e1, cross(d, e2))
    if (det == 0) return false;     // the line runs in the triangle's plane
    const double inv = 1 / det, tol = 1e-12;
    const Vec s = o - a;
    const double uu = dot(s, cross(d, e2)) * inv;
    if (!(uu >= -tol && uu <= 1 + tol)) return false;
    const Vec q = cross(s, e1);
    const double vv = dot(d, q) * inv;
    if (!(vv >= -tol && uu + vv <= 1 + tol)) return false;
    *t = dot(e2, q) * inv;
    *u = uu;
    *v = vv;
    return true;
}

}  // namespace geom
}  // namespace srm

#endif
