// reach.cpp - moving the fitted vertices so that the fitted surface reaches
// the parts of the input it cuts across.
//
// The fit puts every vertex on the input surface; its flat triangles then
// cut corners wherever the input curves or creases between vertices, and
// the input's far points (tips, creases, boundaries) are where the
// Hausdorff distance and much of the RMS distance come from. Each pass is
// one Jacobi step of the least-squares fit of mesh optimization (Hoppe et
// al. 1993) with the correspondences held: every input vertex pulls the
// corners of the fitted face nearest to it by its barycentric weights
// towards itself, and every fitted vertex is held by its own nearest point
// on the input; each vertex moves to the weighted mean. A move is kept
// across the surface (along the fitted vertex normal), where normal-mesh
// wavelets carry it, so that the along-surface values stay zero; the moves
// are made one vertex at a time, and one that would turn a face around it
// against the surface it stands for, or by more than 60 degrees, is not.
//
// Those steps average a narrow tip away: an input vertex pulls a corner by
// a fraction of its distance, the 60-degree bound stops a corner short of
// a steep one, and the corner's own nearest point holds it back. So the
// far ones are reached after them one at a time (reach_tips), a corner
// moved onto each, or part of the way, where nothing around gets farther.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>

#include "reach.hpp"
#include "geometry_triangle.hpp"
#include "parallel.hpp"

