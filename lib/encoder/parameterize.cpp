// parameterize.cpp - MAPS-style simplification with a surface map.
//
// A half-edge collapse v -> u removes v and re-triangulates its star as a
// fan from u. The star is first flattened in the manner of MAPS' z^a map
// (angles at v scaled to sum to 2 pi, or pi on the boundary; distances kept
// relative to their mean), in which the fan must be a valid triangulation of
// the star's polygon; every input vertex that lay in the star, v included,
// keeps its flattened position and takes the barycentric weights of the fan
// triangle around it. Collapses go in order of the largest squared distance
// from a carried vertex to its place on the new faces, plus a hundredth of
// the squared edge length so that flat regions simplify evenly; a collapse
// is refused when it would change the topology (link condition), fold the
// flattened fan or the map, turn a face by more than a limit, make a sliver,
// or leave a boundary vertex in a single face (an ear: its star flattens to
// a straight angle, and the map folds in it). When nothing is left below
// the limits they are eased in stages.
#include "parameterize.hpp"
#include "parallel.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <queue>

namespace srm {
namespace {

using V3 = std::array<double, 3>;

V3 sub(const V3 &a, const V3 &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const V3 &a, const V3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 cross(const V3 &a, const V3 &b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const V3 &a) { return std::sqrt(dot(a, a)); }

double orient(const V2 &a, const V2 &b, const V2 &c) { return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x); }

// Barycentric weights of p in triangle abc, given d = orient(a, b, c) > 0
// (for callers that look up many points in one triangle).
void weights_in(const V2 &a, const V2 &b, const V2 &c, double d, const V2 &p, double l[3]) {
    l[0] = orient(p, b, c) / d;
    l[1] = orient(a, p, c) / d;
    l[2] = 1 - l[0] - l[1];
}

// Barycentric weights of p in the positively oriented triangle abc.
bool bary2(const V2 &a, const V2 &b, const V2 &c, const V2 &p, double l[3]) {
    const double d = orient(a, b, c);
    if (!(d > 0)) return false;
    weights_in(a, b, c, d, p, l);
    return true;
}

double quality(const V3 &a, const V3 &b, const V3 &c) {
    const double l = dot(sub(b, a), sub(b, a)) + dot(sub(c, b), sub(c, b)) + dot(sub(a, c), sub(a, c));
    return l > 0 ? 2 * std::sqrt(3.0) * norm(cross(sub(b, a), sub(c, a))) / l : 0;
}

// The star of v from the faces around it: ring vertices counter-clockwise
// and the faces between them, face i = (v, ring[i], ring[i + 1]); an open
// star (v on the boundary) has one more ring vertex than faces. False if the
// faces are not one fan.
template <class Corners>
bool star(uint32_t v, const std::vector<uint32_t> &around, Corners corners, std::vector<uint32_t> &ring,
          std::vector<uint32_t> &faces, bool &closed) {
    const size_t k = around.size();
    ring.clear();
    faces.clear();
    if (!k) return false;
    std::vector<std::array<uint32_t, 3>> edge(k);  // a -> b across face
    for (size_t i = 0; i < k; ++i) {
        const std::array<uint32_t, 3> c = corners(around[i]);
        int at = c[0] == v ? 0 : c[1] == v ? 1 : c[2] == v ? 2 : -1;
        if (at < 0) return false;
        edge[i] = {c[(at + 1) % 3], c[(at + 2) % 3], around[i]};
    }
    // Start at a vertex no face leads to (the boundary), else anywhere.
    size_t start = 0;
    for (size_t i = 0; i < k; ++i) {
        bool led = false;
        for (size_t j = 0; j < k && !led; ++j) led = edge[j][1] == edge[i][0];
        if (!led) {
            start = i;
            break;
        }
    }
    uint32_t a = edge[start][0];
    const uint32_t first = a;
    for (size_t step = 0; step < k; ++step) {
        size_t e = k;
        for (size_t j = 0; j < k; ++j)
            if (edge[j][0] == a) {
                if (e != k) return false;  // two faces from a: not a fan
                e = j;
            }
        if (e == k) return false;
        ring.push_back(a);
        faces.push_back(edge[e][2]);
        a = edge[e][1];
    }
    closed = a == first;
    if (!closed) ring.push_back(a);
    for (size_t i = 0; i < ring.size(); ++i)
        for (size_t j = i + 1; j < ring.size(); ++j)
            if (ring[i] == ring[j]) return false;
    return true;
}

// The z^a flattening of the star of a vertex at c with ring positions r.
// With split (a closed star of a vertex on a crease, whose crease
// neighbours are ring entries 0 and split): the angles on either side of
// the crease scaled to pi each, so that the crease lies straight through
// the centre, as a boundary would.
bool flatten(const V3 &c, const std::vector<V3> &r, bool closed, std::vector<V2> &out, size_t split = 0) {
    const size_t nr = r.size(), nf = closed ? nr : nr - 1;
    std::vector<double> angle(nf);
    double total[2] = {0, 0}, mean = 0;
    for (size_t i = 0; i < nr; ++i) mean += norm(sub(r[i], c));
    mean /= double(nr);
    if (!(mean > 0)) return false;
    for (size_t i = 0; i < nf; ++i) {
        const V3 e0 = sub(r[i], c), e1 = sub(r[(i + 1) % nr], c);
        angle[i] = std::atan2(norm(cross(e0, e1)), dot(e0, e1));
        total[split && i >= split] += angle[i];
    }
    if (!(total[0] > 1e-9) || (split && !(total[1] > 1e-9))) return false;
    const double a[2] = {split ? M_PI / total[0] : (closed ? 2 * M_PI : M_PI) / total[0],
                         split ? M_PI / total[1] : 0};
    out.resize(nr);
    double phi = 0;
    for (size_t i = 0; i < nr; ++i) {
        const double rho = norm(sub(r[i], c)) / mean;
        out[i] = {rho * std::cos(phi), rho * std::sin(phi)};
        if (i < nf) phi += angle[i] * a[split && i >= split];
    }
    return true;
}

struct Limits {
    double min_dot, min_quality;
};
const Limits kStages[] = {{0.5, 0.3}, {0.2, 0.15}, {0.0, 0.05}, {-0.5, 0.0}};

struct Simplifier {
    std::vector<V3> p;
    std::vector<std::array<uint32_t, 3>> f;       // base faces as simplification goes
    std::vector<std::array<uint32_t, 3>> input;   // the input's faces
    std::vector<std::vector<uint32_t>> input_around;  // per vertex: input faces with it
    std::vector<uint8_t> face_alive, alive, boundary;
    std::vector<std::vector<uint32_t>> around;    // per vertex: base faces with it
    std::vector<std::vector<uint32_t>> points;    // per base face: removed vertices mapped into it
    std::vector<uint32_t> pface;                  // per removed vertex: its base face
    std::vector<std::array<double, 3>> pbary;     // ... and weights there
    std::vector<std::vector<uint32_t>> refused;   // per vertex: collapse targets that would fold the map
    std::vector<std::vector<uint32_t>> crease;    // per vertex: its neighbours along creases
    std::vector<uint32_t> version, stamp;
    uint32_t clock = 0;
    size_t live_faces = 0, clamped = 0, folds = 0;
    Limits lim{};
    int stage = 0;  // how far the shape limits are eased (kStages)

