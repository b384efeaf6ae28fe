// container_writer.hpp - from segment streams to a container: quality
// layers chosen by rate and distortion, index parts, header.
#ifndef SRMESH_CONTAINER_WRITER_HPP
#define SRMESH_CONTAINER_WRITER_HPP

#include "segment_writer.hpp"

namespace srm {

struct ContainerInput {
    const std::vector<uint8_t> *base = nullptr;  // the Draco stream
    uint32_t profile = 2;                        // base-mesh profile it needs
    bool scaled = true, frame = false;
    uint32_t levels = 0, dir_bits = 0, segment_trees = 1;
    uint32_t tangent_shift = 0;                  // frames: along-surface values this many bits coarser
    uint32_t base_shift = 0;                     // grid bits past the base mesh's
    uint32_t base_vertices = 0, base_faces = 0, trees = 0;
    const std::vector<SegmentStream> *segments = nullptr;
    // Per base edge, 1 for a crease (spec 4.1), or null (or all 0): none.
    const std::vector<uint8_t> *creases = nullptr;
    // Each layer adds this many times the bytes the layer before added
    // (the first: (ratio - 1) / 4 of the head); the last ends the file.
    double layer_ratio = 1.2599210498948732;  // 2^(1/3)
};

struct ContainerLayout {
    size_t header = 0, base = 0, head = 0;
    size_t index = 0;       // all index parts
    size_t chunks = 0;      // non-empty chunks
    size_t stream_bytes = 0;
    std::vector<size_t> part_bytes;  // per part
    std::vector<size_t> layer_end;   // file offset where each layer's chunks end
};

std::vector<uint8_t> write_container(const ContainerInput &in, ContainerLayout *layout);

}  // namespace srm

#endif
