/*
 * test_rebuild.c - the incremental rebuild against full ones: a decoder is
 * fed random steps (a plan's chunks for a random view and budget, index
 * parts as the plan asks, a front-to-back read that stops inside a chunk,
 * the rest of the file) and rebuilt after some of them; each rebuild must
 * give, bit for bit, the positions (grid and float), faces and wavelet
 * energies a fresh decoder fed the same bytes gives on its first rebuild,
 * in a workspace that held other bytes.
 * Over the containers of spec/vectors/container (vector and frame
 * wavelets, boundaries, creases, one segment and many), at the finest level,
 * one coarser and level 0.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "srmesh.h"
#include "vectors_common.h"

#define DIR "spec/vectors/container/"

static const char *const kFiles[] = {
    "bipyramids-z10-z17.srm", "box-creases-frame-l3.srm", "field-d6.srm", "field-frame-l3.srm",
    "ico-l4-one-segment.srm", "octahedron-creases-l3.srm", "rounding.srm", "sphere-frame-l3.srm",
    "sphere-l3.srm", "tetra-z3-l5.srm", "torus-unscaled-g3.srm",
};

typedef struct feed {
    uint64_t offset, size;
    int stream;
} feed;

typedef struct run {
    const uint8_t *file;
    size_t size;
    srm_info info;
    uint32_t level;
    void *ws, *ws2, *plan_ws;
    size_t ws_size, plan_ws_size;
    uint32_t *target;
    srm_range *ranges;
    uint32_t max_ranges;
    srm_decoder *dec;
    feed *log;
    size_t num_log, max_log;
} run;

static unsigned g_seed;
static uint32_t rnd(uint32_t n)
{
    g_seed = g_seed * 1103515245u + 12345u;
    return n ? (g_seed >> 8) % n : 0;
}

static void log_feed(run *r, uint64_t offset, uint64_t size, int stream)
{
    assert_true(r->num_log < r->max_log);
    r->log[r->num_log].offset = offset;
    r->log[r->num_log].size = size;
    r->log[r->num_log].stream = stream;
    r->num_log++;
}

static void do_feed(run *r, uint64_t offset, uint64_t size)
{
    assert_int_equal(srm_decoder_feed(r->dec, offset, r->file + offset, (size_t)size), SRM_OK);
    log_feed(r, offset, size, 0);
}

/* A plan's step for a random view and budget: index parts, then chunks. */
static void plan_step(run *r)
{
    srm_view v;
    uint64_t budget = 1 + rnd((uint32_t)(r->size / 8 + 1));
    memset(&v, 0, sizeof v);
    v.mode = (srm_mode)rnd(3);
    v.view[0] = (float)rnd(200) / 100.0f - 1.0f;
    v.view[1] = (float)rnd(200) / 100.0f - 1.0f;
    v.view[2] = 1.0f;
    v.light[0] = 1.0f;
    v.light[1] = (float)rnd(200) / 100.0f - 1.0f;
    v.light[2] = 0.5f;
    v.lambda = 0.5f;
    for (;;) {
        srm_plan plan;
        srm_tables t;
        uint32_t n = 0, i;
        assert_int_equal(srm_decoder_plan(r->dec, &v, budget, r->plan_ws, r->plan_ws_size, r->target, &plan), SRM_OK);
        if (plan.part_size) {
            do_feed(r, plan.part_offset, plan.part_size);
            if (plan.part_size >= budget) return;
            budget -= plan.part_size;
            continue;
        }
        assert_int_equal(srm_decoder_tables(r->dec, &t), SRM_OK);
        assert_int_equal(srm_select_ranges(&t, NULL, r->target, r->ranges, r->max_ranges, &n), SRM_OK);
        for (i = 0; i < n; ++i) do_feed(r, r->ranges[i].offset, r->ranges[i].size);
        return;
    }
}

/* A front-to-back read from the longest prefix held, of a random length
 * (it may end inside a chunk, which is then kept as a partial one). */
static void stream_step(run *r, int all)
{
    srm_status st;
    uint64_t taken = 0, n;
    assert_int_equal(srm_decoder_status(r->dec, &st), SRM_OK);
    if (st.prefix_held >= r->size) return;
    n = all ? r->size - st.prefix_held : 1 + rnd((uint32_t)((r->size - st.prefix_held) / 4 + 1));
    if (n > r->size - st.prefix_held) n = r->size - st.prefix_held;
    assert_int_equal(srm_decoder_feed_stream(r->dec, st.prefix_held, r->file + st.prefix_held, (size_t)n, &taken),
                     SRM_OK);
    log_feed(r, st.prefix_held, n, 1);
}

