// wavelet_code.cpp - quantizing wavelets, and the exact distortion of a tree
// stream prefix as the C99 decoder rebuilds it.
#include <cmath>

#include "codec_internal.hpp"

namespace srm {

void BaseTopology::build(const std::vector<uint32_t> &f, uint32_t num_vertices) {
    faces = f;
    memory.assign(srm_topo_workspace_size(num_vertices, static_cast<uint32_t>(faces.size() / 3)) + SRM_ALIGN, 0);
    srm_arena a;
    srm_arena_init(&a, memory.data(), memory.size());
    const srm_error e = srm_topo_build(&topo, faces.data(), static_cast<uint32_t>(faces.size() / 3), num_vertices, &a);
    if (e == SRM_E_CORRUPT)
        throw Error("the base mesh is not an oriented manifold (an edge with more than two faces, or two fans at a vertex)");
    if (e != SRM_OK) throw Error(std::string("base mesh topology: ") + srm_error_string(e));
}

void BaseTopology::set_creases(const std::vector<uint8_t> &c) {
    creases = c;
    if (creases.size() != topo.num_edges) throw Error("internal: crease bits for another base");
    if (srm_topo_set_creases(&topo, creases.data()) != SRM_OK) throw Error("internal: a crease on the boundary");
}

void TreeShape::build(uint32_t levels, bool boundary) {
    memory.assign(srm_shape_workspace_size(levels, boundary) + SRM_ALIGN, 0);
    srm_arena a;
    srm_arena_init(&a, memory.data(), memory.size());
    if (srm_shape_build(&shape, levels, boundary, &a) != SRM_OK) throw Error("cannot build a tree shape");
}

void TreeShape::build_frame(const TreeShape &v, bool boundary) {
    memory.assign(srm_shape_frame_workspace_size(v.shape.levels, boundary) + SRM_ALIGN, 0);
    srm_arena a;
    srm_arena_init(&a, memory.data(), memory.size());
    if (srm_shape_build_frame(&shape, &v.shape, &a) != SRM_OK) throw Error("cannot build a frame tree shape");
}

Coef quantize_wavelet(const int32_t w[3], uint32_t scale_q16, uint32_t max_dir_bits) {
    Coef best;
    const double len = std::sqrt(double(w[0]) * w[0] + double(w[1]) * w[1] + double(w[2]) * w[2]);
    double best_err = double(w[0]) * w[0] + double(w[1]) * w[1] + double(w[2]) * w[2];  // the zero wavelet
    if (len == 0) return best;
    const uint8_t neg = w[0] < 0;
    const double sgn = neg ? -1.0 : 1.0;
    const double d[3] = {sgn * w[0] / len, sgn * w[1] / len, sgn * w[2] / len};
    const double l1 = std::abs(d[0]) + std::abs(d[1]) + std::abs(d[2]);
    const double s = d[1] / l1, t = d[2] / l1;
    const double a0 = len * scale_q16 / 65536.0;
    // Magnitude and direction are rounded separately; a small search around
    // the rounded code finds the one whose decoded vector is closest.
    for (int da = -1; da <= 1; ++da) {
        const double ar = std::floor(a0 + 0.5) + da;
        if (ar < 1 || ar > 2147483647.0) continue;
        const uint32_t a = static_cast<uint32_t>(ar);
        uint32_t plane = 0;
        while ((a >> plane) > 1) ++plane;
        const uint32_t bits = srm_direction_bits(plane, max_dir_bits);
        const double q = double((1u << bits) - 1);
        const long cx0 = std::lround(((s + t) * q + q) / 2), cy0 = std::lround(((s - t) * q + q) / 2);
        for (long dx = -1; dx <= 1; ++dx)
            for (long dy = -1; dy <= 1; ++dy) {
                const long cx = cx0 + dx, cy = cy0 + dy;
                if (cx < 0 || cy < 0 || cx > long(q) || cy > long(q)) continue;
                int32_t out[3];
                srm_wavelet_vector(a, neg, bits, uint32_t(cx), uint32_t(cy), scale_q16, out);
                double err = 0;
                for (int c = 0; c < 3; ++c) err += (double(w[c]) - out[c]) * (double(w[c]) - out[c]);
                if (err < best_err) {
                    best_err = err;
                    best.mag = a;
                    best.neg = neg;
                    best.bits = static_cast<uint8_t>(bits);
                    best.cx = static_cast<uint16_t>(cx);
                    best.cy = static_cast<uint16_t>(cy);
                    for (int c = 0; c < 3; ++c) best.w[c] = out[c];
                }
            }
    }
    return best;
}

Coef quantize_scalar(double value, uint32_t scale_q16, uint32_t shift) {
    Coef best;
    const double a0 = std::ldexp(std::abs(value) * scale_q16 / 65536.0, -int(shift));
    double best_err = value * value;  // zero
    srm_coef c{};
    c.sig = 1;
    c.neg = value < 0;
    for (int da = -1; da <= 1; ++da) {
        const double ar = std::floor(a0 + 0.5) + da;
        if (ar < 1 || ar > 2147483647.0) continue;
        c.mag = uint32_t(ar);
        c.plane = 0;
        const int32_t v = srm_coef_value(&c, scale_q16, shift);
        const double err = (value - v) * (value - v);
        if (err < best_err) {
            best_err = err;
            best.mag = c.mag;
            best.neg = c.neg;
            best.w[0] = v;
        }
    }
    return best;
}

Forest::Forest(const TreeShape shapes[2], const std::vector<uint8_t> &tree_boundary) : boundary(tree_boundary) {
    if (boundary.empty() || boundary.size() > SRM_MAX_SEGMENT_TREES) throw Error("internal: a segment of no trees or too many");
    f.num_trees = uint32_t(boundary.size());
    f.shapes[0] = &shapes[0].shape;
    f.shapes[1] = &shapes[1].shape;
    f.boundary = boundary.data();
    f.stride = shapes[0].shape.count;
}

double segment_distortion6(const srm_forest &f, uint32_t levels, bool scaled, uint32_t dir_bits, uint32_t tangent_shift,
                           const std::vector<const Coef *> &nodes, const uint8_t *stream, size_t bytes) {
    std::vector<srm_coef> coef(size_t(f.num_trees) * f.stride);
    std::vector<uint8_t> scratch(srm_spiht_scratch_size(f.num_trees, f.stride));
    const srm_piece piece{stream, uint32_t(bytes)};
    if (srm_spiht_decode(&f, dir_bits, &piece, bytes ? 1 : 0, coef.data(), scratch.data()) != SRM_OK)
        throw Error("internal: the decoder rejects a segment stream the encoder wrote");
    double d6 = 0;
    for (uint32_t t = 0; t < f.num_trees; ++t) {
        const srm_shape &s = *f.shapes[f.boundary[t]];
        for (uint32_t i = 0; i < s.count; ++i) {
            const srm_coef &c = coef[size_t(t) * f.stride + i];
            const Coef &want = *nodes[size_t(t) * f.stride + i];
            int32_t got[3] = {0, 0, 0};
            if (dir_bits == 0)
                got[0] = srm_coef_value(&c, srm_scale_q16(s.level[i], levels, scaled),
                                        srm_value_shift(s.vnode[i] & 3u, s.level[i], levels, tangent_shift));
            else
                srm_coef_wavelet(&c, srm_scale_q16(s.level[i], levels, scaled), got);
            double e = 0;
            for (int k = 0; k < 3; ++k) e += (double(want.w[k]) - got[k]) * (double(want.w[k]) - got[k]);
            d6 += double(srm_weight6(s.level[i], levels)) * e;
        }
    }
    return d6;
}

uint32_t distortion_code(double g, double g_max) {
    if (!(g > 0) || !(g_max > 0)) return 0;
    const double c = std::floor(8.0 * std::log2(g_max / g) + 0.5);
    return uint32_t(c < 0 ? 0 : c > 4095 ? 4095 : c);
}

}  // namespace srm
