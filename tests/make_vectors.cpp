// make_vectors.cpp - writes spec/vectors/draco: Draco streams made by
// libdraco, with the expected decoder result in VECTORS. Run by
// "make vectors"; the output is committed and then frozen: tests compare
// against the files, not against libdraco. With a second directory ("make
// vectors-container") it also writes the container vectors there
// (spec/container.md, section 10).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "draco/compression/encode.h"
#include "draco/mesh/mesh.h"
#include "draco/metadata/geometry_metadata.h"
#include "srmesh.h"
#include "srmesh_encoder.hpp"
#include "draco_fixtures.hpp"
#include "vectors_common.h"
#include "../lib/encoder/container_writer.hpp"

extern "C" {
#include "../lib/src/decoder.h"
}

namespace {

const char *coding_word(int c) {
    switch (c) {
    case SRM_DRACO_CODING_TAGGED: return "tagged";
    case SRM_DRACO_CODING_RAW: return "raw";
    case SRM_DRACO_CODING_PLAIN: return "plain";
    default: return "none";
    }
}

struct Writer {
    std::string dir;
    std::FILE *list;

    void add(const std::string &name, const std::vector<uint8_t> &stream, const std::string &note) {
        srm::write_file(dir + "/" + name, stream);
        srm_draco_info info;
        srm_error e = srm_draco_probe(stream.data(), stream.size(), &info);
        srm_draco_mesh m;
        std::vector<uint8_t> ws;
        if (e == SRM_OK) {
            ws.resize(srm_draco_workspace_size(&info));
            e = srm_draco_decode(stream.data(), stream.size(), ws.data(), ws.size(), &m);
        }
        if (e != SRM_OK) {
            std::fprintf(list, "%-28s %-3d %s  # %s\n", name.c_str(), static_cast<int>(e), "-", note.c_str());
            std::printf("%-28s %5zu bytes  error %d: %s\n", name.c_str(), stream.size(), e, srm_error_string(e));
            return;
        }
        // Cross-check with libdraco before freezing anything.
        const srm::DracoReference ref = srm::decode_draco_reference(stream);
        std::vector<float> f(3 * static_cast<size_t>(m.info.num_points));
        srm_grid_to_float(&m.grid, m.positions, m.info.num_points, f.data());
        if (ref.indices.size() != 3 * static_cast<size_t>(m.info.num_faces) ||
            std::memcmp(ref.indices.data(), m.indices, ref.indices.size() * 4) != 0 ||
            std::memcmp(ref.grid.data(), m.positions, f.size() * 4) != 0 ||
            std::memcmp(ref.positions.data(), f.data(), f.size() * 4) != 0)
            throw srm::Error(name + ": the C99 decoder and libdraco disagree; no vector written");
        std::fprintf(list, "%-28s %-3d %u %u %u %s %s %d %08x %08x %08x  # %s\n", name.c_str(), 0, m.info.num_faces,
                     m.info.num_points, m.grid.bits, coding_word(m.info.index_coding),
                     coding_word(m.info.position_coding), m.info.prediction,
                     crc32_words(m.indices, 3 * static_cast<size_t>(m.info.num_faces)),
                     crc32_words(m.positions, f.size()), crc32_words(f.data(), f.size()), note.c_str());
        std::printf("%-28s %5zu bytes  %u faces, %u points, indices %s, positions %s\n", name.c_str(), stream.size(),
                    m.info.num_faces, m.info.num_points, coding_word(m.info.index_coding),
                    coding_word(m.info.position_coding));
    }
};

}  // namespace

using fixtures::concat;