    struct Star {
        std::vector<uint32_t> ring, faces;
        bool closed = false;
        std::vector<V2> flat;
    };
    struct Candidate {
        double cost;
        uint32_t v, u, ver;
        bool operator<(const Candidate &o) const { return cost > o.cost; }  // min-heap
    };
    std::priority_queue<Candidate> heap;

    Simplifier(const Mesh &m, const std::vector<std::vector<uint32_t>> &creases) {
        const size_t nv = m.num_vertices(), nf = m.num_faces();
        p.resize(nv);
        for (size_t v = 0; v < nv; ++v) p[v] = {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
        f.resize(nf);
        around.resize(nv);
        for (size_t i = 0; i < nf; ++i)
            for (int j = 0; j < 3; ++j) {
                f[i][j] = m.indices[3 * i + j];
                around[f[i][j]].push_back(uint32_t(i));
            }
        input = f;
        input_around = around;
        face_alive.assign(nf, 1);
        alive.assign(nv, 1);
        boundary.assign(nv, 0);
        live_faces = nf;
        points.resize(nf);
        pface.assign(nv, 0);
        pbary.assign(nv, {1, 0, 0});
        refused.resize(nv);
        crease = creases;
        crease.resize(nv);
        version.assign(nv, 0);
        stamp.assign(nf, 0);
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> half;
        for (size_t i = 0; i < nf; ++i)
            for (int j = 0; j < 3; ++j) half[{f[i][j], f[i][(j + 1) % 3]}] = uint32_t(i);
        for (size_t i = 0; i < nf; ++i)
            for (int j = 0; j < 3; ++j)
                if (!half.count({f[i][(j + 1) % 3], f[i][j]})) boundary[f[i][j]] = boundary[f[i][(j + 1) % 3]] = 1;
    }

    // A vertex on a crease line between two others, off the boundary: it
    // may move along the line, and its star flattens straight along it.
    bool on_crease_line(uint32_t v) const { return crease[v].size() == 2 && !boundary[v]; }

    bool star_of(uint32_t v, Star &s) const {
        if (!star(v, around[v], [&](uint32_t i) { return f[i]; }, s.ring, s.faces, s.closed)) return false;
        if (s.closed == bool(boundary[v])) return false;
        size_t split = 0;
        if (on_crease_line(v)) {
            // Ring rotated to start at one crease neighbour; split at the other.
            const auto a = std::find(s.ring.begin(), s.ring.end(), crease[v][0]);
            if (a == s.ring.end()) return false;
            const size_t k = size_t(a - s.ring.begin());
            std::rotate(s.ring.begin(), a, s.ring.end());
            std::rotate(s.faces.begin(), s.faces.begin() + std::ptrdiff_t(k), s.faces.end());
            const auto b = std::find(s.ring.begin(), s.ring.end(), crease[v][1]);
            if (b == s.ring.end()) return false;
            split = size_t(b - s.ring.begin());
        }
        std::vector<V3> r(s.ring.size());
        for (size_t i = 0; i < r.size(); ++i) r[i] = p[s.ring[i]];
        return flatten(p[v], r, s.closed, s.flat, split);
    }

    bool adjacent(uint32_t a, uint32_t b) const {
        for (uint32_t i : around[a])
            if (f[i][0] == b || f[i][1] == b || f[i][2] == b) return true;
        return false;
    }

    static V2 flat_in(uint32_t v, const Star &s, uint32_t w) {
        if (w == v) return V2{0, 0};
        for (size_t i = 0; i < s.ring.size(); ++i)
            if (s.ring[i] == w) return s.flat[i];
        return V2{0, 0};
    }

    struct Moving {
        V2 q;  // flattened position in the star
        uint32_t id;
    };
    // Every input vertex the star of v carries (v first), flattened.
    void gather(uint32_t v, const Star &s, std::vector<Moving> &out) const {
        out.clear();
        out.push_back({V2{0, 0}, v});
        for (uint32_t g : s.faces) {
            V2 c[3];
            for (int k = 0; k < 3; ++k) c[k] = flat_in(v, s, f[g][k]);
            for (uint32_t id : points[g]) {
                const auto &b = pbary[id];
                out.push_back({V2{b[0] * c[0].x + b[1] * c[1].x + b[2] * c[2].x, b[0] * c[0].y + b[1] * c[1].y + b[2] * c[2].y}, id});
            }
        }
    }

    // The triangles of the fan around ring vertex j once v is collapsed
    // into it: each with its face of the star and its doubled area in the
    // flattening, which every point's weights (bary2's) divide by.
    struct FanTriangle {
        size_t i;  // the star's face, from ring vertex i to i + 1
        V2 b, c;
        double d;
    };
    static void fan_of(const Star &s, size_t j, std::vector<FanTriangle> &fan) {
        const size_t nr = s.ring.size(), nf = s.faces.size();
        fan.clear();
        for (size_t i = 0; i < nf; ++i) {
            const size_t i1 = (i + 1) % nr;
            if (i == j || i1 == j) continue;
            const double d = orient(s.flat[j], s.flat[i], s.flat[i1]);
            if (d > 0) fan.push_back({i, s.flat[i], s.flat[i1], d});
        }
    }

    // The fan triangle (index into the star's faces) around flattened point
    // q after collapsing into ring vertex j (fan_of's fan, a = its flattened
    // position), and the weights there; the star's face count if none.
    static size_t fan_triangle(const V2 &a, const std::vector<FanTriangle> &fan, size_t nf, const V2 &q, double bl[3],
                               double *min_weight) {
        double best_min = -1e300;
        size_t bi = nf;
        for (const FanTriangle &t : fan) {
            double l[3];
            weights_in(a, t.b, t.c, t.d, q, l);
            const double mn = std::min(l[0], std::min(l[1], l[2]));
            if (mn > best_min) {
                best_min = mn;
                bi = t.i;
                std::copy(l, l + 3, bl);
            }
        }
        *min_weight = best_min;
        return bi;
    }

    // Cost of collapsing v into ring vertex j of its star, or < 0 if refused
    // or, with a bound of 0 or more, if the cost would be no lower than it.
    // worst_old: the least quality of the star's faces (worst_quality()).
    double evaluate(uint32_t v, const Star &s, size_t j, const std::vector<Moving> &moving, double worst_old,
                    double bound) const {
        const size_t nr = s.ring.size(), nf = s.faces.size();
        const uint32_t u = s.ring[j];
        if (!s.closed && j != 0 && j != nr - 1) return -1;  // boundary vertices move along the boundary
        // Crease vertices move along their crease; its corners (ends, and
        // meetings of three or more lines) and crease vertices on the
        // boundary stay.
        if (!crease[v].empty()) {
            if (!on_crease_line(v) || (u != crease[v][0] && u != crease[v][1])) return -1;
            // A loop of three crease edges stays a triangle.
            const uint32_t w = crease[v][0] == u ? crease[v][1] : crease[v][0];
            if (std::find(crease[u].begin(), crease[u].end(), w) != crease[u].end()) return -1;
        }
        if (std::find(refused[v].begin(), refused[v].end(), u) != refused[v].end()) return -1;
        // The cost (below) is the largest distance of a carried vertex plus
        // a hundredth of the squared edge length, so that flat regions
        // simplify evenly, shortest edges first. It only grows as the
        // carried vertices are added, so once it reaches the bound (the
        // cheapest target found before), this target cannot be cheaper and
        // is not looked at further: the choice is the one a full search
        // would make.
        const V3 e = sub(p[u], p[v]);
        const double edge = 0.01 * dot(e, e);
        if (bound >= 0 && edge >= bound) return -1;
        // Link condition: u and v share exactly the vertices of the faces
        // that vanish.
        size_t common = 0;
        for (size_t i = 0; i < nr; ++i)
            if (i != j && adjacent(u, s.ring[i])) {
                const bool beside = (s.closed && (i == (j + 1) % nr || (i + 1) % nr == j)) ||
                                    (!s.closed && (i == j + 1 || i + 1 == j));
                if (!beside) return -1;
                ++common;
                const uint32_t w = s.ring[i];
                // It loses a face: an interior vertex keeps three, one on
                // the boundary two (a boundary vertex in one face, an ear,
                // flattens to a straight angle and folds the map there).
                if (around[w].size() < (boundary[w] ? 3u : 4u)) return -1;
            }
        if (common != (s.closed ? 2u : 1u)) return -1;
        if (boundary[u] && !boundary[v] && nf <= 3) return -1;
        if (boundary[u] && around[u].size() + nf - 2 * common < 2) return -1;
        for (size_t i = 0; i < nf; ++i) {
            const size_t i1 = (i + 1) % nr;
            if (i == j || i1 == j) continue;
            const uint32_t a = s.ring[i], b = s.ring[i1];
            if (!(orient(s.flat[j], s.flat[i], s.flat[i1]) > 1e-12)) return -1;
            const V3 n_new = cross(sub(p[a], p[u]), sub(p[b], p[u]));
            const V3 n_old = cross(sub(p[a], p[v]), sub(p[b], p[v]));
            const double ln = norm(n_new), lo = norm(n_old);
            if (!(ln > 0)) return -1;
            if (lo > 0 && dot(n_new, n_old) < lim.min_dot * ln * lo) return -1;
            const double qn = quality(p[u], p[a], p[b]);
            if (qn < lim.min_quality && qn < worst_old) return -1;
            for (uint32_t g : around[u]) {  // a face (u, b, a) already there would close a pocket
                const auto &c = f[g];
                if ((c[0] == a || c[1] == a || c[2] == a) && (c[0] == b || c[1] == b || c[2] == b)) return -1;
            }
        }
        // The largest distance from a carried vertex to its place on the
        // new flat triangles: how far the base would be from the input.
        thread_local std::vector<FanTriangle> fan;
        fan_of(s, j, fan);
        double worst = 0;
        for (const Moving &m : moving) {
            if (bound >= 0 && worst + edge >= bound) return -1;
            double bl[3] = {1, 0, 0}, mn;
            const size_t bi = fan_triangle(s.flat[j], fan, nf, m.q, bl, &mn);
            if (bi == nf) return -1;
            const V3 &A = p[u], &B = p[s.ring[bi]], &C = p[s.ring[(bi + 1) % nr]];
            const V3 img = {bl[0] * A[0] + bl[1] * B[0] + bl[2] * C[0], bl[0] * A[1] + bl[1] * B[1] + bl[2] * C[1],
                            bl[0] * A[2] + bl[1] * B[2] + bl[2] * C[2]};
            const V3 d = sub(p[m.id], img);
            worst = std::max(worst, dot(d, d));
        }
        return worst + edge;
    }

    // The least quality of the faces of v's star, 1 at most.
    double worst_quality(uint32_t v, const Star &s) const {
        const size_t nr = s.ring.size();
        double q = 1;
        for (size_t i = 0; i < s.faces.size(); ++i) q = std::min(q, quality(p[v], p[s.ring[i]], p[s.ring[(i + 1) % nr]]));
        return q;
    }

    bool best(uint32_t v, Candidate &c) const {
        // Kept from call to call on each thread, for their storage.
        thread_local Star s;
        thread_local std::vector<Moving> moving;
        if (!alive[v] || !star_of(v, s)) return false;
        c.cost = -1;
        gather(v, s, moving);
        const double worst_old = worst_quality(v, s);
        for (size_t j = 0; j < s.ring.size(); ++j) {
            const double cost = evaluate(v, s, j, moving, worst_old, c.cost);
            if (cost >= 0 && (c.cost < 0 || cost < c.cost)) {
                c.cost = cost;
                c.u = s.ring[j];
            }
        }
        c.v = v;
        c.ver = version[v];
        return c.cost >= 0;
    }

    // A new candidate for v; `changed`: its neighbourhood changed, so
    // targets refused before may do now.
    void update(uint32_t v, bool changed) {
        ++version[v];
        if (changed) refused[v].clear();
        Candidate c;
        if (best(v, c)) heap.push(c);
    }

    // update(v, changed) for every v of vs in turn, the searches (which
    // read only the mesh and v's own version and refusals) on the pool's
    // threads: the heap gets what one thread would give it.
    TaskPool *pool = nullptr;
    std::vector<Candidate> found;
    std::vector<uint32_t> found_ver;
    std::vector<uint8_t> found_ok;
    void update_all(const std::vector<uint32_t> &vs, bool changed) {
        found.resize(vs.size());
        found_ver.resize(vs.size());
        found_ok.resize(vs.size());
        for (size_t i = 0; i < vs.size(); ++i) {
            ++version[vs[i]];
            if (changed) refused[vs[i]].clear();
            found_ver[i] = version[vs[i]];
        }
        pool->run(vs.size(), [&](size_t i) { found_ok[i] = best(vs[i], found[i]); });
        for (size_t i = 0; i < vs.size(); ++i)
            if (found_ok[i]) {
                found[i].ver = found_ver[i];
                heap.push(found[i]);
            }
    }

    // Every input face with a vertex in u's star keeps its orientation in
    // the star's flattening, where all three of its vertices are in it: the
    // map stays one to one around u.
    bool map_holds(uint32_t u) {
        Star s;
        if (!star_of(u, s)) return false;
        auto at = [&](uint32_t x, V2 &out) {
            if (alive[x]) {
                if (x != u && std::find(s.ring.begin(), s.ring.end(), x) == s.ring.end()) return false;
                out = flat_in(u, s, x);
                return true;
            }
            const uint32_t g = pface[x];
            if (std::find(s.faces.begin(), s.faces.end(), g) == s.faces.end()) return false;
            const auto &b = pbary[x];
            const V2 c0 = flat_in(u, s, f[g][0]), c1 = flat_in(u, s, f[g][1]), c2 = flat_in(u, s, f[g][2]);
            out = {b[0] * c0.x + b[1] * c1.x + b[2] * c2.x, b[0] * c0.y + b[1] * c1.y + b[2] * c2.y};
            return true;
        };
        // Base vertices whose star holds input vertex x: its face's corners,
        // or x itself and its neighbours.
        auto near = [&](uint32_t x, std::vector<uint32_t> &out) {
            out.clear();
            if (!alive[x]) {
                out.assign(f[pface[x]].begin(), f[pface[x]].end());
                return;
            }
            out.push_back(x);
            for (uint32_t g : around[x]) out.insert(out.end(), f[g].begin(), f[g].end());
        };
        std::vector<uint32_t> n0, n1, n2;
        ++clock;
        auto check = [&](uint32_t x) {
            for (uint32_t t : input_around[x]) {
                if (stamp[t] == clock) continue;
                stamp[t] = clock;
                // Some base vertex's star must hold the whole face, or
                // no chart will find the points on it. It does when all
                // three corners lie in one base face (most faces: its
                // corners' stars hold it).
                const uint32_t x0 = input[t][0], x1 = input[t][1], x2 = input[t][2];
                if (alive[x0] || alive[x1] || alive[x2] || pface[x0] != pface[x1] || pface[x0] != pface[x2]) {
                    near(x0, n0);
                    near(x1, n1);
                    near(x2, n2);
                    bool common = false;
                    for (size_t i = 0; i < n0.size() && !common; ++i)
                        common = std::find(n1.begin(), n1.end(), n0[i]) != n1.end() &&
                                 std::find(n2.begin(), n2.end(), n0[i]) != n2.end();
                    if (!common) return false;
                }
                V2 k[3];
                if (!at(input[t][0], k[0]) || !at(input[t][1], k[1]) || !at(input[t][2], k[2])) continue;
                if (!(orient(k[0], k[1], k[2]) > 0)) return false;
            }
            return true;
        };
        if (!check(u)) return false;
        for (uint32_t g : s.faces)
            for (uint32_t x : points[g])
                if (!check(x)) return false;
        return true;
    }

    // Collapses v into u; false (and nothing changed) if the map would fold.
    // A collapse a run made before on this state (replay_with_maps) is not
    // checked again: false if u is not v's neighbour.
    bool collapse(uint32_t v, uint32_t u, bool checked = true) {
        Star s;
        if (!alive[v] || !star_of(v, s)) return false;
        const size_t nr = s.ring.size();
        size_t j = 0;
        while (j < nr && s.ring[j] != u) ++j;
        if (j == nr) return false;
        std::vector<Moving> moving;
        gather(v, s, moving);
        // What the collapse changes, to undo it.
        struct Saved {
            std::vector<std::array<uint32_t, 3>> f;
            std::vector<std::vector<uint32_t>> points, around;
            std::vector<uint32_t> pface;
            std::vector<std::array<double, 3>> pbary;
            size_t live_faces, clamped;
        } saved;
        std::vector<uint32_t> touched = s.ring;
        touched.push_back(v);
        for (uint32_t g : s.faces) {
            saved.f.push_back(f[g]);
            saved.points.push_back(points[g]);
        }
        for (uint32_t w : touched) saved.around.push_back(around[w]);
        for (const Moving &m : moving) {
            saved.pface.push_back(pface[m.id]);
            saved.pbary.push_back(pbary[m.id]);
        }
        saved.live_faces = live_faces;
        saved.clamped = clamped;

        for (uint32_t g : s.faces) points[g].clear();
        auto drop = [&](uint32_t w, uint32_t g) {
            auto &l = around[w];
            l.erase(std::remove(l.begin(), l.end(), g), l.end());
        };
        for (size_t i = 0; i < s.faces.size(); ++i) {
            const uint32_t g = s.faces[i];
            const size_t i1 = (i + 1) % nr;
            if (i == j || i1 == j) {
                face_alive[g] = 0;
                --live_faces;
                for (uint32_t w : f[g])
                    if (w != v) drop(w, g);
            } else {
                for (uint32_t &w : f[g])
                    if (w == v) w = u;
                around[u].push_back(g);
            }
        }
        around[v].clear();
        alive[v] = 0;
        // Every carried vertex into the fan triangle around it.
        std::vector<FanTriangle> fan;
        fan_of(s, j, fan);
        for (const Moving &m : moving) {
            double bl[3] = {1, 0, 0}, mn;
            const size_t bi = fan_triangle(s.flat[j], fan, s.faces.size(), m.q, bl, &mn);
            const uint32_t g = s.faces[bi];
            if (mn < -1e-9) ++clamped;
            double sum = 0;
            for (double &x : bl) sum += (x = std::max(0.0, x));
            if (!(sum > 0)) bl[0] = sum = 1;
            // bl is on (u, ring[bi], ring[bi + 1]); f[g] has these corners in some rotation.
            const uint32_t corner[3] = {u, s.ring[bi], s.ring[(bi + 1) % nr]};
            for (int k = 0; k < 3; ++k)
                for (int c = 0; c < 3; ++c)
                    if (f[g][c] == corner[k]) pbary[m.id][c] = bl[k] / sum;
            pface[m.id] = g;
            points[g].push_back(m.id);
        }
        // A crease now runs from u to v's other neighbour on it (before the
        // check: u's star flattens along it).
        const std::vector<uint32_t> crease_v = crease[v];
        const uint32_t w = crease_v.empty() ? v : crease_v[0] == u ? crease_v[1] : crease_v[0];
        if (!crease_v.empty()) {
            for (uint32_t x : {u, w}) {
                std::replace(crease[x].begin(), crease[x].end(), v, x == u ? w : u);
                std::sort(crease[x].begin(), crease[x].end());
            }
            crease[v].clear();
        }
        if (!checked || map_holds(u)) return true;
        if (!crease_v.empty()) {
            for (uint32_t x : {u, w}) {
                std::replace(crease[x].begin(), crease[x].end(), x == u ? w : u, v);
                std::sort(crease[x].begin(), crease[x].end());
            }
            crease[v] = crease_v;
        }
        // Undo.
        ++folds;
        for (size_t i = 0; i < s.faces.size(); ++i) {
            f[s.faces[i]] = saved.f[i];
            points[s.faces[i]] = saved.points[i];
            face_alive[s.faces[i]] = 1;
        }
        for (size_t i = 0; i < touched.size(); ++i) around[touched[i]] = saved.around[i];
        for (size_t i = 0; i < moving.size(); ++i) {
            pface[moving[i].id] = saved.pface[i];
            pbary[moving[i].id] = saved.pbary[i];
        }
        live_faces = saved.live_faces;
        clamped = saved.clamped;
        alive[v] = 1;
        return false;
    }

    // Collapses down to `target` faces; `at_count()` runs before the first
    // and after each collapse, which goes into log if given.
    template <class AtCount>
    void run(size_t target, const MapOptions &o, AtCount &&at_count, SimplifyLog *log) {
        size_t next_report = live_faces;
        at_count();
        for (int st = 0; st < int(sizeof kStages / sizeof kStages[0]) && live_faces > target; ++st) {
            lim = kStages[st];
            stage = st;
            heap = {};
            std::vector<uint32_t> vs;
            for (uint32_t v = 0; v < alive.size(); ++v)
                if (alive[v]) vs.push_back(v);
            update_all(vs, true);
            while (live_faces > target && !heap.empty()) {
                const Candidate top = heap.top();
                heap.pop();
                if (!alive[top.v] || top.ver != version[top.v]) continue;
                // The neighbourhood of u may have changed since: look again.
                Candidate now;
                if (!best(top.v, now)) continue;
                if (now.cost > top.cost * (1 + 1e-9) + 1e-300 || now.u != top.u) {
                    ++version[top.v];
                    now.ver = version[top.v];
                    heap.push(now);
                    continue;
                }
                if (!collapse(top.v, top.u)) {
                    refused[top.v].push_back(top.u);
                    update(top.v, false);
                    continue;
                }
                if (log) log->steps.push_back({top.v, top.u, stage, folds});
                at_count();
                vs.assign(1, top.u);
                Star su;
                if (star_of(top.u, su)) vs.insert(vs.end(), su.ring.begin(), su.ring.end());
                update_all(vs, true);
                if (o.progress && live_faces <= next_report) {
                    o.progress(o.progress_ctx, live_faces, target);
                    next_report = live_faces - std::max<size_t>(1, live_faces / 10);
                }
            }
        }
    }
};

// The map of the simplifier's present state.
SurfaceMap map_of(const Simplifier &s) {
    SurfaceMap m;
    m.stage = s.stage;
    m.clamped = s.clamped;
    m.refused_folds = s.folds;
    const size_t nv = s.p.size();
    m.base_vertex.assign(nv, -1);
    m.face.assign(nv, 0);
    m.bary.assign(nv, {1, 0, 0});
    for (uint32_t v = 0; v < nv; ++v)
        if (s.alive[v] && !s.around[v].empty()) {
            m.base_vertex[v] = int32_t(m.base_input.size());
            m.base_input.push_back(v);
            for (int c = 0; c < 3; ++c) m.base.positions.push_back(s.p[v][c]);
        }
    for (uint32_t v = 0; v < nv; ++v)
        for (uint32_t w : s.crease[v])
            if (v < w && m.base_vertex[v] >= 0 && m.base_vertex[w] >= 0)
                m.crease_edges.push_back({uint32_t(m.base_vertex[v]), uint32_t(m.base_vertex[w])});
    std::vector<uint32_t> face_id(s.f.size(), 0);
    for (uint32_t g = 0; g < s.f.size(); ++g)
        if (s.face_alive[g]) {
            face_id[g] = uint32_t(m.base.indices.size() / 3);
            for (int c = 0; c < 3; ++c) m.base.indices.push_back(uint32_t(m.base_vertex[s.f[g][c]]));
        }
    for (uint32_t v = 0; v < nv; ++v)
        if (m.base_vertex[v] >= 0) {  // the first face around it, at its corner
            const uint32_t g = s.around[v][0];
            m.face[v] = face_id[g];
            for (int c = 0; c < 3; ++c) m.bary[v][c] = s.f[g][c] == v ? 1 : 0;
        } else {
            m.face[v] = face_id[s.pface[v]];
            m.bary[v] = s.pbary[v];
        }
    return m;
}

}  // namespace

namespace {

// The maps at `targets` as a simplifier goes down: at each count (at()),
// the state's map for every target the count has reached (one map for all
// of them); at the end (finish()), the end's for those the collapses left
// above it.
struct MapTaker {
    const Simplifier &s;
    const std::vector<size_t> &targets;
    std::vector<size_t> order;  // largest target first: a run passes each on its way down
    size_t next = 0;
    std::vector<SurfaceMap> out;
    MapTaker(const Simplifier &s_, const std::vector<size_t> &t) : s(s_), targets(t), order(t.size()), out(t.size()) {
        for (size_t i = 0; i < order.size(); ++i) order[i] = i;
        std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return targets[a] > targets[b]; });
    }
    bool done() const { return next == order.size(); }
    // The targets the count has reached (at the end, all those left).
    void at(bool end = false) {
        for (size_t first = next; next < order.size() && (end || s.live_faces <= targets[order[next]]); ++next)
            out[order[next]] = next == first ? map_of(s) : out[order[first]];
    }
    std::vector<SurfaceMap> finish() {
        at(true);
        return std::move(out);
    }
};

}  // namespace

