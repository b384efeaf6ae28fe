// remesh.cpp - fitting the semi-regular mesh to the input surface.
//
// Every vertex of the semi-regular mesh is a point of a base face, and the
// surface map of the simplification (parameterize.hpp) sends it to the
// input surface. The decoded base mesh is the map's base mesh renumbered by
// Draco, so its vertices are matched to the map's by position first.
//
// The vertices are then placed level by level as in normal meshes (Guskov
// et al. 2000): each new vertex moves from its parents' midpoint in the
// parameter domain to where the surface meets the normal through its
// butterfly prediction, so that its wavelet lies across the surface, where
// it carries shape, rather than along it (fit_normal.cpp); near input
// creases the move may not take its edges further from the surface. Where
// that leaves faces turned over, the base faces there are placed again at
// midpoints.
//
// Relaxation (off by default: it undoes the normal placement and makes the
// files larger) evens out the map's stretch in the parameter domain: each
// vertex moves towards the centroid of its neighbours there, to where the
// map sends it closest to the centroid of their surface points, as long as
// no lattice triangle around it turns over in the parameter plane, no more
// face against the surface, and the midpoints of its edges stay near the
// surface (within half the fidelity target, or no further than before: on
// creases and flat faces the even spread would cut corners).
//
// The stages work on one fit's state (fitter.hpp), each in a file of its
// own; this file runs them in order and retries where faces stay turned.
#include "remesh.hpp"

#include "fitter.hpp"
#include "reach.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "parameterize.hpp"

namespace srm {
using fit::Fitter;
using fit::V3;

std::vector<uint8_t> faces_near_creases(const Mesh &in, const std::vector<double> &unit_normals, bool by_edge) {
    // An edge whose faces turn by 30 degrees or more is a crease.
    std::unordered_map<uint64_t, uint32_t> half;
    for (size_t f = 0; f < in.num_faces(); ++f)
        for (int j = 0; j < 3; ++j)
            half[uint64_t(in.indices[3 * f + size_t(j)]) << 32 | in.indices[3 * f + size_t((j + 1) % 3)]] = uint32_t(f);
    std::vector<uint8_t> sharp(in.num_vertices(), 0), near(in.num_faces(), 0);
    for (const auto &e : half) {
        const auto t = half.find(e.first << 32 | e.first >> 32);
        if (t == half.end()) continue;
        const double *a = &unit_normals[3 * size_t(e.second)], *b = &unit_normals[3 * size_t(t->second)];
        if (!(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] < 0.866)) continue;
        sharp[e.first >> 32] = sharp[e.first & 0xffffffffu] = 1;
        near[e.second] = near[t->second] = 1;
    }
    if (!by_edge)
        for (size_t f = 0; f < in.num_faces(); ++f)
            for (int j = 0; j < 3; ++j) near[f] = near[f] || sharp[in.indices[3 * f + size_t(j)]];
    return near;
}

std::vector<double> face_unit_normals(const Mesh &in) {
    std::vector<double> out(3 * in.num_faces(), 0.0);
    for (size_t f = 0; f < in.num_faces(); ++f) {
        const float *P[3];
        for (int j = 0; j < 3; ++j) P[j] = &in.positions[3 * size_t(in.indices[3 * f + size_t(j)])];
        const double e1[3] = {double(P[1][0]) - P[0][0], double(P[1][1]) - P[0][1], double(P[1][2]) - P[0][2]};
        const double e2[3] = {double(P[2][0]) - P[0][0], double(P[2][1]) - P[0][1], double(P[2][2]) - P[0][2]};
        const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int a = 0; a < 3; ++a) out[3 * f + size_t(a)] = l > 0 ? n[a] / l : 0;
    }
    return out;
}