namespace srm {
namespace {

// (b - a) x (c - a): twice the area times the unit normal.
void cross_of(const double a[3], const double b[3], const double c[3], double n[3]) {
    const double e[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, g[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    n[0] = e[1] * g[2] - e[2] * g[1];
    n[1] = e[2] * g[0] - e[0] * g[2];
    n[2] = e[0] * g[1] - e[1] * g[0];
}

// The positions i of `key` (each below n) grouped by key, in order:
// members[start[k] .. start[k + 1]) are those with key k.
void group_by(const std::vector<uint32_t> &key, size_t n, std::vector<uint32_t> &start, std::vector<uint32_t> &members) {
    start.assign(n + 1, 0);
    members.resize(key.size());
    for (uint32_t k : key) ++start[k + 1];
    for (size_t k = 0; k < n; ++k) start[k + 1] += start[k];
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t i = 0; i < key.size(); ++i) members[fill[key[i]]++] = uint32_t(i);
}

// Faces around each vertex of `indices` (V vertices): around[start[v] ..
// start[v + 1]).
void faces_around(const std::vector<uint32_t> &indices, size_t V, std::vector<uint32_t> &start,
                  std::vector<uint32_t> &around) {
    group_by(indices, V, start, around);
    for (uint32_t &a : around) a /= 3;  // corner to face
}

// The fitted mesh's surface index as the passes move its vertices over
// faces that stay: built for the first pass, refitted for each after (a
// refit costs a small part of a build).
class PassIndex {
public:
    explicit PassIndex(const std::vector<uint32_t> &indices) { fitted_.indices = indices; }
    const SurfaceIndex &at(const std::vector<double> &x) {
        fitted_.positions.assign(x.begin(), x.end());
        if (index_) index_->refit(fitted_);
        else index_ = std::make_unique<SurfaceIndex>(fitted_);
        return *index_;
    }

private:
    Mesh fitted_;
    std::unique_ptr<SurfaceIndex> index_;
};

}  // namespace

size_t reach_input(const Mesh &input, const SurfaceIndex &surface, const std::vector<uint32_t> &indices,
                   const std::vector<double> &reference, const std::vector<uint8_t> &movable, int passes,
                   std::vector<double> &x, int threads) {
    const size_t V = x.size() / 3;
    size_t moved = 0;
    // Boundary vertices (on an edge of one face) move freely: the input's
    // boundary lies beside theirs, along the surface.
    std::vector<uint8_t> boundary(V, 0);
    {
        std::vector<uint64_t> edges;
        edges.reserve(indices.size());
        for (size_t f = 0; f < indices.size() / 3; ++f)
            for (int c = 0; c < 3; ++c) {
                const uint64_t a = indices[3 * f + size_t(c)], b = indices[3 * f + size_t((c + 1) % 3)];
                edges.push_back(a < b ? a << 32 | b : b << 32 | a);
            }
        std::sort(edges.begin(), edges.end());
        for (size_t i = 0; i < edges.size();) {
            size_t j = i;
            while (j < edges.size() && edges[j] == edges[i]) ++j;
            if (j - i == 1) boundary[edges[i] >> 32] = boundary[edges[i] & 0xFFFFFFFFu] = 1;
            i = j;
        }
    }
    // Faces around each vertex, to refuse a move that turns one over.
    std::vector<uint32_t> start, around;
    faces_around(indices, V, start, around);
    auto face_normal = [&](size_t f, double n[3]) {
        cross_of(&x[3 * size_t(indices[3 * f])], &x[3 * size_t(indices[3 * f + 1])], &x[3 * size_t(indices[3 * f + 2])],
                 n);
    };
    PassIndex index(indices);
    for (int pass = 0; pass < passes; ++pass) {
        const SurfaceIndex &here = index.at(x);  // the mesh as the last pass left it
        std::vector<double> num(3 * V, 0.0), den(V, 0.0), normal(3 * V, 0.0);
        for (size_t f = 0; f < indices.size() / 3; ++f) {
            double n[3];
            face_normal(f, n);
            for (int c = 0; c < 3; ++c)
                for (int k = 0; k < 3; ++k) normal[3 * size_t(indices[3 * f + size_t(c)]) + size_t(k)] += n[k];  // area-weighted
        }
        // The input vertices' closest points, found on up to `threads`
        // threads a block at a time, then summed in vertex order.
        const size_t NI = input.num_vertices();
        constexpr size_t kBlock = 65536;
        std::vector<SurfaceIndex::Hit> hits(std::min(NI, kBlock));
        for (size_t b0 = 0; b0 < NI; b0 += kBlock) {
          const size_t nb = std::min(kBlock, NI - b0);
          parallel_for(threads, (nb + 1023) / 1024, [&](size_t j) {
              for (size_t i = b0 + 1024 * j; i < b0 + std::min(nb, 1024 * (j + 1)); ++i) {
                  const double p[3] = {input.positions[3 * i], input.positions[3 * i + 1], input.positions[3 * i + 2]};
                  hits[i - b0] = here.closest(p);
              }
          });
          for (size_t i = b0; i < b0 + nb; ++i) {
            const double p[3] = {input.positions[3 * i], input.positions[3 * i + 1], input.positions[3 * i + 2]};
            const SurfaceIndex::Hit &h = hits[i - b0];
            for (int c = 0; c < 3; ++c) {
                const uint32_t v = indices[3 * size_t(h.face) + size_t(c)];
                const double w = h.bary[c];
                for (int k = 0; k < 3; ++k) num[3 * size_t(v) + size_t(k)] += w * (p[k] - h.point[k]);
                den[v] += w * w;
            }
          }
        }
        // Each fitted face's reference: the mean normal of the input it
        // stands for, where the fit knows it; else the normal of the input
        // face nearest its centroid.
        // (Each face's on its own: on up to `threads` threads.)
        std::vector<double> ref(reference.begin(), reference.end());
        const size_t F = indices.size() / 3;
        parallel_for(threads, (F + 4095) / 4096, [&](size_t b) {
            for (size_t f = 4096 * b; f < std::min(F, 4096 * (b + 1)); ++f) {
                if (ref[3 * f] != 0 || ref[3 * f + 1] != 0 || ref[3 * f + 2] != 0) continue;
                double c[3] = {0, 0, 0};
                for (int k = 0; k < 3; ++k)
                    for (int j = 0; j < 3; ++j) c[j] += x[3 * size_t(indices[3 * f + size_t(k)]) + size_t(j)] / 3;
                const SurfaceIndex::Hit h = surface.closest(c);
                double P[3][3];
                for (int k = 0; k < 3; ++k)
                    for (int j = 0; j < 3; ++j)
                        P[k][j] = input.positions[3 * size_t(input.indices[3 * size_t(h.face) + size_t(k)]) + size_t(j)];
                cross_of(P[0], P[1], P[2], &ref[3 * f]);
            }
        });
        // Whether moving v to p keeps every face around it within 60 degrees
        // of where it faced, and facing the same side of the input as before.
        auto keeps_faces = [&](size_t v, const double p[3]) {
            double before[64][3];
            const uint32_t k = start[v + 1] - start[v];
            if (k > 64) return false;
            for (uint32_t i = 0; i < k; ++i) face_normal(around[start[v] + i], before[i]);
            double saved[3] = {x[3 * v], x[3 * v + 1], x[3 * v + 2]};
            for (int c = 0; c < 3; ++c) x[3 * v + size_t(c)] = p[c];
            bool ok = true;
            for (uint32_t i = 0; i < k && ok; ++i) {
                double n[3];
                face_normal(around[start[v] + i], n);
                const double d = n[0] * before[i][0] + n[1] * before[i][1] + n[2] * before[i][2];
                const double nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2],
                             bb = before[i][0] * before[i][0] + before[i][1] * before[i][1] + before[i][2] * before[i][2];
                const double *r = &ref[3 * size_t(around[start[v] + i])];
                const bool was_with = before[i][0] * r[0] + before[i][1] * r[1] + before[i][2] * r[2] > 0;
                const bool is_with = n[0] * r[0] + n[1] * r[1] + n[2] * r[2] > 0;
                ok = d > 0 && d * d >= 0.25 * nn * bb && (is_with || !was_with);
            }
            for (int c = 0; c < 3; ++c) x[3 * v + size_t(c)] = saved[c];
            return ok;
        };
        // Vertex v's closest point from where it is when its turn comes,
        // which only its own move changes: found for every vertex first,
        // on up to `threads` threads; the moves then go in vertex order.
        std::vector<SurfaceIndex::Hit> at(V);
        parallel_for(threads, (V + 1023) / 1024, [&](size_t b) {
            for (size_t v = 1024 * b; v < std::min(V, 1024 * (b + 1)); ++v)
                if (movable[v] && den[v] > 0) at[v] = surface.closest(&x[3 * v]);
        });
        size_t pass_moved = 0;
        for (size_t v = 0; v < V; ++v) {
            if (!movable[v] || den[v] <= 0) continue;
            const double u[3] = {x[3 * v], x[3 * v + 1], x[3 * v + 2]};
            const SurfaceIndex::Hit &h = at[v];
            double d[3], n[3], len = 0;
            for (int k = 0; k < 3; ++k) {
                d[k] = (num[3 * v + size_t(k)] + (h.point[k] - u[k])) / (den[v] + 1.0);
                n[k] = normal[3 * v + size_t(k)];
                len += n[k] * n[k];
            }
            double p[3];
            if (boundary[v]) {
                for (int k = 0; k < 3; ++k) p[k] = u[k] + d[k];
            } else {
                if (!(len > 0)) continue;
                len = std::sqrt(len);
                const double t = (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]) / len;
                if (t == 0) continue;
                for (int k = 0; k < 3; ++k) p[k] = u[k] + t * n[k] / len;
            }
            if (!keeps_faces(v, p)) continue;
            for (int k = 0; k < 3; ++k) x[3 * v + size_t(k)] = p[k];
            ++pass_moved;
        }
        moved += pass_moved;
    }
    return moved;
}