std::vector<SurfaceMap> simplify_with_maps(const Mesh &input, const MapOptions &o, const std::vector<size_t> &targets,
                                           SimplifyLog *log) {
    if (targets.empty()) return {};
    Simplifier s(input, o.creases);
    TaskPool pool(o.threads);
    s.pool = &pool;
    if (log) *log = SimplifyLog();
    MapTaker take(s, targets);
    const size_t least = *std::min_element(targets.begin(), targets.end());
    s.run(least, o, [&] { take.at(); }, log);
    if (log) {
        log->end_faces = s.live_faces;
        log->ran_out = s.live_faces > least;
        log->end_stage = s.stage;
        log->end_folds = s.folds;
    }
    return take.finish();
}

std::vector<SurfaceMap> replay_with_maps(const Mesh &input, const MapOptions &o, const SimplifyLog &log,
                                         const std::vector<size_t> &targets) {
    if (targets.empty()) return {};
    for (size_t t : targets)
        if (t < log.end_faces && !log.ran_out)
            throw Error("internal: a simplification replayed past where its run stopped");
    Simplifier s(input, o.creases);
    MapTaker take(s, targets);
    take.at();
    for (size_t i = 0; i < log.steps.size() && !take.done(); ++i) {
        const SimplifyLog::Step &st = log.steps[i];
        if (!s.collapse(st.v, st.u, false)) throw Error("internal: a replayed collapse does not apply");
        s.stage = st.stage;
        s.folds = st.folds;
        take.at();
    }
    if (!take.done()) {  // the whole log: the state its run ended in
        if (s.live_faces != log.end_faces) throw Error("internal: a replayed simplification ends elsewhere");
        s.stage = log.end_stage;
        s.folds = log.end_folds;
    }
    return take.finish();
}

