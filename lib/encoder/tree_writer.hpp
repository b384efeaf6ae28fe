// tree_writer.hpp - coding one edge-based tree.
#ifndef SRMESH_TREE_WRITER_HPP
#define SRMESH_TREE_WRITER_HPP

#include "codec_internal.hpp"

namespace srm {

struct TreeStream {
    std::vector<uint8_t> bytes;
    std::vector<size_t> chunk_ends;  // byte offsets, ascending, last = bytes.size()
    std::vector<double> chunk_g6;    // 6 G after each chunk (last: 0)
    double g0_6 = 0;                 // 6 G with no chunk
};

// SPIHT over a tree whose nodes (shape order) carry quantized wavelets.
TreeStream write_tree(const srm_shape &s, uint32_t levels, bool scaled, uint32_t dir_bits,
                      const std::vector<const Coef *> &nodes, size_t min_chunk_bytes);

}  // namespace srm

#endif
