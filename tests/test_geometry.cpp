// test_geometry.cpp - surface queries, topology, cleaning and surface
// distance (lib/encoder/geometry.hpp).
//
// Closest points and line hits are checked against known answers on a cube
// and against brute force over every triangle, with a reference written
// differently from the library's (plane projection plus edges, instead of
// Voronoi regions), so that one mistake cannot hide in both.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "encoder/geometry.hpp"
#include "srmesh_encoder.hpp"

// cmocka last: its macros (fail, skip) would clash with the C++ headers.
extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
}

#include "checks.hpp"

namespace {

const char *kMeshDir = "../shared/meshes";
const double kInf = std::numeric_limits<double>::infinity();


// The message of the srm::Error that f throws, or "" if it throws none.
template <class F>
std::string error_of(F f) {
    try {
        f();
    } catch (const srm::Error &e) {
        return e.what();
    }
    return "";
}

bool contains(const std::string &s, const char *part) { return s.find(part) != std::string::npos; }

// ---- meshes -------------------------------------------------------------------

// The unit cube [0,1]^3, outward faces; vertex x + 2y + 4z.
srm::Mesh cube() {
    srm::Mesh m;
    for (int v = 0; v < 8; ++v)
        m.positions.insert(m.positions.end(), {float(v & 1), float((v >> 1) & 1), float((v >> 2) & 1)});
    m.indices = {0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4,
                 2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5};
    return m;
}

srm::Mesh without_face(const srm::Mesh &m, size_t f) {
    srm::Mesh out = m;
    out.indices.erase(out.indices.begin() + 3 * f, out.indices.begin() + 3 * f + 3);
    return out;
}

srm::Mesh two_copies(const srm::Mesh &m, float dx) {
    srm::Mesh out = m;
    const uint32_t n = static_cast<uint32_t>(m.num_vertices());
    for (size_t i = 0; i < m.positions.size(); ++i) out.positions.push_back(m.positions[i] + (i % 3 == 0 ? dx : 0));
    for (uint32_t i : m.indices) out.indices.push_back(i + n);
    return out;
}

srm::Mesh scaled(const srm::Mesh &m, float s) {
    srm::Mesh out = m;
    for (float &x : out.positions) x *= s;
    return out;
}

void flip(srm::Mesh &m, size_t f) { std::swap(m.indices[3 * f + 1], m.indices[3 * f + 2]); }

// A strip of `n` quads around a circle with a half twist.
srm::Mesh moebius(int n) {
    srm::Mesh m;
    const double pi = 3.14159265358979323846;
    for (int i = 0; i < n; ++i)
        for (double v : {-0.3, 0.3}) {
            const double u = 2 * pi * i / n;
            m.positions.insert(m.positions.end(), {float((1 + v * std::cos(u / 2)) * std::cos(u)),
                                                   float((1 + v * std::cos(u / 2)) * std::sin(u)),
                                                   float(v * std::sin(u / 2))});
        }
    for (int i = 0; i < n; ++i) {
        const uint32_t a = 2 * i, b = 2 * i + 1;
        // After the last quad the strip comes back upside down.
        const uint32_t c = i + 1 < n ? 2 * i + 3 : 0, d = i + 1 < n ? 2 * i + 2 : 1;
        m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
    }
    return m;
}

// ---- the brute-force reference -----------------------------------------------

struct V {
    double x, y, z;
};
V at(const srm::Mesh &m, uint32_t i) { return {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]}; }
V sub(V a, V b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double dot(V a, V b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V cross(V a, V b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V along(V o, V d, double t) { return {o.x + t * d.x, o.y + t * d.y, o.z + t * d.z}; }

double segment_dist2(V p, V a, V b) {
    const V ab = sub(b, a);
    const double len2 = dot(ab, ab);
    const double t = len2 > 0 ? std::min(std::max(dot(sub(p, a), ab) / len2, 0.0), 1.0) : 0.0;
    const V d = sub(p, along(a, ab, t));
    return dot(d, d);
}

// Nearest of the three edges and, when the projection on the plane falls
// inside, the plane.
double triangle_dist2(V p, V a, V b, V c) {
    double best = std::min({segment_dist2(p, a, b), segment_dist2(p, b, c), segment_dist2(p, c, a)});
    const V n = cross(sub(b, a), sub(c, a));
    const double nn = dot(n, n);
    if (nn > 0) {
        const double t = dot(sub(p, a), n) / nn;
        const V q = along(p, n, -t);
        if (dot(cross(sub(b, a), sub(q, a)), n) >= 0 && dot(cross(sub(c, b), sub(q, b)), n) >= 0 &&
            dot(cross(sub(a, c), sub(q, c)), n) >= 0)
            best = std::min(best, t * t * nn);
    }
    return best;
}

double brute_closest(const srm::Mesh &m, V p) {
    double best = kInf;
    for (size_t f = 0; f < m.num_faces(); ++f)
        best = std::min(best, triangle_dist2(p, at(m, m.indices[3 * f]), at(m, m.indices[3 * f + 1]),
                                             at(m, m.indices[3 * f + 2])));
    return best;
}

// Smallest |t| of a plane hit inside a triangle, by plane equation and
// edge sides; infinity if none.
double brute_line(const srm::Mesh &m, V o, V d, double max_t) {
    double best = kInf;
    for (size_t f = 0; f < m.num_faces(); ++f) {
        const V a = at(m, m.indices[3 * f]), b = at(m, m.indices[3 * f + 1]), c = at(m, m.indices[3 * f + 2]);
        const V n = cross(sub(b, a), sub(c, a));
        if (dot(n, d) == 0) continue;
        const double t = dot(n, sub(a, o)) / dot(n, d);
        const V q = along(o, d, t);
        if (dot(cross(sub(b, a), sub(q, a)), n) >= 0 && dot(cross(sub(c, b), sub(q, b)), n) >= 0 &&
            dot(cross(sub(a, c), sub(q, c)), n) >= 0 && std::abs(t) <= max_t)
            best = std::min(best, std::abs(t));
    }
    return best;
}

// The hit is self-consistent: its point is its face's barycentric
// combination (weights in [0, 1] summing to 1) and dist2 matches `from`.
void check_hit(const srm::Mesh &m, const srm::SurfaceIndex::Hit &h, V from) {
    EXPECT(h.face < m.num_faces());
    if (h.face >= m.num_faces()) return;
    double sum = 0, p[3] = {0, 0, 0};
    for (int j = 0; j < 3; ++j) {
        EXPECT(h.bary[j] >= 0 && h.bary[j] <= 1);
        sum += h.bary[j];
        const V v = at(m, m.indices[3 * h.face + j]);
        p[0] += h.bary[j] * v.x;
        p[1] += h.bary[j] * v.y;
        p[2] += h.bary[j] * v.z;
    }
    EXPECT_NEAR(sum, 1.0, 1e-12);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(h.point[k], p[k], 1e-9);
    const V d = sub({h.point[0], h.point[1], h.point[2]}, from);
    EXPECT_NEAR(h.dist2, dot(d, d), 1e-12 * (1 + dot(d, d)));
}

// ---- closest point ------------------------------------------------------------

void cube_closest() {
    const srm::Mesh m = cube();
    const srm::SurfaceIndex index(m);
    EXPECT(index.num_faces() == 12);
    struct Case {
        double p[3], q[3];
        int axis;  // the cube face the answer is on: all three corners share this coordinate
    };
    const Case cases[] = {
        {{0.5, 0.5, 0.2}, {0.5, 0.5, 0}, 2},     // inside, nearest the bottom
        {{0.3, 0.6, 0.5}, {0, 0.6, 0.5}, 0},     // inside, nearest x = 0
        {{0.5, 0.5, -3}, {0.5, 0.5, 0}, 2},      // outside, over a face
        {{0.3, 0.3, -1}, {0.3, 0.3, 0}, 2},      // over the diagonal two triangles share
        {{1.5, 0.25, -0.5}, {1, 0.25, 0}, -1},   // over an edge of the cube
        {{2, 3, 4}, {1, 1, 1}, -1},              // over a corner
        {{0, 0, 0}, {0, 0, 0}, -1},              // at a corner
        {{1, 0.5, 0.5}, {1, 0.5, 0.5}, 0},       // on a face
    };
    for (const Case &c : cases) {
        const srm::SurfaceIndex::Hit h = index.closest(c.p);
        double d2 = 0;
        for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(h.point[k], c.q[k], 1e-12);
            d2 += (c.p[k] - c.q[k]) * (c.p[k] - c.q[k]);
        }
        EXPECT_NEAR(h.dist2, d2, 1e-12);
        check_hit(m, h, {c.p[0], c.p[1], c.p[2]});
        if (c.axis >= 0 && h.face < 12)
            for (int j = 0; j < 3; ++j) EXPECT(m.positions[3 * m.indices[3 * h.face + j] + c.axis] == c.q[c.axis]);
    }
    // The centre is 0.5 from all six faces.
    const double centre[3] = {0.5, 0.5, 0.5};
    EXPECT_NEAR(index.closest(centre).dist2, 0.25, 1e-12);
}

// The same hit bit for bit.
bool same_hit(const srm::SurfaceIndex::Hit &a, const srm::SurfaceIndex::Hit &b) {
    return std::memcmp(a.point, b.point, sizeof a.point) == 0 && a.face == b.face &&
           std::memcmp(a.bary, b.bary, sizeof a.bary) == 0 && std::memcmp(&a.dist2, &b.dist2, sizeof a.dist2) == 0;
}

void brute_force(const srm::Mesh &m, const char *name, double lo, double hi, uint32_t seed) {
    const srm::SurfaceIndex index(m);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> box(lo, hi), noise(-0.05, 0.05);
    std::uniform_int_distribution<uint32_t> vertex(0, static_cast<uint32_t>(m.num_vertices() - 1));
    int bad = 0, hinted_bad = 0;
    // The hinted search from the last query's triangle (as the surface
    // distance chains them), from a random one and from one out of range.
    uint32_t chain = 0;
    std::uniform_int_distribution<uint32_t> any(0, 2 * static_cast<uint32_t>(m.num_faces()));
    for (int i = 0; i < 1000; ++i) {
        V p = {box(rng), box(rng), box(rng)};
        if (i % 2) {  // near the surface as well, where most queries of the encoder are
            const V v = at(m, vertex(rng));
            p = {v.x + noise(rng), v.y + noise(rng), v.z + noise(rng)};
        }
        const double q[3] = {p.x, p.y, p.z};
        const srm::SurfaceIndex::Hit h = index.closest(q);
        const double want = brute_closest(m, p);
        if (!(std::abs(h.dist2 - want) <= 1e-12 + 1e-9 * want) && bad++ < 3)
            note(__LINE__, "%s: query %d: dist2 %.17g, brute force %.17g", name, i, h.dist2, want);
        check_hit(m, h, p);
        uint32_t random_hint = any(rng);
        const double by_chain = index.closest_dist2(q, &chain), by_random = index.closest_dist2(q, &random_hint);
        if ((by_chain != h.dist2 || by_random != h.dist2) && hinted_bad++ < 3)
            note(__LINE__, "%s: query %d: dist2 %.17g, hinted %.17g and %.17g", name, i, h.dist2, by_chain, by_random);
        if (index.closest_dist2(q, &chain) != h.dist2) ++hinted_bad;  // from its own answer
        // closest() from a hint: the same hit, face and weights included.
        uint32_t hit_chain = chain, hit_random = any(rng), none = UINT32_MAX;
        hinted_bad += !same_hit(index.closest(q, &hit_chain), h) + !same_hit(index.closest(q, &hit_random), h) +
                      !same_hit(index.closest(q, &none), h);
    }
    // At a vertex every face around it is at distance 0: the face found
    // must be the one found without a hint, whichever face the hint names
    // (each is tried, the faces around the vertex among them).
    for (int i = 0; i < 40; ++i) {
        const V v = at(m, vertex(rng));
        const double q[3] = {v.x, v.y, v.z};
        const srm::SurfaceIndex::Hit h = index.closest(q);
        for (uint32_t t = 0; t < m.num_faces(); ++t) {
            uint32_t hint = t;
            const srm::SurfaceIndex::Hit g = index.closest(q, &hint);
            if (!same_hit(g, h) && hinted_bad++ < 3)
                note(__LINE__, "%s: vertex query %d, hint %u: face %u, without a hint %u", name, i, t, g.face, h.face);
        }
    }
    EXPECT(bad == 0);
    EXPECT(hinted_bad == 0);
}

void closest_brute_force() {
    brute_force(srm::make_torus(32, 16, 1.0f, 0.3f), "torus", -1.5, 1.5, 1);
    brute_force(srm::make_random_mesh(300, 600, 5), "random mesh", -1.5, 1.5, 2);
    brute_force(srm::make_icosphere(2), "icosphere", -1.2, 1.2, 3);
}

// A refitted index (SurfaceIndex(m, like)) answers for m, not for like's
// mesh: against brute force, on a torus whose vertices moved a little (the
// prefixes of one container, the case it is for) and on one whose
// positions were shuffled (its tree then fits m badly, which may only slow
// it); the squared distances are those of m's own index bit for bit, so a
// surface distance through either is the same, and so are an index's
// refitted in place (SurfaceIndex::refit). Face counts must agree.
void refitted_index() {
    const srm::Mesh torus = srm::make_torus(32, 16, 1.0f, 0.3f);
    const srm::SurfaceIndex like(torus);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> jitter(-0.02f, 0.02f);
    std::uniform_real_distribution<double> box(-1.5, 1.5);
    srm::Mesh moved = torus, shuffled = torus;
    for (float &x : moved.positions) x += jitter(rng);
    std::vector<uint32_t> order(torus.num_vertices());
    std::iota(order.begin(), order.end(), 0u);
    std::shuffle(order.begin(), order.end(), rng);
    for (size_t v = 0; v < order.size(); ++v)
        for (int k = 0; k < 3; ++k) shuffled.positions[3 * v + k] = torus.positions[3 * size_t(order[v]) + k];
    for (const srm::Mesh *m : {&moved, &shuffled}) {
        const srm::SurfaceIndex own(*m), refit(*m, like);
        srm::SurfaceIndex in_place(torus);  // refitted in place: the same answers again
        in_place.refit(*m);
        EXPECT(refit.num_faces() == m->num_faces());
        int bad = 0;
        uint32_t h_own = 0, h_refit = 0;
        for (int i = 0; i < 500; ++i) {
            const double q[3] = {box(rng), box(rng), 0.5 * box(rng)};
            const srm::SurfaceIndex::Hit h = refit.closest(q);
            check_hit(*m, h, {q[0], q[1], q[2]});
            bad += std::abs(h.dist2 - brute_closest(*m, {q[0], q[1], q[2]})) > 1e-12;
            bad += h.dist2 != own.closest(q).dist2;
            bad += refit.closest_dist2(q, &h_refit) != own.closest_dist2(q, &h_own);
            bad += in_place.closest(q).dist2 != h.dist2;
        }
        EXPECT(bad == 0);
        const srm::DistanceFrom from(torus, 2000, 7);
        const srm::SurfaceDistance a = from.to(*m), b = from.to(*m, refit);
        EXPECT(a.rms == b.rms && a.hausdorff == b.hausdorff && a.samples == b.samples);
    }
    srm::Mesh fewer = torus;
    fewer.indices.resize(fewer.indices.size() - 3);
    EXPECT(contains(error_of([&] { srm::SurfaceIndex(fewer, like); }), "refitted"));
    srm::SurfaceIndex kept(torus);
    EXPECT(contains(error_of([&] { kept.refit(fewer); }), "refitted"));
}

void degenerate_faces() {
    // A proper triangle, one with a repeated corner, three collinear corners
    // and one that is a single point; then nearly degenerate ones: flat (an
    // angle near 180 degrees) and needles with a right angle at the first
    // corner, their short sides 1e-7 and 1e-20 of the long ones (near 0, so
    // that floats hold them).
    srm::Mesh m;
    m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, 3, 0, 0, 4, 0, 0, 5, 5, 5,
                   -1, 0, 1, 3, 0, 1, 1, 1e-7f, 1, 0, 0, 2, 3, 0, 2, 0, 3e-7f, 2, 0, 0, 3, 3, 0, 3, 0, 3e-20f, 3};
    m.indices = {0, 1, 2, 3, 3, 5, 3, 4, 5, 6, 6, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15};
    // Each degenerate shape alone too (together, one can hide another's
    // mistake), with the repeated or middle corner in every position.
    std::vector<srm::Mesh> cases(1, m);
    for (const std::vector<uint32_t> &face : std::vector<std::vector<uint32_t>>{
             {3, 3, 5}, {3, 5, 5}, {5, 3, 5}, {4, 3, 5}, {3, 5, 4}, {5, 4, 3}, {6, 6, 6},
             {7, 8, 9}, {9, 7, 8}, {10, 11, 12}, {11, 12, 10}, {12, 10, 11}, {13, 14, 15}, {14, 15, 13},
             {15, 13, 14}}) {
        cases.push_back(m);
        cases.back().indices = face;
    }
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> box(-1, 6);
    for (const srm::Mesh &c : cases) {
        const srm::SurfaceIndex index(c);
        for (int i = 0; i < 300; ++i) {
            const double q[3] = {box(rng), box(rng), box(rng)};
            const srm::SurfaceIndex::Hit h = index.closest(q);
            EXPECT(std::isfinite(h.dist2) && std::isfinite(h.point[0]) && std::isfinite(h.bary[0]));
            EXPECT_NEAR(h.dist2, brute_closest(c, {q[0], q[1], q[2]}), 1e-12);
            check_hit(c, h, {q[0], q[1], q[2]});
        }
    }
    const srm::SurfaceIndex index(m);
    // Above the segment of the degenerate faces: the answer is on it.
    const double above[3] = {3.5, 1, 0};
    const srm::SurfaceIndex::Hit h = index.closest(above);
    EXPECT_NEAR(h.point[0], 3.5, 1e-12);
    EXPECT_NEAR(h.dist2, 1.0, 1e-12);
    EXPECT(h.face == 1 || h.face == 2);
    // Lines never hit zero-area faces, even through them.
    srm::SurfaceIndex::Hit lh;
    const double o[3] = {3.5, 0, -1}, d[3] = {0, 0, 1}, o2[3] = {0.25, 0.25, 1};
    EXPECT(!index.intersect_line(o, d, 10, &lh));
    EXPECT(index.intersect_line(o2, d, 10, &lh) && lh.face == 0);
}

// Nested triangles growing geometrically: area-based splits peel off the
// largest one level after level, deeper than the traversal stack would
// allow; the index must cap the depth and stay exact.
void deep_tree() {
    srm::Mesh m;
    const uint32_t n = 300;
    for (uint32_t i = 0; i < n; ++i) {
        const float s = std::pow(1.3f, static_cast<float>(i));
        m.positions.insert(m.positions.end(), {s, 0, 0, 0, s, 0, 0, 0, s});
        m.indices.insert(m.indices.end(), {3 * i, 3 * i + 1, 3 * i + 2});
    }
    const srm::SurfaceIndex index(m);
    std::mt19937 rng(13);
    std::uniform_int_distribution<uint32_t> face(0, n - 1);
    std::uniform_real_distribution<double> u(-0.2, 0.6);
    int bad = 0;
    for (int i = 0; i < 2000; ++i) {
        const double s = m.positions[9 * face(rng)];
        const V p = {s * u(rng), s * u(rng), s * u(rng)};
        const double q[3] = {p.x, p.y, p.z};
        const double got = index.closest(q).dist2, want = brute_closest(m, p);
        if (!(std::abs(got - want) <= 1e-9 * want)) ++bad;
        const double d[3] = {1, 1, 1};
        srm::SurfaceIndex::Hit h;
        const double line_want = brute_line(m, p, {1, 1, 1}, 1e39);
        const bool hit = index.intersect_line(q, d, 1e39, &h);
        if (hit != (line_want < kInf) || (hit && !(std::abs(std::sqrt(h.dist2 / 3) - line_want) <= 1e-9 * line_want)))
            ++bad;
    }
    EXPECT(bad == 0);
}

void empty_and_bad_input() {
    const srm::SurfaceIndex empty{srm::Mesh()};
    EXPECT(empty.num_faces() == 0);
    const double p[3] = {0, 0, 0}, d[3] = {1, 0, 0};
    EXPECT(contains(error_of([&] { empty.closest(p); }), "no faces"));
    srm::SurfaceIndex::Hit h;
    EXPECT(!empty.intersect_line(p, d, 1, &h));

    srm::Mesh bad = cube();
    bad.indices[4] = 8;
    EXPECT(contains(error_of([&] { srm::SurfaceIndex{bad}; }), "out of range"));
    EXPECT(contains(error_of([&] { srm::topology(bad); }), "out of range"));
    EXPECT(contains(error_of([&] { srm::clean(bad, nullptr); }), "out of range"));
    srm::Mesh nan = cube();
    nan.positions[5] = std::numeric_limits<float>::quiet_NaN();
    EXPECT(contains(error_of([&] { srm::SurfaceIndex{nan}; }), "non-finite"));

    const srm::SurfaceIndex index(cube());
    const double zero[3] = {0, 0, 0}, inf[3] = {kInf, 0, 0};
    EXPECT(contains(error_of([&] { index.intersect_line(p, zero, 1, &h); }), "direction is zero"));
    EXPECT(contains(error_of([&] { index.closest(inf); }), "not finite"));
}

// Queries from several threads give what one thread gives.
void concurrent_queries() {
    const srm::Mesh m = srm::make_torus(64, 32, 1.0f, 0.3f);
    const srm::SurfaceIndex index(m);
    const int kThreads = 4, kQueries = 2000;
    std::vector<double> queries(3 * kQueries);
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> box(-1.5, 1.5);
    for (double &x : queries) x = box(rng);
    std::vector<double> alone(kQueries), together(kThreads * kQueries);
    for (int i = 0; i < kQueries; ++i) alone[i] = index.closest(&queries[3 * i]).dist2;
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
        threads.emplace_back([&, t] {
            for (int i = 0; i < kQueries; ++i) together[t * kQueries + i] = index.closest(&queries[3 * i]).dist2;
        });
    for (std::thread &t : threads) t.join();
    for (int t = 0; t < kThreads; ++t)
        EXPECT(std::memcmp(&together[t * kQueries], alone.data(), kQueries * sizeof(double)) == 0);
}

// ---- lines --------------------------------------------------------------------

void line_sphere() {
    const srm::Mesh m = srm::make_icosphere(3);
    const srm::SurfaceIndex index(m);
    std::mt19937 rng(11);
    std::normal_distribution<double> gauss;
    // The faces of the level-3 icosphere are all within 0.5% of the unit sphere.
    for (int i = 0; i < 1000; ++i) {
        const double o[3] = {0, 0, 0}, d[3] = {gauss(rng), gauss(rng), gauss(rng)};
        const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        const double unit[3] = {d[0] / len, d[1] / len, d[2] / len};
        srm::SurfaceIndex::Hit h;
        const bool hit = index.intersect_line(o, unit, 2, &h);
        EXPECT(hit);
        if (!hit) continue;
        EXPECT(std::sqrt(h.dist2) > 0.99 && std::sqrt(h.dist2) <= 1 + 1e-9);
        // The point is on the line: along unit, either way.
        const double t = h.point[0] * unit[0] + h.point[1] * unit[1] + h.point[2] * unit[2];
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(h.point[k], t * unit[k], 1e-12);
        check_hit(m, h, {0, 0, 0});
    }
    srm::SurfaceIndex::Hit h;
    const double x[3] = {1, 0, 0};
    const double inside[3] = {0.5, 0, 0}, outside[3] = {2, 0, 0}, above[3] = {0, 0, 5};
    // The nearer of the two hits, whichever sign of t it has.
    EXPECT(index.intersect_line(inside, x, 10, &h));
    EXPECT_NEAR(h.dist2, 0.25, 1e-9);
    EXPECT(h.point[0] > 0.99);
    EXPECT(index.intersect_line(outside, x, 10, &h));
    EXPECT_NEAR(h.dist2, 1.0, 1e-9);
    EXPECT(h.point[0] > 0.99);
    EXPECT(!index.intersect_line(inside, x, 0.4, &h));  // out of range
    EXPECT(index.intersect_line(inside, x, 0.6, &h));
    EXPECT(!index.intersect_line(above, x, 100, &h));   // misses the sphere
    EXPECT(!index.intersect_line(inside, x, -1, &h));
    const double scaled_dir[3] = {2, 0, 0};  // t counts in lengths of dir
    EXPECT(!index.intersect_line(inside, scaled_dir, 0.2, &h));
    EXPECT(index.intersect_line(inside, scaled_dir, 0.3, &h));
}

void line_cube_edges() {
    const srm::Mesh m = cube();
    const srm::SurfaceIndex index(m);
    srm::SurfaceIndex::Hit h;
    // Exactly through the diagonal two bottom triangles share, in a plane the
    // boxes of the tree touch, and through a cube edge and a corner.
    const double o1[3] = {0.5, 0.5, -1}, z[3] = {0, 0, 1};
    EXPECT(index.intersect_line(o1, z, 5, &h));
    EXPECT_NEAR(h.dist2, 1.0, 1e-12);
    EXPECT_NEAR(h.point[2], 0.0, 1e-12);
    const double o2[3] = {1, 0.5, -2};
    EXPECT(index.intersect_line(o2, z, 5, &h));
    EXPECT_NEAR(h.dist2, 4.0, 1e-12);
    const double o3[3] = {-1, -1, -1}, diag[3] = {1, 1, 1};
    EXPECT(index.intersect_line(o3, diag, 5, &h));
    EXPECT_NEAR(h.dist2, 3.0, 1e-12);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(h.point[k], 0.0, 1e-12);
}

void line_brute_force() {
    const srm::Mesh meshes[] = {srm::make_torus(32, 16, 1.0f, 0.3f), srm::make_random_mesh(300, 600, 6)};
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> box(-1.5, 1.5);
    std::normal_distribution<double> gauss;
    int bad = 0, hits = 0;
    for (const srm::Mesh &m : meshes) {
        const srm::SurfaceIndex index(m);
        for (int i = 0; i < 1000; ++i) {
            const V o = {box(rng), box(rng), box(rng)}, d = {gauss(rng), gauss(rng), gauss(rng)};
            const double max_t = i % 3 ? 10 : 0.5;
            const double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
            srm::SurfaceIndex::Hit h;
            const bool hit = index.intersect_line(oo, dd, max_t, &h);
            const double want = brute_line(m, o, d, max_t);
            if (hit != (want < kInf)) {
                if (bad++ < 3) note(__LINE__, "line %d: hit %d, brute force %g", i, int(hit), want);
                continue;
            }
            if (!hit) continue;
            ++hits;
            const double t = std::sqrt(h.dist2 / dot(d, d));
            if (!(std::abs(t - want) <= 1e-9 * (1 + want)) && bad++ < 3)
                note(__LINE__, "line %d: |t| %.17g, brute force %.17g", i, t, want);
            check_hit(m, h, o);
        }
    }
    EXPECT(bad == 0);
    EXPECT(hits > 500);  // the test is not vacuous
}

// ---- topology -----------------------------------------------------------------

void topology_generated() {
    const srm::Topology s = srm::topology(srm::make_icosphere(3));
    EXPECT(s.vertices_used == 642 && s.faces == 1280 && s.edges == 1920);
    EXPECT(s.euler == 2 && s.genus == 0 && s.components == 1 && s.oriented);
    EXPECT(s.boundary_edges == 0 && s.boundary_loops == 0 && s.nonmanifold_edges == 0 && s.nonmanifold_vertices == 0);

    const srm::Topology c = srm::topology(cube());
    EXPECT(c.edges == 18 && c.genus == 0 && c.oriented);

    const srm::Topology t = srm::topology(srm::make_torus(32, 16, 1.0f, 0.3f));
    EXPECT(t.euler == 0 && t.genus == 1 && t.boundary_loops == 0 && t.components == 1 && t.oriented);

    const srm::Topology h = srm::topology(without_face(srm::make_icosphere(3), 100));
    EXPECT(h.boundary_edges == 3 && h.boundary_loops == 1 && h.genus == 0 && h.euler == 1 && h.oriented);

    // A bigger hole: all faces around vertex 0 (an icosahedron corner, 5 of them).
    srm::Mesh fan = srm::make_icosphere(2);
    for (size_t f = fan.num_faces(); f-- > 0;)
        if (fan.indices[3 * f] == 0 || fan.indices[3 * f + 1] == 0 || fan.indices[3 * f + 2] == 0) fan = without_face(fan, f);
    const srm::Topology fh = srm::topology(fan);
    EXPECT(fh.faces == 315 && fh.vertices_used == 161 && fh.boundary_edges == 5 && fh.boundary_loops == 1 && fh.genus == 0);

    const srm::Topology two = srm::topology(two_copies(srm::make_icosphere(2), 3));
    EXPECT(two.components == 2 && two.euler == 4 && two.genus == 0 && two.boundary_loops == 0);
    const srm::Topology tt = srm::topology(two_copies(srm::make_torus(16, 8, 1.0f, 0.3f), 3));
    EXPECT(tt.components == 2 && tt.genus == 2);

    srm::Mesh flipped = srm::make_icosphere(2);
    flip(flipped, 7);
    const srm::Topology fl = srm::topology(flipped);
    EXPECT(!fl.oriented && fl.genus == 0);

    // Two triangles meeting at one vertex: vertex-nonmanifold.
    srm::Mesh bowtie;
    bowtie.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, -1, 0, 0, -1, -1, 0};
    bowtie.indices = {0, 1, 2, 0, 3, 4};
    const srm::Topology b = srm::topology(bowtie);
    EXPECT(b.nonmanifold_vertices == 1 && b.nonmanifold_edges == 0 && b.components == 1 && b.genus == -1);
    EXPECT(b.boundary_edges == 6);

    // Three faces on one edge.
    srm::Mesh book;
    book.positions = {0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 1, 0, -1, -1, 0};
    book.indices = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    const srm::Topology k = srm::topology(book);
    EXPECT(k.nonmanifold_edges == 1 && k.genus == -1 && !k.oriented && k.edges == 7);

    const srm::Topology mo = srm::topology(moebius(12));
    EXPECT(mo.boundary_loops == 1 && mo.boundary_edges == 24 && !mo.oriented && mo.euler == 0 && mo.genus == -1);

    // Unused vertices are not counted; neither is the self-edge of a degenerate face.
    srm::Mesh extra = cube();
    extra.positions.insert(extra.positions.end(), {9, 9, 9});
    const srm::Topology e = srm::topology(extra);
    EXPECT(e.vertices_used == 8 && e.genus == 0);
    // A face that is a single point is no second fan at its vertex.
    extra.indices.insert(extra.indices.end(), {8, 8, 8});
    const srm::Topology pt = srm::topology(extra);
    EXPECT(pt.nonmanifold_vertices == 0 && pt.vertices_used == 9 && pt.edges == 18 && pt.components == 2);
    const srm::Topology none = srm::topology(srm::Mesh());
    EXPECT(none.faces == 0 && none.components == 0 && none.genus == 0);
}

