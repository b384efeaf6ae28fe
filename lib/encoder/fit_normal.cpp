// fit_normal.cpp - normal-mesh placement: each new vertex to where the
// normal through its butterfly prediction meets the surface.
#include "fitter.hpp"
#include "parallel.hpp"

#include <algorithm>
#include <cmath>

namespace srm {
namespace fit {

// A level's vertices move one colour at a time: a greedy colouring of the
// level's vertices in edge order (no two neighbours alike), and within a
// colour in edge order. A move reads only its own and its neighbours'
// positions (the coarser ones stay put during the level), so the vertices of
// one colour move independently, on up to `threads` threads, and the result
// is the same for any count.
void Fitter::place_normal(uint32_t first_level) {
    uint32_t L = 0;
    while ((1u << L) < n) ++L;
    const int threads = options ? options->threads : 1;
    locator.build_charts(threads);
    std::vector<int32_t> gpos(3 * size_t(V));
    auto placed = [&](uint32_t l) {
        if (options && options->progress) options->progress(options->progress_ctx, "placing", l, L);
    };
    constexpr size_t kBlock = 256;
    placed(0);
    for (uint32_t l = 1; l < first_level && l <= L; ++l) placed(l);
    for (uint32_t l = first_level; l <= L; ++l) {
        for (size_t i = 0; i < gpos.size(); ++i)
            gpos[i] = int32_t(std::floor((x[i] - grid.origin[i % 3]) / step + 0.5));
        std::vector<EdgeItem> items;
        srm_for_each_edge(&topo, n, 1u << (L - l + 1),
                          [](void *ctx, const srm_pt *p, const srm_pt *q, uint32_t vid) {
                              static_cast<std::vector<EdgeItem> *>(ctx)->push_back({*p, *q, vid});
                          },
                          &items);
        const int32_t h = int32_t(1u << (L - l));
        // Parents' midpoints first: the start of every vertex of the level
        // (each from its coarser parents alone).
        parallel_for(threads, (items.size() + kBlock - 1) / kBlock, [&](size_t b) {
            for (size_t i = b * kBlock; i < std::min(items.size(), (b + 1) * kBlock); ++i) {
                const EdgeItem &it = items[i];
                const uint32_t pq[2] = {srm_pt_vid(&topo, n, &it.p), srm_pt_vid(&topo, n, &it.q)};
                const uint32_t F = frame_face[it.p.f];
                const Chart *ch = common_chart(pq, 2, F);
                V2 a, b2;
                MapPoint mp;
                double X[3];
                if (!ch || !in_chart_from(*ch, pq[0], F, a) || !in_chart_from(*ch, pq[1], F, b2)) continue;
                const V2 mid = {0.5 * (a.x + b2.x), 0.5 * (a.y + b2.y)};
                if (!locator.from_chart(*ch, mid, mp) || !surface_at(*ch, mid, X)) continue;
                param[it.vid] = mp;
                std::copy(X, X + 3, &x[3 * size_t(it.vid)]);
            }
        });
        // The colouring: neighbours of the level through the rings.
        std::vector<int32_t> item_of(V, -1);
        for (size_t i = 0; i < items.size(); ++i) item_of[items[i].vid] = int32_t(i);
        std::vector<std::vector<uint32_t>> nb(items.size());
        for (size_t i = 0; i < items.size(); ++i) {
            uint32_t ring[6];
            if (!level_ring(items[i], h, ring)) continue;
            for (uint32_t r : ring) {
                const int32_t j = item_of[r];
                if (j < 0 || size_t(j) == i) continue;
                nb[i].push_back(uint32_t(j));
                nb[size_t(j)].push_back(uint32_t(i));
            }
        }
        std::vector<uint8_t> colour(items.size(), 0);
        uint32_t colours = 0;
        for (size_t i = 0; i < items.size(); ++i) {
            uint64_t used = 0;  // a vertex has at most 6 neighbours of its level
            for (uint32_t j : nb[i])
                if (j < i) used |= uint64_t(1) << colour[j];
            uint8_t c = 0;
            while (used >> c & 1) ++c;
            colour[i] = c;
            colours = std::max(colours, uint32_t(c) + 1);
        }
        std::vector<uint8_t> moved(items.size(), 0);
        std::vector<uint32_t> these;
        for (uint32_t c = 0; c < colours; ++c) {
            these.clear();
            for (size_t i = 0; i < items.size(); ++i)
                if (colour[i] == c && !(*plain)[frame_face[items[i].p.f]]) these.push_back(uint32_t(i));
            parallel_for(threads, (these.size() + kBlock - 1) / kBlock, [&](size_t b) {
                for (size_t k = b * kBlock; k < std::min(these.size(), (b + 1) * kBlock); ++k)
                    moved[these[k]] = move_to_normal(items[these[k]], h, gpos);
            });
        }
        for (uint8_t m : moved) stats.normal_moves += m;
        placed(l);
    }
}

bool Fitter::level_ring(const EdgeItem &it, int32_t h, uint32_t ring[6]) const {
    const int dir = srm_pt_dir(&it.p, &it.q, 2 * h);
    if (dir < 0) return false;
    srm_pt m = it.p;
    srm_pt_step(&m, dir, h);
    for (int k = 0; k < 6; ++k) {
        srm_pt r = m;
        srm_pt_step(&r, dir + k, h);
        if (!srm_pt_normalize(&topo, &r)) return false;
        ring[k] = srm_pt_vid(&topo, n, &r);
    }
    return true;
}

bool Fitter::move_to_normal(const EdgeItem &it, int32_t h, const std::vector<int32_t> &gpos) {
    if (on_crease[it.vid]) return false;  // the map keeps it on the crease line
    const int32_t sp = 2 * h;
    const int dir = srm_pt_dir(&it.p, &it.q, sp);
    // The level's neighbours of the new vertex, counter-clockwise,
    // and the coarse triangles on either side of its edge.
    uint32_t ring[6];
    if (!level_ring(it, h, ring)) return false;  // on the boundary: it stays at the midpoint
    srm_pt ol = it.p, orr = it.p;
    srm_pt_step(&ol, dir + 1, sp);
    srm_pt_step(&orr, dir + 5, sp);
    if (!srm_pt_normalize(&topo, &ol) || !srm_pt_normalize(&topo, &orr)) return false;
    const uint32_t vp = srm_pt_vid(&topo, n, &it.p), vq = srm_pt_vid(&topo, n, &it.q),
                   vl = srm_pt_vid(&topo, n, &ol), vr = srm_pt_vid(&topo, n, &orr);
    uint32_t vs[7] = {it.vid, ring[0], ring[1], ring[2], ring[3], ring[4], ring[5]};
    const uint32_t F = frame_face[it.p.f];
    const Chart *ch = common_chart(vs, 7, F);
    if (!ch) return false;
    V2 w, k2[6];
    in_chart_from(*ch, it.vid, F, w);
    for (int k = 0; k < 6; ++k) in_chart_from(*ch, ring[k], F, k2[k]);
    double area0[6];
    for (int k = 0; k < 6; ++k) area0[k] = orient(w, k2[k], k2[(k + 1) % 6]);
    // In the parameter domain the level's triangles around it keep
    // their orientation and 30 % of their area, and it keeps half
    // its distance to each neighbour: finer levels start from
    // these triangles' midpoints.
    const V2 w0 = w;
    auto valid = [&](const V2 &c) {
        for (int k = 0; k < 6; ++k) {
            if (!(orient(c, k2[k], k2[(k + 1) % 6]) > 0.3 * std::max(0.0, area0[k]))) return false;
            if (std::hypot(c.x - k2[k].x, c.y - k2[k].y) < 0.5 * std::hypot(w0.x - k2[k].x, w0.y - k2[k].y)) return false;
        }
        return true;
    };
    int32_t pred[3];
    srm_predict(&topo, n, gpos.data(), &it.p, &it.q, pred);
    const V3 P = {grid.origin[0] + pred[0] * step, grid.origin[1] + pred[1] * step, grid.origin[2] + pred[2] * step};
    auto at = [&](uint32_t v) { return V3{x[3 * size_t(v)], x[3 * size_t(v) + 1], x[3 * size_t(v) + 2]}; };
    const V3 A = at(vp), B = at(vq), C = at(vl), D = at(vr);
    const V3 e = {B[0] - A[0], B[1] - A[1], B[2] - A[2]};
    const V3 cl = {C[0] - A[0], C[1] - A[1], C[2] - A[2]}, dr = {D[0] - A[0], D[1] - A[1], D[2] - A[2]};
    V3 N = {e[1] * cl[2] - e[2] * cl[1] + dr[1] * e[2] - dr[2] * e[1],
            e[2] * cl[0] - e[0] * cl[2] + dr[2] * e[0] - dr[0] * e[2],
            e[0] * cl[1] - e[1] * cl[0] + dr[0] * e[1] - dr[1] * e[0]};
    const double nl = std::sqrt(N[0] * N[0] + N[1] * N[1] + N[2] * N[2]);
    if (!(nl > 0) || !valid(w)) return false;
    for (double &c : N) c /= nl;
    // Tangential offset from the prediction, and a little of the
    // normal one so that the search has one minimum.
    auto residual = [&](const double X[3], double r[3]) {
        const double d[3] = {X[0] - P[0], X[1] - P[1], X[2] - P[2]};
        const double dn = d[0] * N[0] + d[1] * N[1] + d[2] * N[2];
        for (int c = 0; c < 3; ++c) r[c] = d[c] - 0.9 * dn * N[c];
    };
    auto cost = [&](const double r[3]) { return r[0] * r[0] + r[1] * r[1] + r[2] * r[2]; };
    double X[3], r[3];
    uint32_t xface;
    if (!surface_at(*ch, w, X, &xface)) return false;
    residual(X, r);
    double now = cost(r);
    // In space, the level's triangles around it keep to the surface:
    // no more of them than at the start turn 80 degrees or more from
    // the input face under it, and none shrinks below a third.
    auto faces = [&](const double Y[3], uint32_t yface, double *area, int *bad) {
        const double *sn = &input_normal[3 * size_t(yface)];
        *bad = 0;
        for (int k = 0; k < 6; ++k) {
            const double *B = &x[3 * size_t(ring[k])], *C = &x[3 * size_t(ring[(k + 1) % 6])];
            const double u[3] = {B[0] - Y[0], B[1] - Y[1], B[2] - Y[2]}, v[3] = {C[0] - Y[0], C[1] - Y[1], C[2] - Y[2]};
            const double t[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
            area[k] = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
            *bad += !(t[0] * sn[0] + t[1] * sn[1] + t[2] * sn[2] > 0.17 * area[k]);
        }
    };
    double area_start[6], area_c[6];
    int bad_start, bad_c;
    faces(X, xface, area_start, &bad_start);
    // And the midpoints of its edges to the level's neighbours get no
    // further from the surface than at the start near a crease of the
    // input (faces at 30 degrees or more) or where its faces are large at
    // the level's scale (twice its triangles or more): there the
    // normal's point would cut the corner (and lose the exact fit of a
    // mesh whose base is its own faces). Elsewhere the surface is smooth
    // at the level's scale and they may go where the normal says.
    double mean_area = 0;
    for (double a : area_start) mean_area += a / 6;
    bool sharp = near_crease[xface] || input_area2[xface] >= 2 * mean_area;
    const double edge_start = midpoint_error(ring, 6, X, &sharp) * (1 + 1e-9);
    // Never further from the prediction than the midpoint is:
    // the wavelet does not grow, and the search does not cross
    // to another sheet of the surface.
    auto dist2 = [&](const double Y[3]) {
        return (Y[0] - P[0]) * (Y[0] - P[0]) + (Y[1] - P[1]) * (Y[1] - P[1]) + (Y[2] - P[2]) * (Y[2] - P[2]);
    };
    const double start2 = dist2(X);
    V2 pa, pb;
    in_chart_from(*ch, vp, F, pa);
    in_chart_from(*ch, vq, F, pb);
    const double dstep = 0.05 * std::hypot(pb.x - pa.x, pb.y - pa.y);
    bool moved = false;
    for (int iter = 0; iter < 4 && dstep > 0; ++iter) {
        // Gauss-Newton on the residual, derivatives by differences.
        double Xu[3], Xv[3], ru[3], rv[3];
        if (!surface_at(*ch, {w.x + dstep, w.y}, Xu) || !surface_at(*ch, {w.x, w.y + dstep}, Xv)) break;
        residual(Xu, ru);
        residual(Xv, rv);
        double ju[3], jv[3];
        for (int c = 0; c < 3; ++c) ju[c] = (ru[c] - r[c]) / dstep, jv[c] = (rv[c] - r[c]) / dstep;
        const double a11 = ju[0] * ju[0] + ju[1] * ju[1] + ju[2] * ju[2], a12 = ju[0] * jv[0] + ju[1] * jv[1] + ju[2] * jv[2],
                     a22 = jv[0] * jv[0] + jv[1] * jv[1] + jv[2] * jv[2];
        const double b1 = -(ju[0] * r[0] + ju[1] * r[1] + ju[2] * r[2]), b2 = -(jv[0] * r[0] + jv[1] * r[1] + jv[2] * r[2]);
        const double det = a11 * a22 - a12 * a12;
        if (!(det > 1e-12 * (a11 * a22) && det > 0)) break;
        const V2 delta = {(b1 * a22 - b2 * a12) / det, (a11 * b2 - a12 * b1) / det};
        bool better = false;
        for (double s : {1.0, 0.5, 0.25}) {
            const V2 c = {w.x + s * delta.x, w.y + s * delta.y};
            double Xc[3], rc[3];
            uint32_t cface;
            if (!valid(c) || !surface_at(*ch, c, Xc, &cface) || dist2(Xc) > start2) continue;
            faces(Xc, cface, area_c, &bad_c);
            bool shrinks = bad_c > bad_start;
            for (int k = 0; k < 6; ++k) shrinks = shrinks || area_c[k] < area_start[k] / 3;
            if (shrinks) continue;
            residual(Xc, rc);
            if (!(cost(rc) < now)) continue;
            bool sharp_c = sharp || near_crease[cface];
            const double e = midpoint_error(ring, 6, Xc, &sharp_c, edge_start);
            if (sharp_c && e > edge_start) continue;
            w = c;
            now = cost(rc);
            std::copy(Xc, Xc + 3, X);
            std::copy(rc, rc + 3, r);
            better = moved = true;
            break;
        }
        if (!better) break;
    }
    MapPoint mp;
    if (!moved || !locator.from_chart(*ch, w, mp)) return false;
    param[it.vid] = mp;
    std::copy(X, X + 3, &x[3 * size_t(it.vid)]);
    return true;
}

}  // namespace fit
}  // namespace srm
