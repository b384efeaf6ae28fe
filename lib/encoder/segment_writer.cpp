// segment_writer.cpp - one segment's SPIHT stream and its cut points.
//
// The symbols come from the decoder's own srm_spiht_run(), driven by an io
// that knows the coefficients: the encoder cannot drift from the decoder.
#include <algorithm>

#include "range_encoder.hpp"
#include "segment_writer.hpp"

extern "C" {
#include "../src/decoder.h"
}

namespace srm {
namespace {

struct Writer {
    const srm_forest *f;
    const std::vector<const Coef *> *nodes;
    std::vector<uint32_t> desc, grand;  // largest magnitude below a node / below its children
    uint32_t top = 0, dir_bits = 0;
    RangeEncoder enc;
    uint64_t decided = 0;              // bytes a decoder needs for the last symbol coded
    std::vector<uint64_t> pass_ends;   // those bytes at each pass end
    std::vector<uint8_t> sent_x, sent_y;  // direction bits written per node and axis

    size_t at(uint32_t node) const { return size_t(SRM_NODE_TREE(node)) * f->stride + SRM_NODE_INDEX(node); }

    void bypass(uint32_t value, uint32_t n) {
        for (uint32_t i = n; i-- > 0;) {
            decided = 4 + enc.shifts();
            enc.bypass((value >> i) & 1u);
        }
    }