SurfaceMap simplify_with_map(const Mesh &input, const MapOptions &o) {
    return std::move(simplify_with_maps(input, o, {o.target_faces})[0]);
}

MapLocator::MapLocator(const SurfaceMap &map, const Mesh &input) : map_(map), input_(input) {
    const size_t nf = map.base.num_faces(), nv = map.base.num_vertices();
    vfaces_.resize(nv);
    across_.assign(3 * nf, -1);
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> half;
    for (uint32_t g = 0; g < nf; ++g)
        for (int j = 0; j < 3; ++j) {
            vfaces_[map.base.indices[3 * g + j]].push_back(g);
            half[{map.base.indices[3 * g + j], map.base.indices[3 * g + (j + 1) % 3]}] = 3 * g + uint32_t(j);
        }
    for (const auto &h : half) {
        auto t = half.find({h.first.second, h.first.first});
        if (t != half.end()) across_[h.second] = int32_t(t->second / 3);
    }
    in_face_.resize(nf);
    at_vertex_.resize(nv);
    std::vector<uint32_t> n0, n1, n2;
    auto near = [&](uint32_t x, std::vector<uint32_t> &out) {  // base vertices whose star holds x
        out.clear();
        const int32_t bv = map.base_vertex[x];
        if (bv < 0) {
            out.assign(&map.base.indices[3 * size_t(map.face[x])], &map.base.indices[3 * size_t(map.face[x])] + 3);
            std::sort(out.begin(), out.end());
            return;
        }
        out.push_back(uint32_t(bv));
        for (uint32_t g : vfaces_[uint32_t(bv)])
            for (int c = 0; c < 3; ++c) out.push_back(map.base.indices[3 * size_t(g) + size_t(c)]);
        std::sort(out.begin(), out.end());
        out.erase(std::unique(out.begin(), out.end()), out.end());
    };
    for (uint32_t t = 0; t < input.num_faces(); ++t) {
        const uint32_t *k = &input.indices[3 * size_t(t)];
        // Home face: one that holds all three vertices (removed ones in it,
        // base vertices at its corners).
        int32_t home_face = -1;
        for (int c = 0; c < 3 && home_face < 0; ++c)
            if (map.base_vertex[k[c]] < 0) home_face = int32_t(map.face[k[c]]);
        if (home_face >= 0)
            for (int c = 0; c < 3 && home_face >= 0; ++c) {
                const int32_t bv = map.base_vertex[k[c]];
                const uint32_t *gc = &map.base.indices[3 * size_t(home_face)];
                const bool in = bv < 0 ? map.face[k[c]] == uint32_t(home_face)
                                       : (gc[0] == uint32_t(bv) || gc[1] == uint32_t(bv) || gc[2] == uint32_t(bv));
                if (!in) home_face = -1;
            }
        // An input face whose corners all stayed is its own home when the
        // base still has it: its points map to themselves.
        if (home_face < 0 && map.base_vertex[k[0]] >= 0 && map.base_vertex[k[1]] >= 0 && map.base_vertex[k[2]] >= 0) {
            const uint32_t b0 = uint32_t(map.base_vertex[k[0]]), b1 = uint32_t(map.base_vertex[k[1]]),
                           b2 = uint32_t(map.base_vertex[k[2]]);
            for (uint32_t g : vfaces_[b0]) {
                const uint32_t *gc = &map.base.indices[3 * size_t(g)];
                for (int r = 0; r < 3; ++r)
                    if (gc[r] == b0 && gc[(r + 1) % 3] == b1 && gc[(r + 2) % 3] == b2) home_face = int32_t(g);
            }
        }
        if (home_face >= 0) {
            in_face_[size_t(home_face)].push_back(t);
            continue;
        }
        near(k[0], n0);
        near(k[1], n1);
        near(k[2], n2);
        // Of the base vertices whose star holds all three, the one they lie
        // closest to (most weight on it), so that neighbouring faces share
        // homes and the seams between homes stay few.
        int64_t home = -1;
        double most = -1;
        for (uint32_t w : n0) {
            if (!std::binary_search(n1.begin(), n1.end(), w) || !std::binary_search(n2.begin(), n2.end(), w)) continue;
            double weight = 0;
            for (int c = 0; c < 3; ++c) {
                const int32_t bv = map.base_vertex[k[c]];
                if (bv >= 0) {
                    weight += bv == int32_t(w) ? 1 : 0;
                    continue;
                }
                const uint32_t *gc = &map.base.indices[3 * size_t(map.face[k[c]])];
                for (int j = 0; j < 3; ++j)
                    if (gc[j] == w) weight += map.bary[k[c]][size_t(j)];
            }
            if (weight > most) {
                most = weight;
                home = w;
            }
        }
        if (home >= 0)
            at_vertex_[size_t(home)].push_back(t);
        else
            ++homeless_;
    }
    face_charts_.resize(nf);
    vertex_charts_.resize(nv);
}

