// codec_internal.hpp - the C99 library's internals, as the host encoder uses
// them: wherever the encoder must know what a decoder will rebuild it calls
// the decoder's own code.
#ifndef SRMESH_CODEC_INTERNAL_HPP
#define SRMESH_CODEC_INTERNAL_HPP

#include <cstdint>
#include <vector>

extern "C" {
#include "../src/arena.h"
#include "../src/container.h"
#include "../src/lattice.h"
#include "../src/spiht.h"
#include "../src/topology.h"
#include "../src/tree.h"
#include "../src/wavelet.h"
}

#include "../srmesh_encoder.hpp"

namespace srm {

// The base mesh's adjacency, with the memory it lives in.
struct BaseTopology {
    std::vector<uint32_t> faces;
    std::vector<uint8_t> memory;
    srm_topo topo{};
    std::vector<uint8_t> creases;  // per edge: 1 on a crease (empty: none)
    // Throws srm::Error when the faces are not an oriented manifold.
    void build(const std::vector<uint32_t> &f, uint32_t num_vertices);
    // Marks crease edges (per edge 0 or 1) for the predictions (spec 4.4).
    void set_creases(const std::vector<uint8_t> &c);
};

// A tree shape, with its memory.
struct TreeShape {
    std::vector<uint8_t> memory;
    srm_shape shape{};
    void build(uint32_t levels, bool boundary);
    void build_frame(const TreeShape &vertex_shape, bool boundary);  // three coefficients a node (spec 5.1)
};

// One quantized wavelet: what SPIHT codes, and the vector it decodes to.
struct Coef {
    uint32_t mag = 0;  // scaled magnitude; 0: a zero wavelet
    uint8_t neg = 0, bits = 0;
    uint16_t cx = 0, cy = 0;
    int32_t w[3] = {0, 0, 0};  // srm_wavelet_vector of the above
};

// The best code for wavelet w under scale s (Q16) and direction cap.
Coef quantize_wavelet(const int32_t w[3], uint32_t scale_q16, uint32_t max_dir_bits);

// The best code for one value of a wavelet in its local frame (grid units)
// under scale s: w[0] is the value it decodes to (srm_coef_value).
Coef quantize_scalar(double value, uint32_t scale_q16, uint32_t shift);

// A segment's forest (spec section 7) over the two tree shapes, and its
// trees' coefficients: nodes[t * stride + i] is node i of tree t.
struct Forest {
    srm_forest f{};
    std::vector<uint8_t> boundary;
    Forest(const TreeShape shapes[2], const std::vector<uint8_t> &tree_boundary);
    Forest(const Forest &) = delete;  // f points into boundary
    Forest &operator=(const Forest &) = delete;
    Forest(Forest &&) = default;      // a moved vector keeps its buffer
};

// 6 * sum over the segment's nodes of W_l * |full - decoded|^2 (vectors, or
// with dir_bits 0 the scalars of a local frame, where the frame's axes are
// orthonormal so that the sum is the same; the along and across ones
// tangent_shift bits coarser), decoding the first `bytes` bytes of `stream`
// (the distortion G of the segment, times 6).
double segment_distortion6(const srm_forest &f, uint32_t levels, bool scaled, uint32_t dir_bits, uint32_t tangent_shift,
                           const std::vector<const Coef *> &nodes, const uint8_t *stream, size_t bytes);

// The distortion code of the index (section 3.3): round(8 log2(g_max / g))
// within 0..4095.
uint32_t distortion_code(double g, double g_max);

}  // namespace srm

#endif