/* The first rebuild of a fresh decoder fed the same bytes, against `got`. */
static void check_against_fresh(run *r, const srm_mesh *got, const char *name, int step)
{
    srm_decoder *d2;
    srm_mesh m;
    size_t i;
    uint32_t l;
    assert_int_equal(srm_decoder_init(&d2, r->ws2, r->ws_size, r->file, (size_t)r->info.head_size, r->level), SRM_OK);
    for (i = 0; i < r->num_log; ++i) {
        const feed *f = &r->log[i];
        if (f->stream) {
            uint64_t taken = 0;
            assert_int_equal(srm_decoder_feed_stream(d2, f->offset, r->file + f->offset, (size_t)f->size, &taken),
                             SRM_OK);
        } else {
            assert_int_equal(srm_decoder_feed(d2, f->offset, r->file + f->offset, (size_t)f->size), SRM_OK);
        }
    }
    assert_int_equal(srm_decoder_reconstruct(d2, &m), SRM_OK);
    if (m.num_vertices != got->num_vertices || m.num_faces != got->num_faces ||
        memcmp(m.grid_positions, got->grid_positions, 12 * (size_t)m.num_vertices) != 0 ||
        memcmp(m.positions, got->positions, 12 * (size_t)m.num_vertices) != 0 ||
        memcmp(m.indices, got->indices, 12 * (size_t)m.num_faces) != 0) {
        for (i = 0; i < 3 * (size_t)m.num_vertices && m.grid_positions[i] == got->grid_positions[i]; ++i) {}
        fail_msg("%s level %u, step %d: the rebuild differs from a full one (first at vertex %zu)", name, r->level,
                 step, i / 3);
    }
    for (l = 0; l < SRM_MAX_LEVELS; ++l)
        if (memcmp(&m.wavelet_energy[l], &got->wavelet_energy[l], sizeof(double)) != 0)
            fail_msg("%s level %u, step %d: the energy of level %u differs from a full rebuild's", name, r->level,
                     step, l + 1);
}

static void one_run(const char *name, const uint8_t *file, size_t size, uint32_t level, unsigned seed,
                    uint32_t *rebuilds)
{
    run r;
    srm_mesh m;
    int step;
    memset(&r, 0, sizeof r);
    g_seed = seed;
    r.file = file;
    r.size = size;
    assert_int_equal(srm_read_header(file, size, &r.info), SRM_OK);
    r.level = level;
    r.ws_size = srm_decoder_workspace_size(&r.info, level);
    r.plan_ws_size = srm_plan_workspace_size(&r.info);
    r.max_ranges = r.info.num_segments * r.info.layers + 1;
    r.max_log = 4096;
    r.ws = malloc(r.ws_size);
    r.ws2 = malloc(r.ws_size);
    r.plan_ws = malloc(r.plan_ws_size);
    r.target = malloc(sizeof(uint32_t) * r.info.num_segments);
    r.ranges = malloc(sizeof(srm_range) * r.max_ranges);
    r.log = malloc(sizeof(feed) * r.max_log);
    assert_non_null(r.ws);
    assert_non_null(r.ws2);
    assert_non_null(r.plan_ws);
    assert_non_null(r.target);
    assert_non_null(r.ranges);
    assert_non_null(r.log);
    /* Workspaces that held different bytes: what a decoder rebuilds may not
     * depend on them (SPIHT, for one, clears only what it reads). */
    memset(r.ws, 0xA5, r.ws_size);
    memset(r.ws2, 0x5A, r.ws_size);
    assert_int_equal(srm_decoder_init(&r.dec, r.ws, r.ws_size, file, (size_t)r.info.head_size, level), SRM_OK);
    for (step = 0; step < 40; ++step) {
        const uint32_t what = rnd(10);
        if (step == 39) stream_step(&r, 1);       /* the whole file at the end */
        else if (what < 6) plan_step(&r);
        else if (what < 9) stream_step(&r, 0);
        /* else: nothing new; the rebuild must still be the full one */
        if (step < 2 || step == 39 || rnd(3)) {
            assert_int_equal(srm_decoder_reconstruct(r.dec, &m), SRM_OK);
            check_against_fresh(&r, &m, name, step);
            ++*rebuilds;
        }
    }
    free(r.ws);
    free(r.ws2);
    free(r.plan_ws);
    free(r.target);
    free(r.ranges);
    free(r.log);
}

static void test_incremental_equals_full(void **state)
{
    size_t i;
    uint32_t rebuilds = 0, files = 0;
    (void)state;
    for (i = 0; i < sizeof kFiles / sizeof kFiles[0]; ++i) {
        char path[256];
        size_t size;
        uint8_t *data;
        srm_info info;
        unsigned seed;
        snprintf(path, sizeof path, DIR "%s", kFiles[i]);
        data = read_all(path, &size);
        if (!data) fail_msg("cannot read %s", path);
        assert_int_equal(srm_read_header(data, size, &info), SRM_OK);
        for (seed = 1; seed <= 6; ++seed) {
            one_run(kFiles[i], data, size, info.levels, seed * 7919u + (unsigned)i, &rebuilds);
            if (info.levels > 1 && seed <= 2) one_run(kFiles[i], data, size, info.levels - 1, seed * 104729u, &rebuilds);
            if (seed == 1) one_run(kFiles[i], data, size, 0, 31u, &rebuilds);
        }
        ++files;
        free(data);
    }
    printf("incremental rebuilds equal to full ones: %u over %u containers\n", rebuilds, files);
    assert_true(rebuilds > 100);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_incremental_equals_full),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
