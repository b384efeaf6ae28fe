// container_writer.cpp - layers, index parts and the file (spec sections 1
// to 3).
//
// Layers follow JPEG 2000's post-compression rate-distortion choice: a
// layer ends every segment's stream at the cut that buys the most
// distortion drop at a slope lambda, lambda chosen so that the file up to
// the layer's end has its target length. A front-to-back read of the file
// is then, at every layer's end, the view-independent optimum for its
// length, and in between within a layer's step of it.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <cstdlib>

#include "container_writer.hpp"
#include "range_encoder.hpp"

extern "C" {
#include "../src/decoder.h"
}

namespace srm {
namespace {

const uint8_t kMagic[4] = {0x89, 'S', 'R', 'M'};
constexpr double kEntryBytes = 1.25;  // what an index entry costs, about
constexpr double kPartBytes = 4;      // a part's check byte, slope and the part it names, about
constexpr double kLayerDb = 1.5;      // the most a layer lowers the distortion, in dB, where that ends it first

void put32(std::vector<uint8_t> &b, uint32_t v) {
    for (int i = 0; i < 4; ++i) b.push_back(uint8_t(v >> (8 * i)));
}
void putvar(std::vector<uint8_t> &b, uint64_t v) {
    if (v > 0xFFFFFFFFu) throw Error("the container would exceed 4 GiB");
    do {
        b.push_back(uint8_t((v & 0x7F) | (v > 0x7F ? 0x80 : 0)));
        v >>= 7;
    } while (v);
}

uint32_t bit_length(uint32_t v) {
    uint32_t b = 0;
    for (; v; v >>= 1) ++b;
    return b;
}

// The cut each segment's stream reaches in each layer: -1 before its first.
struct Plan {
    std::vector<std::vector<int>> cut;  // [layer][segment]
};

// The furthest-reaching choice at slope lambda from cut `from`: the cut i
// that maximises drop - lambda (bytes + entry), staying put at 0.
int best_cut(const SegmentStream &s, int from, double lambda) {
    const double g0 = from < 0 ? s.g0 : s.cut_g[size_t(from)];
    const double r0 = from < 0 ? 0.0 : double(s.cut_bytes[size_t(from)]);
    int best = from;
    double gain = 0;
    for (size_t i = size_t(from + 1); i < s.cut_bytes.size(); ++i) {
        const double v = (g0 - s.cut_g[i]) - lambda * (double(s.cut_bytes[i]) - r0 + kEntryBytes);
        if (v > gain) {
            gain = v;
            best = int(i);
        }
    }
    return best;
}

Plan plan_layers(const std::vector<SegmentStream> &segs, double head, double ratio) {
    Plan p;
    std::vector<int> at(segs.size(), -1);
    double total = head;  // everything: what the last layer reaches
    for (const SegmentStream &s : segs) total += double(s.bytes.size()) + kEntryBytes * double(s.cut_bytes.size());
    auto g_of = [&](size_t s, int c) { return c < 0 ? segs[s].g0 : segs[s].cut_g[size_t(c)]; };
    double g = 0;  // the distortion through the last layer
    for (size_t s = 0; s < segs.size(); ++s) g += g_of(s, -1);
    // A layer ends where the file has grown `ratio` times as much as the
    // layer before added (the first adds a sixteenth of the head or so),
    // or where the distortion has fallen by kLayerDb, whichever comes
    // first: where the curve is steep (just after the head, above all)
    // layers are short, so that a prefix that ends inside one is never far
    // from the best choice of its length.
    const double first = head * (ratio - 1) / 4;
    double before = head, wait = 0;  // `before`: the file through the last layer
    for (int j = 0; j < SRM_MAX_LAYERS; ++j) {
        // A layer adds (ratio - 1) times what the layers before added, or,
        // while nothing fits, a longer step each time.
        wait = wait > 0 ? wait * ratio : std::max(first, (before - head) * (ratio - 1));
        const double target = before + wait, g_target = g * std::pow(10.0, -kLayerDb / 10);
        std::vector<int> next(segs.size());
        if (target >= total || j + 1 == SRM_MAX_LAYERS) {
            for (size_t s = 0; s < segs.size(); ++s) next[s] = int(segs[s].cut_bytes.size()) - 1;
            p.cut.push_back(next);
            break;
        }
        // The file through this layer at slope lambda, and its distortion.
        double g_next = 0;
        auto length = [&](double lambda, std::vector<int> &out) {
            double bytes = before + kPartBytes;
            g_next = 0;
            for (size_t s = 0; s < segs.size(); ++s) {
                out[s] = best_cut(segs[s], at[s], lambda);
                g_next += g_of(s, out[s]);
                if (out[s] == at[s]) continue;
                const double from = at[s] < 0 ? 0.0 : double(segs[s].cut_bytes[size_t(at[s])]);
                bytes += double(segs[s].cut_bytes[size_t(out[s])]) - from + kEntryBytes;
            }
            return bytes;
        };
        // Bisection on log2 lambda for the longest file within both targets.
        double lo = -100, hi = 100;
        std::vector<int> cand(segs.size());
        for (int it = 0; it < 64; ++it) {
            const double mid = 0.5 * (lo + hi);
            const double len = length(std::exp2(mid), cand);
            if (len > target || g_next < g_target) lo = mid;
            else hi = mid;
        }
        double len = length(std::exp2(hi), next);
        if (next == at) {
            // Nothing within both: the first step that moves anything, if
            // the byte target holds it (then one step alone drops more
            // than kLayerDb); else a longer layer, at the next target.
            double a = -100, b = 100;
            for (int it = 0; it < 64; ++it) {
                const double mid = 0.5 * (a + b);
                length(std::exp2(mid), cand);
                if (cand != at) a = mid;
                else b = mid;
            }
            len = length(std::exp2(a), next);
            if (len > target) continue;
        }
        g = 0;
        for (size_t s = 0; s < segs.size(); ++s) g += g_of(s, next[s]);
        before = len;
        wait = 0;
        p.cut.push_back(next);
        at = next;
    }
    return p;
}

}  // namespace

std::vector<uint8_t> write_container(const ContainerInput &in, ContainerLayout *layout) {
    const std::vector<SegmentStream> &segs = *in.segments;
    const uint32_t S = uint32_t(segs.size());
    if (S == 0 || S != (in.trees + in.segment_trees - 1) / in.segment_trees)
        throw Error("internal: segments do not match the trees");
    // The head's length before part 0 is coded: header and base, and about
    // two bytes a segment.
    const double head_guess = 40 + double(in.base->size()) + 2.0 * S;
    const Plan plan = plan_layers(segs, head_guess, in.layer_ratio);
    const uint32_t J = uint32_t(plan.cut.size());

    // Index parts (section 3), contexts carried from part to part.
    double g_max = 0;
    for (const SegmentStream &s : segs) g_max = std::max(g_max, s.g0);
    const float g_max_f = float(g_max);
    srm_index_ctx ctx;
    srm_index_ctx_init(&ctx);
    std::vector<RangeEncoder> enc(J);
    // Each segment's state as the decoder will have it (index.c).
    enum { WAITING, OPEN, COMPLETE };
    std::vector<int> state(S, WAITING);
    std::vector<uint32_t> code(S, 0), last_rise(S, 0);
    std::vector<int> prev(S, -1);
    std::vector<std::vector<uint32_t>> sizes(J, std::vector<uint32_t>(S, 0));
    int32_t last_g0 = 0, slope = 0;
    size_t chunks = 0;
    double stat[6] = {0, 0, 0, 0, 0, 0};
    for (uint32_t j = 0; j < J; ++j) {
        RangeEncoder &e = enc[j];
        // This layer's chunks: whether each ends its stream, its rise and its
        // size in the units it is coded in.
        struct Entry {
            bool chunk = false, last = false;
            uint32_t rise = 0, u = 0, size = 0, code = 0, before = 0;
        };
        std::vector<Entry> en(S);
        for (uint32_t s = 0; s < S; ++s) {
            const SegmentStream &g = segs[s];
            if (state[s] == COMPLETE || g.cut_bytes.empty()) continue;
            const int to = plan.cut[j][s];
            if (to == prev[s]) continue;
            Entry &x = en[s];
            const size_t from_b = prev[s] < 0 ? 0 : g.cut_bytes[size_t(prev[s])];
            x.chunk = true;
            x.before = state[s] == WAITING ? distortion_code(g.g0, g_max_f) : code[s];
            x.size = uint32_t(g.cut_bytes[size_t(to)] - from_b);
            x.last = size_t(to) + 1 == g.cut_bytes.size();
            if (j + 1 == J && !x.last) throw Error("internal: a stream does not end in the last layer");
            if (!x.last) {
                if (x.size % SRM_CHUNK_UNIT) throw Error("internal: a chunk is not a whole number of units");
                x.code = std::max(x.before, distortion_code(g.cut_g[size_t(to)], g_max_f));
                x.rise = x.code - x.before;
            }
            x.u = x.last ? x.size : x.size / SRM_CHUNK_UNIT;
        }
        // The slope code: the one whose predictions miss the sizes least.
        {
            int32_t best = slope;
            long best_miss = -1;
            auto miss = [&](int32_t a) {
                long m = 0;
                for (uint32_t s = 0; s < S; ++s)
                    if (en[s].chunk)
                        m += std::labs(long(bit_length(en[s].u)) -
                                       long(srm_index_predict_length(a, en[s].before, en[s].last, en[s].rise)));
                return m;
            };
            for (int32_t a = -2048; a <= 4095 + 512; a += 8) {
                const long m = miss(a);
                if (best_miss < 0 || m < best_miss) {
                    best_miss = m;
                    best = a;
                }
            }
            for (int32_t a = best - 8; a <= best + 8; ++a) {
                const long m = miss(a);
                if (m < best_miss) {
                    best_miss = m;
                    best = a;
                }
            }
            const double c = e.cost;
            e.sint(ctx.slope, best - slope);
            stat[5] += e.cost - c;
            slope = best;
        }
        uint32_t neighbour = 0;
        for (uint32_t s = 0; s < S; ++s) {
            const Entry &x = en[s];
            if (state[s] == COMPLETE) {
                neighbour = 0;
                continue;
            }
            double c1 = e.cost;
            if (!(j + 1 == J && state[s] == OPEN)) {
                const uint32_t had = state[s] == OPEN && j > 0 && sizes[j - 1][s] > 0;
                e.bit(ctx.chunk[srm_index_chunk_context(state[s] == WAITING ? SEG_WAITING : SEG_OPEN, had, neighbour)],
                      x.chunk);
            } else if (!x.chunk) {
                throw Error("internal: an open stream without a chunk in the last layer");
            }
            neighbour = x.chunk;
            if (!x.chunk) {
                stat[2] += e.cost - c1;
                continue;
            }
            if (state[s] == WAITING) {
                const double cg = e.cost;
                e.sint(ctx.g0, int32_t(x.before) - last_g0);
                stat[4] += e.cost - cg;
                c1 += e.cost - cg;
                last_g0 = int32_t(x.before);
                state[s] = OPEN;
            }
            if (j + 1 < J) e.bit(ctx.last, x.last);
            stat[2] += e.cost - c1;
            c1 = e.cost;
            if (!x.last) e.uint(ctx.rise[srm_index_rise_context(last_rise[s])], x.rise);
            stat[3] += e.cost - c1;
            c1 = e.cost;
            const uint32_t b = bit_length(x.u);
            e.sint(ctx.length[x.last], int32_t(b) - int32_t(srm_index_predict_length(slope, x.before, x.last, x.rise)));
            stat[0] += e.cost - c1;
            c1 = e.cost;
            for (int i = int(b) - 2; i >= 0; --i) e.bypass((x.u >> i) & 1u);
            stat[1] += e.cost - c1;
            sizes[j][s] = x.size;
            ++chunks;
            if (x.last) {
                state[s] = COMPLETE;
            } else {
                code[s] = x.code;
                last_rise[s] = x.rise;
            }
            prev[s] = plan.cut[j][s];
        }
    }
    if (getenv("SRM_INDEX_STATS"))
        fprintf(stderr, "index bits: length %.0f, mantissa %.0f, chunk/last %.0f, rise %.0f, g0 %.0f, slope %.0f; chunks %zu, segments %u, layers %u\n",
                stat[0], stat[1], stat[2], stat[3], stat[4], stat[5], chunks, S, J);
    // Each part ends naming parts ahead (spec 3.4: part 0 names parts 1 ..
    // K, part j the part j + K) by the chunk bytes of the layer before each
    // and its size, in bypass bits, so that no context depends on them:
    // finish the parts from the last.
    std::vector<uint64_t> layer_bytes(J, 0);
    for (uint32_t j = 0; j < J; ++j)
        for (uint32_t s = 0; s < S; ++s) layer_bytes[j] += sizes[j][s];
    std::vector<std::vector<uint8_t>> parts(J);
    const bool creased = in.creases && std::count(in.creases->begin(), in.creases->end(), uint8_t(1)) > 0;
    if (creased && in.creases->size() != in.trees) throw Error("internal: crease bits for another base");
    for (uint32_t j = J; j-- > 0;) {
        // Each value Rice-coded around the one of its kind before it: the
        // layer before's bytes, and the part before's size (for part 1, 0).
        const uint32_t first = j == 0 ? 1 : j + SRM_PARTS_AHEAD, last = j == 0 ? SRM_PARTS_AHEAD : first;
        for (uint32_t i = first; i <= last && i < J; ++i) {
            if (i >= 2) {
                if (layer_bytes[i - 1] > 0xFFFFFFFEu) throw Error("a layer exceeds 4 GiB");
                enc[j].rice(uint32_t(layer_bytes[i - 1]), uint32_t(std::min<uint64_t>(layer_bytes[i - 2], 0xFFFFFFFFu)));
            }
            enc[j].rice(uint32_t(parts[i].size() - 1), i >= 2 ? uint32_t(parts[i - 1].size() - 1) : 0u);
        }
        std::vector<uint8_t> payload = enc[j].finish();
        std::vector<uint8_t> &part = parts[j];
        if (j == 0 && creased) {  // the crease bits first, edge k at bit k mod 8 of byte k / 8
            part.assign((in.trees + 7) / 8, 0);
            for (uint32_t k = 0; k < in.trees; ++k) part[k / 8] |= uint8_t((*in.creases)[k] << (k % 8));
        }
        if (j == 0) {
            uint32_t u;
            std::memcpy(&u, &g_max_f, 4);
            put32(part, u);
        }
        part.insert(part.end(), payload.begin(), payload.end());
        // A later part ends with the low byte of its CRC-32 (spec 3.1).
        if (j > 0) part.push_back(uint8_t(srm_crc32(0, part.data(), part.size())));
    }
    {  // part 0's CRC covers the base mesh too
        uint32_t crc = srm_crc32(0, in.base->data(), in.base->size());
        crc = srm_crc32(crc, parts[0].data(), parts[0].size());
        put32(parts[0], crc);
    }

    // The file: header, base, then each part and its layer's chunks.
    size_t body = in.base->size();
    size_t stream_bytes = 0;
    for (uint32_t j = 0; j < J; ++j) {
        body += parts[j].size();
        for (uint32_t s = 0; s < S; ++s) body += sizes[j][s];
    }
    for (uint32_t s = 0; s < S; ++s) stream_bytes += segs[s].bytes.size();
    std::vector<uint8_t> header(kMagic, kMagic + 4);
    header.push_back(SRM_CONTAINER_VERSION);
    header.push_back(uint8_t(in.profile));
    header.push_back(uint8_t((in.scaled ? SRM_FLAG_SCALED : 0) | (in.frame ? SRM_FLAG_FRAME : 0) |
                             (creased ? SRM_FLAG_CREASES : 0)));
    header.push_back(uint8_t(in.levels));
    header.push_back(uint8_t(in.frame ? in.tangent_shift : in.dir_bits));
    header.push_back(uint8_t(in.segment_trees));
    header.push_back(uint8_t(J));
    header.push_back(uint8_t(in.base_shift));
    putvar(header, in.base_vertices);
    putvar(header, in.base_faces);
    putvar(header, in.trees);
    putvar(header, in.base->size());
    putvar(header, parts[0].size());
    // The file size counts the header, whose length depends on it.
    size_t file_size = 0;
    for (size_t hl = header.size() + 5; ; ++hl) {
        std::vector<uint8_t> t;
        putvar(t, body + hl);
        if (header.size() + t.size() + 4 == hl) {
            file_size = body + hl;
            break;
        }
        if (hl > header.size() + 9) throw Error("internal: header length");
    }
    putvar(header, file_size);
    put32(header, srm_crc32(0, header.data(), header.size()));

    std::vector<uint8_t> file = header;
    file.insert(file.end(), in.base->begin(), in.base->end());
    ContainerLayout lay;
    lay.header = header.size();
    lay.base = in.base->size();
    std::vector<int> prev2(S, -1);
    for (uint32_t j = 0; j < J; ++j) {
        file.insert(file.end(), parts[j].begin(), parts[j].end());
        lay.part_bytes.push_back(parts[j].size());
        lay.index += parts[j].size();
        if (j == 0) lay.head = file.size();
        for (uint32_t s = 0; s < S; ++s) {
            if (!sizes[j][s]) continue;
            const size_t from = prev2[s] < 0 ? 0 : segs[s].cut_bytes[size_t(prev2[s])];
            file.insert(file.end(), segs[s].bytes.begin() + long(from), segs[s].bytes.begin() + long(from + sizes[j][s]));
            prev2[s] = plan.cut[j][s];
        }
        lay.layer_end.push_back(file.size());
    }
    if (file.size() != file_size) throw Error("internal: the file is not as long as its header says");
    lay.chunks = chunks;
    if (getenv("SRM_INDEX_STATS")) {
        for (size_t j = 0; j < lay.layer_end.size(); ++j) fprintf(stderr, "%zu ", lay.layer_end[j]);
        fprintf(stderr, "\n");
    }
    lay.stream_bytes = stream_bytes;
    if (layout) *layout = lay;
    return file;
}

}  // namespace srm
