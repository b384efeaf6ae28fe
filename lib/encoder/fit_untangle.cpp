// fit_untangle.cpp - the last resort for faces still turned after the
// repair: a short step off the surface.
#include "fitter.hpp"

#include <algorithm>
#include <cmath>

namespace srm {
namespace fit {

bool Fitter::untangle_vertex(uint32_t v) {
    if (on_crease[v]) return false;
    const double *now = &x[3 * size_t(v)];
    std::vector<std::array<double, 3>> steps;
    for (uint32_t i = tri_start[v]; i < tri_start[v + 1]; ++i) {
        const uint32_t t = tri_of[i];
        if (!turned(t, v, now)) continue;
        int j = 0;
        V3 P[3];
        for (int k = 0; k < 3; ++k) {
            const uint32_t q = tri[3 * size_t(t) + size_t(k)];
            if (q == v) j = k;
            P[k] = {x[3 * size_t(q)], x[3 * size_t(q) + 1], x[3 * size_t(q) + 2]};
        }
        const V3 pn = patch_normal(t);
        const V3 &A = P[(j + 2) % 3], &B = P[(j + 1) % 3];
        const V3 d = {A[0] - B[0], A[1] - B[1], A[2] - B[2]};
        // d/dP_j of ((P1 - P0) x (P2 - P0)) . pn is pn x (P_(j+2) - P_(j+1)).
        const V3 g = {pn[1] * d[2] - pn[2] * d[1], pn[2] * d[0] - pn[0] * d[2], pn[0] * d[1] - pn[1] * d[0]};
        const V3 e1 = {P[1][0] - P[0][0], P[1][1] - P[0][1], P[1][2] - P[0][2]};
        const V3 e2 = {P[2][0] - P[0][0], P[2][1] - P[0][1], P[2][2] - P[0][2]};
        const V3 nrm = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        const double gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        const double need = -(nrm[0] * pn[0] + nrm[1] * pn[1] + nrm[2] * pn[2]);
        if (gg > 0)
            for (double k : {1.5, 3.0, 6.0, 12.0}) {
                const double s = k * std::max(need, 1e-12 * gg) / gg;
                steps.push_back({s * g[0], s * g[1], s * g[2]});
            }
        break;
    }
    double c[3] = {0, 0, 0};
    const uint32_t na = adj_start[v + 1] - adj_start[v];
    for (uint32_t i = adj_start[v]; i < adj_start[v + 1]; ++i)
        for (int a = 0; a < 3; ++a) c[a] += x[3 * size_t(adj[i]) + size_t(a)] / na;
    if (na)
        for (double s : {0.1, 0.25, 0.5, 1.0}) steps.push_back({s * (c[0] - now[0]), s * (c[1] - now[1]), s * (c[2] - now[2])});
    // And a ring of steps in the tangent plane, out to the mean edge.
    const V3 &nv = vnormal[v];
    const double nl = std::sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
    double mean_edge = 0;
    for (uint32_t i = adj_start[v]; i < adj_start[v + 1]; ++i) {
        const double *q = &x[3 * size_t(adj[i])];
        mean_edge += std::sqrt((q[0] - now[0]) * (q[0] - now[0]) + (q[1] - now[1]) * (q[1] - now[1]) +
                               (q[2] - now[2]) * (q[2] - now[2])) / na;
    }
    if (nl > 0 && mean_edge > 0) {
        const V3 n = {nv[0] / nl, nv[1] / nl, nv[2] / nl};
        V3 t1, t2;
        tangent_frame(n, t1, t2);
        for (double r : {0.05, 0.15, 0.3, 0.5})
            for (int k = 0; k < 16; ++k) {
                const double a = 2 * 3.14159265358979 * k / 16, cs = r * mean_edge * std::cos(a), sn = r * mean_edge * std::sin(a);
                steps.push_back({cs * t1[0] + sn * t2[0], cs * t1[1] + sn * t2[1], cs * t1[2] + sn * t2[2]});
            }
    }
    // In a fold of several faces no single vertex turns all of them:
    // the step that leaves the fewest turned, if fewer than now.
    int before = 0;
    for (uint32_t i = tri_start[v]; i < tri_start[v + 1]; ++i) before += turned(tri_of[i], v, now);
    int best = before;
    double best_x[3];
    for (const auto &st : steps) {
        const double X[3] = {now[0] + st[0], now[1] + st[1], now[2] + st[2]};
        int after = 0;
        for (uint32_t i = tri_start[v]; i < tri_start[v + 1]; ++i) after += turned(tri_of[i], v, X);
        if (after < best) {
            best = after;
            std::copy(X, X + 3, best_x);
            if (!after) break;
        }
    }
    if (best == before) return false;
    std::copy(best_x, best_x + 3, &x[3 * size_t(v)]);
    return true;
}

}  // namespace fit
}  // namespace srm
