/*
 * test_select.c - chunk allocation and view/light weights on synthetic
 * tables: against brute force, under the budget, monotone in the budget,
 * incremental, and the weights' rules where the paper is silent; the byte
 * ranges of a choice against an independent sort-and-merge; empty chunks,
 * segments spread out in the per-chunk arrays, and tables that do not fit
 * in them.
 *
 * The tables are laid out as a version-2 container lays out its chunks:
 * layer by layer (chunk 0 of every segment, then chunk 1 of every segment,
 * ...), each layer's chunks segment by segment, optionally with the layer's
 * index part in front of it.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "srmesh.h"

#define MAX_SEGS 6
#define MAX_CHUNKS 6 /* per segment, and the stride of LAYOUT_STRIDE */
#define MAX_ALL (MAX_SEGS * MAX_CHUNKS)
#define STREAMS 1000u /* where layer 0's chunks start: the head ends there */
#define PART 6u       /* bytes of an index part in front of layers 1, 2, ... */

/* How make_tables_ex lays tables out. */
enum {
    LAYOUT_STRIDE = 1, /* seg_first[s] = s * MAX_CHUNKS, as a decoder's are; else back to back */
    LAYOUT_PARTS = 2,  /* an index part (PART bytes) before every layer but the first */
    LAYOUT_EMPTY = 4   /* some chunks empty (size 0, G as before); never the last */
};

typedef struct fixture {
    uint32_t n[MAX_SEGS], first[MAX_SEGS], size[MAX_ALL], offset[MAX_ALL];
    float g0[MAX_SEGS], g[MAX_ALL], normal[3 * MAX_SEGS], c[MAX_SEGS];
    float center[3 * MAX_SEGS], radius[MAX_SEGS], spread[MAX_SEGS];
    uint8_t open[MAX_SEGS];
    srm_tables t;
} fixture;

static unsigned g_seed = 1;
static unsigned rnd(unsigned n)
{
    g_seed = g_seed * 1103515245u + 12345u;
    return (g_seed >> 8) % n;
}

/* File offsets as a v2 container has them: layer j's chunks one after the
 * other in segment order, layer j + 1's after them (and after its index
 * part of `part` bytes). An empty chunk takes no bytes: its offset is where
 * the next one starts. */
static void lay_out(fixture *f, uint32_t part)
{
    uint32_t j, k, at = STREAMS;
    for (j = 0; j < MAX_CHUNKS; ++j) {
        if (j > 0) at += part;
        for (k = 0; k < f->t.num_segments; ++k)
            if (j < f->n[k]) {
                f->offset[f->first[k] + j] = at;
                at += f->size[f->first[k] + j];
            }
    }
}

/* Points the tables at the fixture's arrays. */
static void finish(fixture *f, uint32_t segs, uint32_t chunks, uint32_t part)
{
    f->t.num_segments = segs;
    f->t.num_chunks = chunks;
    f->t.seg_chunks = f->n;
    f->t.seg_first = f->first;
    f->t.seg_g0 = f->g0;
    f->t.seg_normal = f->normal;
    f->t.seg_c = f->c;
    f->t.seg_center = f->center;
    f->t.seg_radius = f->radius;
    f->t.seg_spread = NULL;
    f->t.seg_held = NULL;
    f->t.seg_open = NULL;
    f->t.chunk_size = f->size;
    f->t.chunk_offset = f->offset;
    f->t.chunk_g = f->g;
    lay_out(f, part);
}

/* Random tables: convex (decreasing gains) with equal sizes, or anything. */
static void make_tables_ex(fixture *f, uint32_t segs, int convex, unsigned layout)
{
    uint32_t k, j, chunks = 0;
    memset(f, 0, sizeof *f);
    /* Entries no segment owns (between segments in the stride layout): a
     * selection that read them would see a huge cheap gain. */
    for (j = 0; j < MAX_ALL; ++j) {
        f->size[j] = 1;
        f->g[j] = -1000.0f;
        f->offset[j] = 0xFFFFFF00u;
    }
    for (k = 0; k < segs; ++k) {
        float gains[MAX_CHUNKS], sum = 0, g;
        uint8_t empty[MAX_CHUNKS];
        f->n[k] = rnd(MAX_CHUNKS + 1);
        f->first[k] = layout & LAYOUT_STRIDE ? k * MAX_CHUNKS : chunks;
        f->g0[k] = g = f->n[k] ? 10.0f + (float)rnd(1000) : 0.0f; /* no chunk: nothing to gain */
        for (j = 0; j < f->n[k]; ++j) empty[j] = (layout & LAYOUT_EMPTY) && j + 1 < f->n[k] && rnd(3) == 0;
        /* Convex: every chunk gains less than the one before; otherwise any
         * non-increasing G. Either way the last chunk ends at 0, as the
         * encoder's tables do. An empty chunk gains nothing (the gains of
         * the others keep their order, so convex tables stay convex). */
        for (j = 0; j < f->n[k]; ++j) {
            gains[j] = convex ? (j ? gains[j - 1] * (0.3f + 0.6f * (float)rnd(100) / 100.0f) : 1.0f)
                              : (float)rnd(100);
            sum += empty[j] ? 0 : gains[j];
        }
        for (j = 0; j < f->n[k]; ++j) {
            const uint32_t at = f->first[k] + j;
            f->size[at] = empty[j] ? 0 : convex ? 10 : 1 + rnd(40);
            g -= sum > 0 && !empty[j] ? f->g0[k] * gains[j] / sum : 0;
            if (j + 1 == f->n[k] || g < 0) g = 0;
            f->g[at] = g;
        }
        chunks += f->n[k];
        f->normal[3 * k + 2] = 1.0f;
        f->c[k] = 0.43f;
        f->radius[k] = 0.1f;
        f->center[3 * k] = (float)k;
    }
    finish(f, segs, layout & LAYOUT_STRIDE ? segs * MAX_CHUNKS : chunks, layout & LAYOUT_PARTS ? PART : 0);
}

/* Any layout; empty chunks only where they cannot break equal sizes. */
static void make_tables(fixture *f, uint32_t segs, int convex)
{
    const unsigned layout = rnd(8);
    make_tables_ex(f, segs, convex, convex ? layout & ~(unsigned)LAYOUT_EMPTY : layout);
}

static float g_of(const fixture *f, uint32_t k, uint32_t r)
{
    return r ? f->g[f->first[k] + r - 1] : f->g0[k];
}