namespace {

// One fit; `plain` marks the map's base faces whose vertices stay at their
// parents' midpoints. Sets `near_flips` to the base faces around the faces
// still turned over at the end (empty if none is).
FitResult fit_once(const srm_topo &topo, uint32_t levels, const int32_t *base_grid, const srm_grid &grid,
                   const Mesh &input, const SurfaceIndex &surface, const SurfaceMap &map, const FitOptions &o,
                   const std::vector<uint8_t> &plain, std::vector<uint32_t> &near_flips, const Placement *from,
                   Placement *placed) {
    Fitter f(topo, levels, input, surface, map, grid);
    f.plain = &plain;
    f.options = &o;
    f.V = srm_lattice_vertex_count(&topo, f.n);
    if (f.V == 0) throw Error("the semi-regular mesh would have more than 2^31 vertices; use fewer levels");
    f.x.assign(3 * size_t(f.V), 0.0);
    f.param.assign(f.V, MapPoint());
    for (uint32_t v = 0; v < f.V0; ++v)
        for (int c = 0; c < 3; ++c) f.x[3 * v + c] = grid.origin[c] + double(base_grid[3 * v + c]) * f.step;
    f.match_base();
    // Base vertices sit at their input positions (the decoded ones are
    // these, quantized); the rest go through the map.
    for (uint32_t v = 0; v < f.V0; ++v)
        for (int c = 0; c < 3; ++c) f.x[3 * v + c] = map.base.positions[3 * f.to_map[v] + c];
    f.place();
    f.normals_of(input);
    f.tolerance2 = o.relax_tolerance * o.relax_tolerance;
    if (o.normal_placement) {
        uint32_t first = 1;
        if (from && from->levels < levels && from->x.size() == 3 * size_t(srm_lattice_vertex_count(&topo, 1u << from->levels))) {
            // Every vertex of the coarser lattice, at its place in this one.
            const uint32_t nc = 1u << from->levels, up = f.n / nc;
            for (uint32_t fd = 0; fd < topo.num_faces; ++fd)
                for (int32_t b0 = 0; b0 <= int32_t(nc); ++b0)
                    for (int32_t b1 = 0; b0 + b1 <= int32_t(nc); ++b1) {
                        const srm_pt pc = {fd, {b0, b1, int32_t(nc) - b0 - b1}};
                        const srm_pt p = {fd, {b0 * int32_t(up), b1 * int32_t(up), (int32_t(nc) - b0 - b1) * int32_t(up)}};
                        const uint32_t vc = srm_pt_vid(&topo, nc, &pc), v = srm_pt_vid(&topo, f.n, &p);
                        if (v < f.V0) continue;
                        std::copy(&from->x[3 * size_t(vc)], &from->x[3 * size_t(vc)] + 3, &f.x[3 * size_t(v)]);
                        f.param[v] = from->param[vc];
                    }
            f.stats.normal_moves = from->normal_moves;
            first = from->levels + 1;
        }
        f.place_normal(first);
    }
    if (placed) {
        placed->levels = levels;
        placed->x = f.x;
        placed->param = f.param;
        placed->normal_moves = f.stats.normal_moves;
    }
    // Untangle: vertices of triangles that face against the surface move
    // until none does or no move helps.
    f.build_adjacency();
    f.vertex_normals(input);
    for (int pass = 0; pass < o.relax_passes; ++pass) {
        size_t moved = 0;
        for (uint32_t v = f.V0; v < f.V; ++v)
            if (!f.on_boundary[v] && f.relax_vertex(v)) ++moved;
        f.stats.relaxed += moved;
        if (!moved) break;
    }
    std::vector<uint8_t> repaired(f.V, 0);
    for (int pass = 0; pass < o.repair_passes; ++pass) {
        const std::vector<double> sf = f.stands_for();
        std::vector<uint32_t> bad;
        for (size_t t = 0; t < sf.size() / 3; ++t) {
            V3 P[3];
            for (int j = 0; j < 3; ++j)
                for (int a = 0; a < 3; ++a) P[j][a] = f.x[3 * size_t(f.tri[3 * t + j]) + a];
            const V3 e1 = {P[1][0] - P[0][0], P[1][1] - P[0][1], P[1][2] - P[0][2]};
            const V3 e2 = {P[2][0] - P[0][0], P[2][1] - P[0][1], P[2][2] - P[0][2]};
            const V3 nrm = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
            const double *in = &sf[3 * t];
            if ((in[0] != 0 || in[1] != 0 || in[2] != 0) && nrm[0] * in[0] + nrm[1] * in[1] + nrm[2] * in[2] <= 0)
                for (int j = 0; j < 3; ++j) bad.push_back(f.tri[3 * t + j]);
        }
        std::sort(bad.begin(), bad.end());
        bad.erase(std::unique(bad.begin(), bad.end()), bad.end());
        size_t moved = 0;
        for (uint32_t v : bad)
            if (v >= f.V0 && !f.on_boundary[v] && f.unflip_vertex(v)) {
                ++moved;
                repaired[v] = 1;
            }
        f.stats.moved += moved;
        if (o.progress) o.progress(o.progress_ctx, "repair pass", uint32_t(pass + 1), uint32_t(o.repair_passes));
        if (!moved) break;
    }
    // The repair moves through the map's charts, and a chart point in a gap
    // between its triangles (a thin part flattened apart) lies on the
    // nearest one's plane, off the surface: on bunny one vertex of an ear
    // 0.0004 off, the Hausdorff distance of the whole file (55.9 dB, where
    // its next farthest vertex is at 63.5). So each vertex the repair moved
    // that lies off the surface by more than the relaxation's tolerance goes
    // to its nearest surface point, or the largest part of the way in
    // eighths, where that turns no more faces around it than it had.
    for (uint32_t v = f.V0; v < f.V; ++v) {
        if (!repaired[v] || f.on_crease[v] || f.on_boundary[v]) continue;
        double *now = &f.x[3 * size_t(v)];
        const SurfaceIndex::Hit h = surface.closest(now);
        if (!(h.dist2 > f.tolerance2)) continue;
        auto turned_around = [&](const double X[3]) {
            int n = 0;
            for (uint32_t i = f.tri_start[v]; i < f.tri_start[v + 1]; ++i) n += f.turned(f.tri_of[i], v, X);
            return n;
        };
        const int before = turned_around(now);
        for (int e = 8; e > 0; --e) {
            const double s = e / 8.0;
            const double X[3] = {now[0] + s * (h.point[0] - now[0]), now[1] + s * (h.point[1] - now[1]),
                                 now[2] + s * (h.point[2] - now[2])};
            if (turned_around(X) <= before) {
                std::copy(X, X + 3, now);
                ++f.stats.returned;
                break;
            }
        }
    }
    // The last resorts, in rounds while they still turn faces right: moves
    // of one vertex, rings of base vertices laid out again, smoothing
    // around folds (each can leave a fold the others undo).
    for (int round = 0; round < 4; ++round) {
        const size_t untangled = f.stats.untangled;
        for (int pass = 0; pass < 10; ++pass) {
            size_t moved = 0;
            const std::vector<uint32_t> bad = f.turned_corners();
            for (uint32_t v : bad)
                if (v >= f.V0 && f.untangle_vertex(v)) ++moved;
            f.stats.untangled += moved;
            if (!moved) break;
        }
        // Folds at base vertices: their rings laid out again.
        for (uint32_t v : f.turned_corners())
            if (v < f.V0 && f.relayout_ring(v)) f.stats.untangled += f.tri_start[v + 1] - f.tri_start[v];
        // Folds no single vertex undoes: smooth the vertices around what is
        // still turned (one, two or three rings; base vertices fixed) in
        // space, up to 20 half steps towards their neighbours' centroid, and
        // keep the state that leaves the fewest turned faces.
        for (int pass = 0; pass < 3; ++pass) {
            const std::vector<uint32_t> seed = f.turned_corners();
            if (seed.empty()) break;
            long best_gain = 0;
            std::vector<uint32_t> best_region;
            std::vector<double> best_x;
            std::vector<uint32_t> region = seed;
            for (int ring = 1; ring <= 3; ++ring) {
                const size_t n0 = region.size();
                for (size_t i = 0; i < n0; ++i)
                    for (uint32_t a = f.adj_start[region[i]]; a < f.adj_start[region[i] + 1]; ++a) region.push_back(f.adj[a]);
                std::sort(region.begin(), region.end());
                region.erase(std::unique(region.begin(), region.end()), region.end());
                std::vector<uint32_t> faces;
                for (uint32_t v : region)
                    for (uint32_t i = f.tri_start[v]; i < f.tri_start[v + 1]; ++i) faces.push_back(f.tri_of[i]);
                std::sort(faces.begin(), faces.end());
                faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
                auto count = [&] {
                    long c = 0;
                    for (uint32_t t : faces) c += f.turned(t, UINT32_MAX, nullptr);
                    return c;
                };
                std::vector<double> saved;
                for (uint32_t v : region) saved.insert(saved.end(), &f.x[3 * size_t(v)], &f.x[3 * size_t(v)] + 3);
                const long before = count();
                for (int it = 0; it < 20; ++it) {
                    std::vector<double> next;
                    for (uint32_t v : region) {
                        // A boundary vertex moves along the boundary: towards
                        // its neighbours on it.
                        double c[3] = {0, 0, 0};
                        uint32_t na = 0;
                        for (uint32_t a = f.adj_start[v]; a < f.adj_start[v + 1]; ++a)
                            if (!f.on_boundary[v] || f.on_boundary[f.adj[a]]) {
                                for (int k = 0; k < 3; ++k) c[k] += f.x[3 * size_t(f.adj[a]) + size_t(k)];
                                ++na;
                            }
                        for (double &ck : c) ck /= na ? na : 1;
                        for (int k = 0; k < 3; ++k) {
                            const double now = f.x[3 * size_t(v) + size_t(k)];
                            next.push_back(v < f.V0 || f.on_crease[v] || !na ? now : 0.5 * now + 0.5 * c[k]);
                        }
                    }
                    for (size_t i = 0; i < region.size(); ++i)
                        std::copy(&next[3 * i], &next[3 * i] + 3, &f.x[3 * size_t(region[i])]);
                    const long gain = before - count();
                    if (gain > best_gain) {
                        best_gain = gain;
                        best_region = region;
                        best_x = next;
                    }
                    if (gain == before) break;
                }
                for (size_t i = 0; i < region.size(); ++i)
                    std::copy(&saved[3 * i], &saved[3 * i] + 3, &f.x[3 * size_t(region[i])]);
            }
            if (!best_gain) break;
            for (size_t i = 0; i < best_region.size(); ++i)
                std::copy(&best_x[3 * i], &best_x[3 * i] + 3, &f.x[3 * size_t(best_region[i])]);
            f.stats.untangled += best_region.size();
        }
        if (f.stats.untangled == untangled || f.turned_corners().empty()) break;
    }
    for (size_t t = 0; t < f.tri.size() / 3; ++t) f.stats.turned += f.turned(uint32_t(t), UINT32_MAX, nullptr);
    near_flips.clear();
    for (uint32_t v : f.turned_corners()) {
        if (v >= f.V0) {
            near_flips.push_back(f.param[v].face);
            continue;
        }
        const uint32_t b = f.to_map[v];
        for (uint32_t g = 0; g < map.base.num_faces(); ++g)
            for (int c = 0; c < 3; ++c)
                if (map.base.indices[3 * g + c] == b) near_flips.push_back(g);
    }
    std::sort(near_flips.begin(), near_flips.end());
    near_flips.erase(std::unique(near_flips.begin(), near_flips.end()), near_flips.end());
    FitResult r;
    r.surface_normal = f.stands_for();
    r.targets = std::move(f.x);
    r.on_crease = std::move(f.on_crease);
    r.stats = f.stats;
    return r;
}

}  // namespace

