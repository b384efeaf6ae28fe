// test_codec.cpp - the container end to end: encoder, C99 decoder, tables.
//
// Full-rate decodes must give the encoder's mesh bit for bit; every prefix
// of the file, and every choice of chunks, must decode; the index's
// distortion codes must be those of the wavelets the decoder actually
// rebuilds, and never rise; index parts must arrive in order and widen the
// tables; malformed heads, damaged index parts and out-of-order units must
// be refused with the right error and change nothing.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "../lib/encoder/codec_internal.hpp"
#include "../lib/encoder/range_encoder.hpp"
#include "../lib/encoder/rate_curve.hpp"
#include "../lib/encoder/remesh.hpp"
#include "client.hpp"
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

using Wavelets = srm::EncodeOptions::Wavelets;

Encoded encode(const srm::Mesh &m, int base_faces, int levels, bool scaled, int segment_trees = 1,
               Wavelets wavelets = Wavelets::best) {
    srm::EncodeOptions o;
    o.wavelets = wavelets;
    o.base_faces = base_faces;
    o.levels = levels;
    o.scaled = scaled;
    o.keep_mesh = true;
    o.segment_trees = segment_trees;
    o.base_choice = false;  // the base asked for (test_base_choice tries larger ones)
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
    // The whole file from the head on, as a front-to-back read.
    srm_error feed_all(const std::vector<uint8_t> &f) {
        uint64_t taken = 0;
        const srm_error e = srm_decoder_feed_stream(d, info.head_size, f.data() + info.head_size,
                                                    f.size() - size_t(info.head_size), &taken);
        return e != SRM_OK ? e : taken == f.size() - info.head_size ? SRM_OK : SRM_E_TRUNCATED;
    }
    // Index parts until `parts` are held.
    void feed_parts(const std::vector<uint8_t> &f, uint32_t parts) {
        for (;;) {
            srm_status st;
            assert_int_equal(srm_decoder_status(d, &st), SRM_OK);
            if (st.parts_held >= parts || st.next_part_size == 0) return;
            assert_int_equal(srm_decoder_feed(d, st.next_part_offset, f.data() + st.next_part_offset, st.next_part_size),
                             SRM_OK);
        }
    }
    srm_segment_info segment(uint32_t s) const {
        srm_segment_info g;
        assert_int_equal(srm_decoder_segment(d, s, &g), SRM_OK);
        return g;
    }
    srm_status status() const {
        srm_status st;
        assert_int_equal(srm_decoder_status(d, &st), SRM_OK);
        return st;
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
    const uint8_t *base = file.data() + info.header_size;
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
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kUnderSanitizers = true;
#else
constexpr bool kUnderSanitizers = false;
#endif

bool have_shared() {
    std::FILE *f = std::fopen("../shared/meshes/spot.obj", "rb");
    if (f) std::fclose(f);
    return f != nullptr;
}

void expect_exact(const Encoded &e, const char *what) {
    Dec d(e.file, e.report.levels);
    assert_int_equal(d.error, SRM_OK);
    assert_int_equal(d.feed_all(e.file), SRM_OK);
    srm_mesh m;
    assert_int_equal(srm_decoder_reconstruct(d.d, &m), SRM_OK);
    assert_int_equal(m.num_vertices, e.report.vertices);
    assert_int_equal(size_t(m.num_vertices) * 3, e.report.grid_positions.size());
    if (std::memcmp(m.grid_positions, e.report.grid_positions.data(), e.report.grid_positions.size() * 4) != 0)
        fail_msg("%s: full-rate decode differs from the encoder's mesh", what);
    // Triangles reference every vertex.
    std::vector<char> used(m.num_vertices, 0);
    for (uint32_t i = 0; i < 3 * m.num_faces; ++i) {
        assert_true(m.indices[i] < m.num_vertices);
        used[m.indices[i]] = 1;
    }
    assert_true(std::find(used.begin(), used.end(), 0) == used.end());
    // All of it is held: every part, every chunk, the prefix is the file.
    const srm_status st = d.status();
    assert_int_equal(st.parts_held, d.info.layers);
    assert_int_equal(st.next_part_size, 0);
    assert_int_equal(st.bytes_held, e.file.size());
    assert_int_equal(st.prefix_held, e.file.size());
}

void test_full_rate_is_exact(void **) {
    struct Case {
        const char *name;
        srm::Mesh mesh;
        int base, levels, trees;
    };
    std::vector<Case> cases = {{"bumpy sphere", srm::make_bumpy_sphere(4, 0.15f), 80, 3, 1},
                               {"bumpy sphere, 5 trees a segment", srm::make_bumpy_sphere(4, 0.15f), 80, 3, 5},
                               {"torus", srm::make_torus(48, 24, 1.0f, 0.35f), 96, 3, 1},
                               {"height field (boundary)", srm::make_height_field(24), 64, 3, 3}};
    // Not under the sanitizers, ten times slower there: the height field has a boundary too.
    if (!kUnderSanitizers && have_shared())
        cases.push_back({"camelhead (boundary)", srm::load_mesh(std::string(kShared) + "/camelhead.off"), 200, 3, 2});
    // Both forms of wavelets (scaled), each exact; and the encoder's own
    // choice (unscaled) says in its report what the header says.
    for (const Case &c : cases)
        for (bool scaled : {true, false})
            for (Wavelets form : {Wavelets::frame, Wavelets::vector, Wavelets::best}) {
                if ((form == Wavelets::best) == scaled) continue;
                const Encoded e = encode(c.mesh, c.base, c.levels, scaled, c.trees, form);
                expect_exact(e, c.name);
                srm_info info;
                assert_int_equal(srm_read_header(e.file.data(), e.file.size(), &info), SRM_OK);
                assert_int_equal(info.flags & SRM_FLAG_SCALED, scaled ? SRM_FLAG_SCALED : 0u);
                assert_int_equal((info.flags & SRM_FLAG_FRAME) != 0, e.report.frame);
                if (form != Wavelets::best) assert_int_equal(e.report.frame, form == Wavelets::frame);
                assert_int_equal(info.dir_bits, e.report.frame ? 0u : 12u);
                assert_int_equal(info.tangent_shift, e.report.frame ? 2u : 0u);
                assert_int_equal(info.tangent_shift, e.report.tangent_shift);
                assert_int_equal(info.segment_trees, uint32_t(c.trees));
                assert_int_equal(info.num_segments, (info.num_trees + info.segment_trees - 1) / info.segment_trees);
                std::printf("  %-34s %-8s %-6s %6zu bytes, %2u layers, fit %.1f dB\n", c.name, scaled ? "scaled" : "unscaled",
                            form == Wavelets::best ? (e.report.frame ? "best=f" : "best=v")
                                                   : form == Wavelets::frame ? "frame" : "vector",
                            e.file.size(), info.layers, e.report.fit_psnr);
            }
}

// Grouping trees into segments changes how the wavelets are cut, not what
// they are: the full-rate mesh is the same for any number of trees a
// segment.
void test_segments_keep_the_mesh(void **) {
    const srm::Mesh m = srm::make_torus(40, 20, 1.0f, 0.4f);
    const Encoded one = encode(m, 64, 3, true, 1), four = encode(m, 64, 3, true, 4), all = encode(m, 64, 3, true, 255);
    assert_true(one.report.grid_positions == four.report.grid_positions);
    assert_true(one.report.grid_positions == all.report.grid_positions);
    expect_exact(four, "4 trees a segment");
    expect_exact(all, "one segment");
    assert_int_equal(all.report.segments, 1);
    assert_true(four.report.segments * 4 >= one.report.segments);
}

// The distortion of every segment after every chunk, measured on the
// wavelets the decoder rebuilds, against the index's codes.
void test_tables_equal_decoded_distortion(void **) {
    for (int trees : {1, 3}) {
        const Encoded e = encode(srm::make_bumpy_sphere(3, 0.2f), 40, 3, true, trees);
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
        d.feed_parts(e.file, d.info.layers);
        size_t checked = 0;
        double g_max = 0;
        for (uint32_t s = 0; s < d.info.num_segments; ++s) g_max = std::max(g_max, double(d.segment(s).g0));
        for (uint32_t s = 0; s < d.info.num_segments; ++s) {
            const srm_segment_info si = d.segment(s);
            assert_int_equal(si.first_tree, s * d.info.segment_trees);
            assert_true(si.complete);
            double last = 1e300;
            for (uint32_t r = 0; r <= si.num_chunks; ++r) {
                if (r > 0) {
                    uint32_t size;
                    uint64_t off;
                    assert_int_equal(srm_decoder_chunk(d.d, s, r - 1, &size, &off, nullptr), SRM_OK);
                    if (size) assert_int_equal(srm_decoder_feed(d.d, off, e.file.data() + off, size), SRM_OK);
                }
                assert_int_equal(srm_decoder_wavelets(d.d, w.data()), SRM_OK);
                double g6 = 0;
                for (uint32_t k = si.first_tree; k < si.first_tree + si.num_trees; ++k) {
                    const srm_shape &sh = shapes[bt.topo.twin[bt.topo.edge_he[k]] < 0].shape;
                    srm_tree_vids(&bt.topo, k, &sh, L, scratch.data(), vids.data());
                    for (uint32_t i = 0; i < sh.count; ++i) {
                        double err = 0;
                        for (int c = 0; c < 3; ++c) {
                            const double diff = double(wfull[3 * size_t(vids[i]) + c]) - w[3 * size_t(vids[i]) + c];
                            err += diff * diff;
                        }
                        g6 += double(srm_weight6(sh.level[i], L)) * err;
                    }
                }
                const double g = g6 / 6;
                float table = si.g0;
                if (r > 0) assert_int_equal(srm_decoder_chunk(d.d, s, r - 1, nullptr, nullptr, &table), SRM_OK);
                // The table holds g_max 2^(-code/8) with code = round(8 log2(g_max / G)): within
                // a sixteenth of an octave of G (and float rounding), or 0 exactly.
                if (g == 0) {
                    if (table != 0) fail_msg("segment %u chunk %u: G is 0, the table says %g", s, r, double(table));
                } else if (!(std::abs(std::log2(double(table) / g)) <= 1.0 / 16 + 1e-5)) {
                    fail_msg("segment %u after %u chunks: table G %g, decoded distortion %g", s, r, double(table), g);
                }
                if (r == si.num_chunks && g != 0) fail_msg("segment %u: G %g after its last chunk", s, g);
                if (g > last) fail_msg("segment %u: distortion rises at chunk %u", s, r);
                last = g;
                ++checked;
            }
        }
        (void)g_max;
        std::printf("  %u trees a segment: %zu chunk ends checked on %u segments\n", trees, checked, d.info.num_segments);
    }
}

// The plain download: every prefix of the file decodes; at every unit
// boundary what it rebuilds is no further from the full-rate wavelets than
// at the one before, and between boundaries the start of the next chunk
// (decoded with its segment, 8.2) stays near it: inside a refinement pass a
// value refined to the middle of its half interval can go from nearly
// exact to a quarter step off, so G may rise a little inside a chunk
// (section 8.2; up to x1.11 here), where a misread decision would throw
// the values far off; a prefix takes exactly its whole units.
void test_every_prefix_decodes_and_never_worsens(void **) {
    const Encoded e = encode(srm::make_bumpy_sphere(3, 0.2f), 40, 3, true, 2);
    const std::vector<uint8_t> &f = e.file;
    Dec full(f, e.report.levels);
    assert_int_equal(full.feed_all(f), SRM_OK);
    const size_t V = e.report.vertices;
    std::vector<int32_t> wfull(3 * V), w(3 * V);
    assert_int_equal(srm_decoder_wavelets(full.d, wfull.data()), SRM_OK);
    const srm_info &info = full.info;
    const Base b = decode_base(f, info);
    // The level of every vertex, for the weighted error of section 9.
    std::vector<uint8_t> level(V, 0);
    {
        struct Ctx {
            std::vector<uint8_t> *lv;
            uint8_t l;
        } ctx{&level, 0};
        const uint32_t L = info.levels, n = 1u << L;
        for (uint32_t l = 1; l <= L; ++l) {
            ctx.l = uint8_t(l);
            srm_for_each_edge(&b.bt.topo, n, 1u << (L - l + 1),
                              [](void *c, const srm_pt *, const srm_pt *, uint32_t vid) {
                                  Ctx *x = static_cast<Ctx *>(c);
                                  (*x->lv)[vid] = x->l;
                              },
                              &ctx);
        }
    }
    double last = 1e300, at_boundary = 1e300, worst_between = 0;
    uint64_t last_taken = 0;
    size_t boundaries = 0, partials = 0;
    for (size_t n = size_t(info.head_size); n <= f.size(); ++n) {
        // The prefix alone, in an allocation of its size.
        std::unique_ptr<uint8_t[]> p(new uint8_t[n]);
        std::memcpy(p.get(), f.data(), n);
        Dec d(f, e.report.levels);
        uint64_t taken = 0;
        assert_int_equal(srm_decoder_feed_stream(d.d, 0, p.get(), n, &taken), SRM_OK);
        assert_true(taken <= n);
        assert_true(taken >= last_taken);
        const srm_status st = d.status();
        assert_int_equal(st.prefix_held, taken);
        assert_int_equal(st.bytes_held, taken);
        assert_true(st.partial_bytes <= n - taken);
        partials += st.partial_bytes > 0;
        srm_mesh m;
        assert_int_equal(srm_decoder_reconstruct(d.d, &m), SRM_OK);
        assert_int_equal(srm_decoder_wavelets(d.d, w.data()), SRM_OK);
        double err = 0;  // sum of W_l |w - w'|^2, times 6
        for (size_t i = size_t(info.num_base_vertices); i < V; ++i) {
            double e2 = 0;
            for (int c = 0; c < 3; ++c) e2 += (double(w[3 * i + c]) - wfull[3 * i + c]) * (double(w[3 * i + c]) - wfull[3 * i + c]);
            err += double(srm_weight6(level[i], info.levels)) * e2;
        }
        if (taken != last_taken || n == info.head_size) {
            // A new boundary: the tables' distortion, which never rises.
            if (err > at_boundary * (1 + 1e-9)) fail_msg("prefix of %zu bytes: distortion %g after %g", n, err, at_boundary);
            at_boundary = err;
            last_taken = taken;
            ++boundaries;
        } else if (err > at_boundary) {
            worst_between = std::max(worst_between, err / at_boundary);
        }
        last = err;
    }
    assert_int_equal(last_taken, f.size());
    assert_true(last == 0);
    assert_true(partials > 0);
    std::printf("  %zu prefixes, %zu unit boundaries, %zu with part of a chunk; worst rise inside a chunk x%.4f\n",
                f.size() - size_t(info.head_size) + 1, boundaries, partials, worst_between);
    assert_true(worst_between < 1.25);
}

// Growing budgets from a held state, for a view and view-independently:
// index parts come as the plan asks, no budget is exceeded, the tables'
// distortion never rises, and the whole file is reached.
void test_budgets_decode_and_improve(void **) {
    const Encoded e = encode(srm::make_bumpy_sphere(5, 0.15f), 0, 0, true);
    for (int view = 0; view < 2; ++view) {
        srm_test::Client c(e.file, e.report.levels);
        srm_view v{};
        v.mode = view ? SRM_MODE_VIEW_LIGHT : SRM_MODE_UNIFORM;
        v.view[2] = 1;
        v.light[0] = v.light[1] = v.light[2] = 1;
        v.lambda = 0.5f;
        double prev = c.table_distortion();
        const uint64_t step = (c.info.file_size - c.info.head_size) / 30 + 1;
        size_t parts = 0;
        for (int i = 0; i < 40; ++i) {
            const uint64_t before = c.status().bytes_held;
            const uint64_t used = c.spend(step, &v);
            assert_true(used <= step);
            assert_int_equal(c.status().bytes_held, before + used);
            parts += c.last_parts;
            const double g = c.table_distortion();
            if (g > prev * (1 + 1e-6)) fail_msg("step %d: tables' distortion rose from %g to %g", i, prev, g);
            prev = g;
            srm_mesh m = c.reconstruct();
            assert_true(m.num_vertices == e.report.vertices);
        }
        if (view == 0) {  // view-independent: everything, in the end
            assert_int_equal(c.status().bytes_held, e.file.size());
            assert_true(prev == 0);
            assert_int_equal(parts, c.info.layers - 1);
        }
    }
}

// A budget spent once, to the byte: the plan's tail (the start of the next
// chunk of the segment whose next chunk drops the weighted distortion most
// per byte) takes what whole chunks leave; the decoder keeps it, and the
// mesh rebuilt comes closer to the full rate than from the chunks alone.
void test_plan_tail(void **) {
    const Encoded e = encode(srm::make_bumpy_sphere(5, 0.15f), 0, 0, true);
    srm_test::Client full(e.file, e.report.levels);
    full.feed_prefix(e.file.size());
    const srm_mesh fm = full.reconstruct();
    const std::vector<float> ref(fm.positions, fm.positions + 3 * size_t(fm.num_vertices));
    auto error = [&](srm_test::Client &c) {
        const srm_mesh m = c.reconstruct();
        double se = 0;
        for (size_t i = 0; i < ref.size(); ++i) se += (double(m.positions[i]) - ref[i]) * (double(m.positions[i]) - ref[i]);
        return se;
    };
    const uint64_t after_head = e.file.size() - full.info.head_size;
    size_t tails = 0, exact = 0, closer = 0;
    double with = 0, without = 0;  // squared error summed over the budgets with a tail
    double gained = 0, lost = 0;   // what the tails took off, or added, summed
    for (int k = 1; k <= 20; ++k) {
        const uint64_t budget = after_head * uint64_t(k) / 41 + 3;
        srm_test::Client a(e.file, e.report.levels), b(e.file, e.report.levels);
        const uint64_t ua = a.spend(budget, nullptr), ub = b.spend(budget, nullptr, nullptr, true);
        assert_true(ub <= budget);
        assert_int_equal(ub, ua + b.last_tail);
        assert_int_equal(b.status().bytes_held, a.status().bytes_held);  // the tail is kept, not held
        if (!b.last_tail) continue;
        ++tails;
        exact += ub == budget;
        const double ea = error(a), eb = error(b);
        closer += eb < ea;
        (eb < ea ? gained : lost) += std::abs(ea - eb);
        with += eb;
        without += ea;
    }
    // Inside a chunk the distortion may move a little either way (spec 8.2),
    // so not every tail helps; most do, and by far more than the others lose.
    // (How much they take off depends on how long they are, a few bytes
    // after chunks cut where the distortion falls most per byte: 1 to 27 on
    // this sphere, a 1.3 % lower error in all.)
    std::printf("  %zu of 20 budgets with a tail, %zu of them spent to the byte, %zu closer to the full rate; "
                "squared error %.4g with the tails, %.4g without (%.3g taken off, %.3g added)\n",
                tails, exact, closer, with, without, gained, lost);
    assert_true(tails >= 15);
    assert_true(exact * 10 >= tails * 9);
    assert_true(closer * 4 >= tails * 3);
    assert_true(gained >= 4 * lost);
    assert_true(with < without);
}

// Index parts one at a time: the tables widen with each, the selection
// stays within the known chunks, and the next part is where the last one
// said.
void test_partial_index(void **) {
    const Encoded e = encode(srm::make_bumpy_sphere(4, 0.2f), 60, 3, true, 2);
    Dec d(e.file, e.report.levels);
    assert_int_equal(d.error, SRM_OK);
    const uint32_t S = d.info.num_segments, J = d.info.layers;
    assert_true(J >= 4);
    std::vector<uint8_t> sws(srm_select_workspace_size(S, S * J));
    std::vector<uint32_t> target(S), known(S, 0);
    uint64_t expect_next = 0, expect_bytes = d.info.head_size;
    size_t started = 0, in_head = 0;
    std::map<uint32_t, srm_range> ahead;  // parts named ahead, as first named
    for (uint32_t p = 1; p <= J; ++p) {
        const srm_status st = d.status();
        assert_int_equal(st.parts_held, p);
        // The parts held name up to four after them; those are where the
        // decoder will find them, and only the next one may be fed.
        assert_int_equal(st.parts_known, std::min(J, p + 4));
        for (uint32_t q = p; q < st.parts_known; ++q) {
            uint64_t off, size;
            assert_int_equal(srm_decoder_part(d.d, q, &off, &size), SRM_OK);
            if (q == p) {
                assert_int_equal(off, st.next_part_offset);
                assert_int_equal(size, st.next_part_size);
            } else {
                assert_int_equal(srm_decoder_feed(d.d, off, e.file.data() + off, size), SRM_E_CHUNK_ORDER);
                ahead[q] = {off, size};
            }
            if (ahead.count(q)) {
                assert_int_equal(ahead[q].offset, off);
                assert_int_equal(ahead[q].size, size);
            }
        }
        assert_int_equal(srm_decoder_part(d.d, st.parts_known, nullptr, nullptr), SRM_E_INVALID_ARGUMENT);
        srm_tables t;
        assert_int_equal(srm_decoder_tables(d.d, &t), SRM_OK);
        uint64_t layer_end = 0;
        for (uint32_t s = 0; s < S; ++s) {
            // Known chunks grow with the parts, and only while a segment is
            // open; a segment waiting for its first chunk has none.
            assert_true(t.seg_chunks[s] >= known[s]);
            assert_true(t.seg_chunks[s] <= p);
            if (t.seg_open[s] && t.seg_chunks[s] > 0) assert_int_equal(t.seg_chunks[s], p);
            if (t.seg_chunks[s] == 0) assert_true(t.seg_open[s] || p == J);
            if (known[s] == 0 && t.seg_chunks[s] > 0) ++started;
            known[s] = t.seg_chunks[s];
            for (uint32_t j = 0; j < t.seg_chunks[s]; ++j) {
                const uint32_t c = t.seg_first[s] + j;
                layer_end = std::max<uint64_t>(layer_end, uint64_t(t.chunk_offset[c]) + t.chunk_size[c]);
            }
        }
        assert_int_equal(st.bytes_held, expect_bytes);  // the head and the parts fed
        uint64_t spent = 0;
        assert_int_equal(srm_select(&t, nullptr, nullptr, e.file.size(), sws.data(), sws.size(), target.data(), &spent),
                         SRM_OK);
        for (uint32_t s = 0; s < S; ++s) assert_true(target[s] <= t.seg_chunks[s]);
        if (p == 1) in_head = started;
        if (p < J) {
            // The next part follows the chunks of the last layer described.
            if (expect_next) assert_int_equal(st.next_part_offset, expect_next);
            assert_true(st.next_part_offset >= layer_end);
            assert_true(st.next_part_size >= 4);
            // A layer's chunk before its part is refused.
            assert_int_equal(srm_decoder_feed(d.d, st.next_part_offset + st.next_part_size,
                                              e.file.data() + st.next_part_offset + st.next_part_size, 1),
                             SRM_E_CHUNK_ORDER);
            const uint64_t held = st.bytes_held;
            assert_int_equal(srm_decoder_feed(d.d, st.next_part_offset, e.file.data() + st.next_part_offset,
                                              st.next_part_size),
                             SRM_OK);
            assert_int_equal(d.status().parts_held, p + 1);
            // The same part again is skipped.
            assert_int_equal(srm_decoder_feed(d.d, st.next_part_offset, e.file.data() + st.next_part_offset,
                                              st.next_part_size),
                             SRM_OK);
            assert_int_equal(d.status().bytes_held, held + st.next_part_size);
            expect_bytes += st.next_part_size;
            expect_next = 0;
        } else {
            assert_int_equal(st.next_part_size, 0);
            assert_int_equal(layer_end, e.file.size());
        }
    }
    // The head describes some segments, the later parts the others.
    std::printf("  %zu of %u segments start in the head, %zu in all\n", in_head, S, started);
    assert_true(in_head > 0 && in_head < started);
    assert_int_equal(started, S);
}

std::vector<uint8_t> with_crc(std::vector<uint8_t> g, size_t from, size_t to) {
    const uint32_t crc = srm_crc32(0, g.data() + from, to - from);
    for (int b = 0; b < 4; ++b) g[to + size_t(b)] = uint8_t(crc >> (8 * b));
    return g;
}

void test_malformed_heads(void **) {
    const Encoded e = encode(srm::make_torus(24, 12, 1.0f, 0.4f), 64, 2, true);
    const std::vector<uint8_t> &f = e.file;
    srm_info info;
    assert_int_equal(srm_read_header(f.data(), f.size(), &info), SRM_OK);
    const size_t H = info.header_size;
    // Every proper prefix of the head is refused, never read past.
    for (size_t n = 0; n < info.head_size; ++n) {
        Dec d(f, info.levels, n);
        if (d.error == SRM_OK) fail_msg("a head of %zu of %llu bytes was accepted", n, (unsigned long long)info.head_size);
        if (n >= 4 && d.error != SRM_E_TRUNCATED) fail_msg("a head of %zu bytes: error %d, not truncated", n, d.error);
    }
    // Any changed header, base or index part 0 byte is caught.
    for (size_t i = 0; i < info.head_size; ++i) {
        std::vector<uint8_t> g = f;
        g[i] ^= 0x41;
        Dec d(g, info.levels);
        if (d.error == SRM_OK) fail_msg("a change at byte %zu went unnoticed", i);
        if (i >= H && d.error != SRM_E_CRC) fail_msg("byte %zu: error %d, not a CRC error", i, d.error);
    }
    // Headers with a valid CRC and impossible fields (the fixed fields; the
    // varints are rewritten).
    auto header = [&](uint8_t version, uint8_t profile, uint8_t flags, uint8_t levels, uint8_t dir, uint8_t trees,
                      uint8_t layers, uint8_t shift, std::vector<uint64_t> var) {
        std::vector<uint8_t> g = {0x89, 'S', 'R', 'M', version, profile, flags, levels, dir, trees, layers, shift};
        for (uint64_t v : var) do {
                g.push_back(uint8_t((v & 0x7F) | (v > 0x7F ? 0x80 : 0)));
                v >>= 7;
            } while (v);
        g.resize(g.size() + 4);
        g = with_crc(g, 0, g.size() - 4);
        g.insert(g.end(), f.begin() + long(H), f.end());  // the rest as it was
        return g;
    };
    const std::vector<uint64_t> var = {info.num_base_vertices, info.num_base_faces, info.num_trees, info.base_size,
                                       info.part0_size, info.file_size};
    auto read = [&](const std::vector<uint8_t> &g) {
        srm_info i;
        return srm_read_header(g.data(), g.size(), &i);
    };
    auto open = [&](const std::vector<uint8_t> &g) { return Dec(g, std::min<uint32_t>(info.levels, 1)).error; };
    const uint8_t L = uint8_t(info.levels), D = uint8_t(info.dir_bits), G = uint8_t(info.segment_trees),
                  J = uint8_t(info.layers), P = uint8_t(info.profile), V = uint8_t(SRM_CONTAINER_VERSION),
                  F = uint8_t(info.flags), S = uint8_t(info.base_shift);
    assert_int_equal(read(header(V, P, F, L, D, G, J, S, var)), SRM_OK);  // the generator itself is right
    assert_int_equal(read(header(1, P, F, L, D, G, J, S, var)), SRM_E_VERSION);    // container version 1
    assert_int_equal(read(header(2, P, F, L, D, G, J, S, var)), SRM_E_VERSION);    // container version 2
    assert_int_equal(read(header(V, 7, F, L, D, G, J, S, var)), SRM_E_VERSION);    // profile 7
    assert_int_equal(read(header(V, P, F | 8, L, D, G, J, S, var)), SRM_E_CORRUPT); // unknown flag
    assert_int_equal(read(header(V, P, F, 9, D, G, J, S, var)), SRM_E_CORRUPT);    // 9 levels
    assert_int_equal(read(header(V, P, F, 0, D, G, J, S, var)), SRM_E_CORRUPT);    // no level
    assert_int_equal(read(header(V, P, F & ~2, L, 13, G, J, S, var)), SRM_E_CORRUPT);  // 13 direction bits
    assert_int_equal(read(header(V, P, F & ~2, L, 0, G, J, S, var)), SRM_E_CORRUPT);   // vectors without direction bits
    assert_int_equal(read(header(V, P, F | 2, L, 4, G, J, S, var)), SRM_E_CORRUPT);    // local frames, a tangent shift of 4
    {  // of 3: byte 8 is the frames' shift, and no direction bits
        srm_info i;
        const std::vector<uint8_t> g = header(V, P, F | 2, L, 3, G, J, S, var);
        assert_int_equal(srm_read_header(g.data(), g.size(), &i), SRM_OK);
        assert_int_equal(i.tangent_shift, 3u);
        assert_int_equal(i.dir_bits, 0u);
    }
    {  // and for vectors, the direction bits with no shift
        srm_info i;
        const std::vector<uint8_t> g = header(V, P, F & ~2, L, 3, G, J, S, var);
        assert_int_equal(srm_read_header(g.data(), g.size(), &i), SRM_OK);
        assert_int_equal(i.tangent_shift, 0u);
        assert_int_equal(i.dir_bits, 3u);
    }
    assert_int_equal(read(header(V, P, F & ~2, L, 5, G, J, S, var)), SRM_OK);          // vectors of 5 bits
    assert_int_equal(read(header(V, P, F, L, D, 0, J, S, var)), SRM_E_CORRUPT);    // no tree a segment
    assert_int_equal(read(header(V, P, F, L, D, G, 0, S, var)), SRM_E_CORRUPT);    // no layer
    assert_int_equal(read(header(V, P, F, L, D, G, 65, S, var)), SRM_E_CORRUPT);   // 65 layers
    assert_int_equal(read(header(V, P, F, L, D, G, J, 9, var)), SRM_E_CORRUPT);    // a base shift of 9
    assert_int_equal(read(header(V, P, F, L, D, G, J, 8, var)), SRM_OK);           // of 8
    auto var_with = [&](size_t i, uint64_t v) {
        std::vector<uint64_t> x = var;
        x[i] = v;
        return header(V, P, F, L, D, G, J, S, x);
    };
    assert_int_equal(read(var_with(0, 2)), SRM_E_CORRUPT);                            // 2 base vertices
    assert_int_equal(read(var_with(1, 0)), SRM_E_CORRUPT);                            // no face
    assert_int_equal(read(var_with(2, 3 * uint64_t(info.num_base_faces) + 1)), SRM_E_CORRUPT);  // trees beyond 3 a face
    assert_int_equal(read(var_with(3, 0)), SRM_E_CORRUPT);                            // no base mesh
    assert_int_equal(read(var_with(4, 7)), SRM_E_CORRUPT);                            // part 0 too short
    assert_int_equal(read(var_with(5, info.head_size - 1)), SRM_E_CORRUPT);           // file shorter than its head
    {  // A mesh of 2^31 vertices or more at the level asked for: beyond the
       // decoder's vertex numbers, refused before any workspace is looked at.
        std::vector<uint64_t> x = var;
        x[0] = 35002, x[1] = 70000, x[2] = 105000;  // 70,000 base faces, 8 levels: 2.3e9 vertices
        const std::vector<uint8_t> g = header(V, P, F & ~SRM_FLAG_CREASES, 8, D, G, J, S, x);  // no crease bytes to hold
        srm_info big;
        assert_int_equal(srm_read_header(g.data(), g.size(), &big), SRM_OK);
        assert_true(srm_decoder_workspace_size(&big, 8) == 0);
        assert_true(srm_decoder_workspace_size(&big, 1) > 0);
        assert_int_equal(Dec(g, 8).error, SRM_E_LIMIT);
        assert_int_not_equal(Dec(g, 1).error, SRM_E_LIMIT);
    }
    {  // a varint of six bytes
        std::vector<uint8_t> g = {0x89, 'S', 'R', 'M', 2, P, F, L, D, G, J, 0, 0x80, 0x80, 0x80, 0x80, 0x80, 0x01};
        assert_int_equal(read(g), SRM_E_CORRUPT);
    }
    // Fields that disagree with the base mesh or the index, and sizes past
    // the data. The header is one byte longer or shorter with other
    // varints, so the base and part 0 are where the new header says.
    assert_int_equal(open(var_with(2, info.num_trees - 1)), SRM_E_CORRUPT);        // tree count disagrees
    {  // The shift: the grid at most 20 bits (a base of 18 bits shifted by 2
       // and by 3), and the base's vertices keep their floats whatever it is.
        srm::EncodeOptions o;
        o.base_faces = 64;
        o.levels = 1;
        o.grid_bits = 20;
        o.wavelets = Wavelets::frame;
        o.base_choice = false;
        const std::vector<uint8_t> f20 = srm::encode(srm::make_torus(24, 12, 1.0f, 0.4f), o, nullptr);
        srm_info i20;
        assert_int_equal(srm_read_header(f20.data(), f20.size(), &i20), SRM_OK);
        assert_int_equal(i20.base_shift, 2);  // the encoder's default: two bits fewer
        auto shifted = [&](uint8_t shift) {
            std::vector<uint8_t> g = f20;
            g[11] = shift;
            return with_crc(g, 0, i20.header_size - 4);
        };
        assert_int_equal(Dec(shifted(3), 0).error, SRM_E_CORRUPT);
        const Dec d(f20, 0), d0(shifted(0), 0);
        assert_int_equal(d.error, SRM_OK);
        assert_int_equal(d0.error, SRM_OK);
        const srm_grid g = srm_decoder_info(d.d)->grid;
        assert_int_equal(g.bits, 20);
        assert_int_equal(g.shift, 2);
        srm_mesh m0, m;
        assert_int_equal(srm_decoder_reconstruct(d0.d, &m0), SRM_OK);
        assert_int_equal(srm_decoder_reconstruct(d.d, &m), SRM_OK);
        assert_int_equal(m.num_vertices, i20.num_base_vertices);
        for (uint32_t k = 0; k < 3 * i20.num_base_vertices; ++k) {
            assert_int_equal(m.grid_positions[k], m0.grid_positions[k] * 4);
            assert_true(m.positions[k] == m0.positions[k]);
        }
    }
    {  // a file size the index does not end at: found with the last part
        std::vector<uint8_t> g = var_with(5, info.file_size + 5);
        g.resize(g.size() + 5);
        Dec d(g, info.levels);
        assert_int_equal(d.error, SRM_OK);
        assert_int_equal(d.feed_all(g), SRM_E_CORRUPT);
        assert_true(d.status().parts_held < info.layers);
    }
    assert_int_equal(open(var_with(3, 0xFFFFFFF0u)), SRM_E_CORRUPT);               // base "4 GiB", past the file size
    // Not a container; a short header; a level beyond the container's; a
    // short workspace.
    {
        std::vector<uint8_t> g = f;
        g[1] = 'X';
        assert_int_equal(srm_read_header(g.data(), g.size(), &info), SRM_E_MAGIC);
        assert_int_equal(srm_read_header(f.data(), 3, &info), SRM_E_TRUNCATED);
        assert_int_equal(srm_read_header(f.data(), H - 1, &info), SRM_E_TRUNCATED);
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

// Damaged index parts after the head: a byte changed by one bit fails the
// part's check byte, the low byte of its CRC-32 (spec 3.1), but where the
// one-bit pattern's CRC has a zero low byte; with the check made to match,
// impossible entries are SRM_E_CORRUPT; either way the decoder is as it
// was, and takes the right part afterwards.
void test_damaged_index_parts(void **) {
    const Encoded e = encode(srm::make_bumpy_sphere(4, 0.2f), 60, 3, true, 2);
    const std::vector<uint8_t> &f = e.file;
    Dec d(f, e.report.levels);
    assert_int_equal(d.error, SRM_OK);
    std::mt19937 rng(11);
    size_t crc_errors = 0, corrupt = 0, accepted = 0;
    for (uint32_t p = 1; p < d.info.layers; ++p) {
        const srm_status st = d.status();
        const size_t at = size_t(st.next_part_offset), n = size_t(st.next_part_size);
        for (size_t i = 0; i < n; ++i) {
            std::vector<uint8_t> g(f.begin() + long(at), f.begin() + long(at + n));
            g[i] ^= uint8_t(1u << (rng() % 8));
            const uint32_t flip = srm_crc32(0, g.data(), n - 1) ^ srm_crc32(0, f.data() + at, n - 1);
            if (i + 1 == n || (flip & 0xFFu)) {
                assert_int_equal(srm_decoder_feed(d.d, at, g.data(), n), SRM_E_CRC);
                ++crc_errors;
            }
            // The payload changed and the check recomputed: refused as
            // corrupt, or taken if it still describes a layer that fits the
            // file, but never a crash; then the decoder is rebuilt.
            if (i + 1 >= n) continue;
            g[n - 1] = uint8_t(srm_crc32(0, g.data(), n - 1));
            Dec t(f, e.report.levels);
            t.feed_parts(f, p);
            const srm_error err = srm_decoder_feed(t.d, at, g.data(), n);
            if (err == SRM_OK) {
                ++accepted;
            } else {
                assert_int_equal(err, SRM_E_CORRUPT);
                ++corrupt;
                assert_int_equal(t.status().parts_held, p);  // unchanged
                assert_int_equal(srm_decoder_feed(t.d, at, f.data() + at, n), SRM_OK);
            }
        }
        assert_int_equal(d.status().parts_held, p);  // the CRC errors changed nothing
        assert_int_equal(srm_decoder_feed(d.d, at, f.data() + at, n), SRM_OK);
    }
    std::printf("  %zu check-byte errors, %zu corrupt parts refused, %zu changed parts still valid\n", crc_errors, corrupt,
                accepted);
    assert_true(corrupt > 0);
    assert_true(crc_errors > 0);
    // A part whose entries run past the file: the last part is refused if
    // the file does not end where its layer does.
    assert_int_equal(d.feed_all(f), SRM_OK);
}

void test_chunk_order(void **) {
    const Encoded e = encode(srm::make_bumpy_sphere(3, 0.2f), 40, 3, true);
    const std::vector<uint8_t> &f = e.file;
    Dec d(f, e.report.levels);
    assert_int_equal(d.error, SRM_OK);
    d.feed_parts(f, d.info.layers);
    // A segment with two non-empty chunks, the second right after the first
    // in the file? Chunks of one segment are layers apart: find two.
    uint32_t s = 0, j0 = 0, j1 = 0;
    for (;; ++s) {
        assert_true(s < d.info.num_segments);
        const srm_segment_info g = d.segment(s);
        std::vector<uint32_t> nonempty;
        for (uint32_t j = 0; j < g.num_chunks; ++j) {
            uint32_t size;
            srm_decoder_chunk(d.d, s, j, &size, nullptr, nullptr);
            if (size) nonempty.push_back(j);
        }
        if (nonempty.size() >= 2) {
            j0 = nonempty[0];
            j1 = nonempty[1];
            break;
        }
    }
    uint32_t s0, s1;
    uint64_t o0, o1;
    srm_decoder_chunk(d.d, s, j0, &s0, &o0, nullptr);
    srm_decoder_chunk(d.d, s, j1, &s1, &o1, nullptr);
    assert_true(o1 > o0);
    const srm_status before = d.status();
    assert_int_equal(srm_decoder_feed(d.d, o1, f.data() + o1, s1), SRM_E_CHUNK_ORDER);            // second before first
    assert_int_equal(srm_decoder_feed(d.d, o0 + 1, f.data() + o0 + 1, s0 - 1), SRM_E_CHUNK_ORDER);  // mid-chunk
    assert_int_equal(srm_decoder_feed(d.d, o0, f.data() + o0, s0 - 1), SRM_E_CHUNK_ORDER);          // ends mid-chunk
    assert_int_equal(srm_decoder_feed(d.d, 0, f.data(), 20), SRM_E_CHUNK_ORDER);                    // the header
    assert_int_equal(srm_decoder_feed(d.d, d.info.file_size, f.data(), 1), SRM_E_CHUNK_ORDER);      // past the end
    {  // the stream form takes the whole units of a range and says how far
        uint64_t taken = 99;
        assert_int_equal(srm_decoder_feed_stream(d.d, o0, f.data() + o0, s0 - 1, &taken), SRM_OK);
        assert_int_equal(taken, 0);
        assert_int_equal(srm_decoder_feed_stream(d.d, o0 + 1, f.data() + o0 + 1, 4, &taken), SRM_E_CHUNK_ORDER);
    }
    const srm_status after = d.status();
    assert_int_equal(after.chunks_held, before.chunks_held);  // refused feeds change nothing
    assert_int_equal(d.segment(s).held, 0);
    assert_int_equal(srm_decoder_feed(d.d, o0, f.data() + o0, s0), SRM_OK);
    assert_int_equal(srm_decoder_feed(d.d, o0, f.data() + o0, s0), SRM_OK);  // held already: skipped
    assert_int_equal(d.segment(s).held, j0 + 1);
    assert_int_equal(srm_decoder_feed(d.d, o1, f.data() + o1, s1), SRM_OK);  // the empty chunks between are passed
    assert_int_equal(d.segment(s).held, j1 + 1);
    // Segments in any order: the last segment's first chunk before the others.
    const uint32_t last = d.info.num_segments - 1;
    for (uint32_t j = 0; j < d.segment(last).num_chunks; ++j) {
        uint32_t size;
        uint64_t off;
        srm_decoder_chunk(d.d, last, j, &size, &off, nullptr);
        if (!size) continue;
        assert_int_equal(srm_decoder_feed(d.d, off, f.data() + off, size), SRM_OK);
        break;
    }
    // A range over several segments' chunks of one layer at once.
    {
        uint32_t size0, size1;
        uint64_t off0, off1;
        srm_decoder_chunk(d.d, 0, 0, &size0, &off0, nullptr);
        srm_decoder_chunk(d.d, 1, 0, &size1, &off1, nullptr);
        if (size0 && size1 && off1 == off0 + size0)
            assert_int_equal(srm_decoder_feed(d.d, off0, f.data() + off0, size0 + size1), SRM_OK);
    }
    assert_int_equal(d.feed_all(f), SRM_OK);
    assert_int_equal(d.status().bytes_held, f.size());
}

// Garbage in the chunks (right sizes, random bytes) must decode to
// something or to SRM_E_CORRUPT, never crash, and stay in the clamp range.
void test_garbage_streams(void **) {
    const Encoded e = encode(srm::make_bumpy_sphere(3, 0.2f), 40, 3, true);
    std::mt19937 rng(5);
    Dec probe(e.file, e.report.levels);
    probe.feed_parts(e.file, probe.info.layers);
    for (int trial = 0; trial < 20; ++trial) {
        std::vector<uint8_t> g = e.file;
        Dec d(g, e.report.levels);
        d.feed_parts(g, d.info.layers);
        // Chunk bytes only: the parts must stay intact to place them.
        for (uint32_t s = 0; s < d.info.num_segments; ++s)
            for (uint32_t j = 0; j < d.segment(s).num_chunks; ++j) {
                uint32_t size;
                uint64_t off;
                srm_decoder_chunk(d.d, s, j, &size, &off, nullptr);
                for (uint64_t i = off; i < off + size; ++i)
                    g[i] = trial < 10 ? uint8_t(rng()) : (rng() % 8 ? g[i] : uint8_t(g[i] ^ (1u << (rng() % 8))));
                if (size) assert_int_equal(srm_decoder_feed(d.d, off, g.data() + off, size), SRM_OK);
            }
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

// The decoder's segment normals and spreads (spec 9) against the definition
// computed here in double precision from the decoded base mesh: the sum of
// the normals of the faces beside each of the segment's base edges, and the
// cone around it that holds those faces and the faces across their other
// edges.
void test_segment_normals_and_spreads(void **) {
    for (int trees : {1, 3}) {
        const Encoded e = encode(srm::make_bumpy_sphere(4, 0.15f), 80, 2, true, trees);
        Dec d(e.file, e.report.levels);
        assert_int_equal(d.error, SRM_OK);
        srm_tables t;
        assert_int_equal(srm_decoder_tables(d.d, &t), SRM_OK);
        assert_non_null(t.seg_spread);
        const Base b = decode_base(e.file, d.info);
        const std::vector<float> &p = b.positions;
        const srm_topo &tp = b.bt.topo;
        auto normal = [&](uint32_t g, double n[3]) {
            const float *a = &p[3 * tp.faces[3 * g]], *q = &p[3 * tp.faces[3 * g + 1]], *c = &p[3 * tp.faces[3 * g + 2]];
            const double u[3] = {double(q[0]) - a[0], double(q[1]) - a[1], double(q[2]) - a[2]};
            const double v[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
            n[0] = u[1] * v[2] - u[2] * v[1];
            n[1] = u[2] * v[0] - u[0] * v[2];
            n[2] = u[0] * v[1] - u[1] * v[0];
            const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            for (int k = 0; k < 3; ++k) n[k] = len > 0 ? n[k] / len : 0;
            return len > 0;
        };
        size_t folded = 0, spread = 0;
        for (uint32_t s = 0; s < t.num_segments; ++s) {
            const srm_segment_info si = d.segment(s);
            double N[3] = {0, 0, 0};
            std::vector<uint32_t> faces;
            for (uint32_t k = si.first_tree; k < si.first_tree + si.num_trees; ++k) {
                const uint32_t h = tp.edge_he[k];
                double n1[3], n2[3];
                normal(h / 3, n1);
                if (tp.twin[h] >= 0) normal(uint32_t(tp.twin[h]) / 3, n2);
                else std::copy(n1, n1 + 3, n2);
                for (int c = 0; c < 3; ++c) N[c] += n1[c] + n2[c];
                std::vector<uint32_t> f = {h / 3};
                if (tp.twin[h] >= 0) f.push_back(uint32_t(tp.twin[h]) / 3);
                for (size_t i = 0, n = f.size(); i < n; ++i)
                    for (int j = 0; j < 3; ++j) {
                        const int32_t o = tp.twin[3 * f[i] + uint32_t(j)];
                        if (o >= 0 && std::find(f.begin(), f.end(), uint32_t(o) / 3) == f.end()) f.push_back(uint32_t(o) / 3);
                    }
                faces.insert(faces.end(), f.begin(), f.end());
            }
            const double len = std::sqrt(N[0] * N[0] + N[1] * N[1] + N[2] * N[2]);
            for (double &x : N) x /= len;
            for (int c = 0; c < 3; ++c) assert_true(std::fabs(t.seg_normal[3 * s + c] - N[c]) < 1e-4);
            double most = 0;
            bool flipped = false;
            for (uint32_t g : faces) {
                double n[3];
                if (!normal(g, n)) continue;
                if (N[0] * n[0] + N[1] * n[1] + N[2] * n[2] <= 0) flipped = true;
                const double x[3] = {N[1] * n[2] - N[2] * n[1], N[2] * n[0] - N[0] * n[2], N[0] * n[1] - N[1] * n[0]};
                most = std::max(most, std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]));
            }
            const double want = flipped ? 1.0 : std::min(1.0, most);
            if (std::fabs(t.seg_spread[s] - want) > 1e-4) fail_msg("segment %u: spread %.6f, want %.6f", s, double(t.seg_spread[s]), want);
            folded += want == 1.0;
            spread += want > 0.05;
        }
        // A smooth closed surface: the supports are open cones, not folds.
        assert_true(folded * 20 < t.num_segments);
        assert_true(spread * 2 > t.num_segments);
    }
}

// Section 3.2's prefix rule: a strict reader of any prefix of a range-coded
// string takes only the decisions the whole string gives, in order, more of
// them as the prefix grows, and all of them from the whole string. Random
// bits of random skews under eight contexts, and bypass bits; each prefix
// read whole and split into two pieces.
void test_prefix_decides_what_the_stream_says(void **) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int trial = 0; trial < 30; ++trial) {
        const size_t n = 1 + rng() % 2000;
        double skew[8];
        for (double &k : skew) k = 0.01 + 0.98 * unit(rng);
        std::vector<uint32_t> bits(n), kind(n);  // kind: a context 0..7, or 8 for bypass
        for (size_t i = 0; i < n; ++i) {
            kind[i] = rng() % 9;
            bits[i] = kind[i] == 8 ? rng() & 1u : uint32_t(unit(rng) < skew[kind[i]]);
        }
        srm::RangeEncoder enc;
        srm_ctx ec[8];
        for (srm_ctx &c : ec) srm_ctx_init(&c);
        for (size_t i = 0; i < n; ++i) {
            if (kind[i] == 8) enc.bypass(bits[i]);
            else enc.bit(ec[kind[i]], bits[i]);
        }
        std::vector<uint8_t> stream = enc.finish();
        // Decisions a strict reader takes from the first m bytes, split at
        // `cut`; every one must be the bit coded.
        const auto decided = [&](size_t m, size_t cut) {
            const srm_piece pieces[2] = {{stream.data(), uint32_t(cut)}, {stream.data() + cut, uint32_t(m - cut)}};
            srm_rc rc;
            srm_rc_init_pieces(&rc, pieces, 2, 1);
            srm_ctx dc[8];
            for (srm_ctx &c : dc) srm_ctx_init(&c);
            size_t k = 0;
            for (; k < n; ++k) {
                const int32_t v = kind[k] == 8 ? srm_spiht_rc_symbol(&rc, SRM_SYM_DIR_X, 0, 0, 1, nullptr)
                                               : srm_spiht_rc_symbol(&rc, SRM_SYM_COEF, 0, 0, 1, &dc[kind[k]]);
                if (v < 0) break;
                if (uint32_t(v) != bits[k]) fail_msg("trial %d: prefix of %zu bytes decodes bit %zu wrong", trial, m, k);
            }
            return k;
        };
        // The whole string, with the zeros the encoder dropped given back
        // (a segment's stream keeps them, section 7): a few at most.
        size_t pad = 0;
        while (decided(stream.size(), 0) < n) {
            assert_true(++pad <= 4);
            stream.push_back(0);
        }
        size_t last = 0;
        for (size_t m = 0; m <= stream.size(); ++m) {
            const size_t k = decided(m, 0);
            assert_int_equal(decided(m, m / 2), k);  // pieces are one string
            assert_true(k >= last);
            last = k;
        }
        assert_int_equal(last, n);
    }
}

// RMS surface PSNR to the input of what the first `bytes` of f rebuild,
// read front to back.
double prefix_distance_psnr(const std::vector<uint8_t> &f, size_t bytes, const srm::Mesh &input) {
    srm_info info;
    assert_int_equal(srm_read_header(f.data(), f.size(), &info), SRM_OK);
    Dec d(f, info.levels);
    uint64_t taken = 0;
    bytes = std::min(bytes, f.size());
    if (bytes > info.head_size)
        assert_int_equal(srm_decoder_feed_stream(d.d, info.head_size, f.data() + info.head_size,
                                                 bytes - size_t(info.head_size), &taken),
                         SRM_OK);
    srm_mesh m;
    assert_int_equal(srm_decoder_reconstruct(d.d, &m), SRM_OK);
    srm::Mesh out;
    out.positions.assign(m.positions, m.positions + 3 * size_t(m.num_vertices));
    out.indices.assign(m.indices, m.indices + 3 * size_t(m.num_faces));
    return srm::compare_surfaces(out, input).psnr_rms;
}

// Two codings of one input: their prefixes' mean RMS surface PSNR to it at
// the budgets (bits per input vertex) past both heads, and how many those
// are.
struct PrefixMeans {
    double a = 0, b = 0;
    int used = 0;
};
PrefixMeans prefix_means(const std::vector<uint8_t> &a, const srm::EncodeReport &ra, const std::vector<uint8_t> &b,
                         const srm::EncodeReport &rb, const srm::Mesh &input, std::initializer_list<double> bpvs) {
    PrefixMeans m;
    for (double bpv : bpvs) {
        const size_t bytes = size_t(bpv * double(ra.input_vertices) / 8);
        if (bytes < std::max(ra.head_bytes, rb.head_bytes)) continue;
        m.a += prefix_distance_psnr(a, bytes, input);
        m.b += prefix_distance_psnr(b, bytes, input);
        ++m.used;
    }
    if (m.used) m.a /= m.used, m.b /= m.used;
    return m;
}

// The meshes the encoder's choices are tried on: a generated bumpy sphere
// and, where the shared meshes are, spot (not under the sanitizers, which
// are ten times slower: the release run covers it).
struct NamedMesh {
    const char *name;
    srm::Mesh m;
};
std::vector<NamedMesh> choice_meshes(int sphere_levels) {
    std::vector<NamedMesh> cases;
    cases.push_back({"bumpy sphere", srm::make_bumpy_sphere(sphere_levels, 0.15f)});
    if (!kUnderSanitizers && have_shared()) cases.push_back({"spot", srm::load_mesh(std::string(kShared) + "/spot.obj")});
    return cases;
}

// The level choice: where the fit target's levels make the finest level
// four times the input's faces or more, the encoder also codes a level
// fewer over the same base and keeps the file whose prefixes come closer
// to the input at 0.5 to 8 bits per input vertex. Measured here on its
// own: the file kept is never further from the input, on average over
// those budgets, than the other.
void test_level_choice(void **) {
    for (const NamedMesh &c : choice_meshes(3)) {
        srm::EncodeOptions o;
        o.ceiling_db = 0;  // the ceiling's level more has its own test
        srm::EncodeReport fixed, chosen;
        o.base_choice = false;  // the same base for both
        o.level_choice = false;
        const std::vector<uint8_t> a = srm::encode(c.m, o, &fixed);
        o.level_choice = true;
        const std::vector<uint8_t> b = srm::encode(c.m, o, &chosen);
        const PrefixMeans p = prefix_means(a, fixed, b, chosen, c.m, {0.5, 1.0, 2.0, 4.0, 8.0});
        std::printf("  %-12s %6zu faces: %zu levels (%zu faces) -> %zu levels kept; prefixes %.2f -> %.2f dB on "
                    "average at %d budgets\n",
                    c.name, fixed.input_faces, fixed.levels, fixed.faces, chosen.levels, p.a, p.b, p.used);
        assert_true(fixed.faces >= 4 * fixed.input_faces);  // the choice applies to these meshes
        assert_true(chosen.levels == fixed.levels || chosen.levels + 1 == fixed.levels);
        assert_int_equal(chosen.base_faces, fixed.base_faces);
        assert_true(p.used > 0);
        assert_true(p.b >= p.a - 0.05);  // the two measures differ in their sampling only
        if (chosen.levels == fixed.levels) assert_true(a == b);
    }
}

// The ceiling (EncodeOptions::ceiling_db): where the fit is below it, one
// level more over the same base is coded and kept if it needs fewer bytes
// for the same distances. On a generated bumpy sphere, at the levels of
// the lattice rule alone (no fit target: small lattices, so that the
// sanitizers' run stays short): a ceiling at the fit itself codes no level
// more; one above it keeps, byte for byte, one of the two codings, with
// one of their level counts (the level more's fit starts from the first
// fit's placement, fit_semiregular's `from`, the fixed coding's from
// nothing: the same file).
void test_ceiling_choice(void **) {
    const srm::Mesh m = srm::make_bumpy_sphere(3, 0.15f);
    srm::EncodeOptions o;
    o.base_choice = false;
    o.fit_target_db = 0;
    o.ceiling_db = 0;  // never
    srm::EncodeReport none, at_fit, raised, more;
    const std::vector<uint8_t> a = srm::encode(m, o, &none);
    o.ceiling_db = none.remesh_psnr;  // the fit is not below it
    const std::vector<uint8_t> b = srm::encode(m, o, &at_fit);
    assert_true(a == b);
    o.ceiling_db = 400;
    const std::vector<uint8_t> c = srm::encode(m, o, &raised);
    srm::EncodeOptions fixed = o;
    fixed.levels = int(none.levels) + 1;
    fixed.base_faces = int(none.base_faces);
    fixed.wavelets = none.frame ? srm::EncodeOptions::Wavelets::frame : srm::EncodeOptions::Wavelets::vector;
    const std::vector<uint8_t> d = srm::encode(m, fixed, &more);
    std::printf("  bumpy sphere %zu faces: %zu levels (%.1f dB, %zu bytes) or %zu (%.1f dB, %zu bytes): %zu kept\n",
                none.input_faces, none.levels, none.remesh_psnr, a.size(), more.levels, more.remesh_psnr, d.size(),
                raised.levels);
    assert_true(4 * none.faces <= 16 * none.input_faces);  // within the level loop's limits
    assert_int_equal(raised.base_faces, none.base_faces);
    assert_true(raised.levels == none.levels || raised.levels == none.levels + 1);
    assert_true(raised.levels == none.levels ? c == a : c == d);
    // And the file kept comes closer to the input at the budgets up to 16
    // bits per vertex, on average, than the one left (another measure than
    // the choice's, which agrees with it here).
    const bool kept_more = raised.levels == more.levels;
    const PrefixMeans p = kept_more ? prefix_means(a, none, d, more, m, {0.5, 1.0, 2.0, 4.0, 8.0, 16.0})
                                    : prefix_means(d, more, a, none, m, {0.5, 1.0, 2.0, 4.0, 8.0, 16.0});
    std::printf("  prefixes %.2f dB (left) against %.2f (kept) on average at %d budgets\n", p.a, p.b, p.used);
    assert_true(p.used > 0 && p.b >= p.a);
    // On a grid too coarse for the lattice (8 bits, over a sphere pressed to
    // a hundredth of its height: 2.5 steps of it), the first file already
    // turns or flattens so many faces at full rate that four for each among
    // a level more's children would pass the guard's limit: the level more
    // is not coded, and the file is the one made without level choices
    // (under the same ceiling, which also sets how far the fit reaches for
    // the input's far points).
    srm::Mesh pressed = m;
    for (size_t i = 2; i < pressed.positions.size(); i += 3) pressed.positions[i] *= 0.01f;
    o.grid_bits = 8;
    o.ceiling_db = 400;
    o.level_choice = false;
    srm::EncodeReport coarse, coarse_raised;
    const std::vector<uint8_t> a8 = srm::encode(pressed, o, &coarse);
    o.level_choice = true;
    const size_t bad = coarse.flipped_faces + coarse.degenerate_faces;
    std::printf("  on an 8-bit grid: %zu of %zu faces turned or flattened at %zu levels\n", bad, coarse.faces,
                coarse.levels);
    assert_true(4 * bad > bad + 4 * coarse.faces / 1000);
    std::vector<std::string> lines;
    o.ceiling_db = 400;
    o.progress = [](void *ctx, const char *line) { static_cast<std::vector<std::string> *>(ctx)->push_back(line); };
    o.progress_ctx = &lines;
    const std::vector<uint8_t> b8 = srm::encode(pressed, o, &coarse_raised);
    o.progress = nullptr;
    assert_true(a8 == b8);
    bool not_coded = false, coded = false;
    for (const std::string &l : lines) {
        not_coded = not_coded || l.find("no level more") != std::string::npos;
        coded = coded || l.find("again with " + std::to_string(coarse.levels + 1)) != std::string::npos;
    }
    assert_true(not_coded && !coded);
    o.grid_bits = 14;
    o.ceiling_db = -1;
    bool refused = false;
    try {
        srm::check_options(o);
    } catch (const srm::Error &e) {
        refused = e.code == srm::ErrorCode::bad_option && std::strstr(e.what(), "ceiling");
    }
    assert_true(refused);
}

// The tangent shift (spec 6.2): local frames whose along-surface values
// are coded two bit planes later give prefixes closer to the input than
// the same frames with every value alike, on a generated torus and, where
// the shared meshes are, on spot; the full-rate mesh stays as close.
void test_tangent_shift(void **) {
    std::vector<NamedMesh> cases;
    cases.push_back({"torus", srm::make_torus(48, 24, 1.0f, 0.35f)});
    if (!kUnderSanitizers && have_shared()) cases.push_back({"spot", srm::load_mesh(std::string(kShared) + "/spot.obj")});
    for (const NamedMesh &c : cases) {
        srm::EncodeOptions o;
        o.wavelets = Wavelets::frame;
        o.base_choice = false;
        o.level_choice = false;
        srm::EncodeReport r0, r2;
        o.tangent_shift = 0;
        const std::vector<uint8_t> a = srm::encode(c.m, o, &r0);
        o.tangent_shift = 2;
        const std::vector<uint8_t> b = srm::encode(c.m, o, &r2);
        assert_int_equal(r0.tangent_shift, 0u);
        assert_int_equal(r2.tangent_shift, 2u);
        assert_int_equal(r0.base_faces, r2.base_faces);
        assert_int_equal(r0.levels, r2.levels);
        const PrefixMeans p = prefix_means(a, r0, b, r2, c.m, {1.0, 2.0, 4.0, 8.0});
        std::printf("  %-6s prefixes at %d budgets from 1 to 8 bpv: %.2f dB with t = 0, %.2f with t = 2; full rate "
                    "%.2f and %.2f dB in %zu and %zu bytes\n",
                    c.name, p.used, p.a, p.b, r0.fit_psnr, r2.fit_psnr, a.size(), b.size());
        assert_true(p.used >= 2);
        assert_true(p.b > p.a + 0.3);
        assert_true(r2.fit_psnr > r0.fit_psnr - 0.5);
        assert_true(b.size() < a.size());
    }
}

// Bytes for a distance to the input, from a few measured prefixes: the
// head's bytes below the head's PSNR, log-bytes linear in PSNR between
// prefixes, nothing above the best; and the mean ratio of two such curves.
void test_rate_curve(void **) {
    using srm::RatePoint;
    const std::vector<RatePoint> a{{100, 30}, {200, 40}, {400, 50}, {800, 60}};
    assert_true(srm::bytes_for(a, 20) == 100);
    assert_true(srm::bytes_for(a, 30) == 100);
    assert_true(std::fabs(srm::bytes_for(a, 45) - std::sqrt(200.0 * 400.0)) < 1e-9);
    assert_true(std::fabs(srm::bytes_for(a, 60) - 800) < 1e-9);
    assert_true(srm::bytes_for(a, 60.5) == 0);
    // A prefix that measures below an earlier one counts as the earlier one.
    const std::vector<RatePoint> dip{{100, 30}, {200, 40}, {300, 38}, {400, 50}};
    assert_true(std::fabs(srm::bytes_for(dip, 40) - 200) < 1e-9);
    assert_true(std::fabs(srm::bytes_for(dip, 45) - std::sqrt(300.0 * 400.0)) < 1e-9);
    // Half the bytes at every quality: -1, whichever order the points come in.
    std::vector<RatePoint> half;
    for (auto it = a.rbegin(); it != a.rend(); ++it) half.push_back({it->bytes / 2, it->psnr});
    double from = 0, to = 0;
    assert_true(std::fabs(srm::mean_log2_bytes_ratio(a, half, &from, &to) + 1) < 1e-9);
    assert_true(from == 30 && to == 60);
    assert_true(std::fabs(srm::mean_log2_bytes_ratio(half, a) - 1) < 1e-9);
    // A larger head that is ahead from a little above it: the range starts
    // at the lower head, and the ratio is what the two curves give there.
    const std::vector<RatePoint> big{{250, 45}, {400, 56}, {800, 62}};
    const double r = srm::mean_log2_bytes_ratio(a, big, &from, &to);
    assert_true(from == 30 && to == 60);
    double sum = 0;  // the same mean, by a finer sum
    for (int k = 0; k < 30000; ++k) {
        const double q = 30 + 30 * (k + 0.5) / 30000;
        sum += std::log2(srm::bytes_for(big, q) / srm::bytes_for(a, q));
    }
    assert_true(std::fabs(r - sum / 30000) < 1e-3);
    assert_true(std::fabs(r + srm::mean_log2_bytes_ratio(big, a)) < 1e-12);
    // Its head costs 250 bytes at 30 dB, where a needs 100: a head twice as
    // large again loses what it gains above.
    const std::vector<RatePoint> bigger{{700, 45}, {800, 62}};
    assert_true(srm::mean_log2_bytes_ratio(a, bigger) > 0);
    assert_true(srm::mean_log2_bytes_ratio(a, std::vector<RatePoint>{}) == 0);  // no range: neither ahead
    // An exact copy (infinite PSNR) counts as 200 dB: its bytes, not a NaN.
    const std::vector<RatePoint> exact{{100, 30}, {300, HUGE_VAL}};
    assert_true(std::fabs(srm::bytes_for(exact, HUGE_VAL) - 300) < 1e-9);
    assert_true(std::isfinite(srm::bytes_for(exact, 150)) && srm::bytes_for(exact, 150) > 100);
    assert_true(std::isfinite(srm::mean_log2_bytes_ratio(a, exact)));
}

// With the base left to the encoder, a larger base is kept only where its
// prefixes need fewer bytes for the same distance to the input, measured
// here on the test's own decodes (another sampling than the encoder's);
// and no larger one is coded after a base that gained under 1 % (Duck's
// 32 faces against 16, -0.4 % at this writing).
void test_base_choice(void **) {
    std::vector<NamedMesh> cases = choice_meshes(4);
    if (!kUnderSanitizers && have_shared()) cases.push_back({"Duck", srm::load_mesh(std::string(kShared) + "/Duck.glb")});
    for (const NamedMesh &c : cases) {
        srm::EncodeOptions o;
        // The ceiling's level more has its own test; Duck's is not coded at
        // the default ceiling (it would pass 16 times the input's faces),
        // which also sets how far the fit reaches for far points.
        if (std::strcmp(c.name, "Duck") != 0) o.ceiling_db = 0;
        srm::EncodeReport rule, chosen;
        o.base_choice = false;
        const std::vector<uint8_t> a = srm::encode(c.m, o, &rule);
        o.base_choice = true;
        std::vector<std::string> lines;
        o.progress = [](void *ctx, const char *line) { static_cast<std::vector<std::string> *>(ctx)->push_back(line); };
        o.progress_ctx = &lines;
        const std::vector<uint8_t> b = srm::encode(c.m, o, &chosen);
        // Each base's comparison with the one before, in order: only the
        // last may have gained under 1 % (or lost).
        std::vector<double> gains;
        for (const std::string &l : lines) {
            const size_t at = l.find(" faces against ");
            if (at == std::string::npos) continue;
            const size_t colon = l.find(": ", at);
            assert_true(colon != std::string::npos);
            gains.push_back(std::atof(l.c_str() + colon + 2));
        }
        for (size_t i = 0; i + 1 < gains.size(); ++i) assert_true(gains[i] < -0.95);
        if (!gains.empty() && gains.back() < 0 && gains.back() >= -0.95)
            std::printf("  %-12s a base gaining %.1f %%: no larger one coded\n", c.name, gains.back());
        std::printf("  %-12s base of %zu faces (head %zu bytes) -> %zu faces (head %zu bytes)", c.name,
                    rule.base_faces, rule.head_bytes, chosen.base_faces, chosen.head_bytes);
        if (chosen.base_faces == rule.base_faces) {
            std::printf(", the same file\n");
            assert_true(a == b);
            continue;
        }
        assert_true(chosen.base_faces >= 2 * rule.base_faces);
        auto curve = [&](const std::vector<uint8_t> &f, const srm::EncodeReport &r) {
            std::vector<srm::RatePoint> pts{{double(r.head_bytes), prefix_distance_psnr(f, r.head_bytes, c.m)}};
            for (double bpv = 0.25;; bpv *= 2) {
                const size_t bytes = size_t(bpv * double(r.input_vertices) / 8);
                if (bytes >= f.size()) break;
                if (bytes > r.head_bytes) pts.push_back({double(bytes), prefix_distance_psnr(f, bytes, c.m)});
            }
            pts.push_back({double(f.size()), prefix_distance_psnr(f, f.size(), c.m)});
            return pts;
        };
        double from, to;
        const double ratio = srm::mean_log2_bytes_ratio(curve(a, rule), curve(b, chosen), &from, &to);
        std::printf(": %+.1f %% bytes for the same distance, %.1f to %.1f dB\n", 100 * (std::exp2(ratio) - 1), from,
                    to);
        assert_true(ratio < 0.02);  // the two measures differ in their sampling only
    }
}

// The input coded single-rate by libdraco beside the container: five files
// of rising size and fidelity, each with the bytes the container's prefixes
// need for as close (a prefix that long, decoded here, is that close), and
// the verdict; a box of 12 triangles, which Draco codes whole in fewer bytes
// than the container's head, goes to Draco, a smooth sphere to the container.
void test_single_rate_check(void **) {
    struct Case {
        const char *name;
        srm::Mesh m;
        bool draco_better;
    };
    const Case cases[] = {{"bumpy sphere", srm::make_bumpy_sphere(4, 0.15f), false},
                          {"12-face box", srm::make_box(1, 0.0f), true}};
    for (const Case &c : cases) {
        srm::EncodeOptions o;
        o.ceiling_db = 0;  // the ceiling's level more has its own test
        o.single_rate_check = true;
        srm::EncodeReport r;
        const std::vector<uint8_t> f = srm::encode(c.m, o, &r);
        std::printf("  %-12s container %zu bytes; libdraco", c.name, f.size());
        assert_int_equal(r.single_rate.size(), 5);
        bool ahead = false;
        for (size_t i = 0; i < r.single_rate.size(); ++i) {
            const auto &p = r.single_rate[i];
            std::printf(" %d bits %zu B %.1f dB (container %.0f B)", p.bits, p.bytes, p.psnr, p.container_bytes);
            assert_int_equal(p.bits, 8 + 2 * int(i));
            if (i > 0) assert_true(p.bytes >= r.single_rate[i - 1].bytes && p.psnr >= r.single_rate[i - 1].psnr);
            if (p.container_bytes > 0) {
                assert_true(p.container_bytes <= double(f.size()));
                const double q = prefix_distance_psnr(f, size_t(std::ceil(p.container_bytes)), c.m);
                assert_true(q >= p.psnr - 0.5);
                ahead = ahead || p.container_bytes <= double(p.bytes);
            }
        }
        std::printf("\n");
        assert_true(r.single_rate_better == !ahead);
        assert_true(r.single_rate_better == c.draco_better);
    }
}

// A box's twelve edges are creases: the encoder finds them, keeps them as
// base edges and the decoder's prediction does not smooth across them, so
// the box comes out sharper at every rate than with the creases ignored;
// the default keeps them. Crease bits the spec forbids are refused.
void test_creases(void **) {
    const srm::Mesh box = srm::make_box(12, 0.15f);
    {  // the crease lines: the cube's edges, 12 edges of the grid each, meeting at 8 corners of three
        const srm::Mesh w = srm::weld(box);
        const std::vector<std::vector<uint32_t>> g = srm::crease_graph(w);
        size_t ends = 0, line = 0, edges = 0;
        for (const auto &l : g) {
            edges += l.size();
            ends += l.size() == 3;
            line += l.size() == 2;
        }
        assert_int_equal(edges / 2, 12 * 12);
        assert_int_equal(ends, 8);
        assert_int_equal(line, 12 * 11);
        for (const auto &l : srm::crease_graph(srm::make_bumpy_sphere(3, 0.15f))) assert_true(l.empty());
    }
    srm::EncodeOptions o;
    o.ceiling_db = 0;  // the ceiling's level more has its own test
    srm::EncodeReport kept, ignored, best;
    o.base_choice = false;  // with and without creases over the head budget's base
    o.creases = srm::EncodeOptions::Creases::keep;
    const std::vector<uint8_t> a = srm::encode(box, o, &kept);
    o.creases = srm::EncodeOptions::Creases::ignore;
    const std::vector<uint8_t> b = srm::encode(box, o, &ignored);
    o.creases = srm::EncodeOptions::Creases::best;
    // On one thread the file without creases is coded after the one with
    // them and takes its form of the wavelets: only the first weighs both.
    std::vector<std::string> lines;
    o.threads = 1;
    o.progress = [](void *ctx, const char *line) { static_cast<std::vector<std::string> *>(ctx)->push_back(line); };
    o.progress_ctx = &lines;
    const std::vector<uint8_t> c = srm::encode(box, o, &best);
    o.progress = nullptr;
    int forms_weighed = 0;
    bool without = false;
    for (const std::string &l : lines) {
        forms_weighed += l.find("against vectors") != std::string::npos;
        without = without || l.find("again without them") != std::string::npos;
    }
    assert_true(without);
    assert_int_equal(forms_weighed, 1);
    srm_info ia, ib;
    assert_int_equal(srm_read_header(a.data(), a.size(), &ia), SRM_OK);
    assert_int_equal(srm_read_header(b.data(), b.size(), &ib), SRM_OK);
    assert_true(ia.flags & SRM_FLAG_CREASES);
    assert_false(ib.flags & SRM_FLAG_CREASES);
    assert_int_equal(ignored.crease_edges, 0);
    assert_true(kept.crease_edges >= 12);  // the cube's edges, split where the base keeps more vertices
    std::printf("  box: full rate %.1f dB with creases, %.1f without; prefixes", kept.fit_psnr, ignored.fit_psnr);
    assert_true(kept.fit_psnr > ignored.fit_psnr);
    for (double bpv : {2.0, 4.0, 8.0, 16.0}) {
        const size_t bytes = size_t(bpv * double(kept.input_vertices) / 8);
        const double pa = prefix_distance_psnr(a, bytes, box), pb = prefix_distance_psnr(b, bytes, box);
        std::printf(" %.1f / %.1f", pa, pb);
        assert_true(pa > pb + 3);
    }
    std::printf(" dB at 2, 4, 8, 16 bpv\n");
    assert_true(c == a);
    // A crease bit past the last edge (part 0's CRC made right again).
    const size_t part0 = size_t(ia.header_size) + ia.base_size;
    if (ia.num_trees % 8) {
        std::vector<uint8_t> g = a;
        g[part0 + ia.num_trees / 8] |= uint8_t(0x80);
        g = with_crc(g, ia.header_size, part0 + ia.part0_size - 4);
        assert_int_equal(Dec(g, ia.levels).error, SRM_E_CORRUPT);
    }
    // A crease on the boundary.
    srm::BaseTopology bt;
    const srm::Mesh field = srm::make_height_field(2);
    bt.build(field.indices, uint32_t(field.num_vertices()));
    std::vector<uint8_t> bits(bt.topo.num_edges, 0);
    for (uint32_t e = 0; e < bt.topo.num_edges; ++e) bits[e] = bt.topo.twin[bt.topo.edge_he[e]] < 0;
    bool refused = false;
    try {
        bt.set_creases(bits);
    } catch (const srm::Error &) {
        refused = true;
    }
    assert_true(refused);
    // The file without creases, weighed against the one with them, stops
    // its levels short of four times the input's faces even where its fit
    // misses the target: fandisk's, over 18 base faces, at 5 levels (69.6
    // dB; a sixth would make 73,728 faces, 5.7 times the input's), with no
    // level fewer weighed after it. The file with creases is kept.
    if (kUnderSanitizers || !have_shared()) return;
    const srm::Mesh fandisk = srm::load_mesh(std::string(kShared) + "/fandisk.m.obj");
    srm::EncodeOptions of;
    of.base_choice = false;
    of.ceiling_db = 0;
    of.threads = 1;
    lines.clear();
    of.progress = [](void *ctx, const char *line) { static_cast<std::vector<std::string> *>(ctx)->push_back(line); };
    of.progress_ctx = &lines;
    srm::EncodeReport fr;
    srm::encode(fandisk, of, &fr);
    bool after = false, weighed = false, short_of_target = false;
    for (const std::string &l : lines) {
        after = after || l.find("again without them") != std::string::npos;
        if (!after) continue;
        assert_true(l.find("times the input's") == std::string::npos);
        const size_t at = l.find("] fitted ");
        if (at != std::string::npos) {
            const size_t db = l.find("levels: ", at);
            assert_true(db != std::string::npos);
            short_of_target = short_of_target || std::atof(l.c_str() + db + 8) < of.fit_target_db;
        }
        weighed = weighed || l.find("without creases") != std::string::npos;
    }
    std::printf("  fandisk: the file without creases %s the fit target, weighed against the one with them\n",
                short_of_target ? "short of" : "at");
    assert_true(after && weighed && short_of_target);
    assert_true(fr.crease_edges > 0);
}

// srm_isqrt64 (section 6's isqrt) is the floor of the square root for
// every 64-bit value: against a bit-at-a-time reference on random values of
// every size, on squares and their neighbours (small ones, and those up to
// (2^32 - 1)^2, where a double rounds), and on 2^64 - 1.
void test_isqrt_is_the_floor(void **) {
    const auto reference = [](uint64_t v) {
        uint64_t r = 0, b = uint64_t(1) << 62;
        while (b > v) b >>= 2;
        for (; b; b >>= 2) {
            if (v >= r + b) {
                v -= r + b;
                r = (r >> 1) + b;
            } else {
                r >>= 1;
            }
        }
        return r;
    };
    uint64_t x = 88172645463325252ull;
    for (int i = 0; i < 2000000; ++i) {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        const uint64_t v = x >> (i % 64);
        if (srm_isqrt64(v) != reference(v)) fail_msg("isqrt(%llu)", (unsigned long long)v);
    }
    for (uint64_t r = 1; r < 100000; ++r)
        for (uint64_t v : {r * r - 1, r * r, r * r + 1})
            if (srm_isqrt64(v) != reference(v)) fail_msg("isqrt(%llu)", (unsigned long long)v);
    for (uint64_t r = 0xFFFFFFFFull - 100000; r <= 0xFFFFFFFFull; ++r)
        for (uint64_t v : {r * r - 1, r * r, r * r + 1})
            if (srm_isqrt64(v) != reference(v)) fail_msg("isqrt(%llu)", (unsigned long long)v);
    assert_int_equal(srm_isqrt64(~uint64_t(0)), 0xFFFFFFFFull);
}

}  // namespace

int main(int argc, char **argv) {
    if (argc > 1) cmocka_set_test_filter(argv[1]);
    const CMUnitTest tests[] = {
        cmocka_unit_test(test_full_rate_is_exact),
        cmocka_unit_test(test_segments_keep_the_mesh),
        cmocka_unit_test(test_tables_equal_decoded_distortion),
        cmocka_unit_test(test_every_prefix_decodes_and_never_worsens),
        cmocka_unit_test(test_budgets_decode_and_improve),
        cmocka_unit_test(test_plan_tail),
        cmocka_unit_test(test_partial_index),
        cmocka_unit_test(test_malformed_heads),
        cmocka_unit_test(test_damaged_index_parts),
        cmocka_unit_test(test_chunk_order),
        cmocka_unit_test(test_garbage_streams),
        cmocka_unit_test(test_levels_below_the_finest),
        cmocka_unit_test(test_segment_normals_and_spreads),
        cmocka_unit_test(test_level_choice),
        cmocka_unit_test(test_ceiling_choice),
        cmocka_unit_test(test_tangent_shift),
        cmocka_unit_test(test_rate_curve),
        cmocka_unit_test(test_base_choice),
        cmocka_unit_test(test_single_rate_check),
        cmocka_unit_test(test_creases),
        cmocka_unit_test(test_isqrt_is_the_floor),
        cmocka_unit_test(test_prefix_decides_what_the_stream_says),
    };
    return cmocka_run_group_tests(tests, nullptr, nullptr);
}