// ---- cleaning -----------------------------------------------------------------

bool same_mesh(const srm::Mesh &a, const srm::Mesh &b) {
    return a.positions == b.positions && a.indices == b.indices;
}

void clean_repairs() {
    const srm::Mesh base = srm::make_icosphere(2);  // 162 vertices, 320 faces

    // One of each: a duplicated face, a degenerate face, an unused vertex,
    // a flipped face.
    srm::Mesh m = base;
    m.indices.insert(m.indices.end(), {base.indices[15], base.indices[16], base.indices[17]});
    m.indices.insert(m.indices.end(), {4, 4, 9});
    m.positions.insert(m.positions.end(), {7, 7, 7});
    flip(m, 10);
    srm::CleanReport r;
    const srm::Mesh out = srm::clean(m, &r);
    EXPECT(r.duplicate_faces == 1 && r.degenerate_faces == 1 && r.unused_vertices == 1 && r.flipped_faces == 1);
    EXPECT(r.welded_vertices == 0 && r.split_vertices == 0);
    EXPECT(same_mesh(out, base));
    EXPECT(srm::topology(out).oriented);

    // More of each: a welded copy, a zero-area face on three new collinear
    // vertices (then unused), a duplicate in the other orientation.
    srm::Mesh n = base;
    const uint32_t v = base.indices[60];
    n.positions.insert(n.positions.end(), &base.positions[3 * v], &base.positions[3 * v] + 3);
    n.indices[60] = 162;
    n.positions.insert(n.positions.end(), {2, 0, 0, 3, 0, 0, 4, 0, 0, 5, 5, 5});
    n.indices.insert(n.indices.end(), {163, 164, 165});
    n.indices.insert(n.indices.end(), {base.indices[23], base.indices[22], base.indices[21]});
    n.indices.insert(n.indices.end(), {base.indices[15], base.indices[16], base.indices[17]});
    n.indices.insert(n.indices.end(), {1, 2, 1});
    flip(n, 30);
    flip(n, 31);
    const srm::Mesh out2 = srm::clean(n, &r);
    EXPECT(r.welded_vertices == 1 && r.degenerate_faces == 2 && r.duplicate_faces == 2 && r.unused_vertices == 4);
    EXPECT(r.flipped_faces == 2 && r.split_vertices == 0);
    EXPECT(same_mesh(out2, base));

    // Every face but the first reversed: the first decides, the rest follow.
    srm::Mesh inside_out = base;
    for (size_t f = 1; f < inside_out.num_faces(); ++f) flip(inside_out, f);
    const srm::Mesh out3 = srm::clean(inside_out, &r);
    EXPECT(r.flipped_faces == 319 && same_mesh(out3, base));
    // ... and with the first reversed too, everything stays reversed.
    flip(inside_out, 0);
    const srm::Mesh out4 = srm::clean(inside_out, &r);
    EXPECT(r.flipped_faces == 0 && same_mesh(out4, inside_out));

    // Each component keeps its own first face's orientation.
    srm::Mesh pair = two_copies(base, 3);
    for (size_t f = 320; f < 640; ++f) flip(pair, f);
    flip(pair, 400);
    const srm::Mesh out5 = srm::clean(pair, &r);
    EXPECT(r.flipped_faces == 1 && srm::topology(out5).oriented && srm::topology(out5).components == 2);

    // A bow tie is split into two triangles, the second fan gets a copy.
    srm::Mesh bowtie;
    bowtie.positions = {3, 2, 1, 4, 2, 1, 4, 3, 1, 2, 2, 1, 2, 1, 1};
    bowtie.indices = {0, 1, 2, 0, 3, 4};
    const srm::Mesh out6 = srm::clean(bowtie, &r);
    EXPECT(r.split_vertices == 1 && out6.num_vertices() == 6);
    EXPECT((out6.indices == std::vector<uint32_t>{0, 1, 2, 5, 3, 4}));
    EXPECT(out6.num_vertices() == 6 && std::equal(&out6.positions[15], &out6.positions[18], &out6.positions[0]));
    const srm::Topology t6 = srm::topology(out6);
    EXPECT(t6.nonmanifold_vertices == 0 && t6.components == 2 && t6.genus == 0);

    // Two icospheres touching at one vertex: the second is the first moved
    // by twice its rightmost vertex (the sphere is point-symmetric), and its
    // leftmost vertex is set to the very bits of the first's rightmost.
    uint32_t right = 0;
    for (uint32_t i = 0; i < base.num_vertices(); ++i)
        if (base.positions[3 * i] > base.positions[3 * right]) right = i;
    const uint32_t left = [&] {
        uint32_t l = 0;
        for (uint32_t i = 0; i < base.num_vertices(); ++i)
            if (base.positions[3 * i] < base.positions[3 * l]) l = i;
        return l;
    }();
    srm::Mesh touching = base;
    const uint32_t nb = static_cast<uint32_t>(base.num_vertices());
    for (uint32_t i = 0; i < nb; ++i)
        for (int k = 0; k < 3; ++k) touching.positions.push_back(base.positions[3 * i + k] + 2 * base.positions[3 * right + k]);
    for (uint32_t i : base.indices) touching.indices.push_back(i + nb);
    for (int k = 0; k < 3; ++k) touching.positions[3 * (nb + left) + k] = base.positions[3 * right + k];
    const srm::Mesh out7 = srm::clean(touching, &r);
    const srm::Topology t7 = srm::topology(out7);
    EXPECT(r.welded_vertices == 1 && r.split_vertices == 1 && r.unused_vertices == 0);
    EXPECT(out7.num_vertices() == 2 * nb && t7.components == 2 && t7.nonmanifold_vertices == 0 && t7.genus == 0);
    const srm::Topology before = srm::topology(srm::weld(touching));
    EXPECT(before.nonmanifold_vertices == 1 && before.components == 1 && before.genus == -1);
}