// ---- Container vectors (spec/container.md, section 10) -------------------
//
// Containers from the encoder, and containers crafted here that the remesher
// would never produce: a chosen base mesh, chosen levels and chosen quantized
// coefficients at chosen lattice vertices, coded by the encoder's own
// segment and container writers. Every container is decoded by the C99
// decoder before it is written (a crafted one must rebuild, at full rate,
// exactly the positions the closed loop here computes), and every VECTORS
// line is what the C99 decoder gives for its rule.
namespace cv {

using srm::Coef;

[[noreturn]] void fail(const std::string &what) { throw srm::Error(what); }

void ok(srm_error e, const std::string &what) {
    if (e != SRM_OK) fail(what + ": " + srm_error_string(e));
}

// A decoder set up from a copy of the head alone.
struct Dec {
    srm_info info{};
    std::vector<uint8_t> ws;
    srm_decoder *d = nullptr;
    Dec(const std::vector<uint8_t> &file, uint32_t level) {
        ok(srm_read_header(file.data(), file.size(), &info), "header");
        ws.resize(srm_decoder_workspace_size(&info, level));
        if (ws.empty()) fail("no workspace size");
        const std::vector<uint8_t> head(file.begin(), file.begin() + long(info.head_size));
        ok(srm_decoder_init(&d, ws.data(), ws.size(), head.data(), head.size(), level), "decoder init");
    }
    Dec(const Dec &) = delete;
    Dec &operator=(const Dec &) = delete;
    srm_status status() const {
        srm_status s;
        ok(srm_decoder_status(d, &s), "status");
        return s;
    }
    srm_error feed(const std::vector<uint8_t> &file, uint64_t offset, uint64_t size) {
        return srm_decoder_feed(d, offset, file.data() + offset, size_t(size));
    }
    // Index parts until `parts` are held, each fed as a range of its own.
    void feed_parts(const std::vector<uint8_t> &file, uint32_t parts) {
        for (srm_status s = status(); s.parts_held < parts; s = status())
            ok(feed(file, s.next_part_offset, s.next_part_size), "feeding an index part");
    }
};

// A unit of the file (section 1): an index part or a non-empty chunk.
struct Unit {
    uint64_t offset = 0, size = 0;
    bool part = false;
    uint32_t layer = 0, segment = 0;
    uint64_t end() const { return offset + size; }
};

struct Layout {
    srm_info info{};
    std::vector<Unit> parts;                // parts[j]; part 0 ends the head
    std::vector<std::vector<Unit>> chunks;  // chunks[s][j] for the segment's entries; size 0: empty
    std::vector<Unit> units;                // every unit after the head, in file order
    // Layer j's non-empty chunks, in file order.
    std::vector<Unit> layer(uint32_t j) const {
        std::vector<Unit> out;
        for (const Unit &u : units)
            if (!u.part && u.layer == j) out.push_back(u);
        return out;
    }
    // Segment s's non-empty chunks, in order.
    std::vector<Unit> own(uint32_t s) const {
        std::vector<Unit> out;
        for (const Unit &c : chunks[s])
            if (c.size) out.push_back(c);
        return out;
    }
    // The layers that have chunks, in order.
    std::vector<uint32_t> busy_layers() const {
        std::vector<uint32_t> out;
        for (uint32_t j = 0; j < parts.size(); ++j)
            if (!layer(j).empty()) out.push_back(j);
        return out;
    }
    // Where layer j's chunks start and end (the next part starts at the end).
    uint64_t layer_start(uint32_t j) const { return parts[j].end(); }
    uint64_t layer_end(uint32_t j) const { return j + 1 < parts.size() ? parts[j + 1].offset : info.file_size; }
};

Layout layout_of(const std::vector<uint8_t> &file) {
    Dec d(file, 0);
    Layout lay;
    lay.info = d.info;
    Unit p0;
    p0.offset = d.info.header_size + d.info.base_size;
    p0.size = d.info.part0_size;
    p0.part = true;
    lay.parts.push_back(p0);
    for (srm_status s = d.status(); s.parts_held < d.info.layers; s = d.status()) {
        Unit p;
        p.offset = s.next_part_offset;
        p.size = s.next_part_size;
        p.part = true;
        p.layer = s.parts_held;
        lay.parts.push_back(p);
        lay.units.push_back(p);
        ok(d.feed(file, p.offset, p.size), "feeding an index part");
    }
    lay.chunks.resize(d.info.num_segments);
    for (uint32_t s = 0; s < d.info.num_segments; ++s) {
        srm_segment_info g;
        ok(srm_decoder_segment(d.d, s, &g), "segment");
        for (uint32_t j = 0; j < g.num_chunks; ++j) {
            Unit c;
            uint32_t size = 0;
            ok(srm_decoder_chunk(d.d, s, j, &size, &c.offset, nullptr), "chunk");
            c.size = size;
            c.layer = j;
            c.segment = s;
            lay.chunks[s].push_back(c);
            if (size) lay.units.push_back(c);
        }
    }
    std::sort(lay.units.begin(), lay.units.end(), [](const Unit &a, const Unit &b) { return a.offset < b.offset; });
    // Section 1: the units after the head tile the file.
    uint64_t at = d.info.head_size;
    for (const Unit &u : lay.units) {
        if (u.offset != at) fail("the units do not tile the file");
        at = u.end();
    }
    if (at != d.info.file_size) fail("the units do not end at file_size");
    return lay;
}

// The bytes a front-to-back read of the first n bytes takes: the head, then
// the whole units among them (8.2).
uint64_t whole_units(const Layout &lay, uint64_t n) {
    uint64_t at = lay.info.head_size;
    for (const Unit &u : lay.units) {
        if (u.end() > n) break;
        at = u.end();
    }
    return at;
}

// Whether the first n bytes end inside a chunk (not inside a part).
bool ends_in_chunk(const Layout &lay, uint64_t n) {
    const uint64_t at = whole_units(lay, n);
    for (const Unit &u : lay.units)
        if (u.offset == at) return at < n && !u.part;
    return false;
}

struct Result {
    uint32_t vertices = 0, faces = 0, crc_grid = 0, crc_indices = 0;
    std::vector<int32_t> grid;
};

Result rebuild(Dec &d) {
    srm_mesh m;
    ok(srm_decoder_reconstruct(d.d, &m), "reconstruct");
    Result r;
    r.vertices = m.num_vertices;
    r.faces = m.num_faces;
    r.crc_grid = crc32_words(m.grid_positions, 3 * size_t(m.num_vertices));
    r.crc_indices = crc32_words(m.indices, 3 * size_t(m.num_faces));
    r.grid.assign(m.grid_positions, m.grid_positions + 3 * size_t(m.num_vertices));
    return r;
}

// Non-empty chunks held of a segment of n non-empty chunks under a rule.
uint32_t rule_chunks(const std::string &rule, uint32_t n) {
    if (rule == "none") return 0;
    if (rule == "first") return n ? 1 : 0;
    if (rule == "half") return (n + 1) / 2;
    return n;
}

// A range rule: the head and index parts 0 .. parts - 1 held, then ranges
// fed in turn as whole units (srm_decoder_feed), each with the error 8.2
// gives it.
struct Range {
    uint64_t offset, size;
    srm_error error;
};
struct Feed {
    uint32_t parts;
    std::vector<Range> ranges;
    std::string what;
    std::string rule() const {
        std::string r = "feed:" + std::to_string(parts) + ":";
        for (size_t i = 0; i < ranges.size(); ++i)
            r += (i ? "," : "") + std::to_string(ranges[i].offset) + "+" + std::to_string(ranges[i].size) + "=" +
                 std::to_string(int(ranges[i].error));
        return r;
    }
};

Result decode_rule(const std::vector<uint8_t> &file, const Layout &lay, uint32_t level, const std::string &rule,
                   const Feed *feed) {
    Dec d(file, level);
    const srm_info &info = lay.info;
    if (rule == "all") {
        ok(d.feed(file, info.head_size, info.file_size - info.head_size), "feeding the whole file");
    } else if (rule == "first" || rule == "half") {
        d.feed_parts(file, info.layers);
        for (uint32_t s = 0; s < info.num_segments; ++s) {
            const std::vector<Unit> own = lay.own(s);
            const uint32_t k = rule_chunks(rule, uint32_t(own.size()));
            for (uint32_t i = 0; i < k; ++i) ok(d.feed(file, own[i].offset, own[i].size), "feeding a chunk");
        }
    } else if (rule.compare(0, 7, "prefix:") == 0 || rule.compare(0, 7, "stream:") == 0) {
        // prefix: the whole units among the first n bytes, as a front-to-back
        // read takes them. stream: those and the start of the chunk the read
        // ends inside, which a front-to-back reader may keep (8.2) and this
        // library does.
        const uint64_t n = std::stoull(rule.substr(7));
        uint64_t taken = 0;
        Dec reader(file, level);
        ok(srm_decoder_feed_stream(reader.d, 0, file.data(), size_t(n), &taken), "front-to-back read");
        if (taken != whole_units(lay, n)) fail("a prefix takes other bytes than its whole units");
        const srm_status st = reader.status();
        if (st.prefix_held != taken) fail("prefix_held is not what a prefix took");
        if (st.partial_bytes != (ends_in_chunk(lay, n) ? n - taken : 0)) fail("partial_bytes is not the chunk's start");
        if (rule[0] == 's') return rebuild(reader);
        ok(d.feed(file, info.head_size, taken - info.head_size), "feeding a prefix's whole units");
        return rebuild(d);
    } else if (feed) {
        d.feed_parts(file, feed->parts);
        for (const Range &r : feed->ranges) {
            const srm_error e = d.feed(file, r.offset, r.size);
            if (e != r.error)
                fail(feed->what + ": the decoder answers " + std::to_string(int(e)) + ", section 8.2 says " +
                     std::to_string(int(r.error)));
        }
    } else if (rule != "none") {
        fail("unknown rule " + rule);
    }
    return rebuild(d);
}

// Prefix lengths worth a line: the head; for the first layers, the first
// three layers that have chunks and the last layer: the start of the
// layer's part (the end of the layer before), inside it and its end (for a
// later part: some index parts held, not all), inside and at the end of the
// layer's first chunk; the file less a byte, the file.
std::vector<uint64_t> prefix_points(const Layout &lay) {
    std::set<uint64_t> n;
    const uint32_t J = uint32_t(lay.parts.size());
    std::set<uint32_t> layers = {0, 1, 2, J - 1};
    const std::vector<uint32_t> busy = lay.busy_layers();
    for (size_t i = 0; i < busy.size() && i < 3; ++i) layers.insert(busy[i]);
    n.insert(lay.info.head_size);
    for (uint32_t j : layers) {
        if (j >= J) continue;
        if (j > 0) {
            const Unit &p = lay.parts[j];
            n.insert(p.offset);
            n.insert(p.offset + p.size / 2);
            n.insert(p.end());
        }
        const std::vector<Unit> chunks = lay.layer(j);
        if (!chunks.empty()) {
            n.insert(chunks[0].offset + chunks[0].size / 2);
            n.insert(chunks[0].end());
        }
    }
    n.insert(lay.info.file_size - 1);
    n.insert(lay.info.file_size);
    return std::vector<uint64_t>(n.begin(), n.end());
}

// A prefix that ends inside a chunk between the two direction bits of a
// refinement (section 7: the magnitude bit stays, the direction does not
// change), or 0 when the file has none: each chunk is tried, one byte
// more at a time, with its segment's chunks before it.
struct SplitFinder {
    srm_rc rc{};
    int prev = -1, prev2 = -1;
    uint32_t prev_bits = 0;
    bool found = false;
    static int32_t symbol(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits, srm_ctx *c) {
        SplitFinder &f = *static_cast<SplitFinder *>(ctx);
        const int32_t v = srm_spiht_rc_symbol(&f.rc, kind, node, plane, bits, c);
        if (v < 0 && kind == SRM_SYM_DIR_Y && f.prev == SRM_SYM_DIR_X && f.prev2 == SRM_SYM_REFINE) f.found = true;
        if (kind != SRM_SYM_PASS_END) {
            f.prev2 = f.prev;
            f.prev = kind;
            f.prev_bits = bits;
        }
        return v;
    }
};

uint64_t split_refinement_point(const std::vector<uint8_t> &file, const Layout &lay) {
    Dec dec(file, lay.info.levels);
    uint64_t taken = 0;
    ok(srm_decoder_feed_stream(dec.d, lay.info.head_size, file.data() + lay.info.head_size,
                               file.size() - size_t(lay.info.head_size), &taken),
       "front-to-back read");
    const srm_decoder *d = dec.d;
    const uint32_t G = lay.info.segment_trees;
    std::vector<srm_coef> coef(size_t(G) * d->forest_stride);
    std::vector<uint8_t> scratch(srm_spiht_scratch_size(G, d->forest_stride));
    for (uint32_t s = 0; s < lay.info.num_segments; ++s) {
        const srm_forest f = srm_segment_forest(d, s);
        std::vector<srm_piece> pieces;
        for (const Unit &c : lay.chunks[s]) {
            if (!c.size) continue;
            for (uint64_t n = 1; n < c.size; ++n) {
                std::vector<srm_piece> held = pieces;
                held.push_back(srm_piece{file.data() + c.offset, uint32_t(n)});
                SplitFinder finder;
                srm_rc_init_pieces(&finder.rc, held.data(), uint32_t(held.size()), 1);
                const srm_spiht_io io{SplitFinder::symbol, &finder};
                ok(srm_spiht_run(&f, lay.info.dir_bits, &io, coef.data(), scratch.data()), "SPIHT");
                if (finder.found) return c.offset + n;
            }
            pieces.push_back(srm_piece{file.data() + c.offset, uint32_t(c.size)});
        }
    }
    return 0;
}

// Range rules (8.2) this file can show: what must be refused, and what must
// be taken.
std::vector<Feed> range_rules(const Layout &lay) {
    std::vector<Feed> out;
    const uint32_t J = uint32_t(lay.parts.size()), S = lay.info.num_segments;
    const srm_error kOrder = SRM_E_CHUNK_ORDER;
    const uint64_t head = lay.info.head_size;
    auto layer_range = [&](uint32_t j) {
        return Range{lay.layer_start(j), lay.layer_end(j) - lay.layer_start(j), SRM_OK};
    };
    auto name = [](const char *what, uint32_t j) { return std::string(what) + " " + std::to_string(j); };
    const std::vector<uint32_t> busy = lay.busy_layers();
    // A range that starts inside a chunk.
    for (const Unit &u : lay.units)
        if (!u.part && u.size >= 2) {
            out.push_back({J, {{u.offset + 1, u.size - 1, kOrder}}, "starts inside a chunk"});
            break;
        }
    // A range that starts in the head.
    if (!lay.units.empty())
        out.push_back({J, {{head - 1, 1 + lay.units[0].size, kOrder}}, "starts in the head"});
    // The first layer with chunks: all are their segments' first.
    if (!busy.empty()) {
        const uint32_t j0 = busy[0];
        const std::vector<Unit> c = lay.layer(j0);
        if (c.size() >= 2) {
            // A range that ends inside a chunk: the whole chunk before it is taken.
            out.push_back({J, {{c[0].offset, c[0].size + c[1].size - 1, kOrder}},
                           name("ends inside the second chunk of layer", j0) + " (the first is taken)"});
            // Several segments' chunks of a layer in one range, then of the
            // next layer with chunks.
            Feed f{J, {layer_range(j0)}, name("several segments' chunks of layer", j0) + " in one range"};
            if (busy.size() >= 2) {
                f.ranges.push_back(layer_range(busy[1]));
                f.what += ", then of layer " + std::to_string(busy[1]);
            }
            out.push_back(f);
        }
    }
    // A segment's chunk before the one it needs, then in order, then again.
    for (uint32_t s = 0; s < S; ++s) {
        const std::vector<Unit> own = lay.own(s);
        if (own.size() < 2) continue;
        out.push_back({J,
                       {{own[1].offset, own[1].size, kOrder},
                        {own[0].offset, own[0].size, SRM_OK},
                        {own[0].offset, own[0].size, SRM_OK},
                        {own[1].offset, own[1].size, SRM_OK}},
                       "segment " + std::to_string(s) + ": chunk " + std::to_string(own[1].layer) + " before chunk " +
                           std::to_string(own[0].layer) + ", then both (the first twice: held, skipped)"});
        break;
    }
    // Empty chunks count as held: a segment's first non-empty chunks with
    // empty ones before and between them.
    for (uint32_t s = 0; s < S; ++s) {
        const std::vector<Unit> own = lay.own(s);
        if (own.size() < 2 || own[1].layer == own[0].layer + 1) continue;
        out.push_back({J, {{own[0].offset, own[0].size, SRM_OK}, {own[1].offset, own[1].size, SRM_OK}},
                       "segment " + std::to_string(s) + ": chunks " + std::to_string(own[0].layer) + " and " +
                           std::to_string(own[1].layer) + ", the empty chunks between them passed"});
        break;
    }
    if (J >= 2) {
        // A chunk of a layer whose part is not held.
        for (uint32_t j : busy)
            if (j >= 1) {
                const Unit c = lay.layer(j)[0];
                out.push_back({j, {{c.offset, c.size, kOrder}}, name("a chunk of layer", j) + " before its part"});
                break;
            }
        // From the head on, through a later layer with chunks, in one range:
        // taking a part makes its layer and the next part placeable.
        uint32_t j1 = 1;
        for (uint32_t j : busy)
            if (j >= 1) {
                j1 = j;
                break;
            }
        out.push_back({1, {{head, lay.layer_end(j1) - head, SRM_OK}}, name("layers 0 to", j1) + " and their parts in one range"});
        // A range that ends inside a part: the units before it are taken,
        // the part is not.
        out.push_back({1, {{head, lay.parts[j1].end() - 1 - head, kOrder}},
                       name("from the head to part", j1) + " less its last byte (the units before it are taken)"});
        // A part already held is skipped.
        Feed f{J, {}, "part 1 (held: skipped) and layer 1"};
        if (!lay.layer(0).empty()) {
            f.ranges.push_back(layer_range(0));
            f.what = "layer 0, then " + f.what;
        }
        f.ranges.push_back({lay.parts[1].offset, lay.layer_end(1) - lay.parts[1].offset, SRM_OK});
        out.push_back(f);
    }
    // A part that is not the next one.
    if (J >= 3) out.push_back({1, {{lay.parts[2].offset, lay.parts[2].size, kOrder}}, "part 2 before part 1"});
    return out;
}

// One container into the directory and its lines into VECTORS.
struct Vectors {
    std::string dir;
    std::FILE *list = nullptr;
    size_t bytes = 0;
    size_t partial = 0;  // stream lines whose chunk start changes the mesh
    size_t splits = 0;   // files with a prefix between a refinement's two direction bits