namespace {

V3 base_pos(const SurfaceMap &m, uint32_t v) {
    return {m.base.positions[3 * v], m.base.positions[3 * v + 1], m.base.positions[3 * v + 2]};
}

V2 combine(const std::array<double, 3> &b, const std::array<V2, 3> &k) {
    return {b[0] * k[0].x + b[1] * k[1].x + b[2] * k[2].x, b[0] * k[0].y + b[1] * k[1].y + b[2] * k[2].y};
}

}  // namespace

bool MapLocator::vertex_to_chart(const Chart &c, uint32_t v, V2 &out) const {
    for (size_t i = 0; i < c.faces.size(); ++i) {
        const uint32_t *gc = &map_.base.indices[3 * size_t(c.faces[i])];
        for (int k = 0; k < 3; ++k)
            if (gc[k] == v) {
                out = c.corners[i][k];
                return true;
            }
    }
    return false;
}

bool MapLocator::to_chart(const Chart &c, const MapPoint &p, V2 &out) const {
    for (size_t i = 0; i < c.faces.size(); ++i)
        if (c.faces[i] == p.face) {
            out = combine(p.b, c.corners[i]);
            return true;
        }
    return false;
}

bool MapLocator::from_chart(const Chart &c, const V2 &q, MapPoint &out) const {
    double best = -1e300;
    for (size_t i = 0; i < c.faces.size(); ++i) {
        double l[3];
        if (!bary2(c.corners[i][0], c.corners[i][1], c.corners[i][2], q, l)) continue;
        const double mn = std::min(l[0], std::min(l[1], l[2]));
        if (mn > best) {
            best = mn;
            out.face = c.faces[i];
            out.b = {l[0], l[1], l[2]};
        }
    }
    if (best < -1e-9) return false;
    double sum = 0;
    for (double &x : out.b) sum += (x = std::max(0.0, x));
    for (double &x : out.b) x /= sum;
    return true;
}

