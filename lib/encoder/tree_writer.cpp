// tree_writer.cpp - one tree's SPIHT stream and its chunks.
//
// The symbols come from the decoder's own srm_spiht_run(), driven by an io
// that knows the coefficients: the encoder cannot drift from the decoder.
#include <algorithm>

#include "tree_writer.hpp"

namespace srm {
namespace {

struct Writer {
    const srm_shape *s;
    const std::vector<const Coef *> *nodes;
    std::vector<uint32_t> desc, grand;  // largest magnitude below a node / below its children
    uint32_t top = 0;
    std::vector<uint8_t> bytes;
    uint64_t bit = 0;
    std::vector<uint64_t> pass_ends;  // in bits

    void put(uint32_t value, uint32_t n) {
        for (uint32_t i = n; i-- > 0;) {
            if (bit % 8 == 0) bytes.push_back(0);
            if ((value >> i) & 1u) bytes.back() |= static_cast<uint8_t>(0x80u >> (bit % 8));
            ++bit;
        }
    }

    static int32_t symbol(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits) {
        Writer &w = *static_cast<Writer *>(ctx);
        // TOP and PASS_END name no node: look one up only for the others.
        auto coef = [&]() -> const Coef & { return *(*w.nodes).at(node); };
        uint32_t v = 0, n = 1;
        switch (kind) {
        case SRM_SYM_TOP: v = w.top; n = 5; break;
        case SRM_SYM_COEF: v = (coef().mag >> plane) != 0; break;
        case SRM_SYM_DESC: v = (w.desc[node] >> plane) != 0; break;
        case SRM_SYM_GRAND: v = (w.grand[node] >> plane) != 0; break;
        case SRM_SYM_SIGN: v = coef().neg; break;
        case SRM_SYM_DIR_X: v = coef().cx; n = bits; break;
        case SRM_SYM_DIR_Y: v = coef().cy; n = bits; break;
        case SRM_SYM_REFINE: v = (coef().mag >> plane) & 1u; break;
        case SRM_SYM_PASS_END: w.pass_ends.push_back(w.bit); return 0;
        default: throw Error("internal: unknown SPIHT symbol");
        }
        // The decoder reads as many direction bits as the plane allows; the
        // quantizer picked them for the same plane.
        if ((kind == SRM_SYM_DIR_X || kind == SRM_SYM_DIR_Y) && coef().bits != bits)
            throw Error("internal: direction bits disagree with the significance plane");
        w.put(v, n);
        return static_cast<int32_t>(v);
    }
};

}  // namespace

TreeStream write_tree(const srm_shape &s, uint32_t levels, bool scaled, uint32_t dir_bits,
                      const std::vector<const Coef *> &nodes, size_t min_chunk_bytes) {
    TreeStream out;
    Writer w;
    w.s = &s;
    w.nodes = &nodes;
    w.desc.assign(s.count, 0);
    w.grand.assign(s.count, 0);
    uint32_t most = 0;
    for (uint32_t i = s.count; i-- > 0;) {
        most = std::max(most, nodes[i]->mag);
        for (uint32_t c = s.first_child[i]; c < s.first_child[i] + s.num_children[i]; ++c) {
            w.desc[i] = std::max({w.desc[i], nodes[c]->mag, w.desc[c]});
            w.grand[i] = std::max(w.grand[i], w.desc[c]);
        }
    }
    out.g0_6 = tree_distortion6(s, levels, scaled, dir_bits, nodes, nullptr, 0);
    if (most == 0) return out;  // all wavelets zero: no stream, no chunk
    while ((most >> w.top) > 1) ++w.top;
    std::vector<srm_coef> coef(s.count);
    std::vector<uint8_t> scratch(srm_spiht_scratch_size(&s));
    srm_spiht_io io{Writer::symbol, &w};
    if (srm_spiht_run(&s, dir_bits, &io, coef.data(), scratch.data()) != SRM_OK)
        throw Error("internal: SPIHT refused the encoder's tree");
    out.bytes = w.bytes;

    // Candidate truncation points: pass ends rounded up to whole bytes, plus
    // points every 65535 bytes so that no chunk outgrows its 16-bit size.
    std::vector<size_t> cand;
    for (uint64_t b : w.pass_ends) cand.push_back(static_cast<size_t>((b + 7) / 8));
    for (size_t b = 65535; b < out.bytes.size(); b += 65535) cand.push_back(b);
    cand.push_back(out.bytes.size());
    std::sort(cand.begin(), cand.end());
    cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
    cand.erase(std::remove(cand.begin(), cand.end(), size_t(0)), cand.end());

    // Keep a candidate when the chunk it closes is big enough and the
    // distortion has not risen since the last kept one (a partly refined
    // coefficient can sit further from its value than before), unless the
    // 16-bit size forces a cut. The stream ends where the distortion first
    // reaches 0: the bits after it only confirm what is already exact.
    size_t last = 0;
    double g_last = out.g0_6;
    for (size_t i = 0; i < cand.size(); ++i) {
        const size_t b = cand[i];
        const bool final = i + 1 == cand.size();
        const bool forced = !final && cand[i + 1] - last > 65535;
        if (!final && !forced && b - last < min_chunk_bytes) continue;
        const double g = tree_distortion6(s, levels, scaled, dir_bits, nodes, out.bytes.data(), b);
        if (final && g != 0) throw Error("internal: the whole tree stream does not decode exactly");
        if (!final && !forced && g > g_last) continue;
        out.chunk_ends.push_back(b);
        out.chunk_g6.push_back(g);
        last = b;
        g_last = g;
        if (g == 0) break;  // every wavelet exact: the rest of the stream adds nothing
    }
    out.bytes.resize(last);
    return out;
}

}  // namespace srm