    void add(const std::string &name, const std::vector<uint8_t> &file, const std::string &covers) {
        const Layout lay = layout_of(file);
        const srm_info &info = lay.info;
        const uint32_t L = info.levels;
        std::fprintf(list, "# %s: %s\n", name.c_str(), covers.c_str());
        auto line = [&](uint32_t level, const std::string &rule, const Feed *feed) {
            const Result r = decode_rule(file, lay, level, rule, feed);
            std::fprintf(list, "%-24s %u %-10s %u %u %08x %08x%s%s\n", name.c_str(), level, rule.c_str(), r.vertices,
                         r.faces, r.crc_grid, r.crc_indices, feed ? "  # " : "", feed ? feed->what.c_str() : "");
            return r;
        };
        // The full rate, as a decoder fed the file in one range and as a
        // front-to-back reader: the same mesh.
        const Result all = line(L, "all", nullptr);
        {
            Dec reader(file, L);
            uint64_t taken = 0;
            ok(srm_decoder_feed_stream(reader.d, 0, file.data(), file.size(), &taken), "front-to-back read");
            if (taken != file.size() || rebuild(reader).grid != all.grid)
                fail(name + ": a front-to-back read of the whole file rebuilds another mesh");
        }
        for (const char *rule : {"none", "first", "half"}) line(L, rule, nullptr);
        if (L >= 2)
            for (const char *rule : {"none", "first", "half", "all"}) line(L - 1, rule, nullptr);
        line(0, "all", nullptr);
        std::vector<uint64_t> points = prefix_points(lay);
        if (const uint64_t split = split_refinement_point(file, lay)) {
            if (std::find(points.begin(), points.end(), split) == points.end()) points.push_back(split);
            std::sort(points.begin(), points.end());
            ++splits;
        }
        for (uint64_t n : points) {
            const Result whole = line(L, "prefix:" + std::to_string(n), nullptr);
            if (ends_in_chunk(lay, n) && line(L, "stream:" + std::to_string(n), nullptr).grid != whole.grid) ++partial;
        }
        for (const Feed &f : range_rules(lay)) line(L, f.rule(), &f);
        srm::write_file(dir + "/" + name, file);
        bytes += file.size();
        uint32_t nonempty = 0;
        for (const Unit &u : lay.units) nonempty += !u.part;
        std::printf("%-24s %5zu bytes: head %llu, %u levels, D %u, G %u, %u trees, %u segments, %u layers, %u chunks\n",
                    name.c_str(), file.size(), (unsigned long long)info.head_size, L, info.dir_bits,
                    info.segment_trees, info.num_trees, info.num_segments, info.layers, nonempty);
    }
};

// ---- crafted containers ----------------------------------------------------

// A base mesh through libdraco and the C99 decoder: the faces and vertices
// in the order a decoder has them, and their topology.
struct Base {
    std::vector<uint8_t> draco, dws;
    srm_draco_mesh dm{};
    srm::BaseTopology bt;
};

std::unique_ptr<Base> make_base(const srm::Mesh &mesh) {
    std::unique_ptr<Base> b(new Base);
    b->draco = srm::encode_draco(mesh, srm::DracoOptions());  // edgebreaker: profile 2
    srm_draco_info di;
    ok(srm_draco_probe(b->draco.data(), b->draco.size(), &di), "base probe");
    b->dws.resize(srm_draco_workspace_size(&di));
    ok(srm_draco_decode(b->draco.data(), b->draco.size(), b->dws.data(), b->dws.size(), &b->dm), "base decode");
    if (b->dm.info.num_faces != mesh.num_faces()) fail("the base mesh lost faces");
    b->bt.build(std::vector<uint32_t>(b->dm.indices, b->dm.indices + 3 * size_t(b->dm.info.num_faces)),
                b->dm.info.num_points);
    return b;
}

struct EdgeItem {
    srm_pt p, q;
    uint32_t vid;
};

void collect_edge(void *ctx, const srm_pt *p, const srm_pt *q, uint32_t vid) {
    static_cast<std::vector<EdgeItem> *>(ctx)->push_back({*p, *q, vid});
}

// The level-L lattice over a base: each level's new vertices, as the
// midpoints of the edges of 4.3 in canonical order.
struct Lattice {
    uint32_t L = 0, n = 0, V = 0;
    std::vector<std::vector<EdgeItem>> level;  // level[l - 1]
    Lattice(const srm_topo &t, uint32_t levels) : L(levels), n(1u << levels) {
        V = srm_lattice_vertex_count(&t, n);
        level.resize(L);
        for (uint32_t l = 1; l <= L; ++l) srm_for_each_edge(&t, n, 1u << (L - l + 1), collect_edge, &level[l - 1]);
    }
};

// A chosen coefficient: the magnitude (as decoded at full rate), the sign and
// the direction codes (taken modulo 2^B, B the bits its plane gets).
struct Pick {
    uint32_t mag = 0;
    bool neg = false;
    uint32_t cx = 0, cy = 0;
};
// level, the node's place among its level's new vertices (canonical order).
using PickFn = std::function<Pick(uint32_t level, uint32_t index)>;
// The wavelet of a coefficient under a level's scale.
using WaveletFn = std::function<void(const Coef &c, uint32_t scale, int32_t out[3])>;

constexpr int64_t kPositionLimit = int64_t(1) << 29;

// Positions at level L as a decoder rebuilds them (8.3), with the wavelets of
// wf: the closed loop.
std::vector<int32_t> closed_loop(const Base &b, const Lattice &lat, const std::vector<Coef> &coef, bool scaled,
                                 const WaveletFn &wf) {
    std::vector<int32_t> pos(3 * size_t(lat.V), 0);
    std::copy(b.dm.positions, b.dm.positions + 3 * size_t(b.dm.info.num_points), pos.begin());
    for (uint32_t l = 1; l <= lat.L; ++l) {
        const uint32_t scale = srm_scale_q16(l, lat.L, scaled);
        for (const EdgeItem &it : lat.level[l - 1]) {
            int32_t pred[3], w[3] = {0, 0, 0};
            srm_predict(&b.bt.topo, lat.n, pos.data(), &it.p, &it.q, pred);
            const Coef &c = coef[it.vid];
            if (c.mag) wf(c, scale, w);
            for (int k = 0; k < 3; ++k)
                pos[3 * size_t(it.vid) + size_t(k)] = int32_t(
                    std::max(-kPositionLimit, std::min(kPositionLimit, int64_t(pred[k]) + int64_t(w[k]))));
        }
    }
    return pos;
}

const WaveletFn kLibraryWavelet = [](const Coef &c, uint32_t, int32_t out[3]) {
    for (int k = 0; k < 3; ++k) out[k] = c.w[k];
};

struct Crafted {
    std::vector<uint8_t> file;
    std::vector<Coef> coef;     // per vertex of level L
    std::vector<int32_t> grid;  // level L at full rate
};

Crafted craft(const Base &b, const Lattice &lat, bool scaled, uint32_t D, uint32_t G, double layer_ratio,
              const PickFn &pick) {
    const srm_topo &topo = b.bt.topo;
    const uint32_t L = lat.L;
    Crafted out;
    out.coef.assign(lat.V, Coef());
    for (uint32_t l = 1; l <= L; ++l) {
        const uint32_t scale = srm_scale_q16(l, L, scaled);
        for (size_t i = 0; i < lat.level[l - 1].size(); ++i) {
            const Pick p = pick(l, uint32_t(i));
            Coef &c = out.coef[lat.level[l - 1][i].vid];
            if (!p.mag) continue;
            if (p.mag > 0x7FFFFFFFu) fail("a magnitude above 2^31 - 1");
            uint32_t plane = 0;
            while ((p.mag >> plane) > 1) ++plane;
            c.mag = p.mag;
            c.neg = p.neg;
            c.bits = uint8_t(srm_direction_bits(plane, D));
            c.cx = uint16_t(p.cx & ((1u << c.bits) - 1));
            c.cy = uint16_t(p.cy & ((1u << c.bits) - 1));
            srm_wavelet_vector(c.mag, c.neg, c.bits, c.cx, c.cy, scale, c.w);
        }
    }
    out.grid = closed_loop(b, lat, out.coef, scaled, kLibraryWavelet);

    // Segments as encode.cpp (section 5) makes them.
    srm::TreeShape shapes[2];
    shapes[0].build(L, false);
    shapes[1].build(L, true);
    const uint32_t T = topo.num_edges, g = std::min(G, T), S = (T + g - 1) / g;
    const uint32_t stride = shapes[0].shape.count;
    std::vector<srm::SegmentStream> segments(S);
    std::vector<uint8_t> scratch(srm_tree_scratch_size(&shapes[0].shape, L));
    std::vector<uint32_t> vids(stride);
    static const Coef zero{};
    for (uint32_t s = 0; s < S; ++s) {
        const uint32_t k0 = s * g, nt = std::min(g, T - k0);
        std::vector<uint8_t> bnd(nt);
        std::vector<const Coef *> nodes(size_t(nt) * stride, &zero);
        for (uint32_t t = 0; t < nt; ++t) {
            bnd[t] = topo.twin[topo.edge_he[k0 + t]] < 0;
            const srm_shape &sh = shapes[bnd[t]].shape;
            srm_tree_vids(&topo, k0 + t, &sh, L, scratch.data(), vids.data());
            for (uint32_t i = 0; i < sh.count; ++i) nodes[size_t(t) * stride + i] = &out.coef[vids[i]];
        }
        const srm::Forest forest(shapes, bnd);
        segments[s] = srm::write_segment(forest.f, L, scaled, D, 0, nodes);
    }
    srm::ContainerInput ci;
    ci.base = &b.draco;
    ci.profile = 2;
    ci.scaled = scaled;
    ci.levels = L;
    ci.dir_bits = D;
    ci.segment_trees = G;
    ci.base_vertices = b.dm.info.num_points;
    ci.base_faces = b.dm.info.num_faces;
    ci.trees = T;
    ci.segments = &segments;
    ci.layer_ratio = layer_ratio;
    ci.creases = b.bt.creases.empty() ? nullptr : &b.bt.creases;
    out.file = srm::write_container(ci, nullptr);

    // The C99 decoder must rebuild the closed loop's mesh.
    Dec d(out.file, L);
    ok(d.feed(out.file, d.info.head_size, d.info.file_size - d.info.head_size), "feeding a crafted container");
    if (rebuild(d).grid != out.grid) fail("the decoder rebuilds another mesh than the closed loop");
    return out;
}

// A small deterministic hash for chosen coefficients.
uint32_t mix(uint32_t a, uint32_t b) {
    uint32_t h = a * 0x9E3779B1u ^ (b + 0x7F4A7C15u) * 0x85EBCA77u;
    h ^= h >> 15;
    h *= 0x2C1B3C6Du;
    h ^= h >> 12;
    return h;
}

srm::Mesh tetrahedron() {
    srm::Mesh m;
    m.positions = {1, 1, 1, 1, -1, -1, -1, 1, -1, -1, -1, 1};
    m.indices = {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2};
    return m;
}

// A closed bipyramid over a k-gon: its apexes have valence k, the equator's
// vertices 4. Shifted along x by dx.
srm::Mesh bipyramid(int k, float dx) {
    srm::Mesh m;
    const float pi = 3.14159265358979f;
    for (int i = 0; i < k; ++i)
        m.positions.insert(m.positions.end(), {dx + std::cos(2 * pi * i / k), std::sin(2 * pi * i / k), 0.0f});
    m.positions.insert(m.positions.end(), {dx, 0.0f, 1.2f});
    m.positions.insert(m.positions.end(), {dx, 0.0f, -1.2f});
    const uint32_t top = uint32_t(k), bottom = uint32_t(k + 1);
    for (int i = 0; i < k; ++i) {
        const uint32_t a = uint32_t(i), b = uint32_t((i + 1) % k);
        m.indices.insert(m.indices.end(), {top, a, b});
        m.indices.insert(m.indices.end(), {bottom, b, a});
    }
    return m;
}

// ---- the rounding of div and isqrt (section 6) ------------------------------
//
// The wavelet formula of section 6 with a choice of rounding for div and for
// the square root. With Div::away and Sqrt::floor it is the spec's (and must
// equal srm_wavelet_vector); every other choice is a plausible misreading,
// and the brute force below finds, for each, a coefficient whose wavelet it
// changes. rounding.srm carries those coefficients, and the generator checks
// that each wrong rule rebuilds a mesh of another CRC than the VECTORS line.

enum class Div { away, half_up, half_down, half_to_zero, half_even, trunc, floor };
enum class Sqrt { floor, round, ceil };

int64_t floor_div(int64_t x, int64_t y) {
    int64_t q = x / y;
    if (x % y != 0 && (x < 0) != (y < 0)) --q;
    return q;
}

int64_t divide(int64_t x, int64_t y, Div r) {  // y > 0
    switch (r) {
    case Div::away: return x >= 0 ? (x + y / 2) / y : -((-x + y / 2) / y);
    case Div::half_up: return floor_div(x + y / 2, y);
    case Div::half_down: return -floor_div(-x + y / 2, y);
    case Div::half_to_zero: return x >= 0 ? (x + (y - 1) / 2) / y : -((-x + (y - 1) / 2) / y);
    case Div::half_even: {
        const int64_t q = floor_div(x, y), m = x - q * y;
        return 2 * m > y ? q + 1 : 2 * m < y ? q : q + (q & 1);
    }
    case Div::trunc: return x / y;
    case Div::floor: return floor_div(x, y);
    }
    return 0;
}

uint64_t square_root(uint64_t v, Sqrt r) {
    const uint64_t f = srm_isqrt64(v);
    if (r == Sqrt::round) return v > f * f + f ? f + 1 : f;
    if (r == Sqrt::ceil) return f * f == v ? f : f + 1;
    return f;
}

void wavelet_rule(uint32_t a, bool neg, uint32_t bits, uint32_t cx, uint32_t cy, uint32_t sigma, Div dr, Sqrt sr,
                  int32_t out[3]) {
    const int64_t Q = (int64_t(1) << bits) - 1, x = 2 * int64_t(cx) - Q, y = 2 * int64_t(cy) - Q;
    const int64_t n[3] = {Q - std::max(x < 0 ? -x : x, y < 0 ? -y : y), (x + y) / 2, (x - y) / 2};
    const int64_t len = int64_t(square_root(uint64_t(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]) << 30, sr));
    for (int c = 0; c < 3; ++c) {
        const int64_t u = divide(n[c] * (int64_t(1) << 30), len, dr);
        int64_t w = divide(int64_t(a) * u * 2, int64_t(sigma), dr);
        if (neg) w = -w;
        out[c] = int32_t(std::max<int64_t>(-0x7FFFFFFF, std::min<int64_t>(0x7FFFFFFF, w)));
    }
}

