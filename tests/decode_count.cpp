// decode_count.cpp - one container decode, or libdraco's decode of the same
// semi-regular mesh coded single-rate as make bench codes it, repeated, for
// an instruction counter (scripts/count-decode.sh runs it under valgrind's
// cachegrind: instruction counts move far less between runs than timings).
//
//   decode_count srmesh|libdraco FILE.srm REPS
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "draco/compression/decode.h"
#include "srmesh.h"
#include "srmesh_encoder.hpp"

int main(int argc, char **argv) {
    if (argc != 4 || (std::string(argv[1]) != "srmesh" && std::string(argv[1]) != "libdraco")) {
        std::fprintf(stderr, "usage: decode_count srmesh|libdraco FILE.srm REPS\n");
        return 2;
    }
    std::ifstream in(argv[2], std::ios::binary);
    const std::vector<uint8_t> file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const int reps = std::atoi(argv[3]);
    srm_info info;
    if (srm_read_header(file.data(), file.size(), &info) != SRM_OK) {
        std::fprintf(stderr, "decode_count: %s is not a container\n", argv[2]);
        return 1;
    }
    if (std::string(argv[1]) == "srmesh") {
        std::vector<uint8_t> ws(srm_decoder_workspace_size(&info, info.levels));
        size_t vertices = 0;
        for (int r = 0; r < reps; ++r) {
            srm_decoder *d = nullptr;
            srm_mesh out{};
            uint64_t taken = 0;
            if (srm_decoder_init(&d, ws.data(), ws.size(), file.data(), info.head_size, info.levels) != SRM_OK ||
                srm_decoder_feed_stream(d, info.head_size, file.data() + info.head_size, file.size() - info.head_size,
                                        &taken) != SRM_OK ||
                srm_decoder_reconstruct(d, &out) != SRM_OK)
                return 1;
            vertices += out.num_vertices;
        }
        std::printf("%zu vertices\n", vertices);
        return 0;
    }
    // As make bench: the full-rate mesh, edgebreaker with parallelogram
    // prediction on the container's grid, libdraco's speed 5.
    std::vector<uint8_t> ws(srm_decoder_workspace_size(&info, 0));
    srm_decoder *d = nullptr;
    if (srm_decoder_init(&d, ws.data(), ws.size(), file.data(), info.head_size, 0) != SRM_OK) return 1;
    srm::DracoOptions o;
    o.quantization_bits = int(srm_decoder_info(d)->grid.bits);
    const std::vector<uint8_t> stream = srm::encode_draco(srm::decode_full(file, info.levels), o);
    size_t points = 0;
    for (int r = 0; r < reps; ++r) {
        draco::DecoderBuffer buf;
        buf.Init(reinterpret_cast<const char *>(stream.data()), stream.size());
        draco::Decoder dec;
        auto m = dec.DecodeMeshFromBuffer(&buf);
        if (!m.ok()) return 1;
        points += m.value()->num_points();
    }
    std::printf("%zu points\n", points);
    return 0;
}
