// segment_writer.hpp - one segment's SPIHT stream and the points where it
// may be cut into chunks.
#ifndef SRMESH_SEGMENT_WRITER_HPP
#define SRMESH_SEGMENT_WRITER_HPP

#include "codec_internal.hpp"

namespace srm {

struct SegmentStream {
    std::vector<uint8_t> bytes;
    // Where the stream may be cut (pass ends, in whole bytes), ascending,
    // each lowering the distortion; the last is bytes.size(), where G is 0.
    std::vector<size_t> cut_bytes;
    std::vector<double> cut_g;  // G after each cut
    double g0 = 0;              // G with nothing decoded
};

// SPIHT over the segment's forest, whose nodes carry quantized wavelets
// (nodes[t * stride + i]). G counts W_l |w - w'|^2 over its nodes, w' as the
// C99 decoder rebuilds it from each prefix (scalars of a local frame with
// dir_bits 0, their along and across values tangent_shift bits coarser).
SegmentStream write_segment(const srm_forest &f, uint32_t levels, bool scaled, uint32_t dir_bits, uint32_t tangent_shift,
                            const std::vector<const Coef *> &nodes);

}  // namespace srm

#endif