    static int32_t symbol(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits, srm_ctx *cx) {
        Writer &w = *static_cast<Writer *>(ctx);
        // TOP and PASS_END name no node: look one up only for the others.
        auto coef = [&]() -> const Coef & { return *(*w.nodes).at(w.at(node)); };
        uint32_t v = 0, n = 1;
        switch (kind) {
        case SRM_SYM_TOP: v = w.top; n = 5; break;
        case SRM_SYM_COEF: v = (coef().mag >> plane) != 0; break;
        case SRM_SYM_DESC: v = (w.desc[w.at(node)] >> plane) != 0; break;
        case SRM_SYM_GRAND: v = (w.grand[w.at(node)] >> plane) != 0; break;
        case SRM_SYM_SIGN: v = coef().neg; break;
        case SRM_SYM_DIR_X:
        case SRM_SYM_DIR_Y: {
            // The code's next `bits` bits, from the top: the first ones with
            // the significance, then one per refinement.
            const Coef &c = coef();
            uint8_t &sent = (kind == SRM_SYM_DIR_X ? w.sent_x : w.sent_y)[w.at(node)];
            if (sent + bits > c.bits) throw Error("internal: more direction bits asked for than the code has");
            v = ((kind == SRM_SYM_DIR_X ? c.cx : c.cy) >> (c.bits - sent - bits)) & ((1u << bits) - 1u);
            n = bits;
            sent = uint8_t(sent + bits);
            break;
        }
        case SRM_SYM_REFINE: v = (coef().mag >> plane) & 1u; break;
        case SRM_SYM_PASS_END: w.pass_ends.push_back(w.decided); return 0;
        default: throw Error("internal: unknown SPIHT symbol");
        }
        // The quantizer picked as many direction bits as the decoder reads
        // in all for the plane the node turns significant at.
        if (kind == SRM_SYM_SIGN && w.dir_bits && coef().bits != srm_direction_bits(plane, w.dir_bits))
            throw Error("internal: direction bits disagree with the significance plane");
        if (cx) {
            if (n != 1) throw Error("internal: a context for a symbol of several bits");
            w.decided = 4 + w.enc.shifts();
            w.enc.bit(*cx, v);
        } else {
            w.bypass(v, n);
        }
        return static_cast<int32_t>(v);
    }
};

}  // namespace

SegmentStream write_segment(const srm_forest &f, uint32_t levels, bool scaled, uint32_t dir_bits, uint32_t tangent_shift,
                            const std::vector<const Coef *> &nodes) {
    SegmentStream out;
    Writer w;
    w.f = &f;
    w.nodes = &nodes;
    w.desc.assign(nodes.size(), 0);
    w.grand.assign(nodes.size(), 0);
    w.sent_x.assign(nodes.size(), 0);
    w.sent_y.assign(nodes.size(), 0);
    w.dir_bits = dir_bits;
    uint32_t most = 0;
    for (uint32_t t = 0; t < f.num_trees; ++t) {
        const srm_shape &s = *f.shapes[f.boundary[t]];
        const size_t base = size_t(t) * f.stride;
        for (uint32_t i = s.count; i-- > 0;) {
            most = std::max(most, nodes[base + i]->mag);
            for (uint32_t c = s.first_child[i]; c < s.first_child[i] + s.num_children[i]; ++c) {
                w.desc[base + i] = std::max({w.desc[base + i], nodes[base + c]->mag, w.desc[base + c]});
                w.grand[base + i] = std::max(w.grand[base + i], w.desc[base + c]);
            }
        }
    }
    out.g0 = segment_distortion6(f, levels, scaled, dir_bits, tangent_shift, nodes, nullptr, 0) / 6.0;
    if (most == 0) return out;  // all wavelets zero: no stream, no chunk
    while ((most >> w.top) > 1) ++w.top;
    std::vector<srm_coef> coef(nodes.size());
    std::vector<uint8_t> scratch(srm_spiht_scratch_size(f.num_trees, f.stride));
    srm_spiht_io io{Writer::symbol, &w};
    if (srm_spiht_run(&f, dir_bits, &io, coef.data(), scratch.data()) != SRM_OK)
        throw Error("internal: SPIHT refused the encoder's segment");
    // The decoder reads a stream as a prefix (section 7): the last symbol
    // needs the bytes it is decided with, zeros the encoder would drop
    // included.
    out.bytes = w.enc.finish();
    if (out.bytes.size() < w.decided) out.bytes.resize(w.decided, 0);
    const auto g_at = [&](size_t b) {
        return segment_distortion6(f, levels, scaled, dir_bits, tangent_shift, nodes, out.bytes.data(), b) / 6.0;
    };
    // Those bytes are a bound: the decoder decides a bit as soon as the
    // bytes it holds leave one answer (3.2), often a byte or two earlier.
    while (out.bytes.size() > 1 && g_at(out.bytes.size() - 1) == 0) out.bytes.pop_back();

    // Candidate cuts: the bytes a decoder needs for each pass, rounded up to
    // whole units of chunk bytes (section 3.4), or the end of the stream.
    std::vector<size_t> cand;
    for (uint64_t b : w.pass_ends) {
        const size_t at = static_cast<size_t>((b + SRM_CHUNK_UNIT - 1) / SRM_CHUNK_UNIT * SRM_CHUNK_UNIT);
        cand.push_back(std::min(at, out.bytes.size()));
    }
    cand.push_back(out.bytes.size());
    std::sort(cand.begin(), cand.end());
    cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
    cand.erase(std::remove(cand.begin(), cand.end(), size_t(0)), cand.end());

    // Keep a cut where the distortion falls below the last one kept (a
    // partly refined coefficient can sit further from its value than
    // before). The stream ends where the distortion first reaches 0: the
    // bits after it only confirm what is already exact.
    // A pass end's cut moves a unit earlier while that decodes the same.
    double g_last = out.g0;
    for (size_t i = 0; i < cand.size(); ++i) {
        size_t b = cand[i];
        const bool final = i + 1 == cand.size();
        const double g = g_at(b);
        if (final && g != 0) throw Error("internal: the whole segment stream does not decode exactly");
        if (!(g < g_last)) continue;
        const size_t kept = out.cut_bytes.empty() ? 0 : out.cut_bytes.back();
        while (!final && b > kept + SRM_CHUNK_UNIT && g_at(b - SRM_CHUNK_UNIT) == g) b -= SRM_CHUNK_UNIT;
        out.cut_bytes.push_back(b);
        out.cut_g.push_back(g);
        g_last = g;
        if (g == 0) break;
    }
    out.bytes.resize(out.cut_bytes.back());
    return out;
}

}  // namespace srm