struct WrongRule {
    Div div;
    Sqrt sqrt;
    const char *name;
    // The coefficient found: magnitude, bits, codes; the component it
    // changes, the right value and the wrong one.
    bool found = false;
    uint32_t a = 0, bits = 0, cx = 0, cy = 0;
    int comp = 0;
    int32_t right = 0, wrong = 0;
};

// For each wrong rule, the first coefficient (by direction bits, then
// magnitude, then codes) whose wavelet it changes, with sigma = 65536 and
// D = 12. Also checks wavelet_rule(away, floor) against the library on
// every coefficient it tries.
void brute_force(std::vector<WrongRule> &rules) {
    const uint32_t sigma = 65536;
    size_t left = rules.size();
    for (uint32_t bits = 2; bits <= 12 && left; ++bits) {
        // The magnitudes whose significance plane gives `bits` direction
        // bits: [2^(bits-2), 2^(bits-1)), all of [1024, 2^31) for 12; tried
        // from the smallest, a few of each.
        const uint32_t lo = 1u << (bits - 2), hi = bits < 12 ? std::min(lo + 8, 2 * lo) : lo + 8;
        for (uint32_t a = lo; a < hi && left; ++a)
            for (uint32_t cx = 0; cx < (1u << bits) && left; ++cx)
                for (uint32_t cy = 0; cy < (1u << bits) && left; ++cy) {
                    int32_t lib[3], right[3];
                    srm_wavelet_vector(a, 0, bits, cx, cy, sigma, lib);
                    wavelet_rule(a, false, bits, cx, cy, sigma, Div::away, Sqrt::floor, right);
                    if (std::memcmp(lib, right, sizeof lib) != 0) fail("section 6 as written here is not the library's");
                    for (WrongRule &r : rules) {
                        if (r.found) continue;
                        int32_t wrong[3];
                        wavelet_rule(a, false, bits, cx, cy, sigma, r.div, r.sqrt, wrong);
                        for (int c = 0; c < 3; ++c)
                            if (wrong[c] != right[c]) {
                                r.found = true;
                                r.a = a;
                                r.bits = bits;
                                r.cx = cx;
                                r.cy = cy;
                                r.comp = c;
                                r.right = right[c];
                                r.wrong = wrong[c];
                                --left;
                                break;
                            }
                    }
                }
    }
    if (left) fail("the brute force did not find a coefficient for every wrong rule");
}