void MapLocator::fill(Chart &ch, const std::vector<uint32_t> &cand) const {
    for (uint32_t t : cand) {
        std::array<V2, 3> p2;
        bool ok = true;
        for (int c = 0; c < 3 && ok; ++c) {
            const uint32_t x = input_.indices[3 * size_t(t) + c];
            const int32_t bv = map_.base_vertex[x];
            MapPoint mp;
            mp.face = map_.face[x];
            mp.b = map_.bary[x];
            ok = bv >= 0 ? vertex_to_chart(ch, uint32_t(bv), p2[c]) : to_chart(ch, mp, p2[c]);
        }
        const double area = ok ? orient(p2[0], p2[1], p2[2]) : 0;
        if (!(area > 0)) continue;
        ch.tri.push_back(p2);
        ch.tri_face.push_back(t);
        ch.tri_area.push_back(area);
    }
    // Bins of about one triangle each over the chart's bounding box.
    double hi[2] = {-1e300, -1e300};
    ch.lo[0] = ch.lo[1] = 1e300;
    for (const auto &k : ch.corners)
        for (const V2 &p : k) {
            ch.lo[0] = std::min(ch.lo[0], p.x), ch.lo[1] = std::min(ch.lo[1], p.y);
            hi[0] = std::max(hi[0], p.x), hi[1] = std::max(hi[1], p.y);
        }
    for (const auto &k : ch.tri)
        for (const V2 &p : k) {
            ch.lo[0] = std::min(ch.lo[0], p.x), ch.lo[1] = std::min(ch.lo[1], p.y);
            hi[0] = std::max(hi[0], p.x), hi[1] = std::max(hi[1], p.y);
        }
    ch.bins = std::max(1, std::min(256, int(std::sqrt(double(ch.tri.size())))));
    const double span = std::max(hi[0] - ch.lo[0], hi[1] - ch.lo[1]);
    ch.cell = span > 0 ? span / ch.bins * (1 + 1e-9) : 1;
    const size_t nb = size_t(ch.bins) * size_t(ch.bins);
    std::vector<std::vector<uint32_t>> bin(nb);
    auto cell_of = [&](double v, double lo) { return std::max(0, std::min(ch.bins - 1, int((v - lo) / ch.cell))); };
    for (uint32_t t = 0; t < ch.tri.size(); ++t) {
        const auto &k = ch.tri[t];
        const int x0 = cell_of(std::min({k[0].x, k[1].x, k[2].x}), ch.lo[0]), x1 = cell_of(std::max({k[0].x, k[1].x, k[2].x}), ch.lo[0]);
        const int y0 = cell_of(std::min({k[0].y, k[1].y, k[2].y}), ch.lo[1]), y1 = cell_of(std::max({k[0].y, k[1].y, k[2].y}), ch.lo[1]);
        for (int y = y0; y <= y1; ++y)
            for (int x = x0; x <= x1; ++x) bin[size_t(y) * size_t(ch.bins) + size_t(x)].push_back(t);
    }
    ch.bin_start.assign(nb + 1, 0);
    for (size_t i = 0; i < nb; ++i) ch.bin_start[i + 1] = ch.bin_start[i] + uint32_t(bin[i].size());
    ch.bin_tri.clear();
    for (auto &b : bin) ch.bin_tri.insert(ch.bin_tri.end(), b.begin(), b.end());
}

