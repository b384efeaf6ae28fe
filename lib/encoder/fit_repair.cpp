// fit_repair.cpp - the repair of lattice faces turned against the surface
// they stand for: moves in the parameter domain, and base rings laid out
// again.
#include "fitter.hpp"

#include <algorithm>
#include <cmath>

namespace srm {
namespace fit {

double Fitter::badness_at(uint32_t v, const Neighbourhood &nb, const V2 &w, const double X[3], const V3 &nv,
                  int *flips) const {
    double bad = 0;
    *flips = 0;
    for (size_t i = 0; i < nb.tris.size(); ++i) {
        std::array<V2, 3> k2 = nb.flat[i];
        k2[size_t(nb.self[i])] = w;
        if (!(orient(k2[0], k2[1], k2[2]) > 0)) return -1;
        const V3 pn = patch_normal(nb.tris[i], v, &nv);
        V3 P[3];
        for (int j = 0; j < 3; ++j) {
            const uint32_t q = tri[3 * size_t(nb.tris[i]) + size_t(j)];
            const double *src = q == v ? X : &x[3 * size_t(q)];
            P[j] = {src[0], src[1], src[2]};
        }
        const V3 e1 = {P[1][0] - P[0][0], P[1][1] - P[0][1], P[1][2] - P[0][2]};
        const V3 e2 = {P[2][0] - P[0][0], P[2][1] - P[0][1], P[2][2] - P[0][2]};
        const V3 nrm = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        const double l = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
        const double pl = std::sqrt(pn[0] * pn[0] + pn[1] * pn[1] + pn[2] * pn[2]);
        // A sliver (below a hundredth of the mean area around v now)
        // counts as turned over: its normal means nothing.
        const double cosine = l > 0.01 * nb.mean_area2 && pl > 0
                                  ? (nrm[0] * pn[0] + nrm[1] * pn[1] + nrm[2] * pn[2]) / (l * pl)
                                  : -1;
        if (cosine <= 0) ++*flips;
        bad += std::max(0.0, 0.25 - cosine);
    }
    return bad;
}

bool Fitter::unflip_vertex(uint32_t v) {
    if (on_crease[v]) return false;
    Neighbourhood nb;
    if (!neighbourhood(v, nb)) return false;
    int now_flips;
    const double now = badness_at(v, nb, nb.u, &x[3 * size_t(v)], vnormal[v], &now_flips);
    if (now <= 0) return false;
    std::vector<V2> ring;
    V2 c = {0, 0};
    for (uint32_t i = adj_start[v]; i < adj_start[v + 1]; ++i) {
        V2 w;
        if (!in_chart(*nb.chart, adj[i], w)) return false;
        ring.push_back(w);
        c.x += w.x, c.y += w.y;
    }
    c.x /= double(ring.size()), c.y /= double(ring.size());
    std::vector<V2> tries;
    for (double s : {1.0, 0.5, 0.25}) tries.push_back({nb.u.x + s * (c.x - nb.u.x), nb.u.y + s * (c.y - nb.u.y)});
    for (const V2 &w : ring)
        for (double s : {0.5, 0.25}) tries.push_back({nb.u.x + s * (w.x - nb.u.x), nb.u.y + s * (w.y - nb.u.y)});
    // And a grid over the ring's bounding box, for what no straight
    // move reaches.
    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    for (const V2 &w : ring) {
        lo[0] = std::min(lo[0], w.x), lo[1] = std::min(lo[1], w.y);
        hi[0] = std::max(hi[0], w.x), hi[1] = std::max(hi[1], w.y);
    }
    const int G = 12;
    for (int i = 1; i < G; ++i)
        for (int j = 1; j < G; ++j)
            tries.push_back({lo[0] + (hi[0] - lo[0]) * i / G, lo[1] + (hi[1] - lo[1]) * j / G});
    double best = now;
    V2 best_w;
    double best_x[3];
    V3 best_n = vnormal[v];
    for (const V2 &w : tries) {
        double X[3];
        uint32_t face;
        int flips;
        if (!surface_at(*nb.chart, w, X, &face)) continue;
        const V3 nv = {input_normal[3 * size_t(face)], input_normal[3 * size_t(face) + 1], input_normal[3 * size_t(face) + 2]};
        const double b = badness_at(v, nb, w, X, nv, &flips);
        if (b >= 0 && b < best - 1e-9 && flips <= now_flips) {
            best = b;
            best_w = w;
            best_n = nv;
            std::copy(X, X + 3, best_x);
        }
    }
    MapPoint np;
    if (best == now || !locator.from_chart(*nb.chart, best_w, np)) return false;
    param[v] = np;
    vnormal[v] = best_n;
    std::copy(best_x, best_x + 3, &x[3 * size_t(v)]);
    return true;
}

bool Fitter::relayout_ring(uint32_t b) {
    // The ring in cyclic order: triangle (b, p, q) gives the step p -> q.
    std::map<uint32_t, uint32_t> next;
    for (uint32_t i = tri_start[b]; i < tri_start[b + 1]; ++i) {
        const uint32_t t = tri_of[i];
        int j = 0;
        while (tri[3 * size_t(t) + size_t(j)] != b) ++j;
        next[tri[3 * size_t(t) + size_t((j + 1) % 3)]] = tri[3 * size_t(t) + size_t((j + 2) % 3)];
    }
    if (next.size() < 3 || on_boundary[b]) return false;
    std::vector<uint32_t> ring = {next.begin()->first};
    while (ring.size() <= next.size()) {
        const auto it = next.find(ring.back());
        if (it == next.end()) return false;
        if (it->second == ring.front()) break;
        ring.push_back(it->second);
    }
    if (ring.size() != next.size()) return false;
    for (uint32_t r : ring)
        if (r < V0 || on_boundary[r] || on_crease[r]) return false;
    const V3 &nb = vnormal[b];
    const double nl = std::sqrt(nb[0] * nb[0] + nb[1] * nb[1] + nb[2] * nb[2]);
    if (!(nl > 0)) return false;
    const V3 n = {nb[0] / nl, nb[1] / nl, nb[2] / nl};
    V3 t1, t2;
    tangent_frame(n, t1, t2);
    const double *c = &x[3 * size_t(b)];
    const size_t m = ring.size();
    const double two_pi = 2 * 3.14159265358979323846;
    std::vector<double> rho(m), height(m), phi(m);
    double sx = 0, sy = 0;
    for (size_t i = 0; i < m; ++i) {
        const double *q = &x[3 * size_t(ring[i])];
        const double d[3] = {q[0] - c[0], q[1] - c[1], q[2] - c[2]};
        const double u = d[0] * t1[0] + d[1] * t1[1] + d[2] * t1[2], w = d[0] * t2[0] + d[1] * t2[1] + d[2] * t2[2];
        height[i] = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
        rho[i] = std::sqrt(u * u + w * w);
        phi[i] = std::atan2(w, u);
        sx += std::cos(phi[i] - two_pi * double(i) / double(m));
        sy += std::sin(phi[i] - two_pi * double(i) / double(m));
    }
    const double theta0 = std::atan2(sy, sx);
    std::vector<uint32_t> faces;
    for (uint32_t r : ring)
        for (uint32_t i = tri_start[r]; i < tri_start[r + 1]; ++i) faces.push_back(tri_of[i]);
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    auto count = [&] {
        size_t k = 0;
        for (uint32_t t : faces) k += turned(t, UINT32_MAX, nullptr);
        return k;
    };
    const size_t before = count();
    std::vector<double> saved;
    for (uint32_t r : ring) saved.insert(saved.end(), &x[3 * size_t(r)], &x[3 * size_t(r)] + 3);
    for (size_t i = 0; i < m; ++i) {
        const double a = theta0 + two_pi * double(i) / double(m);
        for (int k = 0; k < 3; ++k)
            x[3 * size_t(ring[i]) + size_t(k)] =
                c[k] + rho[i] * (std::cos(a) * t1[size_t(k)] + std::sin(a) * t2[size_t(k)]) + height[i] * n[size_t(k)];
    }
    if (count() < before) return true;
    for (size_t i = 0; i < m; ++i) std::copy(&saved[3 * i], &saved[3 * i] + 3, &x[3 * size_t(ring[i])]);
    return false;
}

}  // namespace fit
}  // namespace srm