static double total_g(const fixture *f, const uint32_t *count, const float *w)
{
    double d = 0;
    uint32_t k;
    for (k = 0; k < f->t.num_segments; ++k) d += (w ? w[k] : 1.0) * g_of(f, k, count[k]);
    return d;
}

static uint64_t bytes_of(const fixture *f, const uint32_t *from, const uint32_t *to)
{
    uint64_t b = 0;
    uint32_t k, j;
    for (k = 0; k < f->t.num_segments; ++k)
        for (j = from ? from[k] : 0; j < to[k]; ++j) b += f->size[f->first[k] + j];
    return b;
}

/* The ranges for held..target worked out another way: every new non-empty
 * chunk as an interval, sorted by offset, adjacent ones joined. With the
 * layer-major layout that is what srm_select_ranges must return. */
static uint32_t expected_ranges(const fixture *f, const uint32_t *held, const uint32_t *target, srm_range *out)
{
    uint32_t k, j, m = 0, n = 0, a, b;
    srm_range iv[MAX_ALL];
    if (!held) held = f->t.seg_held; /* as srm_select_ranges does */
    for (k = 0; k < f->t.num_segments; ++k)
        for (j = held ? held[k] : 0; j < target[k]; ++j) {
            const uint32_t c = f->first[k] + j;
            if (!f->size[c]) continue;
            iv[m].offset = f->offset[c];
            iv[m].size = f->size[c];
            ++m;
        }
    for (a = 1; a < m; ++a) /* insertion sort by offset */
        for (b = a; b > 0 && iv[b - 1].offset > iv[b].offset; --b) {
            const srm_range x = iv[b];
            iv[b] = iv[b - 1];
            iv[b - 1] = x;
        }
    for (a = 0; a < m; ++a) {
        if (n > 0 && out[n - 1].offset + out[n - 1].size == iv[a].offset) out[n - 1].size += iv[a].size;
        else out[n++] = iv[a];
    }
    return n;
}

/* srm_select_ranges for held..target: no empty range, the bytes spent in
 * all, and the same ranges as the sort-and-merge above. Returns the count. */
static uint32_t check_ranges(const fixture *f, const uint32_t *held, const uint32_t *target, uint64_t spent)
{
    srm_range r[MAX_ALL], want[MAX_ALL];
    uint32_t n = 12345, m, i;
    uint64_t sum = 0;
    assert_int_equal(srm_select_ranges(&f->t, held, target, r, MAX_ALL, &n), SRM_OK);
    m = expected_ranges(f, held, target, want);
    if (n != m) fail_msg("%u ranges, expected %u", n, m);
    for (i = 0; i < n; ++i) {
        if (r[i].size == 0) fail_msg("range %u is empty (offset %llu)", i, (unsigned long long)r[i].offset);
        if (r[i].offset != want[i].offset || r[i].size != want[i].size)
            fail_msg("range %u: [%llu, +%llu), expected [%llu, +%llu)", i, (unsigned long long)r[i].offset,
                     (unsigned long long)r[i].size, (unsigned long long)want[i].offset,
                     (unsigned long long)want[i].size);
        sum += r[i].size;
    }
    assert_int_equal(sum, spent);
    return n;
}

/* The best distortion any choice reaches within the budget. */
static double brute_force(const fixture *f, uint64_t budget)
{
    uint32_t count[MAX_SEGS] = {0}, k;
    double best = 1e300;
    for (;;) {
        if (bytes_of(f, NULL, count) <= budget) {
            const double d = total_g(f, count, NULL);
            if (d < best) best = d;
        }
        for (k = 0; k < f->t.num_segments; ++k) {
            if (count[k] < f->n[k]) {
                ++count[k];
                break;
            }
            count[k] = 0;
        }
        if (k == f->t.num_segments) return best;
    }
}

static double greedy(const fixture *f, const uint32_t *held, uint64_t budget, uint32_t *target)
{
    uint8_t ws[4096];
    uint64_t spent = 0;
    uint32_t k;
    assert_true(srm_select_workspace_size(f->t.num_segments, f->t.num_chunks) <= sizeof ws);
    assert_int_equal(srm_select(&f->t, NULL, held, budget, ws, sizeof ws, target, &spent), SRM_OK);
    assert_true(spent <= budget);
    assert_int_equal(spent, bytes_of(f, held, target));
    for (k = 0; k < f->t.num_segments; ++k) {
        assert_true(target[k] >= (held ? held[k] : f->t.seg_held ? f->t.seg_held[k] : 0));
        assert_true(target[k] <= f->n[k]);
    }
    check_ranges(f, held, target, spent);
    return total_g(f, target, NULL);
}

static void test_convex_tables_match_brute_force(void **state)
{
    int trial;
    (void)state;
    for (trial = 0; trial < 300; ++trial) {
        fixture f;
        uint64_t budget, all;
        uint32_t target[MAX_SEGS], zero[MAX_SEGS] = {0};
        make_tables(&f, 1 + rnd(MAX_SEGS), 1);
        all = bytes_of(&f, zero, f.n);
        for (budget = 0; budget <= all; budget += 10) {
            const double g = greedy(&f, NULL, budget, target), opt = brute_force(&f, budget);
            if (fabs(g - opt) > 1e-3 * (1 + opt)) fail_msg("trial %d budget %llu: greedy %g, optimum %g", trial,
                                                          (unsigned long long)budget, g, opt);
        }
    }
}

/* On tables that are not convex a hull segment can span several chunks, and
 * greedy allocation is then optimal only at the budgets where it stops on
 * hull points. It is never worse than the optimum with one hull segment's
 * bytes less: the moment the first segment does not fit, it holds a
 * Lagrangian solution, optimal for its own bytes, and it only adds to it.
 * A hull segment never exceeds its table segment's bytes, which bounds it
 * here. Empty chunks are mixed in half the time. */
static void test_any_tables_within_one_segment(void **state)
{
    int trial;
    (void)state;
    for (trial = 0; trial < 300; ++trial) {
        fixture f;
        uint64_t budget, all;
        uint32_t target[MAX_SEGS], zero[MAX_SEGS] = {0}, k, biggest = 0;
        make_tables(&f, 1 + rnd(MAX_SEGS), 0);
        all = bytes_of(&f, zero, f.n);
        for (k = 0; k < f.t.num_segments; ++k) {
            uint32_t one[MAX_SEGS] = {0};
            one[k] = f.n[k];
            if (bytes_of(&f, zero, one) > biggest) biggest = (uint32_t)bytes_of(&f, zero, one);
        }
        for (budget = 0; budget <= all + 5; budget += 1 + rnd(7)) {
            const double g = greedy(&f, NULL, budget, target);
            const double opt = brute_force(&f, budget > biggest ? budget - biggest : 0);
            if (g > opt * (1 + 1e-6) + 1e-6)
                fail_msg("trial %d budget %llu: greedy %g, optimum one segment lower %g", trial,
                         (unsigned long long)budget, g, opt);
        }
        /* And with a whole budget it is optimal. */
        assert_true(greedy(&f, NULL, all, target) == 0.0);
    }
}