FitResult fit_semiregular(const srm_topo &topo, uint32_t levels, const int32_t *base_grid, const srm_grid &grid,
                          const Mesh &input, const SurfaceIndex &surface, const SurfaceMap &map,
                          const FitOptions &o, const Placement *from, Placement *placed) {
    std::vector<uint8_t> plain(map.base.num_faces(), 0);
    std::vector<uint32_t> near;
    FitResult r = fit_once(topo, levels, base_grid, grid, input, surface, map, o, plain, near, from, placed);
    // Where faces are still turned over, normal placement can have pulled
    // vertices together where the map is already tight: again with the base
    // faces there, and those around their corners, placed at midpoints (which
    // the repair untangles on every shared mesh), while that leaves fewer.
    // Not for one face in 10,000 or fewer (the bar of the encoder's retry
    // with a smaller base): a base face at midpoints loses the normal
    // placement of every lattice vertex in it, for far more bytes than the
    // one face costs a picture.
    const size_t lattice_faces = size_t(topo.num_faces) << (2 * levels);
    for (int round = 0; round < 3 && o.normal_placement && !near.empty() && r.stats.turned * 10000 > lattice_faces;
         ++round) {
        std::vector<uint8_t> corner(map.base.num_vertices(), 0);
        for (uint32_t g : near)
            for (int c = 0; c < 3; ++c) corner[map.base.indices[3 * g + c]] = 1;
        std::vector<uint8_t> next = plain;
        for (uint32_t g = 0; g < map.base.num_faces(); ++g)
            for (int c = 0; c < 3; ++c) next[g] = next[g] || corner[map.base.indices[3 * g + c]];
        std::vector<uint32_t> near2;
        FitResult r2 = fit_once(topo, levels, base_grid, grid, input, surface, map, o, next, near2, nullptr, nullptr);
        r2.stats.plain_faces = size_t(std::count(next.begin(), next.end(), uint8_t(1)));
        if (near2.size() >= near.size() && !near2.empty()) break;
        r = std::move(r2);
        near = std::move(near2);
        plain = std::move(next);
    }
    if (o.reach_passes > 0) {
        // The vertices of the last two levels (midpoints of the lattice edges
        // of spacing 2 and 4): the finest triangles are where the surface is
        // cut across; coarser vertices stay where the coarse approximations
        // a low rate shows want them, on the surface.
        const uint32_t n = 1u << levels;
        std::vector<uint32_t> indices(3 * size_t(topo.num_faces) * n * n);
        srm_lattice_triangles(&topo, n, indices.data());
        std::vector<uint8_t> movable(r.targets.size() / 3, 0);
        struct Mark {
            static void fn(void *ctx, const srm_pt *, const srm_pt *, uint32_t vid) {
                (*static_cast<std::vector<uint8_t> *>(ctx))[vid] = 1;
            }
        };
        for (uint32_t l = 1; l <= 2 && l <= levels; ++l) srm_for_each_edge(&topo, n, 1u << l, Mark::fn, &movable);
        for (size_t v = 0; v < movable.size(); ++v) movable[v] = movable[v] && !r.on_crease[v];
        r.stats.reached = reach_input(input, surface, indices, r.surface_normal, movable, o.reach_passes, r.targets, o.threads);
        // Then the far input points those steps average away, up to 8
        // passes (each after the moves before it: a tip that needs a
        // corner moved part of the way takes a few).
        r.stats.tips = reach_tips(input, surface, indices, r.surface_normal, movable, o.tip_tolerance, 8, r.targets,
                                  r.pinned, o.threads);
    }
    r.pinned.resize(r.targets.size() / 3, 0);
    return r;
}

}  // namespace srm