void clean_refuses() {
    srm::Mesh book;
    book.positions = {0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 1, 0, -1, -1, 0};
    book.indices = {0, 1, 2, 1, 0, 3, 0, 1, 4};
    const std::string e = error_of([&] { srm::clean(book, nullptr); });
    EXPECT(contains(e, "1 non-manifold edge (used by more than two faces), e.g. between vertices 0 and 1"));

    // Two such edges; a welded duplicate is named by its first occurrence.
    srm::Mesh two = book;
    two.positions.insert(two.positions.end(), {0, 0, 0});  // vertex 5, the same as 0
    two.indices.insert(two.indices.end(), {5, 2, 3, 2, 5, 4});
    const std::string e2 = error_of([&] { srm::clean(two, nullptr); });
    EXPECT(contains(e2, "2 non-manifold edges"));

    const std::string e3 = error_of([&] { srm::clean(moebius(12), nullptr); });
    EXPECT(contains(e3, "1 connected component is one-sided"));
    const std::string e4 = error_of([&] { srm::clean(two_copies(moebius(12), 5), nullptr); });
    EXPECT(contains(e4, "2 connected components are one-sided"));

    srm::CleanReport empty_report;
    empty_report.flipped_faces = 99;
    const srm::Mesh nothing = srm::clean(srm::Mesh(), &empty_report);
    EXPECT(nothing.positions.empty() && nothing.indices.empty() && empty_report.flipped_faces == 0);

    // A book whose third page is a copy of the first is repaired, not refused.
    srm::Mesh dup = book;
    dup.indices = {0, 1, 2, 1, 0, 3, 2, 1, 0};
    srm::CleanReport r;
    const srm::Mesh out = srm::clean(dup, &r);
    EXPECT(r.duplicate_faces == 1 && out.num_faces() == 2 && r.unused_vertices == 1);
}