static void test_more_budget_never_more_distortion(void **state)
{
    int trial;
    (void)state;
    for (trial = 0; trial < 300; ++trial) {
        fixture f;
        uint64_t budget, all;
        uint32_t target[MAX_SEGS], zero[MAX_SEGS] = {0};
        double last = 1e300;
        make_tables(&f, 1 + rnd(MAX_SEGS), trial % 2);
        all = bytes_of(&f, zero, f.n);
        for (budget = 0; budget <= all + 3; ++budget) {
            const double g = greedy(&f, NULL, budget, target);
            if (g > last * (1 + 1e-6) + 1e-6)
                fail_msg("trial %d: distortion %g at %llu bytes, %g at one byte less", trial, g,
                         (unsigned long long)budget, last);
            last = g;
        }
        assert_true(last == 0); /* everything fits in the end */
    }
}

static void test_incremental_equals_scratch(void **state)
{
    int trial;
    (void)state;
    for (trial = 0; trial < 200; ++trial) {
        fixture f;
        uint8_t ws[4096];
        uint32_t a[MAX_SEGS], b[MAX_SEGS], c[MAX_SEGS], d[MAX_SEGS], zero[MAX_SEGS] = {0}, k;
        uint64_t all, b1, b2, spent_b = 0, spent_d = 1;
        make_tables(&f, 1 + rnd(MAX_SEGS), 1);
        all = bytes_of(&f, zero, f.n);
        b1 = 10 * rnd((unsigned)(all / 10 + 1));
        b2 = b1 + 10 * rnd((unsigned)(all / 10 + 1));
        greedy(&f, NULL, b1, a);
        greedy(&f, a, b2 - bytes_of(&f, zero, a), b); /* from what is held */
        greedy(&f, NULL, b2, c);
        for (k = 0; k < f.t.num_segments; ++k) {
            assert_true(b[k] >= a[k]); /* never asks again for what it has */
            if (b[k] != c[k]) fail_msg("trial %d segment %u: incremental %u, from scratch %u", trial, k, b[k], c[k]);
        }
        /* The held counts may come from the tables instead (held NULL). */
        f.t.seg_held = a;
        assert_int_equal(srm_select(&f.t, NULL, NULL, b2 - bytes_of(&f, zero, a), ws, sizeof ws, d, &spent_d), SRM_OK);
        assert_int_equal(srm_select(&f.t, NULL, a, b2 - bytes_of(&f, zero, a), ws, sizeof ws, b, &spent_b), SRM_OK);
        assert_int_equal(spent_d, spent_b);
        for (k = 0; k < f.t.num_segments; ++k) assert_int_equal(d[k], b[k]);
        check_ranges(&f, NULL, d, spent_d); /* ranges from the tables' held counts too */
    }
}

static void test_edge_cases(void **state)
{
    fixture f;
    uint8_t ws[4096];
    uint32_t target[MAX_SEGS], held[MAX_SEGS], n, k, layers = 0;
    uint64_t spent = 7, at, sum = 0;
    srm_range r[8];
    (void)state;
    g_seed = 99;
    make_tables_ex(&f, 4, 1, 0);
    assert_int_equal(srm_select(&f.t, NULL, NULL, 0, ws, sizeof ws, target, &spent), SRM_OK);
    assert_int_equal(spent, 0); /* zero budget: nothing */
    for (n = 0; n < 4; ++n) assert_int_equal(target[n], 0);
    assert_int_equal(srm_select(&f.t, NULL, NULL, 1000000, ws, 8, target, &spent), SRM_E_WORKSPACE_TOO_SMALL);
    memset(held, 0, sizeof held);
    held[0] = f.n[0] + 1;
    assert_int_equal(srm_select(&f.t, NULL, held, 100, ws, sizeof ws, target, &spent), SRM_E_INVALID_ARGUMENT);
    {
        float w[MAX_SEGS] = {1, 1, 1, 1};
        w[2] = NAN;
        assert_int_equal(srm_select(&f.t, w, NULL, 100, ws, sizeof ws, target, &spent), SRM_E_INVALID_ARGUMENT);
        w[2] = -1;
        assert_int_equal(srm_select(&f.t, w, NULL, 100, ws, sizeof ws, target, &spent), SRM_E_INVALID_ARGUMENT);
    }
    /* Everything, then the ranges merge into one run from the first chunk:
     * with nothing between the layers, layer j's last chunk ends where
     * layer j + 1's first starts. */
    assert_int_equal(srm_select(&f.t, NULL, NULL, 1u << 30, ws, sizeof ws, target, &spent), SRM_OK);
    assert_true(spent > 0);
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, 8, &n), SRM_OK);
    assert_int_equal(n, 1);
    assert_int_equal(r[0].offset, STREAMS);
    assert_int_equal(r[0].size, spent);
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, 0, &n), SRM_E_WORKSPACE_TOO_SMALL);
    assert_int_equal(n, 1);
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, NULL, 0, &n), SRM_E_WORKSPACE_TOO_SMALL);
    assert_int_equal(n, 1);
    /* In a real file each layer after the first has its index part in front
     * of it, so everything is one range per layer that has a chunk (one
     * range in all before, when each tree's stream was one run). */
    lay_out(&f, PART);
    for (k = 0; k < 4; ++k)
        if (f.n[k] > layers) layers = f.n[k];
    assert_true(layers >= 2); /* the seed gives a segment of several chunks */
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, 8, &n), SRM_OK);
    assert_int_equal(n, layers);
    for (at = STREAMS, k = 0; k < n; ++k) {
        assert_int_equal(r[k].offset, at);
        at += r[k].size + PART;
        sum += r[k].size;
    }
    assert_int_equal(sum, spent);
    /* Too few ranges: the first ones are written, and the count needed. */
    {
        srm_range one[2];
        memset(one, 0xAB, sizeof one);
        assert_int_equal(srm_select_ranges(&f.t, NULL, target, one, 1, &n), SRM_E_WORKSPACE_TOO_SMALL);
        assert_int_equal(n, layers);
        assert_int_equal(one[0].offset, r[0].offset);
        assert_int_equal(one[0].size, r[0].size);
        assert_int_equal(one[1].offset, 0xABABABABABABABABull); /* nothing past max_ranges */
    }
    /* Bad arguments to srm_select_ranges. */
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, NULL, 8, &n), SRM_E_INVALID_ARGUMENT);
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, 8, NULL), SRM_E_INVALID_ARGUMENT);
    assert_int_equal(srm_select_ranges(&f.t, NULL, NULL, r, 8, &n), SRM_E_INVALID_ARGUMENT);
    for (k = 0; k < 4; ++k) assert_int_equal(target[k], f.n[k]); /* everything was chosen */
    k = 0;
    while (f.n[k] == 0) ++k; /* a segment with chunks (layers >= 2 says there is one) */
    ++target[k]; /* beyond its chunks */
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, 8, &n), SRM_E_INVALID_ARGUMENT);
    target[k] -= 2; /* below what is held */
    memcpy(held, f.n, sizeof held);
    assert_int_equal(srm_select_ranges(&f.t, held, target, r, 8, &n), SRM_E_INVALID_ARGUMENT);
    ++target[k];
    n = 99;
    assert_int_equal(srm_select_ranges(&f.t, held, target, r, 8, &n), SRM_OK);
    assert_int_equal(n, 0); /* all held: nothing to fetch */
    f.t.chunk_offset = NULL;
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, 8, &n), SRM_E_INVALID_ARGUMENT);
}