void write_containers(const std::string &dir) {
    Vectors v;
    v.dir = dir;
    v.list = std::fopen((dir + "/VECTORS").c_str(), "w");
    if (!v.list) fail("cannot write " + dir + "/VECTORS");
    std::fprintf(v.list,
                 "# Container test vectors (spec/container.md, section 10).\n"
                 "# file level rule vertices faces crc_grid crc_indices [# comment]\n"
                 "# The rules: none, first, half, all, prefix:N, stream:N and\n"
                 "# feed:P:OFFSET+SIZE=ERROR[,OFFSET+SIZE=ERROR...], as section 10 defines them.\n"
                 "# CRCs are CRC-32 of the grid positions and of the triangle indices, as\n"
                 "# little-endian 32-bit words. A line '# name: ...' says what a file covers.\n");

    // The encoder, with explicit small options.
    struct Case {
        const char *file;
        srm::Mesh mesh;
        int base, levels, dir_bits, segment_trees;
        bool scaled;
        const char *covers;
        bool frame = false;  // wavelets in local frames (dir_bits unused)
        bool creases = false;  // the input's creases kept as base edges
        int base_shift = 0;    // the base mesh coded at the grid's bits less this
        int tangent_shift = 0; // frames: the along-surface values this many bits coarser
    };
    const Case cases[] = {
        {"sphere-l3.srm", srm::make_bumpy_sphere(3, 0.2f), 40, 3, 12, 1, true,
         "encoder; closed genus 0, 3 levels, scaled, D 12, one tree per segment"},
        {"torus-unscaled-g3.srm", srm::make_torus(24, 12, 1.0f, 0.4f), 64, 2, 12, 3, false,
         "encoder; genus 1, 2 levels, unscaled, 3 trees per segment"},
        {"field-d6.srm", srm::make_height_field(16), 32, 3, 6, 2, true,
         "encoder; open surface (boundary rules, 3-child trees), 3 levels, scaled, D 6, 2 trees per segment"},
        {"ico-l4-one-segment.srm", srm::make_bumpy_sphere(3, 0.1f), 20, 4, 8, 255, true,
         "encoder; 4 levels, scaled, D 8, every tree in one segment"},
        {"sphere-frame-l3.srm", srm::make_bumpy_sphere(3, 0.2f), 40, 3, 0, 2, true,
         "encoder; wavelets in local frames (frame shapes, scalar SPIHT), closed, 3 levels, scaled, 2 trees per segment",
         true},
        {"field-frame-l3.srm", srm::make_height_field(16), 32, 3, 0, 1, false,
         "encoder; local frames on an open surface (a boundary edge's missing side mirrored), 3 levels, unscaled",
         true},
        {"box-creases-frame-l3.srm", srm::make_box(8, 0.15f), 12, 3, 0, 2, true,
         "encoder; creases (flag bit 2): a bulged box whose 12 edges are creases, the 4-point rule along them, "
         "corners of 3 creases, rings cut at creases, frames with a crease edge's far side missing; 3 levels, "
         "scaled, 2 trees per segment",
         true, true},
        {"sphere-shift2-l3.srm", srm::make_bumpy_sphere(3, 0.2f), 40, 3, 0, 2, true,
         "encoder; a base of 12 bits on a grid of 14 (base_shift 2): base vertices times 4, the step a quarter of "
         "the base's; local frames, closed, 3 levels, scaled, 2 trees per segment",
         true, false, 2},
        {"sphere-frame-t3-l3.srm", srm::make_bumpy_sphere(3, 0.2f), 40, 3, 0, 2, true,
         "encoder; local frames whose along and across values below the last level are 8 times coarser "
         "than the normal one (tangent shift 3, the most); closed, 3 levels, scaled, 2 trees per segment",
         true, false, 0, 3},
    };
    for (const Case &c : cases) {
        srm::EncodeOptions o;
        o.base_faces = c.base;
        o.levels = c.levels;
        o.wavelets = c.frame ? srm::EncodeOptions::Wavelets::frame : srm::EncodeOptions::Wavelets::vector;
        if (!c.frame) o.dir_bits = c.dir_bits;
        o.segment_trees = c.segment_trees;
        o.scaled = c.scaled;
        o.creases = c.creases ? srm::EncodeOptions::Creases::keep : srm::EncodeOptions::Creases::ignore;
        o.base_bits = o.grid_bits - c.base_shift;
        o.tangent_shift = c.tangent_shift;
        srm::EncodeReport r;
        const std::vector<uint8_t> file = srm::encode(c.mesh, o, &r);
        if (c.creases != (r.crease_edges > 0)) fail(std::string(c.file) + ": creases other than asked for");
        v.add(c.file, file, c.covers);
    }

    // Crafted: the tetrahedron, every vertex of valence 3 (Z_3 next to
    // regular vertices from level 2 on, the mean rule of two Z_3 at level
    // 1), 5 levels, D 5, two trees per segment; every node of levels 1 to
    // 3 non-zero, a quarter of level 4, an eighth of level 5. The level-1
    // wavelets are 2^17 to 2^18 grid units long, so the ring points of the
    // k-point rules differ by more than 2^16 and a weight one unit off
    // moves a prediction (weights are in units of 2^-16).
    {
        const std::unique_ptr<Base> b = make_base(tetrahedron());
        const Lattice lat(b->bt.topo, 5);
        const Crafted c = craft(*b, lat, true, 5, 2, 1.15, [](uint32_t l, uint32_t i) {
            const uint32_t h = mix(l, i);
            Pick p;
            if (l >= 4 && h % (l == 4 ? 4 : 8)) return p;
            p.mag = l == 1 ? 2000000 + h % 2000000 : l == 2 ? 100000 + h % 200000 : 1 + h % (l == 3 ? 600 : 60);
            p.neg = (h >> 20) & 1;
            p.cx = h >> 8;
            p.cy = h >> 14;
            return p;
        });
        v.add("tetra-z3-l5.srm", c.file,
              "crafted; tetrahedron: Z_3 and the mean rule, 5 levels, scaled, D 5, 2 trees per segment");
    }
    // Crafted: closed bipyramids whose apexes have valence 10 .. 17 (Z_k
    // for k = 10 .. 16, and 17, above the table: the fallback rule) beside
    // equators of valence 4 (Z_4), 3 levels, D 4, 7 trees per segment;
    // every level-1 node non-zero (the ring points of the k-point rules at
    // level 2), 2^17 to 2^18 grid units long as for the tetrahedron, a
    // quarter of level 2, a sixteenth of level 3.
    {
        srm::Mesh m = bipyramid(10, 0.0f);
        for (int k = 11; k <= 17; ++k) m = concat(m, bipyramid(k, 2.5f * float(k - 10)));
        const std::unique_ptr<Base> b = make_base(m);
        for (uint32_t vtx = 0; vtx < b->bt.topo.num_vertices; ++vtx) {
            const uint32_t k = srm_vertex_valence(&b->bt.topo, vtx);
            if (k != 4 && (k < 10 || k > 17)) fail("a bipyramid vertex of another valence");
        }
        const Lattice lat(b->bt.topo, 3);
        const Crafted c = craft(*b, lat, true, 4, 7, 1.15, [](uint32_t l, uint32_t i) {
            const uint32_t h = mix(l + 10, i);
            Pick p;
            if (l >= 2 && h % (l == 2 ? 4 : 16)) return p;
            p.mag = l == 1 ? 500000 + h % 500000 : 1 + h % (l == 2 ? 100000 : 200);
            p.neg = (h >> 20) & 1;
            p.cx = h >> 8;
            p.cy = h >> 14;
            return p;
        });
        v.add("bipyramids-z10-z17.srm", c.file,
              "crafted; bipyramids, apexes of valence 10..17 (Z_10..Z_16, and 17: the fallback rule), "
              "equators Z_4, 3 levels, scaled, D 4, 7 trees per segment");
    }
    // Crafted: the rounding of div and isqrt. An octahedron (Z_4), 2 levels,
    // unscaled (sigma 65536, where exact halves occur), D 12, one tree per
    // segment (some segments empty). The coefficients the brute force finds
    // sit on the first level-1 nodes, a few ordinary ones on level 2.
    {
        std::vector<WrongRule> rules = {
            {Div::half_up, Sqrt::floor, "div rounding halves up (a negative exact half)"},
            {Div::half_down, Sqrt::floor, "div rounding halves down (a positive exact half)"},
            {Div::half_to_zero, Sqrt::floor, "div rounding halves towards zero"},
            {Div::half_even, Sqrt::floor, "div rounding halves to even"},
            {Div::trunc, Sqrt::floor, "div truncating"},
            {Div::floor, Sqrt::floor, "div flooring"},
            {Div::away, Sqrt::round, "isqrt rounded to nearest"},
            {Div::away, Sqrt::ceil, "isqrt rounded up"},
        };
        brute_force(rules);
        const std::unique_ptr<Base> b = make_base(bipyramid(4, 0.0f));
        const Lattice lat(b->bt.topo, 2);
        if (lat.level[0].size() < rules.size()) fail("too few level-1 nodes");
        const Crafted c = craft(*b, lat, false, 12, 1, 1.26, [&rules](uint32_t l, uint32_t i) {
            Pick p;
            if (l == 1 && i < rules.size()) {
                p.mag = rules[i].a;
                p.cx = rules[i].cx;
                p.cy = rules[i].cy;
            } else if (l == 2 && i % 7 == 0) {
                const uint32_t h = mix(l + 20, i);
                p.mag = 100 + h % 900;
                p.neg = (h >> 20) & 1;
                p.cx = h >> 8;
                p.cy = h >> 14;
            }
            return p;
        });
        for (size_t i = 0; i < rules.size(); ++i)
            if (c.coef[lat.level[0][i].vid].bits != rules[i].bits) fail("a rounding coefficient got other bits");
        // The mesh each wrong rule rebuilds: its CRC must differ from the
        // right one, the VECTORS line of rule all at level 2.
        const uint32_t right = crc32_words(c.grid.data(), c.grid.size());
        std::string note;
        for (const WrongRule &r : rules) {
            const std::vector<int32_t> g = closed_loop(*b, lat, c.coef, false, [&r](const Coef &k, uint32_t s, int32_t o[3]) {
                wavelet_rule(k.mag, k.neg, k.bits, k.cx, k.cy, s, r.div, r.sqrt, o);
            });
            const uint32_t wrong = crc32_words(g.data(), g.size());
            if (wrong == right) fail(std::string("a wrong rule keeps the CRC: ") + r.name);
            char line[256];
            std::snprintf(line, sizeof line,
                          "#   %s: a %u, B %u, cx %u, cy %u: w_%d %d, not %d; level 2 all: crc_grid %08x, not %08x\n",
                          r.name, r.a, r.bits, r.cx, r.cy, r.comp, r.right, r.wrong, right, wrong);
            note += line;
            std::printf("%s", line + 2);
        }
        std::fprintf(v.list, "# rounding.srm: level-1 nodes 0..%zu of the octahedron carry, in order, the\n"
                             "# coefficients a brute force found for these wrong rules (sigma 65536):\n%s",
                     rules.size() - 1, note.c_str());
        v.add("rounding.srm", c.file,
              "crafted; octahedron (Z_4, the mean rule), 2 levels, unscaled, D 12, one tree per segment, "
              "empty segments; div's halves away from zero, isqrt's floor");
    }
    // Crafted: creases on an octahedron. The four edges around one apex's
    // neighbours (the equator, a closed line through base vertices of two
    // crease edges each) and one from that apex to an equator vertex, which
    // makes it a corner of three and the apex one of one: the 4-point rule
    // along the equator through base vertices, the 2-point rule at corners,
    // rings cut at the creases. 3 levels, scaled, D 12, 2 trees per segment;
    // every node of levels 1 and 2 non-zero, half of level 3.
    {
        const std::unique_ptr<Base> b = make_base(bipyramid(4, 0.0f));
        const srm_topo &t = b->bt.topo;
        const uint32_t apex = 0;
        std::vector<uint32_t> ring;
        for (uint32_t e = 0; e < t.num_edges; ++e) {
            const uint32_t a = srm_he_tail(&t, t.edge_he[e]), c = srm_he_head(&t, t.edge_he[e]);
            if (a == apex || c == apex) ring.push_back(a == apex ? c : a);
        }
        std::vector<uint8_t> crease(t.num_edges, 0);
        size_t equator = 0, meridian = 0;
        for (uint32_t e = 0; e < t.num_edges; ++e) {
            const uint32_t a = srm_he_tail(&t, t.edge_he[e]), c = srm_he_head(&t, t.edge_he[e]);
            const bool ra = std::find(ring.begin(), ring.end(), a) != ring.end(),
                       rc = std::find(ring.begin(), ring.end(), c) != ring.end();
            if (ra && rc) crease[e] = 1, ++equator;
            if ((a == apex && c == ring[0]) || (c == apex && a == ring[0])) crease[e] = 1, ++meridian;
        }
        if (ring.size() != 4 || equator != 4 || meridian != 1) fail("the octahedron's creases");
        b->bt.set_creases(crease);
        const Lattice lat(b->bt.topo, 3);
        const Crafted c = craft(*b, lat, true, 12, 2, 1.2, [](uint32_t l, uint32_t i) {
            const uint32_t h = mix(l + 40, i);
            Pick p;
            if (l == 3 && h % 2) return p;
            p.mag = l == 1 ? 200000 + h % 200000 : l == 2 ? 5000 + h % 20000 : 1 + h % 3000;
            p.neg = (h >> 20) & 1;
            p.cx = h >> 8;
            p.cy = h >> 14;
            return p;
        });
        v.add("octahedron-creases-l3.srm", c.file,
              "crafted; creases on an octahedron: a closed line through base vertices and a corner of three, "
              "3 levels, scaled, D 12, 2 trees per segment");
    }
    // Crafted: huge magnitudes. An octahedron, 3 levels, unscaled, D 12,
    // segment_trees 255 above its 12 trees (one segment). Every level-1 node
    // has magnitude 2^31 - 1 along an axis (a wavelet component of exactly
    // +-(2^31 - 1), the saturation bound) and clamps at +-2^29; levels 2
    // and 3 predict from clamped positions and add more huge wavelets.
    {
        const std::unique_ptr<Base> b = make_base(bipyramid(4, 0.0f));
        const Lattice lat(b->bt.topo, 3);
        const Crafted c = craft(*b, lat, false, 12, 255, 1.26, [](uint32_t l, uint32_t i) {
            // +x (4094, 1, 0)/|n|, +y (0, Q, 0), +z (0, 0, Q) and a diagonal.
            static const uint32_t codes[4][2] = {{2048, 2048}, {4095, 4095}, {4095, 0}, {3000, 1200}};
            const uint32_t h = mix(l + 30, i);
            Pick p;
            p.neg = (i / 4) & 1;
            p.cx = codes[i % 4][0];
            p.cy = codes[i % 4][1];
            if (l == 1) p.mag = 0x7FFFFFFFu;
            else if (l == 2) p.mag = i % 3 == 0 ? 0x7FFFFFFFu : i % 3 == 1 ? (1u << 30) + h % 1000000 : 1000 + h % 1000;
            else p.mag = i % 5 == 0 ? 0x7FFFFFFFu - h % 1000 : i % 5 == 1 ? 1 + h % 5000 : 0;
            return p;
        });
        bool at_bound = false, clamped[2] = {false, false};
        for (const Coef &k : c.coef)
            for (int j = 0; j < 3; ++j) at_bound |= k.w[j] == 0x7FFFFFFF || k.w[j] == -0x7FFFFFFF;
        for (int32_t x : c.grid) {
            clamped[0] |= x == -(1 << 29);
            clamped[1] |= x == (1 << 29);
        }
        if (!at_bound || !clamped[0] || !clamped[1]) fail("huge.srm misses the bounds");
        v.add("huge.srm", c.file,
              "crafted; octahedron, 3 levels, unscaled, D 12, segment_trees 255 above 12 trees; magnitudes "
              "2^31 - 1: wavelet components of +-(2^31 - 1), positions clamped at +-2^29");
    }
    std::fclose(v.list);
    std::printf("container vectors: %zu bytes in all\n", v.bytes);
    std::printf("stream lines where the start of a chunk changes the mesh: %zu\n", v.partial);
    std::printf("files with a prefix that ends between a refinement's direction bits: %zu\n", v.splits);
    if (v.splits == 0) fail("no vector ends between a refinement's two direction bits");
}

}  // namespace cv