// ---- surface distance ---------------------------------------------------------

void distance_checks() {
    const srm::Mesh sphere = srm::make_icosphere(3);
    const srm::SurfaceDistance self = srm::surface_distance(sphere, sphere, 2000, 1);
    EXPECT(self.rms == 0 && self.rms_ab == 0 && self.rms_ba == 0 && self.hausdorff == 0);
    EXPECT(self.psnr_rms == kInf && self.psnr_hausdorff == kInf);
    EXPECT(self.samples == 2 * (642 + 2000));
    EXPECT_NEAR(self.diag, 2 * std::sqrt(3.0), 0.05);

    // Two parallel unit squares 0.1 apart: every sample is exactly 0.1 away.
    srm::Mesh lower, upper;
    lower.positions = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    lower.indices = {0, 1, 2, 0, 2, 3};
    upper = lower;
    for (size_t i = 2; i < upper.positions.size(); i += 3) upper.positions[i] = 0.1f;
    const srm::SurfaceDistance sq = srm::surface_distance(lower, upper, 500, 2);
    const double gap = 0.1f;
    EXPECT_NEAR(sq.rms, gap, 1e-12);
    EXPECT_NEAR(sq.rms_ab, gap, 1e-12);
    EXPECT_NEAR(sq.rms_ba, gap, 1e-12);
    EXPECT_NEAR(sq.hausdorff, gap, 1e-12);
    EXPECT_NEAR(sq.diag, std::sqrt(2.0), 1e-12);
    EXPECT_NEAR(sq.psnr_rms, 20 * std::log10(std::sqrt(2.0) / gap), 1e-9);
    EXPECT(sq.samples == 2 * (4 + 500));

    const srm::Mesh unit = srm::make_icosphere(4);
    const srm::SurfaceDistance grown = srm::surface_distance(unit, scaled(unit, 1.01f), 20000, 3);
    std::printf("  icosphere(4) against itself scaled by 1.01: rms %.5f (ab %.5f, ba %.5f), hausdorff %.5f, "
                "PSNR %.2f dB\n", grown.rms, grown.rms_ab, grown.rms_ba, grown.hausdorff, grown.psnr_rms);
    EXPECT(std::abs(grown.rms - 0.01) < 0.002);
    EXPECT(std::abs(grown.hausdorff - 0.01) < 0.001);
    EXPECT(grown.hausdorff >= grown.rms);

    // One-sided: a sphere with a hole against the whole one. The holed
    // sphere lies on the whole, not the other way round.
    srm::Mesh holed = sphere;
    holed.indices.erase(holed.indices.begin(), holed.indices.begin() + 3 * 200);
    const srm::SurfaceDistance hd = srm::surface_distance(sphere, holed, 5000, 4);
    EXPECT(hd.rms_ab > 0.01 && hd.rms_ba == 0 && hd.hausdorff > 0.1);
    // rms pools the squares of both sides, weighted by their sample counts.
    const srm::Topology holed_t = srm::topology(holed);
    const double n_a = 642 + 5000, n_b = holed_t.vertices_used + 5000.0;
    EXPECT(hd.samples == n_a + n_b);
    EXPECT_NEAR(hd.rms, hd.rms_ab * std::sqrt(n_a / (n_a + n_b)), 1e-12);

    // By area alone: no vertex is a sample, so both sides count the same
    // and rms pools them half and half; the parallel squares are still
    // exactly their gap apart; DistanceFrom measures as surface_distance.
    const srm::SurfaceDistance hd_area =
        srm::surface_distance(sphere, holed, 5000, 4, 1, nullptr, srm::Sampling::area);
    EXPECT(hd_area.samples == 2 * 5000 && hd_area.rms_ba == 0 && hd_area.rms_ab > 0.01);
    EXPECT_NEAR(hd_area.rms, hd_area.rms_ab * std::sqrt(0.5), 1e-12);
    const srm::SurfaceDistance sq_area = srm::surface_distance(lower, upper, 500, 2, 1, nullptr, srm::Sampling::area);
    EXPECT(sq_area.samples == 2 * 500);
    EXPECT_NEAR(sq_area.rms, gap, 1e-12);
    const srm::SurfaceDistance hd_from = srm::DistanceFrom(sphere, 5000, 4, nullptr, srm::Sampling::area).to(holed);
    EXPECT(hd_from.rms == hd_area.rms && hd_from.hausdorff == hd_area.hausdorff && hd_from.samples == hd_area.samples);
    // The same points as the default's after its vertices: the area
    // points are drawn alike, so the one-sided sums differ by the vertices'.
    EXPECT(hd_area.rms_ab != hd.rms_ab);
    // With the vertices in the maximum alone: the RMS is the area points'
    // (the same points), the maximum that of every vertex and those points
    // (here a vertex, farther than every area point).
    const srm::SurfaceDistance hd_vmax =
        srm::surface_distance(sphere, holed, 5000, 4, 1, nullptr, srm::Sampling::area_with_vertex_max);
    EXPECT(hd_vmax.samples == 2 * 5000 && hd_vmax.rms == hd_area.rms && hd_vmax.rms_ab == hd_area.rms_ab);
    EXPECT(hd_vmax.hausdorff == hd.hausdorff && hd_vmax.hausdorff > hd_area.hausdorff);
    // A surface with no area has its vertices as its samples, by area too.
    srm::Mesh flat_line;
    flat_line.positions = {0, 0, 0, 1, 0, 0, 2, 0, 0};
    flat_line.indices = {0, 1, 2};
    const srm::SurfaceDistance line_area =
        srm::surface_distance(flat_line, lower, 100, 1, 1, nullptr, srm::Sampling::area);
    EXPECT(line_area.samples == 3 + 100);

    // Uniform by area: a triangle x, y >= 0, x + y <= 1 at z = 0 against the
    // plane z = x, where a point is |x| / sqrt(2) away; over the triangle
    // the mean of x^2 is 1/6, so rms_ab is sqrt(1/12).
    srm::Mesh corner, tilted;
    corner.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    corner.indices = {0, 1, 2};
    tilted.positions = {-5, -5, -5, 5, -5, 5, -5, 10, -5};
    tilted.indices = {0, 1, 2};
    const srm::SurfaceDistance tl = srm::surface_distance(corner, tilted, 400000, 5);
    EXPECT_NEAR(tl.rms_ab, std::sqrt(1.0 / 12), 0.002);

    // The same seed, the same samples; another seed, others.
    const srm::SurfaceDistance again = srm::surface_distance(unit, scaled(unit, 1.01f), 20000, 3);
    EXPECT(again.rms == grown.rms && again.hausdorff == grown.hausdorff);
    const srm::SurfaceDistance other = srm::surface_distance(unit, scaled(unit, 1.01f), 20000, 4);
    EXPECT(other.rms_ab != grown.rms_ab);

    EXPECT(contains(error_of([&] { srm::surface_distance(sphere, srm::Mesh(), 10, 1); }), "no faces"));
    EXPECT_NEAR(srm::bbox_diagonal(cube()), std::sqrt(3.0), 1e-12);

    // far_points: a flat 3 x 3 grid on the unit square against itself with
    // the middle vertex raised by h. The raised vertex is exactly h above
    // the flat one's surface; the flat middle vertex is under the tent, less
    // than h from it; every other vertex lies on both. The reference's
    // unused vertex far away is not a vertex of it (nor of its diagonal).
    srm::Mesh flat;
    for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) flat.positions.insert(flat.positions.end(), {0.5f * i, 0.5f * j, 0.0f});
    for (uint32_t j = 0; j < 2; ++j)
        for (uint32_t i = 0; i < 2; ++i) {
            const uint32_t a = 3 * j + i;
            flat.indices.insert(flat.indices.end(), {a, a + 1, a + 4, a, a + 4, a + 3});
        }
    srm::Mesh tent = flat;
    const float h = 0.25f;
    tent.positions[3 * 4 + 2] = h;
    flat.positions.insert(flat.positions.end(), {5.0f, 5.0f, 5.0f});
    const double bound_h2 = 20 * std::log10(std::sqrt(2.0) / (h / 2));  // h / 2 as a PSNR
    const srm::FarPoints fp = srm::far_points(tent, flat, 3, {bound_h2, 200.0});
    const auto &fm = fp.mesh.far_vertices, &fr = fp.reference.far_vertices;
    EXPECT(fp.reference.vertices == 9 && fp.mesh.vertices == 9);
    EXPECT(fp.reference.faces == 8 && fp.mesh.faces == 8);
    EXPECT_NEAR(fp.diagonal, std::sqrt(2.0), 1e-12);
    EXPECT(fm.size() == 3 && fr.size() == 3);
    EXPECT(fm[0].vertex == 4 && fm[0].distance == double(h) && fm[0].position[2] == double(h));
    EXPECT_NEAR(fm[0].psnr, 20 * std::log10(std::sqrt(2.0) / h), 1e-9);
    EXPECT(fr[0].vertex == 4 && fr[0].distance > 0 && fr[0].distance < h);
    // The rest are at 0, in vertex order.
    EXPECT(fm[1].distance == 0 && fm[1].vertex == 0 && fm[2].vertex == 1);
    EXPECT(fr[1].distance == 0 && fr[1].vertex == 0 && fr[1].psnr == kInf);
    EXPECT(fp.mesh.vertices_beyond == std::vector<size_t>({1, 1}));
    EXPECT(fp.reference.vertices_beyond[1] == 1 && fp.reference.vertices_beyond[0] == (fr[0].distance > h / 2 ? 1u : 0u));
    // Face centres: those of the tent's faces around the raised vertex are
    // h / 3 above the flat surface, the others on it; the flat's centres
    // under them lie less than h / 3 from the tent (and farther than 0).
    size_t around = 0;
    for (size_t f = 0; f < 8; ++f)
        around += tent.indices[3 * f] == 4 || tent.indices[3 * f + 1] == 4 || tent.indices[3 * f + 2] == 4;
    const auto &cm = fp.mesh.far_centres, &cr = fp.reference.far_centres;
    EXPECT(cm.size() == 3 && cr.size() == 3);
    EXPECT_NEAR(cm[0].distance, h / 3.0, 1e-7);
    EXPECT(cm[0].vertex < 8 && cr[0].distance > 0 && cr[0].distance < h / 3.0);
    EXPECT(fp.mesh.centres_beyond[1] == around && fp.reference.centres_beyond[1] == around);
    EXPECT(srm::far_points(tent, flat, 100, {}).mesh.far_vertices.size() == 9);
    EXPECT(srm::far_points(tent, flat, 100, {}).mesh.far_centres.size() == 8);
    EXPECT(contains(error_of([&] { srm::far_points(srm::Mesh(), flat, 1, {}); }), "no faces"));
    EXPECT(srm::bbox_diagonal(srm::Mesh()) == 0);
}