/* Fills segment k of f with count chunks of these sizes and G values. */
static void set_segment(fixture *f, uint32_t k, uint32_t first, float g0, uint32_t count, const uint32_t *sizes,
                        const float *gs)
{
    uint32_t j;
    f->n[k] = count;
    f->first[k] = first;
    f->g0[k] = g0;
    for (j = 0; j < count; ++j) {
        f->size[first + j] = sizes[j];
        f->g[first + j] = gs[j];
    }
    f->normal[3 * k + 2] = 1.0f;
    f->c[k] = 0.43f;
    f->radius[k] = 0.1f;
}

/* Three segments with empty chunks in the middle and in front:
 *   0: 10 B, empty, 10 B, empty, 10 B   G 100 -> 60, 60, 30, 30, 0
 *   1: empty, 8 B, empty, 8 B           G 50 -> 50, 20, 20, 0
 *   2: empty, empty, 5 B                G 40 -> 40, 40, 0
 * All three are convex in bytes; segment 2 is the steepest (8 per byte),
 * then 0 (4), then 1 (3.75). Layer-major offsets with index parts. */
static void empty_tables(fixture *f)
{
    static const uint32_t s0[5] = {10, 0, 10, 0, 10}, s1[4] = {0, 8, 0, 8}, s2[3] = {0, 0, 5};
    static const float g0[5] = {60, 60, 30, 30, 0}, g1[4] = {50, 20, 20, 0}, g2[3] = {40, 40, 0};
    memset(f, 0, sizeof *f);
    set_segment(f, 0, 0, 100, 5, s0, g0);
    set_segment(f, 1, 5, 50, 4, s1, g1);
    set_segment(f, 2, 9, 40, 3, s2, g2);
    finish(f, 3, 12, PART);
}

/* (a) Empty chunks: a selection passes over them to the chunk after, and
 * no range is ever empty, however held and target fall among them. */
static void test_empty_chunks_skipped_and_never_ranged(void **state)
{
    fixture f;
    uint8_t ws[4096];
    uint32_t target[MAX_SEGS], held[MAX_SEGS], n;
    uint64_t budget, spent;
    srm_range r[MAX_ALL];
    double last = 1e300;
    (void)state;
    empty_tables(&f);
    /* 5 bytes buy segment 2's one chunk, past its two empty ones. */
    assert_int_equal(srm_select(&f.t, NULL, NULL, 5, ws, sizeof ws, target, &spent), SRM_OK);
    assert_int_equal(spent, 5);
    assert_int_equal(target[0], 0);
    assert_int_equal(target[1], 0);
    assert_int_equal(target[2], 3);
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, MAX_ALL, &n), SRM_OK);
    assert_int_equal(n, 1);
    assert_int_equal(r[0].offset, f.offset[9 + 2]);
    assert_int_equal(r[0].size, 5);
    /* 8 bytes buy nothing more: segment 1's next chunk is empty, but the
     * one after it does not fit in the 3 bytes left. */
    assert_int_equal(srm_select(&f.t, NULL, NULL, 8, ws, sizeof ws, target, &spent), SRM_OK);
    assert_int_equal(spent, 5);
    assert_int_equal(target[1], 0);
    /* Every budget: within it, monotone (the tables are convex), and ranges
     * without an empty one. */
    for (budget = 0; budget <= 60; ++budget) {
        const double g = greedy(&f, NULL, budget, target);
        if (g > last + 1e-6) fail_msg("budget %llu: distortion %g, %g with a byte less", (unsigned long long)budget, g, last);
        last = g;
    }
    assert_true(last == 0);
    /* Held and target among the empty chunks only: nothing to fetch. */
    held[0] = 1; held[1] = 0; held[2] = 0;
    target[0] = 2; target[1] = 1; target[2] = 2;
    n = 99;
    assert_int_equal(srm_select_ranges(&f.t, held, target, r, MAX_ALL, &n), SRM_OK);
    assert_int_equal(n, 0);
    assert_int_equal(srm_select_ranges(&f.t, held, target, NULL, 0, &n), SRM_OK);
    assert_int_equal(n, 0);
    /* An empty chunk takes no bytes, so two chunks on either side of one in
     * a layer are one range: layer 2 holds segment 0's chunk, segment 1's
     * empty one (not wanted), segment 2's chunk. Layer 0 adds segment 0's
     * first chunk, layer 1 nothing (its wanted chunks are empty). */
    target[0] = 3; target[1] = 0; target[2] = 3;
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, MAX_ALL, &n), SRM_OK);
    assert_int_equal(n, 2);
    assert_int_equal(r[0].offset, STREAMS);
    assert_int_equal(r[0].size, 10);
    assert_int_equal(r[1].offset, f.offset[2]);
    assert_int_equal(r[1].size, 15);
    assert_int_equal(f.offset[9 + 2], f.offset[2] + 10);
    /* Every held and target pair. */
    for (held[0] = 0; held[0] <= 5; ++held[0])
        for (held[1] = 0; held[1] <= 4; ++held[1])
            for (held[2] = 0; held[2] <= 3; ++held[2])
                for (target[0] = held[0]; target[0] <= 5; ++target[0])
                    for (target[1] = held[1]; target[1] <= 4; ++target[1])
                        for (target[2] = held[2]; target[2] <= 3; ++target[2])
                            check_ranges(&f, held, target, bytes_of(&f, held, target));
}

