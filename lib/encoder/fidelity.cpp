// fidelity.cpp - how faithfully a semi-regular mesh follows the input.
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

}  // namespace srm