const Chart &MapLocator::face_chart(uint32_t f) const {
    if (face_charts_[f]) return *face_charts_[f];
    face_charts_[f].reset(new Chart);
    Chart &ch = *face_charts_[f];
    const uint32_t *fc = &map_.base.indices[3 * size_t(f)];
    const V3 A = base_pos(map_, fc[0]), B = base_pos(map_, fc[1]), C = base_pos(map_, fc[2]);
    const double ab = norm(sub(B, A)), ac = norm(sub(C, A)), bc = norm(sub(C, B));
    std::array<V2, 3> k;
    k[0] = {0, 0};
    k[1] = {ab, 0};
    const double x = ab > 0 ? (ac * ac - bc * bc + ab * ab) / (2 * ab) : 0;
    k[2] = {x, std::sqrt(std::max(0.0, ac * ac - x * x))};
    ch.faces.push_back(f);
    ch.corners.push_back(k);
    for (int j = 0; j < 3; ++j) {
        const int32_t g = across_[3 * size_t(f) + size_t(j)];
        if (g < 0) continue;
        const uint32_t a = fc[j], b = fc[(j + 1) % 3];
        const uint32_t *gc = &map_.base.indices[3 * size_t(g)];
        uint32_t d = gc[0];
        for (int c = 0; c < 3; ++c)
            if (gc[c] != a && gc[c] != b) d = gc[c];
        const V3 D = base_pos(map_, d);
        const double e = norm(sub(base_pos(map_, b), base_pos(map_, a)));
        const double d0 = norm(sub(D, base_pos(map_, a))), d1 = norm(sub(D, base_pos(map_, b)));
        const double along = e > 0 ? (d0 * d0 - d1 * d1 + e * e) / (2 * e) : 0;
        const double h = std::sqrt(std::max(0.0, d0 * d0 - along * along));
        const V2 pa = k[size_t(j)], pb = k[size_t(j + 1) % 3];
        const double el = std::hypot(pb.x - pa.x, pb.y - pa.y);
        const V2 t = el > 0 ? V2{(pb.x - pa.x) / el, (pb.y - pa.y) / el} : V2{1, 0};
        const V2 pd = {pa.x + along * t.x + h * t.y, pa.y + along * t.y - h * t.x};  // right of a -> b
        std::array<V2, 3> kg;
        for (int c = 0; c < 3; ++c) kg[size_t(c)] = gc[c] == a ? pa : gc[c] == b ? pb : pd;
        ch.faces.push_back(uint32_t(g));
        ch.corners.push_back(kg);
    }
    fill(ch, in_face_[f]);
    return ch;
}