/* The chunk a target ends on, if it is an empty one that lowers nothing. */
static int ends_on_empty(const fixture *f, uint32_t k, uint32_t held, uint32_t target)
{
    return target > held && f->size[f->first[k] + target - 1] == 0 && !(g_of(f, k, target) < g_of(f, k, target - 1));
}

/* (a) A target never ends on an empty chunk that gains nothing: such a
 * chunk is free but useless, and a decoder counts it held only once the
 * chunk after it arrives. Every budget, from every held point. */
static void test_empty_chunk_never_ends_a_target(void **state)
{
    fixture f;
    uint8_t ws[4096];
    uint32_t target[MAX_SEGS], held[MAX_SEGS], k;
    uint64_t budget, spent;
    (void)state;
    empty_tables(&f);
    for (held[0] = 0; held[0] <= 5; ++held[0])
        for (held[1] = 0; held[1] <= 4; ++held[1])
            for (held[2] = 0; held[2] <= 3; ++held[2])
                for (budget = 0; budget <= 52; ++budget) {
                    assert_int_equal(srm_select(&f.t, NULL, held, budget, ws, sizeof ws, target, &spent), SRM_OK);
                    for (k = 0; k < 3; ++k)
                        if (ends_on_empty(&f, k, held[k], target[k]))
                            fail_msg("held %u %u %u, budget %llu: segment %u ends on empty chunk %u", held[0],
                                     held[1], held[2], (unsigned long long)budget, k, target[k] - 1);
                }
    /* The same on random tables with empty chunks. */
    g_seed = 5;
    for (k = 0; k < 300; ++k) {
        uint32_t s, all;
        make_tables_ex(&f, 1 + rnd(MAX_SEGS), k & 1, LAYOUT_EMPTY | (k & 2 ? LAYOUT_STRIDE : 0));
        all = (uint32_t)bytes_of(&f, NULL, f.n);
        for (budget = 0; budget <= all; ++budget) {
            assert_int_equal(srm_select(&f.t, NULL, NULL, budget, ws, sizeof ws, target, &spent), SRM_OK);
            for (s = 0; s < f.t.num_segments; ++s)
                if (ends_on_empty(&f, s, 0, target[s]))
                    fail_msg("trial %u budget %llu: segment %u ends on empty chunk %u", k, (unsigned long long)budget,
                             s, target[s] - 1);
        }
    }
}

/* The same for a segment of more chunks than srm_select scans (it builds
 * the whole hull then): 41 chunks, every second one empty. */
static void test_empty_chunk_never_ends_a_long_target(void **state)
{
    enum { N = 41 };
    uint32_t n = N, first = 0, size[N], offset[N], target, j, held;
    float g0 = 1000.0f, g[N], gg = g0;
    uint8_t ws[8192];
    uint64_t budget, spent, all = 0;
    srm_tables t;
    (void)state;
    for (j = 0; j < N; ++j) {
        size[j] = j % 2 ? 0 : 3 + j % 5;
        if (!(j % 2)) gg *= 0.8f;
        g[j] = j + 1 == N ? 0.0f : gg;
        offset[j] = STREAMS + (uint32_t)all + j * PART; /* one segment: one chunk a layer */
        all += size[j];
    }
    memset(&t, 0, sizeof t);
    t.num_segments = 1;
    t.num_chunks = N;
    t.seg_chunks = &n;
    t.seg_first = &first;
    t.seg_g0 = &g0;
    t.chunk_size = size;
    t.chunk_offset = offset;
    t.chunk_g = g;
    assert_true(srm_select_workspace_size(1, N) <= sizeof ws);
    for (held = 0; held <= N; ++held)
        for (budget = 0; budget <= all + 1; ++budget) {
            assert_int_equal(srm_select(&t, NULL, &held, budget, ws, sizeof ws, &target, &spent), SRM_OK);
            assert_true(spent <= budget && target >= held && target <= N);
            if (target > held && size[target - 1] == 0)
                fail_msg("held %u, budget %llu: ends on empty chunk %u", held, (unsigned long long)budget, target - 1);
        }
}

/* (b) Segments need not follow each other in the per-chunk arrays: a
 * decoder gives segment s the entries from s * J, whatever it knows of
 * them. Such tables choose exactly what the same tables packed back to back
 * choose; tables whose segments run past num_chunks are refused. */