int main(int argc, char **argv) {
    if (argc != 2 && argc != 3) {
        std::fprintf(stderr, "usage: %s DRACO_DIR [CONTAINER_DIR]\n", argv[0]);
        return 2;
    }
    try {
        if (argc == 3) cv::write_containers(argv[2]);
        Writer w{argv[1], std::fopen((std::string(argv[1]) + "/VECTORS").c_str(), "w")};
        if (!w.list) throw srm::Error("cannot write VECTORS");
        std::fprintf(w.list,
                     "# Draco base-mesh test vectors (spec/base-mesh.md, section 7).\n"
                     "# file error [faces points bits index_coding position_coding prediction"
                     " crc_indices crc_grid crc_floats]\n"
                     "# error is the srm_error value (0 = decodes). CRCs are CRC-32 of the decoded\n"
                     "# arrays as little-endian 32-bit words: face indices, grid integers, floats.\n"
                     "# A coding is tagged, raw, plain or none (nothing coded). index_coding is the\n"
                     "# face indices' coding; for edgebreaker, the coding of the valence traversal's\n"
                     "# context symbols (the first context holding any), none for the standard one.\n");
        const srm::Mesh ico = srm::make_icosphere(2), torus = srm::make_torus(12, 8, 1.0f, 0.4f);
        const srm::Mesh rnd = srm::make_random_mesh(300, 500, 7);
        using O = srm::DracoOptions;
        // The sequential vectors, as profile 1 froze them.
        O seq;
        seq.method = O::Method::sequential;
        seq.prediction = O::Prediction::difference;
        O o = seq;
        o.quantization_bits = 11;
        w.add("ico-rans.drc", srm::encode_draco(ico, o), "icosphere, compressed indices, difference");
        o.prediction = O::Prediction::none;
        w.add("ico-nopred.drc", srm::encode_draco(ico, o), "icosphere, prediction none");
        o = seq;
        o.quantization_bits = 8;
        o.compress_connectivity = false;
        o.prediction = O::Prediction::none;
        o.entropy_code_positions = false;
        w.add("torus-plain.drc", srm::encode_draco(torus, o), "8-bit indices, plain 1-byte positions");
        o = seq;
        o.quantization_bits = 20;
        o.compress_connectivity = false;
        o.entropy_code_positions = false;
        w.add("random-plain-u16.drc", srm::encode_draco(rnd, o), "16-bit indices, plain 3-byte positions");
        o.compress_connectivity = true;
        o.entropy_code_positions = true;
        w.add("random-tagged.drc", srm::encode_draco(rnd, o), "tagged indices and positions");
        o = seq;
        o.quantization_bits = 18;
        w.add("torus-raw-indices.drc", srm::encode_draco(srm::make_torus(16, 10, 1.0f, 0.4f), o),
              "raw-rANS indices");
        o = seq;
        o.quantization_bits = 20;
        o.speed = 10;
        o.quantization_bits = 16;
        w.add("random-speed10.drc", srm::encode_draco(rnd, o), "speed 10");

        // Edgebreaker (profile 2): both traversals, every prediction, a
        // boundary, handles (topology splits), several pieces.
        const srm::Mesh field = srm::make_height_field(8), ring = srm::make_torus(10, 6, 1.0f, 0.4f);
        const srm::Mesh pieces = concat(concat(srm::make_icosphere(1), ring), field);
        o = O();
        o.quantization_bits = 11;
        w.add("eb-ico-standard.drc", srm::encode_draco(ico, o), "edgebreaker, standard, parallelogram");
        o.traversal = O::Traversal::valence;
        w.add("eb-torus-valence.drc", srm::encode_draco(ring, o), "valence, parallelogram, genus 1");
        o.prediction = O::Prediction::multi_parallelogram;
        o.quantization_bits = 14;
        w.add("eb-field-multi.drc", srm::encode_draco(field, o), "valence, constrained multi-parallelogram, boundary");
        o = O();
        o.prediction = O::Prediction::difference;
        o.quantization_bits = 16;
        w.add("eb-pieces-difference.drc", srm::encode_draco(pieces, o), "three pieces, difference");
        o = O();
        o.speed = 0;
        o.prediction = O::Prediction::multi_parallelogram;
        o.traversal = O::Traversal::valence;
        o.quantization_bits = 20;
        w.add("eb-pieces-degree.drc", srm::encode_draco(pieces, o), "prediction-degree order, multi-parallelogram");
        o = O();
        o.prediction = O::Prediction::none;
        o.entropy_code_positions = false;
        o.quantization_bits = 8;
        w.add("eb-ring-plain.drc", srm::encode_draco(ring, o), "no prediction, plain positions");
        // libdraco's own choices at speed 5 (this was x-edgebreaker.drc in profile 1).
        w.add("eb-ico-libdraco.drc", fixtures::libdraco_encode(*fixtures::to_draco_mesh(ico, false), draco::MESH_EDGEBREAKER_ENCODING, 11), "libdraco defaults");

        // Valid Draco, outside the profile.
        {
            // The deprecated predictive traversal: a valid stream with its
            // traversal byte changed, enough for the profile's check.
            std::vector<uint8_t> s = srm::encode_draco(ring, O());
            s[11] = 1;
            w.add("x-eb-predictive.drc", s, "predictive edgebreaker traversal");
        }
        w.add("x-point-cloud.drc", fixtures::libdraco_encode(*fixtures::to_draco_mesh(ico, false), draco::MESH_SEQUENTIAL_ENCODING, 11, true), "point cloud");
        w.add("x-normals.drc", fixtures::libdraco_encode(*fixtures::to_draco_mesh(ico, true), draco::MESH_SEQUENTIAL_ENCODING, 11), "POSITION and NORMAL");
        w.add("x-generic.drc", fixtures::libdraco_encode(*fixtures::to_draco_mesh(ico, false, draco::GeometryAttribute::GENERIC), draco::MESH_SEQUENTIAL_ENCODING, 11), "GENERIC attribute only");
        w.add("x-float.drc", fixtures::libdraco_encode(*fixtures::to_draco_mesh(ico, false), draco::MESH_SEQUENTIAL_ENCODING, 0), "unquantized floats");
        w.add("x-bits7.drc", fixtures::libdraco_encode(*fixtures::to_draco_mesh(ico, false), draco::MESH_SEQUENTIAL_ENCODING, 7), "7-bit quantization");
        {
            auto dm = fixtures::to_draco_mesh(ico, false);
            auto md = std::make_unique<draco::GeometryMetadata>();
            md->AddEntryString("name", "icosphere");
            dm->AddMetadata(std::move(md));
            w.add("x-metadata.drc", fixtures::libdraco_encode(*dm, draco::MESH_SEQUENTIAL_ENCODING, 11), "geometry metadata");
        }
        {
            std::vector<uint8_t> s = srm::encode_draco(ico, seq);
            s[6] = 1;  // minor version 2.1
            w.add("x-version-2-1.drc", s, "header says 2.1");
        }
        std::fclose(w.list);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "make_vectors: %s\n", e.what());
        return 1;
    }
    return 0;
}