size_t reach_tips(const Mesh &input, const SurfaceIndex &surface, const std::vector<uint32_t> &indices,
                  const std::vector<double> &reference, const std::vector<uint8_t> &movable, double tolerance,
                  int passes, std::vector<double> &x, std::vector<uint8_t> &pinned, int threads) {
    const size_t V = x.size() / 3, F = indices.size() / 3, NI = input.num_vertices();
    pinned.resize(V, 0);
    if (!(tolerance > 0) || F == 0 || NI == 0) return 0;
    std::vector<uint32_t> start, around;
    faces_around(indices, V, start, around);
    auto corner = [&](size_t f, int c) { return geom::load(&x[3 * size_t(indices[3 * f + size_t(c)])]); };
    auto in_point = [&](size_t i) { return geom::load(&input.positions[3 * i]); };
    size_t moved = 0;
    PassIndex index(indices);
    for (int pass = 0; pass < passes; ++pass) {
        const SurfaceIndex &here = index.at(x);  // the mesh as the moves left it
        // Every input vertex's nearest face and distance, on up to
        // `threads` threads (each query on its own).
        std::vector<uint32_t> near_face(NI);
        std::vector<double> dist(NI);
        parallel_for(threads, (NI + 1023) / 1024, [&](size_t b) {
            for (size_t i = 1024 * b; i < std::min(NI, 1024 * (b + 1)); ++i) {
                const double p[3] = {input.positions[3 * i], input.positions[3 * i + 1], input.positions[3 * i + 2]};
                const SurfaceIndex::Hit h = here.closest(p);
                near_face[i] = h.face;
                dist[i] = std::sqrt(h.dist2);
            }
        });
        // Far: beyond the tolerance, and among the farthest hundredth of
        // the input's vertices (outliers: on a coarse input many of its
        // vertices lie off a finer lattice by about as much, corners its
        // triangles cut, and moving them all costs more bytes than it buys).
        // The first pass's distances set it for all.
        if (pass == 0) {
            std::vector<double> d = dist;
            const size_t k = NI / 100;  // the (k + 1)-th farthest bounds the far ones
            std::nth_element(d.begin(), d.begin() + ptrdiff_t(k), d.end(), std::greater<double>());
            tolerance = std::max(tolerance, d[k]);
        }
        std::vector<uint32_t> far;
        for (size_t i = 0; i < NI; ++i)
            if (dist[i] > tolerance) far.push_back(uint32_t(i));
        if (far.empty()) break;
        std::stable_sort(far.begin(), far.end(), [&](uint32_t a, uint32_t b) { return dist[a] > dist[b]; });
        // The input vertices by nearest face.
        std::vector<uint32_t> by_start, by_face;
        group_by(near_face, F, by_start, by_face);
        // A move in this pass changes the faces around the vertices it
        // moves: their corners are locked until the next pass's index sees
        // them.
        std::vector<uint8_t> locked(V, 0);
        size_t pass_moved = 0;
        // Moves vertex v to `to` if that brings the mesh nearer input vertex
        // i and keeps the faces around v (see reach.hpp); else leaves it.
        auto try_move = [&](uint32_t i, uint32_t v, geom::Vec to) {
            const uint32_t n0 = start[v], n1 = start[v + 1];
            std::vector<geom::Vec> before(n1 - n0);
            for (uint32_t j = n0; j < n1; ++j) {
                const size_t g = around[j];
                before[j - n0] = geom::cross(corner(g, 1) - corner(g, 0), corner(g, 2) - corner(g, 0));
            }
            const geom::Vec saved = geom::load(&x[3 * size_t(v)]);
            double *q = &x[3 * size_t(v)];
            q[0] = to.x, q[1] = to.y, q[2] = to.z;
            auto nearest_in = [&](geom::Vec y) {
                double best = std::numeric_limits<double>::infinity();
                for (uint32_t j = n0; j < n1; ++j) {
                    const size_t g = around[j];
                    best = std::min(best, geom::closest_on_triangle(y, corner(g, 0), corner(g, 1), corner(g, 2)).dist2);
                }
                return std::sqrt(best);
            };
            // Nearer the far point, and the corner itself no farther from
            // the input than the far point was (part of the way, it is off
            // the input).
            uint32_t none = uint32_t(surface.num_faces());
            bool ok = nearest_in(in_point(i)) < dist[i] && std::sqrt(surface.closest_dist2(q, &none)) < dist[i];
            for (uint32_t j = n0; j < n1 && ok; ++j) {
                const size_t g = around[j];
                const geom::Vec a = corner(g, 0), b = corner(g, 1), c = corner(g, 2);
                const geom::Vec n = geom::cross(b - a, c - a), r = geom::load(&reference[3 * g]);
                // Facing the input's side if it did, and not collapsed: twice
                // the area above a millionth of the longest edge squared.
                const double longest =
                    std::max({geom::dot(b - a, b - a), geom::dot(c - b, c - b), geom::dot(a - c, a - c)});
                ok = (geom::dot(n, r) > 0 || !(geom::dot(before[j - n0], r) > 0)) &&
                     geom::dot(n, n) > 1e-12 * longest * longest;
                // Its points no farther from the input than the far point was.
                const geom::Vec pts[4] = {0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a), (1.0 / 3) * (a + b + c)};
                for (int k = 0; k < 4 && ok; ++k) {
                    const double y[3] = {pts[k].x, pts[k].y, pts[k].z};
                    uint32_t hint = uint32_t(surface.num_faces());  // none
                    ok = std::sqrt(surface.closest_dist2(y, &hint)) < dist[i];
                }
                // The input vertices it was nearest, no farther from the
                // moved faces than the tolerance or than they were.
                for (uint32_t m = by_start[g]; m < by_start[g + 1] && ok; ++m)
                    ok = nearest_in(in_point(by_face[m])) <= std::max(tolerance, dist[by_face[m]]);
            }
            if (!ok) {
                q[0] = saved.x, q[1] = saved.y, q[2] = saved.z;
                return false;
            }
            pinned[v] = 1;
            for (uint32_t j = n0; j < n1; ++j)
                for (int c = 0; c < 3; ++c) locked[indices[3 * size_t(around[j]) + size_t(c)]] = 1;
            return true;
        };
        for (uint32_t i : far) {
            const size_t f = near_face[i];
            const geom::Vec p = in_point(i);
            bool stale = false;
            for (int c = 0; c < 3; ++c) stale = stale || locked[indices[3 * f + size_t(c)]];
            if (stale) continue;
            // The corners of the nearest face, nearest first.
            int order[3] = {0, 1, 2};
            double d2[3];
            for (int c = 0; c < 3; ++c) {
                const geom::Vec e = corner(f, c) - p;
                d2[c] = geom::dot(e, e);
            }
            std::stable_sort(order, order + 3, [&](int a, int b) { return d2[a] < d2[b]; });
            // Each onto the far point, then half and a quarter of the way (a
            // tip the faces around cannot all lean to at once).
            bool done = false;
            for (int k = 0; k < 9 && !done; ++k) {
                const uint32_t v = indices[3 * f + size_t(order[k % 3])];
                if (!movable[v]) continue;
                const double t = k < 3 ? 1.0 : k < 6 ? 0.5 : 0.25;
                const geom::Vec u = geom::load(&x[3 * size_t(v)]);
                done = try_move(i, v, u + t * (p - u));
            }
            pass_moved += done;
        }
        moved += pass_moved;
        if (pass_moved == 0) break;
    }
    return moved;
}

}  // namespace srm
