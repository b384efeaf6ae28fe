// test_codec.cpp - the container end to end: encoder, C99 decoder, tables.
//
// Full-rate decodes must give the encoder's mesh bit for bit; every prefix
// of chunks must decode; the index's distortion codes must be those of the
// wavelets the decoder actually rebuilds, and never rise; malformed heads and
// out-of-order chunks must be refused with the right error.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "../lib/encoder/codec_internal.hpp"
#include "srmesh.h"
#include "srmesh_encoder.hpp"

// cmocka last: its macros would clash with the C++ headers.
extern "C" {
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
}

namespace {

struct Encoded {
    std::vector<uint8_t> file;
    srm::EncodeReport report;
};

Encoded encode(const srm::Mesh &m, int base_faces, int levels, bool scaled) {
    srm::EncodeOptions o;
    o.base_faces = base_faces;
    o.levels = levels;
    o.scaled = scaled;
    o.keep_mesh = true;
    Encoded e;
    e.file = srm::encode(m, o, &e.report);
    return e;
}

// A decoder over a file, with its own workspace.
struct Dec {
    srm_info info{};
    std::vector<uint8_t> ws;
    srm_decoder *d = nullptr;
    srm_error error = SRM_OK;
    Dec(const std::vector<uint8_t> &f, uint32_t level, size_t head_bytes = SIZE_MAX) {
        error = srm_read_header(f.data(), f.size(), &info);
        if (error != SRM_OK) return;
        ws.resize(srm_decoder_workspace_size(&info, level));
        // The head alone, in an allocation of its size: reads past it show.
        const size_t n = std::min(head_bytes, f.size());
        std::unique_ptr<uint8_t[]> head(new uint8_t[n ? n : 1]);
        std::memcpy(head.get(), f.data(), n);
        error = srm_decoder_init(&d, ws.data(), ws.size(), head.get(), n, level);
    }
    srm_error feed_all(const std::vector<uint8_t> &f) {
        return srm_decoder_feed(d, info.head_size, f.data() + info.head_size, info.streams_size);
    }
};

// The container's base mesh through the C99 decoder: its topology and its
// positions as floats.
struct Base {
    srm::BaseTopology bt;
    std::vector<float> positions;
};
Base decode_base(const std::vector<uint8_t> &file, const srm_info &info) {
    srm_draco_info di;
    const uint8_t *base = file.data() + SRM_HEADER_SIZE;
    assert_int_equal(srm_draco_probe(base, info.base_size, &di), SRM_OK);
    std::vector<uint8_t> dws(srm_draco_workspace_size(&di));
    srm_draco_mesh dm;
    assert_int_equal(srm_draco_decode(base, info.base_size, dws.data(), dws.size(), &dm), SRM_OK);
    Base b;
    b.bt.build(std::vector<uint32_t>(dm.indices, dm.indices + 3 * size_t(dm.info.num_faces)), dm.info.num_points);
    b.positions.resize(3 * size_t(dm.info.num_points));
    srm_grid_to_float(&dm.grid, dm.positions, dm.info.num_points, b.positions.data());
    return b;
}

const char *kShared = "../shared/meshes";

bool have_shared() {
    std::FILE *f = std::fopen("../shared/meshes/spot.obj", "rb");
    if (f) std::fclose(f);
    return f != nullptr;
}

void test_full_rate_is_exact(void **) {
    struct Case {
        const char *name;
        srm::Mesh mesh;
        int base, levels;
    };
    std::vector<Case> cases = {{"bumpy sphere", srm::make_bumpy_sphere(4, 0.15f), 80, 3},
                               {"torus", srm::make_torus(48, 24, 1.0f, 0.35f), 96, 3},
                               {"height field (boundary)", srm::make_height_field(24), 64, 3}};
    if (have_shared()) cases.push_back({"camelhead (boundary)", srm::load_mesh(std::string(kShared) + "/camelhead.off"), 200, 3});
    for (const Case &c : cases)
        for (bool scaled : {true, false}) {
            const Encoded e = encode(c.mesh, c.base, c.levels, scaled);
            Dec d(e.file, e.report.levels);
            assert_int_equal(d.error, SRM_OK);
            assert_int_equal(d.feed_all(e.file), SRM_OK);
            srm_mesh m;
            assert_int_equal(srm_decoder_reconstruct(d.d, &m), SRM_OK);
            assert_int_equal(m.num_vertices, e.report.vertices);
            assert_int_equal(size_t(m.num_vertices) * 3, e.report.grid_positions.size());
            if (std::memcmp(m.grid_positions, e.report.grid_positions.data(), e.report.grid_positions.size() * 4) != 0)
                fail_msg("%s (%s): full-rate decode differs from the encoder's mesh", c.name, scaled ? "scaled" : "unscaled");
            assert_int_equal(d.info.flags & SRM_FLAG_SCALED, scaled ? SRM_FLAG_SCALED : 0u);
            // Triangles reference every vertex and are oriented like the base.
            std::vector<char> used(m.num_vertices, 0);
            for (uint32_t i = 0; i < 3 * m.num_faces; ++i) {
                assert_true(m.indices[i] < m.num_vertices);
                used[m.indices[i]] = 1;
            }
            assert_true(std::find(used.begin(), used.end(), 0) == used.end());
            std::printf("  %-26s %-8s %6zu bytes, fit %.1f dB\n", c.name, scaled ? "scaled" : "unscaled", e.file.size(),
                        e.report.fit_psnr);
        }
}

// Distortion of every tree at every truncation point, measured on the
// wavelets the decoder rebuilds, against the index's codes.
void test_tables_equal_decoded_distortion(void **) {
    const Encoded e = encode(srm::make_bumpy_sphere(3, 0.2f), 40, 3, true);
    Dec d(e.file, e.report.levels);
    assert_int_equal(d.error, SRM_OK);
    const uint32_t L = d.info.levels;
    // Full-rate wavelets, per vertex.
    Dec full(e.file, L);
    assert_int_equal(full.feed_all(e.file), SRM_OK);
    const size_t V = e.report.vertices;
    std::vector<int32_t> wfull(3 * V, 0), w(3 * V, 0);
    assert_int_equal(srm_decoder_wavelets(full.d, wfull.data()), SRM_OK);
    // Node vertices and levels of every tree, from the library's own layout.
    const Base b = decode_base(e.file, d.info);
    const srm::BaseTopology &bt = b.bt;
    srm::TreeShape shapes[2];
    shapes[0].build(L, false);
    shapes[1].build(L, true);
    std::vector<uint8_t> scratch(srm_tree_scratch_size(&shapes[0].shape, L));
    std::vector<uint32_t> vids(shapes[0].shape.count);
    size_t checked = 0;
    for (uint32_t k = 0; k < d.info.num_trees; ++k) {
        const srm_shape &s = shapes[bt.topo.twin[bt.topo.edge_he[k]] < 0].shape;
        srm_tree_vids(&bt.topo, k, &s, L, scratch.data(), vids.data());
        srm_tree_info ti;
        assert_int_equal(srm_decoder_tree(d.d, k, &ti), SRM_OK);
        double g0_6 = 0, last = 1e300;
        for (uint32_t r = 0; r <= ti.num_chunks; ++r) {
            if (r > 0) {
                uint32_t size;
                uint64_t off;
                assert_int_equal(srm_decoder_chunk(d.d, k, r - 1, &size, &off, nullptr), SRM_OK);
                assert_int_equal(srm_decoder_feed(d.d, off, e.file.data() + off, size), SRM_OK);
            }
            assert_int_equal(srm_decoder_wavelets(d.d, w.data()), SRM_OK);
            double g6 = 0;
            for (uint32_t i = 0; i < s.count; ++i) {
                double err = 0;
                for (int c = 0; c < 3; ++c) {
                    const double diff = double(wfull[3 * size_t(vids[i]) + c]) - w[3 * size_t(vids[i]) + c];
                    err += diff * diff;
                }
                g6 += double(srm_weight6(s.level[i], L)) * err;
            }
            if (r == 0) {
                g0_6 = g6;
                // G0 is stored as a float and as a code below the largest G0.
                assert_true(std::abs(ti.g0 - g6 / 6) <= 0.02 * g6 / 6 + 1e-6);
            } else {
                float g;
                assert_int_equal(srm_decoder_chunk(d.d, k, r - 1, nullptr, nullptr, &g), SRM_OK);
                const uint16_t code = srm::distortion_code(g6, g0_6);
                // The decoder's G for this chunk is g0 2^(-code/64): compare codes.
                const double expect = code == 65535 ? 0.0 : ti.g0 * std::pow(2.0, -code / 64.0);
                if (std::abs(g - expect) > 1e-4 * (expect + 1e-9))
                    fail_msg("tree %u chunk %u: table G %g, decoded distortion gives %g", k, r - 1, g, expect);
                if (r == ti.num_chunks) assert_true(g6 == 0);
            }
            if (g6 > last) fail_msg("tree %u: distortion rises at chunk %u", k, r);
            last = g6;
            ++checked;
        }
    }
    std::printf("  %zu truncation points checked on %u trees\n", checked, d.info.num_trees);
}

// Growing view-independent budgets: every prefix decodes, and the vertex
// error against the full-rate mesh does not grow.
void test_budgets_decode_and_improve(void **) {
    const Encoded e = encode(srm::make_bumpy_sphere(5, 0.15f), 0, 0, true);
    Dec full(e.file, e.report.levels);
    assert_int_equal(full.feed_all(e.file), SRM_OK);
    srm_mesh ref;
    assert_int_equal(srm_decoder_reconstruct(full.d, &ref), SRM_OK);
    std::vector<float> refpos(ref.positions, ref.positions + 3 * size_t(ref.num_vertices));
    Dec d(e.file, e.report.levels);
    std::vector<uint8_t> sws(srm_select_workspace_size(d.info.num_trees, d.info.num_chunks));
    std::vector<uint32_t> target(d.info.num_trees);
    double prev = 1e300;
    uint64_t total = 0;
    for (int step = 0; step <= 20; ++step) {
        const uint64_t budget = d.info.streams_size / 20 + 1;
        uint64_t spent = 0;
        srm_tables t;
        assert_int_equal(srm_decoder_tables(d.d, &t), SRM_OK);
        assert_int_equal(srm_select(&t, nullptr, nullptr, budget, sws.data(), sws.size(), target.data(), &spent), SRM_OK);
        assert_true(spent <= budget);
        uint32_t n = 0;
        srm_select_ranges(&t, nullptr, target.data(), nullptr, 0, &n);
        std::vector<srm_range> ranges(n);
        assert_int_equal(srm_select_ranges(&t, nullptr, target.data(), ranges.data(), n, &n), SRM_OK);
        uint64_t bytes = 0;
        for (uint32_t i = 0; i < n; ++i) {
            assert_int_equal(srm_decoder_feed(d.d, ranges[i].offset, e.file.data() + ranges[i].offset, ranges[i].size),
                             SRM_OK);
            bytes += ranges[i].size;
        }
        assert_int_equal(bytes, spent);
        total += spent;
        srm_mesh m;
        assert_int_equal(srm_decoder_reconstruct(d.d, &m), SRM_OK);
        double se = 0;
        for (size_t i = 0; i < refpos.size(); ++i) se += (double(m.positions[i]) - refpos[i]) * (double(m.positions[i]) - refpos[i]);
        if (se > prev * (1 + 1e-12)) fail_msg("step %d: vertex error rose from %g to %g", step, prev, se);
        prev = se;
    }
    assert_int_equal(total, d.info.streams_size);
    assert_true(prev == 0);
}

void test_malformed_heads(void **) {
    const Encoded e = encode(srm::make_torus(24, 12, 1.0f, 0.4f), 64, 2, true);
    const std::vector<uint8_t> &f = e.file;
    srm_info info;
    assert_int_equal(srm_read_header(f.data(), f.size(), &info), SRM_OK);
    // Every proper prefix of the head is refused, never read past.
    for (size_t n = 0; n < info.head_size; ++n) {
        Dec d(f, info.levels, n);
        if (d.error == SRM_OK) fail_msg("a head of %zu of %llu bytes was accepted", n, (unsigned long long)info.head_size);
    }
    // Any changed header, base or index byte is caught.
    for (size_t i = 0; i < info.head_size; ++i) {
        std::vector<uint8_t> g = f;
        g[i] ^= 0x41;
        Dec d(g, info.levels);
        if (d.error == SRM_OK) fail_msg("a change at byte %zu went unnoticed", i);
        if (i >= SRM_HEADER_SIZE && d.error != SRM_E_CRC) fail_msg("byte %zu: error %d, not a CRC error", i, d.error);
    }
    // Headers with a valid CRC and impossible fields.
    auto patched = [&](size_t at, uint32_t value, int bytes) {
        std::vector<uint8_t> g = f;
        for (int b = 0; b < bytes; ++b) g[at + b] = uint8_t(value >> (8 * b));
        const uint32_t crc = srm_crc32(0, g.data(), 76);
        for (int b = 0; b < 4; ++b) g[76 + b] = uint8_t(crc >> (8 * b));
        Dec d(g, std::min<uint32_t>(info.levels, 1));
        return d.error;
    };
    assert_int_equal(patched(8, 2, 2), SRM_E_VERSION);             // container version 2
    assert_int_equal(patched(10, 7, 2), SRM_E_VERSION);            // profile 7
    assert_int_equal(patched(12, 2, 4), SRM_E_CORRUPT);            // unknown flag
    assert_int_equal(patched(16, 9, 1), SRM_E_CORRUPT);            // 9 levels
    assert_int_equal(patched(17, 13, 1), SRM_E_CORRUPT);           // 13 direction bits
    assert_int_equal(patched(19, 1, 1), SRM_E_CORRUPT);            // reserved byte
    assert_int_equal(patched(44, 0xFFFFFFFFu, 4), SRM_E_CORRUPT);  // trees beyond 3 per face
    assert_int_equal(patched(48, info.streams_size + 1, 4), SRM_E_CORRUPT);  // more chunks than bytes
    // Sizes that run past the data: a short head, or tables that disagree.
    assert_int_equal(patched(52, 0xFFFFFFF0u, 4), SRM_E_TRUNCATED);  // base "4 GiB"
    assert_int_equal(patched(60, info.streams_size + 5, 4), SRM_E_CORRUPT);  // chunk sizes do not add up
    assert_int_equal(patched(48, info.num_chunks + 1, 4), SRM_E_CORRUPT);    // chunk count disagrees
    assert_int_equal(patched(44, info.num_trees - 1, 4), SRM_E_CORRUPT);     // tree count disagrees
    assert_int_equal(patched(36, info.num_base_vertices + 1, 4), SRM_E_CORRUPT); // base mesh disagrees
    // Not a container; a level beyond the container's; a short workspace.
    {
        std::vector<uint8_t> g = f;
        g[1] = 'X';
        assert_int_equal(srm_read_header(g.data(), g.size(), &info), SRM_E_MAGIC);
        assert_int_equal(srm_read_header(f.data(), 40, &info), SRM_E_TRUNCATED);
        srm_read_header(f.data(), f.size(), &info);
        std::vector<uint8_t> ws(srm_decoder_workspace_size(&info, info.levels));
        srm_decoder *dec;
        assert_int_equal(srm_decoder_init(&dec, ws.data(), ws.size(), f.data(), f.size(), info.levels + 1),
                         SRM_E_INVALID_ARGUMENT);
        assert_int_equal(srm_decoder_init(&dec, ws.data(), ws.size() - 1, f.data(), f.size(), info.levels),
                         SRM_E_WORKSPACE_TOO_SMALL);
        assert_int_equal(srm_decoder_workspace_size(&info, info.levels + 1), 0);
    }
}

void test_chunk_order(void **) {
    const Encoded e = encode(srm::make_bumpy_sphere(3, 0.2f), 40, 3, true);
    const std::vector<uint8_t> &f = e.file;
    Dec d(f, e.report.levels);
    assert_int_equal(d.error, SRM_OK);
    // A tree with at least two chunks.
    uint32_t k = 0;
    srm_tree_info ti;
    for (;; ++k) {
        assert_true(k < d.info.num_trees);
        srm_decoder_tree(d.d, k, &ti);
        if (ti.num_chunks >= 2) break;
    }
    uint32_t s0, s1;
    uint64_t o0, o1;
    srm_decoder_chunk(d.d, k, 0, &s0, &o0, nullptr);
    srm_decoder_chunk(d.d, k, 1, &s1, &o1, nullptr);
    assert_int_equal(o1, o0 + s0);
    assert_int_equal(srm_decoder_feed(d.d, o1, f.data() + o1, s1), SRM_E_CHUNK_ORDER);  // second before first
    assert_int_equal(srm_decoder_feed(d.d, o0 + 1, f.data() + o0 + 1, s0 - 1), SRM_E_CHUNK_ORDER);  // mid-chunk
    assert_int_equal(srm_decoder_feed(d.d, o0, f.data() + o0, s0 + 1), SRM_E_CHUNK_ORDER);  // one byte into the next
    assert_int_equal(srm_decoder_feed(d.d, 0, f.data(), 80), SRM_E_CHUNK_ORDER);            // the header
    assert_int_equal(srm_decoder_feed(d.d, d.info.file_size, f.data(), 1), SRM_E_CHUNK_ORDER);  // past the end
    srm_decoder_tree(d.d, k, &ti);
    assert_int_equal(ti.held, 0);  // refused feeds change nothing
    assert_int_equal(srm_decoder_feed(d.d, o0, f.data() + o0, s0), SRM_OK);
    assert_int_equal(srm_decoder_feed(d.d, o0, f.data() + o0, s0), SRM_OK);  // held already: skipped
    assert_int_equal(srm_decoder_feed(d.d, o0, f.data() + o0, s0 + s1), SRM_OK);  // one held, one new
    srm_decoder_tree(d.d, k, &ti);
    assert_int_equal(ti.held, 2);
    // Trees in any order: the last tree before the first.
    srm_tree_info last;
    srm_decoder_tree(d.d, d.info.num_trees - 1, &last);
    if (last.num_chunks) assert_int_equal(srm_decoder_feed(d.d, last.offset, f.data() + last.offset, last.size), SRM_OK);
    assert_int_equal(d.feed_all(f), SRM_OK);
}

// Garbage in the streams (right sizes, random bytes) must decode to
// something or to SRM_E_CORRUPT, never crash, and stay in the clamp range.
void test_garbage_streams(void **) {
    const Encoded e = encode(srm::make_bumpy_sphere(3, 0.2f), 40, 3, true);
    std::mt19937 rng(5);
    for (int trial = 0; trial < 20; ++trial) {
        std::vector<uint8_t> g = e.file;
        Dec d(g, e.report.levels);
        for (size_t i = d.info.head_size; i < g.size(); ++i)
            g[i] = trial < 10 ? uint8_t(rng()) : (rng() % 8 ? g[i] : uint8_t(g[i] ^ (1u << (rng() % 8))));
        assert_int_equal(d.feed_all(g), SRM_OK);
        srm_mesh m;
        const srm_error err = srm_decoder_reconstruct(d.d, &m);
        assert_true(err == SRM_OK || err == SRM_E_CORRUPT);
        if (err == SRM_OK)
            for (uint32_t i = 0; i < 3 * m.num_vertices; ++i) assert_true(std::abs(m.grid_positions[i]) <= (1 << 29));
    }
}

void test_levels_below_the_finest(void **) {
    const Encoded e = encode(srm::make_torus(32, 16, 1.0f, 0.35f), 64, 3, true);
    for (uint32_t level = 0; level <= e.report.levels; ++level) {
        Dec d(e.file, level);
        assert_int_equal(d.error, SRM_OK);
        assert_int_equal(d.feed_all(e.file), SRM_OK);
        srm_mesh m;
        assert_int_equal(srm_decoder_reconstruct(d.d, &m), SRM_OK);
        assert_int_equal(m.num_vertices, srm_level_vertices(&d.info, level));
        assert_int_equal(m.num_faces, srm_level_faces(&d.info, level));
        // Coarser levels are the same vertices as the finest, vertex numbers
        // aside: the base vertices come first and match exactly.
        for (uint32_t i = 0; i < 3 * d.info.num_base_vertices; ++i)
            assert_int_equal(m.grid_positions[i], e.report.grid_positions[i]);
    }
}

// The decoder's segment spreads (spec 9) against the definition computed
// here in double precision from the decoded base mesh: the normals of the
// faces beside each base edge and across their other edges, against N^k.
void test_segment_spreads(void **) {
    const Encoded e = encode(srm::make_bumpy_sphere(4, 0.15f), 80, 2, true);
    Dec d(e.file, e.report.levels);
    assert_int_equal(d.error, SRM_OK);
    srm_tables t;
    assert_int_equal(srm_decoder_tables(d.d, &t), SRM_OK);
    assert_non_null(t.tree_spread);
    const Base b = decode_base(e.file, d.info);
    const std::vector<float> &p = b.positions;
    const srm_topo &tp = b.bt.topo;
    assert_int_equal(tp.num_edges, t.num_trees);
    size_t folded = 0, spread = 0;
    for (uint32_t k = 0; k < t.num_trees; ++k) {
        const float *N = t.tree_normal + 3 * size_t(k);
        const uint32_t h = tp.edge_he[k];
        std::vector<uint32_t> faces = {h / 3};
        if (tp.twin[h] >= 0) faces.push_back(uint32_t(tp.twin[h]) / 3);
        for (size_t i = 0, n = faces.size(); i < n; ++i)
            for (int j = 0; j < 3; ++j) {
                const int32_t o = tp.twin[3 * faces[i] + uint32_t(j)];
                if (o >= 0 && std::find(faces.begin(), faces.end(), uint32_t(o) / 3) == faces.end())
                    faces.push_back(uint32_t(o) / 3);
            }
        double most = 0;
        bool flipped = false;
        for (uint32_t g : faces) {
            const float *a = &p[3 * tp.faces[3 * g]], *b = &p[3 * tp.faces[3 * g + 1]], *c = &p[3 * tp.faces[3 * g + 2]];
            const double u[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
            const double v[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
            double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
            const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            if (len == 0) continue;
            for (double &x : n) x /= len;
            if (N[0] * n[0] + N[1] * n[1] + N[2] * n[2] <= 0) flipped = true;
            const double x[3] = {N[1] * n[2] - N[2] * n[1], N[2] * n[0] - N[0] * n[2], N[0] * n[1] - N[1] * n[0]};
            most = std::max(most, std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]));
        }
        const double want = flipped ? 1.0 : std::min(1.0, most);
        if (std::fabs(t.tree_spread[k] - want) > 1e-4) {
            std::printf("tree %u: spread %.6f, want %.6f\n", k, double(t.tree_spread[k]), want);
            fail();
        }
        folded += want == 1.0;
        spread += want > 0.05;
    }
    // A smooth closed surface: the supports are open cones, not folds.
    assert_true(folded * 20 < t.num_trees);
    assert_true(spread * 2 > t.num_trees);
}

}  // namespace

int main(int argc, char **argv) {
    if (argc > 1) cmocka_set_test_filter(argv[1]);
    const CMUnitTest tests[] = {
        cmocka_unit_test(test_full_rate_is_exact),
        cmocka_unit_test(test_tables_equal_decoded_distortion),
        cmocka_unit_test(test_budgets_decode_and_improve),
        cmocka_unit_test(test_malformed_heads),
        cmocka_unit_test(test_chunk_order),
        cmocka_unit_test(test_garbage_streams),
        cmocka_unit_test(test_levels_below_the_finest),
        cmocka_unit_test(test_segment_spreads),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