static void test_segments_anywhere_in_the_arrays(void **state)
{
    fixture f, p;
    uint8_t ws[4096];
    uint32_t target[MAX_SEGS], packed[MAX_SEGS], n, k, trial, keep;
    uint64_t budget, spent, spent_p, all;
    srm_range r[MAX_ALL];
    (void)state;
    for (trial = 0; trial < 200; ++trial) {
        const unsigned seed = 1000 + trial, layout = (trial & 1 ? LAYOUT_EMPTY : 0) | (trial & 2 ? LAYOUT_PARTS : 0);
        const uint32_t segs = 1 + trial % MAX_SEGS;
        g_seed = seed;
        make_tables_ex(&f, segs, 0, layout | LAYOUT_STRIDE);
        g_seed = seed;
        make_tables_ex(&p, segs, 0, layout);
        assert_int_equal(f.t.num_chunks, segs * MAX_CHUNKS);
        for (k = 0; k < segs; ++k) {
            assert_int_equal(f.first[k], k * MAX_CHUNKS);
            assert_int_equal(f.n[k], p.n[k]);
        }
        all = bytes_of(&f, NULL, f.n);
        for (budget = 0; budget <= all; budget += 1 + rnd(5)) {
            assert_int_equal(srm_select(&f.t, NULL, NULL, budget, ws, sizeof ws, target, &spent), SRM_OK);
            assert_int_equal(srm_select(&p.t, NULL, NULL, budget, ws, sizeof ws, packed, &spent_p), SRM_OK);
            assert_int_equal(spent, spent_p);
            for (k = 0; k < segs; ++k) assert_int_equal(target[k], packed[k]);
            assert_int_equal(spent, bytes_of(&f, NULL, target));
            /* Same file offsets, so the same ranges. */
            assert_int_equal(check_ranges(&f, NULL, target, spent), check_ranges(&p, NULL, target, spent));
        }
        /* seg_open (more chunks in parts not held yet) changes nothing: only
         * chunks whose entries are known are chosen, and all it takes to
         * reach G = 0 fit. */
        assert_int_equal(srm_select(&f.t, NULL, NULL, all, ws, sizeof ws, packed, &spent_p), SRM_OK);
        memset(f.open, 1, sizeof f.open);
        f.t.seg_open = f.open;
        assert_int_equal(srm_select(&f.t, NULL, NULL, all, ws, sizeof ws, target, &spent), SRM_OK);
        assert_int_equal(spent, spent_p);
        for (k = 0; k < segs; ++k) assert_int_equal(target[k], packed[k]);
        assert_true(total_g(&f, target, NULL) == 0.0);
    }
    /* A segment may end exactly at num_chunks; a segment with no chunks may
     * start there. */
    g_seed = 3;
    make_tables_ex(&f, 3, 1, LAYOUT_STRIDE);
    f.n[2] = MAX_CHUNKS;
    assert_int_equal(srm_select(&f.t, NULL, NULL, 50, ws, sizeof ws, target, &spent), SRM_OK);
    f.n[2] = 0;
    f.first[2] = f.t.num_chunks;
    assert_int_equal(srm_select(&f.t, NULL, NULL, 50, ws, sizeof ws, target, &spent), SRM_OK);
    assert_int_equal(target[2], 0);
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, MAX_ALL, &n), SRM_OK);
    /* One chunk past the arrays: refused by both. */
    g_seed = 3;
    make_tables_ex(&f, 3, 1, LAYOUT_STRIDE);
    memset(target, 0, sizeof target);
    keep = f.n[2];
    f.n[2] = MAX_CHUNKS + 1;
    assert_int_equal(srm_select(&f.t, NULL, NULL, 50, ws, sizeof ws, target, &spent), SRM_E_INVALID_ARGUMENT);
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, MAX_ALL, &n), SRM_E_INVALID_ARGUMENT);
    f.n[2] = keep;
    f.first[2] = f.t.num_chunks - keep + 1;
    assert_int_equal(srm_select(&f.t, NULL, NULL, 50, ws, sizeof ws, target, &spent), SRM_E_INVALID_ARGUMENT);
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, MAX_ALL, &n), SRM_E_INVALID_ARGUMENT);
    f.first[2] = f.t.num_chunks + 1;
    f.n[2] = 0;
    assert_int_equal(srm_select(&f.t, NULL, NULL, 50, ws, sizeof ws, target, &spent), SRM_E_INVALID_ARGUMENT);
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, MAX_ALL, &n), SRM_E_INVALID_ARGUMENT);
    /* A start so large that start + count wraps around 2^32. */
    f.first[2] = 0xFFFFFFFFu;
    f.n[2] = 2;
    assert_int_equal(srm_select(&f.t, NULL, NULL, 50, ws, sizeof ws, target, &spent), SRM_E_INVALID_ARGUMENT);
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, MAX_ALL, &n), SRM_E_INVALID_ARGUMENT);
    /* Each segment inside, but more chunks in all than the arrays hold
     * (segments sharing entries): refused too. */
    g_seed = 3;
    make_tables_ex(&f, 3, 1, LAYOUT_STRIDE);
    for (k = 0; k < 3; ++k) {
        f.first[k] = 0;
        f.n[k] = MAX_CHUNKS + 1;
    }
    assert_true(3 * (MAX_CHUNKS + 1) > f.t.num_chunks && MAX_CHUNKS + 1 <= f.t.num_chunks);
    assert_int_equal(srm_select(&f.t, NULL, NULL, 50, ws, sizeof ws, target, &spent), SRM_E_INVALID_ARGUMENT);
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, MAX_ALL, &n), SRM_E_INVALID_ARGUMENT);
}

/* (c) Three segments of two chunks (10, 20 and 30 bytes in both layers),
 * layer-major. Ranges join across segments inside a layer where the
 * offsets meet, never across a gap: the index part between layers, a
 * chunk that is not wanted, or offsets that do not meet. */