// ---- shared meshes --------------------------------------------------------------

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void shared_topology(const char *file, long genus, size_t loops) {
    const srm::Topology t = srm::topology(srm::weld(srm::load_mesh(std::string(kMeshDir) + "/" + file)));
    std::printf("  %s: %zu faces, %zu components, %zu boundary loops, genus %ld\n", file, t.faces, t.components,
                t.boundary_loops, t.genus);
    if (t.genus != genus || t.boundary_loops != loops)
        note(__LINE__, "%s: genus %ld and %zu boundary loops, expected %ld and %zu", file, t.genus, t.boundary_loops,
             genus, loops);
}

void shared_meshes() {
    shared_topology("horse.ply", 0, 0);
    shared_topology("camelhead.off", 0, 1);
    shared_topology("fertility.off", 4, 0);
    shared_topology("bun_zipper.ply", 0, 5);
    shared_topology("rocker-arm.obj", 1, 0);

    // The index on a 100k-face mesh: time to build, time for 300k queries
    // near the surface, and agreement with brute force on some of them.
    const srm::Mesh horse = srm::load_mesh(std::string(kMeshDir) + "/horse.ply");
    auto t0 = std::chrono::steady_clock::now();
    const srm::SurfaceIndex index(horse);
    const double build = seconds_since(t0);
    const double diag = srm::bbox_diagonal(horse);
    std::mt19937 rng(5);
    std::normal_distribution<double> noise(0, 0.01 * diag);
    const size_t n = 300000;
    std::vector<double> q(3 * n);
    for (size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) q[3 * i + k] = horse.positions[3 * (i % horse.num_vertices()) + k] + noise(rng);
    t0 = std::chrono::steady_clock::now();
    double sum = 0;
    for (size_t i = 0; i < n; ++i) sum += index.closest(&q[3 * i]).dist2;
    const double query = seconds_since(t0);
    std::printf("  horse.ply (%zu faces): index built in %.3f s, %zu closest-point queries in %.3f s (rms %.3g)\n",
                horse.num_faces(), build, n, query, std::sqrt(sum / n));
    int bad = 0;
    for (size_t i = 0; i < n; i += n / 100) {
        const double want = brute_closest(horse, {q[3 * i], q[3 * i + 1], q[3 * i + 2]});
        if (std::abs(index.closest(&q[3 * i]).dist2 - want) > 1e-12 + 1e-9 * want) ++bad;
    }
    EXPECT(bad == 0);

    // Cleaning a real mesh changes nothing a weld would not.
    srm::CleanReport r;
    const srm::Mesh cleaned = srm::clean(horse, &r);
    EXPECT(r.degenerate_faces == 0 && r.duplicate_faces == 0 && r.split_vertices == 0 && r.flipped_faces == 0);
    EXPECT(cleaned.num_faces() == horse.num_faces());
    const srm::SurfaceDistance d = srm::surface_distance(horse, srm::simplify(horse, 5000), 50000, 1);
    std::printf("  horse against 5000 faces: rms %.3g, hausdorff %.3g (%.1f dB, %.1f dB)\n", d.rms, d.hausdorff,
                d.psnr_rms, d.psnr_hausdorff);
    EXPECT(d.rms > 0 && d.rms < 0.01 * d.diag && d.hausdorff >= d.rms);
}

