// fidelity.cpp - how faithfully a semi-regular mesh follows the input.
#include <algorithm>
#include <cmath>

#include "geometry.hpp"
#include "remesh.hpp"

namespace srm {
namespace {

using V = std::array<double, 3>;

V at(const Mesh &m, uint32_t v) { return V{m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]}; }
V normal(const Mesh &m, size_t f) {
    const V a = at(m, m.indices[3 * f]), b = at(m, m.indices[3 * f + 1]), c = at(m, m.indices[3 * f + 2]);
    const V u = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    return V{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
}
double dot(const V &a, const V &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

FaceChecks check_faces(const Mesh &sr, const std::vector<double> &stands_for, const SurfaceIndex &surface,
                       const Mesh &input, size_t per_base, const Mesh *base) {
    FaceChecks r;
    const double diag = bbox_diagonal(input);
    for (size_t f = 0; f < sr.num_faces(); ++f) {
        const V n = normal(sr, f);
        if (0.5 * std::sqrt(dot(n, n)) <= 1e-12 * diag * diag) {
            ++r.degenerate;
            continue;
        }
        if (base && dot(n, normal(*base, f / per_base)) < 0) ++r.flipped_base;
        V s = {0, 0, 0};
        if (3 * f + 2 < stands_for.size()) s = {stands_for[3 * f], stands_for[3 * f + 1], stands_for[3 * f + 2]};
        if (s[0] == 0 && s[1] == 0 && s[2] == 0) {
            const V a = at(sr, sr.indices[3 * f]), b = at(sr, sr.indices[3 * f + 1]), c = at(sr, sr.indices[3 * f + 2]);
            const double centre[3] = {(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3};
            s = normal(input, surface.closest(centre).face);
        }
        if (dot(n, s) <= 0) ++r.flipped;
    }
    return r;
}

SurfaceComparison compare_surfaces(const Mesh &mesh, const Mesh &reference) {
    SurfaceComparison c;
    const Mesh ref = clean(reference, nullptr);
    const SurfaceIndex surface(ref);
    const FaceChecks fc = check_faces(mesh, {}, surface, ref, 1, nullptr);
    c.flipped = fc.flipped;
    c.degenerate = fc.degenerate;
    const SurfaceDistance d = surface_distance(ref, mesh, 200000, 1);
    c.rms = d.rms;
    c.hausdorff = d.hausdorff;
    c.diagonal = d.diag;
    c.psnr_rms = d.psnr_rms;
    c.psnr_hausdorff = d.psnr_hausdorff;
    const Topology a = topology(mesh), b = topology(ref);
    c.genus = a.genus;
    c.boundary_loops = a.boundary_loops;
    c.components = a.components;
    c.reference_genus = b.genus;
    c.reference_boundary_loops = b.boundary_loops;
    c.reference_components = b.components;
    return c;
}

namespace {

// Points (xyz, 3 each, with their ids) at their distance to `to`'s
// surface; the count farthest, and how many lie beyond each bound
// (distances, not PSNRs).
void farthest(const std::vector<double> &xyz, const std::vector<size_t> &ids, const SurfaceIndex &to, double diag,
              size_t count, const std::vector<double> &bounds, std::vector<FarPoint> &out, std::vector<size_t> &beyond) {
    std::vector<std::pair<double, size_t>> d(ids.size());
    for (size_t i = 0; i < ids.size(); ++i) d[i] = {std::sqrt(to.closest(&xyz[3 * i]).dist2), i};
    beyond.assign(bounds.size(), 0);
    for (const auto &x : d)
        for (size_t k = 0; k < bounds.size(); ++k) beyond[k] += x.first > bounds[k];
    const size_t n = std::min(count, d.size());
    // Farthest first; ties by id, so that the list is the same on every
    // platform.
    std::partial_sort(d.begin(), d.begin() + long(n), d.end(), [&](const auto &a, const auto &b) {
        return a.first != b.first ? a.first > b.first : ids[a.second] < ids[b.second];
    });
    out.clear();
    for (size_t i = 0; i < n; ++i) {
        FarPoint f;
        for (int c = 0; c < 3; ++c) f.position[c] = xyz[3 * d[i].second + size_t(c)];
        f.distance = d[i].first;
        f.psnr = f.distance > 0 ? 20 * std::log10(diag / f.distance) : INFINITY;
        f.vertex = ids[d[i].second];
        out.push_back(f);
    }
}

// Every vertex a face of m uses, with its number.
void used_vertices(const Mesh &m, std::vector<double> &xyz, std::vector<size_t> &ids) {
    std::vector<uint8_t> used(m.num_vertices(), 0);
    for (uint32_t i : m.indices) used[i] = 1;
    for (size_t v = 0; v < m.num_vertices(); ++v)
        if (used[v]) {
            for (int c = 0; c < 3; ++c) xyz.push_back(m.positions[3 * v + size_t(c)]);
            ids.push_back(v);
        }
}

// Every face's centroid (in double, from its float corners), with its number.
void face_centres(const Mesh &m, std::vector<double> &xyz, std::vector<size_t> &ids) {
    for (size_t f = 0; f < m.num_faces(); ++f) {
        for (int c = 0; c < 3; ++c) {
            double sum = 0;
            for (int k = 0; k < 3; ++k) sum += m.positions[3 * size_t(m.indices[3 * f + size_t(k)]) + size_t(c)];
            xyz.push_back(sum / 3);
        }
        ids.push_back(f);
    }
}

}  // namespace

FarPoints far_points(const Mesh &mesh, const Mesh &reference, size_t count, const std::vector<double> &psnr_db) {
    const Mesh ref = clean(reference, nullptr);
    if (ref.num_faces() == 0 || mesh.num_faces() == 0) throw Error("far_points: a mesh has no faces");
    FarPoints r;
    r.diagonal = bbox_diagonal(ref);
    std::vector<double> bounds;
    for (double db : psnr_db) bounds.push_back(r.diagonal * std::pow(10.0, -db / 20.0));
    const SurfaceIndex to_mesh(mesh), to_ref(ref);
    auto both = [&](const Mesh &from, const SurfaceIndex &to, FarPoints::Side &side) {
        std::vector<double> xyz;
        std::vector<size_t> ids;
        used_vertices(from, xyz, ids);
        side.vertices = ids.size();
        farthest(xyz, ids, to, r.diagonal, count, bounds, side.far_vertices, side.vertices_beyond);
        xyz.clear();
        ids.clear();
        face_centres(from, xyz, ids);
        side.faces = ids.size();
        farthest(xyz, ids, to, r.diagonal, count, bounds, side.far_centres, side.centres_beyond);
    };
    both(ref, to_mesh, r.reference);
    both(mesh, to_ref, r.mesh);
    return r;
}

}  // namespace srm