static void test_ranges_merge_within_a_layer(void **state)
{
    static const uint32_t s0[2] = {10, 10}, s1[2] = {20, 20}, s2[2] = {30, 30};
    static const float g0[2] = {5, 0}, g1[2] = {5, 0}, g2[2] = {5, 0};
    fixture f;
    uint32_t held[3] = {0, 0, 0}, target[3], n;
    srm_range r[8];
    (void)state;
    memset(&f, 0, sizeof f);
    set_segment(&f, 0, 0, 10, 2, s0, g0);
    set_segment(&f, 1, 2, 10, 2, s1, g1);
    set_segment(&f, 2, 4, 10, 2, s2, g2);
    finish(&f, 3, 6, PART);
    /* Layer 0 at 1000..1060, part 1 at 1060..1066, layer 1 at 1066..1126. */
    assert_int_equal(f.offset[0], 1000);
    assert_int_equal(f.offset[2], 1010);
    assert_int_equal(f.offset[4], 1030);
    assert_int_equal(f.offset[1], 1066);
    assert_int_equal(f.offset[3], 1076);
    assert_int_equal(f.offset[5], 1096);
    /* Layer 0 of all three: one range. */
    target[0] = target[1] = target[2] = 1;
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, 8, &n), SRM_OK);
    assert_int_equal(n, 1);
    assert_int_equal(r[0].offset, 1000);
    assert_int_equal(r[0].size, 60);
    /* Both layers: one range each, the part between them not fetched. */
    target[0] = target[1] = target[2] = 2;
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, 8, &n), SRM_OK);
    assert_int_equal(n, 2);
    assert_int_equal(r[0].offset, 1000);
    assert_int_equal(r[0].size, 60);
    assert_int_equal(r[1].offset, 1066);
    assert_int_equal(r[1].size, 60);
    /* Segment 1 not wanted: its chunk splits layer 0. */
    target[0] = 1; target[1] = 0; target[2] = 1;
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, 8, &n), SRM_OK);
    assert_int_equal(n, 2);
    assert_int_equal(r[0].offset, 1000);
    assert_int_equal(r[0].size, 10);
    assert_int_equal(r[1].offset, 1030);
    assert_int_equal(r[1].size, 30);
    /* Segment 0's first chunk held: layer 0 from segment 1 on, then layer 1
     * of segment 0. */
    held[0] = 1;
    target[0] = 2; target[1] = 1; target[2] = 1;
    assert_int_equal(srm_select_ranges(&f.t, held, target, r, 8, &n), SRM_OK);
    assert_int_equal(n, 2);
    assert_int_equal(r[0].offset, 1010);
    assert_int_equal(r[0].size, 50);
    assert_int_equal(r[1].offset, 1066);
    assert_int_equal(r[1].size, 10);
    /* Layer 1 of segments 0 and 2 with 1 held: two ranges, 1 between. */
    held[0] = held[1] = held[2] = 1;
    target[0] = 2; target[1] = 1; target[2] = 2;
    assert_int_equal(srm_select_ranges(&f.t, held, target, r, 8, &n), SRM_OK);
    assert_int_equal(n, 2);
    assert_int_equal(r[0].offset, 1066);
    assert_int_equal(r[1].offset, 1096);
    /* No part between the layers: both layers are one run. */
    lay_out(&f, 0);
    target[0] = target[1] = target[2] = 2;
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, 8, &n), SRM_OK);
    assert_int_equal(n, 1);
    assert_int_equal(r[0].offset, 1000);
    assert_int_equal(r[0].size, 120);
    /* Offsets that do not meet (a byte between segments 0 and 1 of layer
     * 0): layer 0 is two ranges, layer 1 still one. */
    lay_out(&f, PART);
    f.offset[2] += 1;
    f.offset[4] += 1;
    target[0] = target[1] = target[2] = 2;
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, 8, &n), SRM_OK);
    assert_int_equal(n, 3);
    assert_int_equal(r[0].offset, 1000);
    assert_int_equal(r[0].size, 10);
    assert_int_equal(r[1].offset, 1011);
    assert_int_equal(r[1].size, 50);
    assert_int_equal(r[2].offset, 1066);
    assert_int_equal(r[2].size, 60);
    /* Only the offsets decide: a chunk that starts where the one before it
     * in the walk ends joins its range, whatever lies between them. */
    lay_out(&f, PART);
    f.offset[1] = 1060; /* segment 0's layer-1 chunk right after layer 0 */
    target[0] = 2; target[1] = 1; target[2] = 1;
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, 8, &n), SRM_OK);
    assert_int_equal(n, 1);
    assert_int_equal(r[0].offset, 1000);
    assert_int_equal(r[0].size, 70);
}

static srm_view ortho(float vx, float vy, float vz, srm_mode mode)
{
    srm_view v;
    memset(&v, 0, sizeof v);
    v.mode = mode;
    v.view[0] = vx;
    v.view[1] = vy;
    v.view[2] = vz;
    v.light[2] = 1.0f;
    v.lambda = 0.5f;
    return v;
}

static void test_view_only_skips_back_faces(void **state)
{
    fixture f;
    float w[MAX_SEGS];
    uint8_t ws[4096];
    uint32_t target[MAX_SEGS], k;
    srm_view v = ortho(0, 0, 1, SRM_MODE_VIEW);
    (void)state;
    make_tables(&f, 6, 1);
    /* Segments 0..2 face +z (towards the viewer), 3..5 face -z; all tilted so
     * that |N x V| is not zero. */
    for (k = 0; k < 6; ++k) {
        f.normal[3 * k] = 0.6f;
        f.normal[3 * k + 1] = 0.0f;
        f.normal[3 * k + 2] = k < 3 ? 0.8f : -0.8f;
    }
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_OK);
    for (k = 0; k < 6; ++k) {
        if (k < 3) assert_true(fabsf(w[k] - 0.36f) < 1e-5f); /* |N x V|^2 = 0.6^2 */
        else assert_true(w[k] == 0.0f);
    }
    assert_int_equal(srm_select(&f.t, w, NULL, 1u << 30, ws, sizeof ws, target, NULL), SRM_OK);
    for (k = 3; k < 6; ++k) assert_int_equal(target[k], 0);
    for (k = 0; k < 3; ++k) assert_int_equal(target[k], f.n[k]);
}

/* The spread widens the screen term to the segment's support (spec 9):
 * zero spread is Eq. 19; a cone that reaches 90 degrees from V counts as a
 * silhouette; a cone wholly facing away weighs nothing; the light term
 * keeps the segment normal. */
static void test_spread_widens_screen_term(void **state)
{
    fixture f;
    float w[MAX_SEGS], w0[MAX_SEGS];
    uint32_t k;
    srm_view v = ortho(0, 0, 1, SRM_MODE_VIEW);
    const float normals[6][3] = {{0, 0, 1}, {0.6f, 0, -0.8f}, {0.6f, 0, -0.8f}, {0.8f, 0, 0.6f}, {0, 0, -1}, {0.6f, 0, 0.8f}};
    const float spreads[6] = {0.6f, 0.6f, 0.9f, 0.6f, 1.0f, 0.0f};
    (void)state;
    make_tables(&f, 6, 1);
    for (k = 0; k < 6; ++k) {
        memcpy(f.normal + 3 * k, normals[k], sizeof normals[k]);
        f.spread[k] = spreads[k];
    }
    /* Without spreads (NULL), and with all of them 0: the paper's weights. */
    assert_int_equal(srm_weights(&f.t, &v, w0), SRM_OK);
    f.t.seg_spread = f.spread;
    memset(f.spread, 0, sizeof f.spread);
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_OK);
    for (k = 0; k < 6; ++k) assert_true(w[k] == w0[k]);
    assert_true(w0[0] == 0.0f && w0[1] == 0.0f && w0[4] == 0.0f && fabsf(w0[3] - 0.64f) < 1e-5f);
    memcpy(f.spread, spreads, sizeof spreads);
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_OK);
    /* Facing the viewer, half-angle asin(0.6): sin^2 of 36.87 degrees. */
    assert_true(fabsf(w[0] - 0.36f) < 1e-5f);
    /* 143.13 degrees from V: a cone of 36.87 stays behind, one of 64.16 does not. */
    assert_true(w[1] == 0.0f);
    assert_true(w[2] == 1.0f);
    /* 53.13 + 36.87 degrees reaches the silhouette. */
    assert_true(w[3] == 1.0f);
    /* A support folded over itself is a silhouette from everywhere. */
    assert_true(w[4] == 1.0f);
    /* Zero spread: |N x V|^2. */
    assert_true(fabsf(w[5] - 0.36f) < 1e-5f);
    /* With the light: the illumination term is the same as without spread. */
    v.mode = SRM_MODE_VIEW_LIGHT;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_OK);
    f.t.seg_spread = NULL;
    assert_int_equal(srm_weights(&f.t, &v, w0), SRM_OK);
    assert_true(fabsf((w[5] - w0[5])) < 1e-6f);
    assert_true(fabsf((w[0] - 0.5f * 0.36f) - w0[0]) < 1e-5f);
    assert_true(fabsf(w[3] - 0.5f * 1.0f - (w0[3] - 0.5f * 0.64f)) < 1e-5f);
    /* Spreads outside [0, 1] are refused. */
    f.t.seg_spread = f.spread;
    f.spread[2] = -0.1f;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_E_INVALID_ARGUMENT);
    f.spread[2] = 1.5f;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_E_INVALID_ARGUMENT);
    f.spread[2] = NAN;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_E_INVALID_ARGUMENT);
}