void MapLocator::build_charts(int threads) const {
    const size_t nf = face_charts_.size(), nv = vertex_charts_.size();
    parallel_for(threads, nf + nv, [&](size_t i) { i < nf ? face_chart(uint32_t(i)) : vertex_chart(uint32_t(i - nf)); });
}

const Chart &MapLocator::vertex_chart(uint32_t v) const {
    if (vertex_charts_[v]) return *vertex_charts_[v];
    vertex_charts_[v].reset(new Chart);
    Chart &ch = *vertex_charts_[v];
    std::vector<uint32_t> ring, faces;
    bool closed = false;
    auto corners = [&](uint32_t g) {
        const uint32_t *c = &map_.base.indices[3 * size_t(g)];
        return std::array<uint32_t, 3>{c[0], c[1], c[2]};
    };
    std::vector<V2> flat;
    if (star(v, vfaces_[v], corners, ring, faces, closed)) {
        std::vector<V3> r(ring.size());
        for (size_t i = 0; i < r.size(); ++i) r[i] = base_pos(map_, ring[i]);
        if (flatten(base_pos(map_, v), r, closed, flat))
            for (size_t i = 0; i < faces.size(); ++i) {
                const std::array<uint32_t, 3> c = corners(faces[i]);
                std::array<V2, 3> k;
                for (int m = 0; m < 3; ++m)
                    k[size_t(m)] = c[size_t(m)] == v ? V2{0, 0} : c[size_t(m)] == ring[i] ? flat[i] : flat[(i + 1) % ring.size()];
                ch.faces.push_back(faces[i]);
                ch.corners.push_back(k);
            }
    }
    fill(ch, at_vertex_[v]);
    return ch;
}

size_t MapLocator::find(const Chart &ch, const V2 &q, double l_out[3], bool nearest) const {
    if (!ch.bins) return ch.tri.size();
    const int x = int(std::floor((q.x - ch.lo[0]) / ch.cell)), y = int(std::floor((q.y - ch.lo[1]) / ch.cell));
    double best_min = -1e300;
    size_t best_t = ch.tri.size();
    auto scan = [&](int bx, int by) {
        if (bx < 0 || by < 0 || bx >= ch.bins || by >= ch.bins) return;
        const size_t b = size_t(by) * size_t(ch.bins) + size_t(bx);
        for (uint32_t i = ch.bin_start[b]; i < ch.bin_start[b + 1]; ++i) {
            const uint32_t t = ch.bin_tri[i];
            double l[3];
            weights_in(ch.tri[t][0], ch.tri[t][1], ch.tri[t][2], ch.tri_area[t], q, l);
            const double mn = std::min(l[0], std::min(l[1], l[2]));
            if (mn > best_min) {
                best_min = mn;
                best_t = t;
                std::copy(l, l + 3, l_out);
            }
        }
    };
    scan(x, y);
    // Where folded input faces leave a gap, the nearest face of the bins
    // around, clamped to it (if asked for).
    if (nearest && best_min < -1e-7)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx)
                if (dx || dy) scan(x + dx, y + dy);
    return best_t == ch.tri.size() || best_min < (nearest ? -0.25 : -1e-7) ? ch.tri.size() : best_t;
}

bool MapLocator::point(const MapPoint &p, double out[3], uint32_t *face, bool nearest) const {
    // The home charts that may hold p: its face's, and its corners' stars.
    const uint32_t *fc = &map_.base.indices[3 * size_t(p.face)];
    const Chart *charts[4] = {&face_chart(p.face), &vertex_chart(fc[0]), &vertex_chart(fc[1]), &vertex_chart(fc[2])};
    double best_l[3] = {0, 0, 0}, best_min = -1e300;
    uint32_t best_face = 0;
    bool any = false;
    for (const Chart *ch : charts) {
        V2 q;
        double l[3];
        if (!to_chart(*ch, p, q)) continue;
        const size_t t = find(*ch, q, l, nearest);
        if (t == ch->tri.size()) continue;
        const double mn = std::min(l[0], std::min(l[1], l[2]));
        if (!any || mn > best_min) {
            any = true;
            best_min = mn;
            best_face = ch->tri_face[t];
            std::copy(l, l + 3, best_l);
        }
    }
    if (!any) return false;
    // Inside a face: clamp rounding away. In a gap (nearest): extend the
    // nearest face's plane instead, so that points across the gap stay
    // apart and in order.
    double sum = 0;
    if (best_min >= -1e-7)
        for (double &w : best_l) sum += (w = std::max(0.0, w));
    else
        sum = best_l[0] + best_l[1] + best_l[2];
    const uint32_t *ti = &input_.indices[3 * size_t(best_face)];
    for (int a = 0; a < 3; ++a) {
        out[a] = 0;
        for (int c = 0; c < 3; ++c) out[a] += best_l[c] / sum * double(input_.positions[3 * size_t(ti[c]) + size_t(a)]);
    }
    if (face) *face = best_face;
    return true;
}

void MapLocator::locate(uint32_t f, const std::vector<std::array<double, 3>> &bary, std::vector<double> &out,
                        std::vector<uint8_t> &found) const {
    const uint32_t *fc = &map_.base.indices[3 * size_t(f)];
    out.assign(3 * bary.size(), 0.0);
    found.assign(bary.size(), 0);
    for (size_t i = 0; i < bary.size(); ++i) {
        MapPoint p;
        p.face = f;
        p.b = bary[i];
        found[i] = point(p, &out[3 * i], nullptr, false) || point(p, &out[3 * i], nullptr, true);
        if (!found[i])
            for (int a = 0; a < 3; ++a) {
                out[3 * i + size_t(a)] = 0;
                for (int c = 0; c < 3; ++c)
                    out[3 * i + size_t(a)] += bary[i][size_t(c)] * double(map_.base.positions[3 * size_t(fc[c]) + size_t(a)]);
            }
    }
}

}  // namespace srm
