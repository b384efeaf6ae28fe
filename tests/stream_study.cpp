// stream_study.cpp - where a container's SPIHT bits go.
//
// For each container given, every segment's stream is read with the C99
// decoder's own SPIHT (srm_spiht_run over its range decoder), and every
// symbol is costed as it is coded: -log2 of the probability its context
// gave it, 1 bit for a bypass bit. The costs are summed by symbol kind, by
// level and, in local frames, by component (normal, along the edge,
// across it); beside them, how many symbols of each kind there are, which
// is what the stream would cost written raw.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

extern "C" {
#include "../lib/src/decoder.h"
#include "../lib/src/wavelet.h"
}

namespace {

enum Kind { K_TOP, K_LIP, K_CHILD, K_DESC, K_GRAND, K_SIGN, K_DIR, K_REFINE, K_COUNT };
const char *kKindName[K_COUNT] = {"top", "significance (LIP)", "significance (child)", "set (type A)",
                                  "set (type B)", "sign", "direction", "refinement"};

struct Study {
    const srm_forest *f = nullptr;
    srm_rc rc{};
    bool child_next = false;  // a set's children are being tested
    double raw[K_COUNT] = {}, coded[K_COUNT] = {};
    double level[K_COUNT][SRM_MAX_LEVELS + 1] = {};
    double comp[K_COUNT][3] = {};

    const srm_shape &shape(uint32_t node) const { return *f->shapes[f->boundary[SRM_NODE_TREE(node)]]; }

    static int32_t symbol(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits, srm_ctx *c) {
        Study &s = *static_cast<Study *>(ctx);
        const double p0 = c ? double(c->p) / SRM_CTX_ONE : 0.5;
        const int32_t v = srm_spiht_rc_symbol(&s.rc, kind, node, plane, bits, c);
        if (kind == SRM_SYM_PASS_END) s.child_next = false;
        if (v < 0 || kind == SRM_SYM_PASS_END) return v;
        int k = K_TOP;
        switch (kind) {
        case SRM_SYM_COEF: k = s.child_next ? K_CHILD : K_LIP; break;
        case SRM_SYM_DESC: k = K_DESC; s.child_next = v != 0; break;
        case SRM_SYM_GRAND: k = K_GRAND; s.child_next = false; break;
        case SRM_SYM_SIGN: k = K_SIGN; break;
        case SRM_SYM_DIR_X:
        case SRM_SYM_DIR_Y: k = K_DIR; break;
        case SRM_SYM_REFINE: k = K_REFINE; break;
        default: break;
        }
        // A LIP test comes after a set's children only in the next pass.
        const double n = kind == SRM_SYM_TOP ? 5 : c ? 1 : bits;
        const double cost = c ? -std::log2(v ? 1 - p0 : p0) : n;
        s.raw[k] += n;
        s.coded[k] += cost;
        if (kind != SRM_SYM_TOP) {
            const srm_shape &sh = s.shape(node);
            const uint32_t i = SRM_NODE_INDEX(node);
            s.level[k][sh.level[i]] += cost;
            s.comp[k][sh.vnode ? sh.vnode[i] & 3u : 0u] += cost;
        }
        return v;
    }
};

std::vector<uint8_t> read_file(const char *path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

int study(const char *path) {
    const std::vector<uint8_t> file = read_file(path);
    srm_info info;
    if (file.empty() || srm_read_header(file.data(), file.size(), &info) != SRM_OK) {
        std::fprintf(stderr, "stream_study: %s: not a container\n", path);
        return 1;
    }
    std::vector<uint8_t> ws(srm_decoder_workspace_size(&info, info.levels));
    srm_decoder *d = nullptr;
    uint64_t taken = 0;
    if (srm_decoder_init(&d, ws.data(), ws.size(), file.data(), file.size(), info.levels) != SRM_OK ||
        srm_decoder_feed_stream(d, info.head_size, file.data() + info.head_size, file.size() - info.head_size,
                                &taken) != SRM_OK) {
        std::fprintf(stderr, "stream_study: %s: does not decode\n", path);
        return 1;
    }
    Study st;
    const uint32_t G = info.segment_trees, J = d->J;
    std::vector<srm_coef> coef(size_t(G) * d->forest_stride);
    std::vector<uint8_t> scratch(srm_spiht_scratch_size(G, d->forest_stride));
    std::vector<srm_piece> pieces(J + 1);
    for (uint32_t s = 0; s < d->S; ++s) {
        const srm_forest f = srm_segment_forest(d, s);
        const uint32_t np = srm_segment_pieces(d, s, pieces.data());
        st.f = &f;
        st.child_next = false;
        srm_rc_init_pieces(&st.rc, pieces.data(), np, 1);
        srm_spiht_io io{Study::symbol, &st};
        if (srm_spiht_run(&f, info.dir_bits, &io, coef.data(), scratch.data()) != SRM_OK) {
            std::fprintf(stderr, "stream_study: %s: segment %u does not decode\n", path, s);
            return 1;
        }
    }
    double raw = 0, coded = 0;
    for (int k = 0; k < K_COUNT; ++k) {
        raw += st.raw[k];
        coded += st.coded[k];
    }
    const bool frame = d->comps == 3;
    std::printf("%s: %u segments of %u trees, %u levels, %s; %.0f bytes coded, %.0f raw (%.1f%% less)\n", path,
                d->S, G, info.levels, frame ? "local frames" : "vectors", coded / 8, raw / 8,
                100 * (raw - coded) / raw);
    std::printf("  %-22s %9s %9s %6s %7s ", "symbols", "count", "coded B", "bits", "share");
    if (frame) std::printf(" %7s %7s %7s ", "normal", "along", "across");
    std::printf(" coded bytes by level 1..%u\n", info.levels);
    for (int k = 0; k < K_COUNT; ++k) {
        if (!st.raw[k]) continue;
        std::printf("  %-22s %9.0f %9.0f %6.3f %6.1f%% ", kKindName[k], st.raw[k], st.coded[k] / 8,
                    st.coded[k] / st.raw[k], 100 * st.coded[k] / coded);
        if (frame)
            for (int c = 0; c < 3; ++c) std::printf(" %6.1f%%", st.coded[k] ? 100 * st.comp[k][c] / st.coded[k] : 0.0);
        std::printf(" ");
        for (uint32_t l = 1; l <= info.levels; ++l) std::printf(" %5.1f%%", 100 * st.level[k][l] / st.coded[k]);
        std::printf("\n");
    }
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    if (argc < 2 || !std::strcmp(argv[1], "--help")) {
        std::printf(
            "usage: stream_study FILE.srm...\n\n"
            "Reads every SPIHT symbol of each container with the decoder's own contexts and\n"
            "costs it as coded (-log2 of its context's probability; a bypass bit: 1 bit), by\n"
            "kind, level and, in local frames, component, beside the symbol counts (what the\n"
            "same symbols would take written raw).\n");
        return argc < 2;
    }
    int rc = 0;
    for (int i = 1; i < argc; ++i) rc |= study(argv[i]);
    return rc;
}