static void test_light_rules(void **state)
{
    fixture f;
    float w[MAX_SEGS];
    srm_view v = ortho(0, 0, 1, SRM_MODE_VIEW_LIGHT);
    (void)state;
    make_tables(&f, 2, 1);
    /* Both face the viewer at 45 degrees; the light lights segment 0
     * and comes from behind segment 1. */
    f.normal[0] = 0.70710678f; f.normal[1] = 0; f.normal[2] = 0.70710678f;
    f.normal[3] = -0.70710678f; f.normal[4] = 0; f.normal[5] = 0.70710678f;
    v.light[0] = 1; v.light[1] = 0; v.light[2] = 0;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_OK);
    /* Segment 1 is lit from behind: only the screen term, lambda * 0.5. */
    assert_true(fabsf(w[1] - 0.25f) < 1e-5f);
    assert_true(w[0] > w[1]);
    /* With lambda 0, a back-lit segment weighs nothing. */
    v.lambda = 0;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_OK);
    assert_true(w[1] == 0.0f && w[0] > 0.0f);
    /* Light straight behind the object (L = -V): no half vector; finite. */
    v.light[0] = 0; v.light[2] = -1;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_OK);
    assert_true(isfinite(w[0]) && isfinite(w[1]));
    /* The uniform mode ignores everything else. */
    v.mode = SRM_MODE_UNIFORM;
    v.view[0] = NAN;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_OK);
    assert_true(w[0] == 1.0f && w[1] == 1.0f);
}

static void test_camera_culls_and_scales(void **state)
{
    fixture f;
    float w[MAX_SEGS];
    srm_view v;
    uint32_t k;
    (void)state;
    make_tables(&f, 4, 1);
    /* Segment k on the view axis at z = -2k, normals tilted towards +y, radius 0.1. */
    for (k = 0; k < 4; ++k) {
        f.normal[3 * k] = 0; f.normal[3 * k + 1] = 0.6f; f.normal[3 * k + 2] = 0.8f;
        f.center[3 * k] = 0; f.center[3 * k + 1] = 0; f.center[3 * k + 2] = -(float)k * 2.0f;
    }
    f.center[3 * 3] = 40.0f; /* segment 3 far to the side */
    memset(&v, 0, sizeof v);
    v.mode = SRM_MODE_VIEW;
    v.perspective = 1;
    v.eye[2] = 5;
    v.forward[2] = -1;
    v.up[1] = 1;
    v.fov_y = 1.0f;
    v.aspect = 1.5f;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_OK);
    assert_true(w[0] > w[1] && w[1] > w[2] && w[2] > 0); /* farther: smaller on screen */
    assert_true(w[3] == 0.0f);                              /* outside the frustum */
    /* Behind the camera. */
    v.forward[2] = 1;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_OK);
    for (k = 0; k < 4; ++k) assert_true(w[k] == 0.0f);
}

static void test_bad_views(void **state)
{
    fixture f;
    float w[MAX_SEGS];
    srm_view v;
    (void)state;
    make_tables(&f, 2, 1);
    v = ortho(0, 0, 0, SRM_MODE_VIEW);
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_E_INVALID_ARGUMENT); /* zero view */
    v = ortho(NAN, 0, 1, SRM_MODE_VIEW);
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_E_INVALID_ARGUMENT);
    v = ortho(0, 0, 1, SRM_MODE_VIEW_LIGHT);
    v.light[2] = INFINITY;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_E_INVALID_ARGUMENT);
    v = ortho(0, 0, 1, SRM_MODE_VIEW_LIGHT);
    v.light[2] = 0;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_E_INVALID_ARGUMENT); /* zero light */
    v = ortho(0, 0, 1, SRM_MODE_VIEW_LIGHT);
    v.lambda = -1;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_E_INVALID_ARGUMENT);
    v.lambda = 0.5f;
    v.material.m = 0.5f;
    v.material.kd = 1;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_E_INVALID_ARGUMENT); /* m < 1 */
    v = ortho(0, 0, 1, SRM_MODE_VIEW);
    v.perspective = 1;
    v.forward[2] = -1;
    v.up[2] = 1; /* up along forward */
    v.fov_y = 1;
    v.aspect = 1;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_E_INVALID_ARGUMENT);
    v.up[2] = 0;
    v.up[1] = 1;
    v.fov_y = 0;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_E_INVALID_ARGUMENT);
    v.fov_y = 1;
    v.aspect = 0;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_E_INVALID_ARGUMENT);
    v.aspect = 1;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_OK);
    v.mode = (srm_mode)7;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_E_INVALID_ARGUMENT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_convex_tables_match_brute_force),
        cmocka_unit_test(test_any_tables_within_one_segment),
        cmocka_unit_test(test_more_budget_never_more_distortion),
        cmocka_unit_test(test_incremental_equals_scratch),
        cmocka_unit_test(test_edge_cases),
        cmocka_unit_test(test_empty_chunks_skipped_and_never_ranged),
        cmocka_unit_test(test_empty_chunk_never_ends_a_target),
        cmocka_unit_test(test_empty_chunk_never_ends_a_long_target),
        cmocka_unit_test(test_segments_anywhere_in_the_arrays),
        cmocka_unit_test(test_ranges_merge_within_a_layer),
        cmocka_unit_test(test_view_only_skips_back_faces),
        cmocka_unit_test(test_spread_widens_screen_term),
        cmocka_unit_test(test_light_rules),
        cmocka_unit_test(test_camera_culls_and_scales),
        cmocka_unit_test(test_bad_views),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