bool have_shared_meshes() {
    DIR *dir = opendir(kMeshDir);
    if (dir) closedir(dir);
    return dir != nullptr;
}

void test_cube_closest(void **) { run(cube_closest); }
void test_closest_brute_force(void **) { run(closest_brute_force); }
void test_refitted_index(void **) { run(refitted_index); }
void test_degenerate_faces(void **) { run(degenerate_faces); }
void test_deep_tree(void **) { run(deep_tree); }
void test_empty_and_bad_input(void **) { run(empty_and_bad_input); }
void test_concurrent_queries(void **) { run(concurrent_queries); }
void test_line_sphere(void **) { run(line_sphere); }
void test_line_cube_edges(void **) { run(line_cube_edges); }
void test_line_brute_force(void **) { run(line_brute_force); }
void test_topology_generated(void **) { run(topology_generated); }
void test_clean_repairs(void **) { run(clean_repairs); }
void test_clean_refuses(void **) { run(clean_refuses); }
void test_surface_distance(void **) { run(distance_checks); }
void test_shared_meshes(void **) {
    if (!have_shared_meshes()) {  // (no live C++ objects across skip())
        std::printf("  %s not found: shared meshes skipped\n", kMeshDir);
        skip();
    }
    run(shared_meshes);
}

}  // namespace

int main(int argc, char **argv) {
    if (argc > 1) cmocka_set_test_filter(argv[1]);  // e.g. "test_clean*"
    const CMUnitTest tests[] = {
        cmocka_unit_test(test_cube_closest),       cmocka_unit_test(test_closest_brute_force),
        cmocka_unit_test(test_refitted_index),
        cmocka_unit_test(test_degenerate_faces),   cmocka_unit_test(test_deep_tree),
        cmocka_unit_test(test_empty_and_bad_input),
        cmocka_unit_test(test_concurrent_queries), cmocka_unit_test(test_line_sphere),
        cmocka_unit_test(test_line_cube_edges),    cmocka_unit_test(test_line_brute_force),
        cmocka_unit_test(test_topology_generated), cmocka_unit_test(test_clean_repairs),
        cmocka_unit_test(test_clean_refuses),      cmocka_unit_test(test_surface_distance),
        cmocka_unit_test(test_shared_meshes),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
