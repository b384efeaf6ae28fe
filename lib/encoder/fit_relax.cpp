// fit_relax.cpp - relaxation in the parameter domain (off by default).
#include "fitter.hpp"

#include <algorithm>
#include <cmath>

namespace srm {
namespace fit {

bool Fitter::relax_vertex(uint32_t v) {
    if (on_crease[v]) return false;
    Neighbourhood nb;
    if (!neighbourhood(v, nb)) return false;
    V2 pc = {0, 0};
    double c[3] = {0, 0, 0};
    const uint32_t na = adj_start[v + 1] - adj_start[v];
    if (!na) return false;
    for (uint32_t i = adj_start[v]; i < adj_start[v + 1]; ++i) {
        V2 w;
        if (!in_chart(*nb.chart, adj[i], w)) return false;
        pc.x += w.x / na, pc.y += w.y / na;
        for (int a = 0; a < 3; ++a) c[a] += x[3 * size_t(adj[i]) + size_t(a)] / na;
    }
    const double *now = &x[3 * size_t(v)];
    auto dist2 = [&](const double *X) {
        return (X[0] - c[0]) * (X[0] - c[0]) + (X[1] - c[1]) * (X[1] - c[1]) + (X[2] - c[2]) * (X[2] - c[2]);
    };
    int now_flips;
    if (badness_at(v, nb, nb.u, now, vnormal[v], &now_flips) < 0) return false;
    double best = dist2(now), best_x[3];
    V2 best_w;
    V3 best_n;
    bool found = false;
    for (double s : {1.0, 0.5, 0.25}) {
        const V2 w = {nb.u.x + s * (pc.x - nb.u.x), nb.u.y + s * (pc.y - nb.u.y)};
        double X[3];
        uint32_t face;
        if (!surface_at(*nb.chart, w, X, &face)) continue;
        const V3 nv = normal_at(X, face);
        int flips;
        if (badness_at(v, nb, w, X, nv, &flips) < 0 || flips > now_flips) continue;
        const double d = dist2(X);
        if (d < best) {
            best = d;
            best_w = w;
            best_n = nv;
            std::copy(X, X + 3, best_x);
            found = true;
        }
    }
    // Kept only where the edges around v do not leave the surface more:
    // on a crease or a flat face the map's best point can pull a
    // vertex off the line that carries the shape.
    if (!found) return false;
    const double e_new = midpoint_error(v, best_x);
    if (e_new > tolerance2 * na && e_new > midpoint_error(v, now) * (1 + 1e-9)) return false;
    MapPoint np;
    if (!locator.from_chart(*nb.chart, best_w, np)) return false;
    param[v] = np;
    vnormal[v] = best_n;
    std::copy(best_x, best_x + 3, &x[3 * size_t(v)]);
    return true;
}

}  // namespace fit
}  // namespace srm
