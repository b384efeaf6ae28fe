/*
 * test_select.c - chunk allocation and view/light weights on synthetic
 * tables: against brute force, under the budget, monotone in the budget,
 * incremental, and the weights' rules where the paper is silent.
 */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "srmesh.h"

#define MAX_TREES 6
#define MAX_CHUNKS 6

typedef struct fixture {
    uint32_t n[MAX_TREES], first[MAX_TREES], offset[MAX_TREES], size[MAX_TREES * MAX_CHUNKS];
    float g0[MAX_TREES], g[MAX_TREES * MAX_CHUNKS], normal[3 * MAX_TREES], c[MAX_TREES];
    float center[3 * MAX_TREES], radius[MAX_TREES], spread[MAX_TREES];
    srm_tables t;
} fixture;

static unsigned g_seed = 1;
static unsigned rnd(unsigned n)
{
    g_seed = g_seed * 1103515245u + 12345u;
    return (g_seed >> 8) % n;
}

/* Random tables: convex (decreasing gains) with equal sizes, or anything. */
static void make_tables(fixture *f, uint32_t trees, int convex)
{
    uint32_t k, j, chunks = 0, off = 0;
    memset(f, 0, sizeof *f);
    for (k = 0; k < trees; ++k) {
        float gains[MAX_CHUNKS], sum = 0, g;
        f->n[k] = rnd(MAX_CHUNKS + 1);
        f->first[k] = chunks;
        f->offset[k] = off;
        f->g0[k] = g = f->n[k] ? 10.0f + (float)rnd(1000) : 0.0f; /* no chunk: nothing to gain */
        /* Convex: every chunk gains less than the one before; otherwise any
         * non-increasing G. Either way the last chunk ends at 0, as the
         * encoder's tables do. */
        for (j = 0; j < f->n[k]; ++j) {
            gains[j] = convex ? (j ? gains[j - 1] * (0.3f + 0.6f * (float)rnd(100) / 100.0f) : 1.0f)
                              : (float)rnd(100);
            sum += gains[j];
        }
        for (j = 0; j < f->n[k]; ++j) {
            const uint32_t at = chunks + j;
            f->size[at] = convex ? 10 : 1 + rnd(40);
            g -= sum > 0 ? f->g0[k] * gains[j] / sum : 0;
            if (j + 1 == f->n[k] || g < 0) g = j + 1 == f->n[k] ? 0 : 0;
            f->g[at] = g;
            off += f->size[at];
        }
        chunks += f->n[k];
        f->normal[3 * k + 2] = 1.0f;
        f->c[k] = 0.43f;
        f->radius[k] = 0.1f;
        f->center[3 * k] = (float)k;
    }
    f->t.num_trees = trees;
    f->t.num_chunks = chunks;
    f->t.tree_chunks = f->n;
    f->t.tree_first = f->first;
    f->t.tree_g0 = f->g0;
    f->t.tree_normal = f->normal;
    f->t.tree_c = f->c;
    f->t.tree_center = f->center;
    f->t.tree_radius = f->radius;
    f->t.tree_offset = f->offset;
    f->t.tree_held = NULL;
    f->t.chunk_size = f->size;
    f->t.chunk_g = f->g;
    f->t.streams_offset = 1000;
}

static double total_g(const fixture *f, const uint32_t *count, const float *w)
{
    double d = 0;
    uint32_t k;
    for (k = 0; k < f->t.num_trees; ++k)
        d += (w ? w[k] : 1.0) * (count[k] ? f->g[f->first[k] + count[k] - 1] : f->g0[k]);
    return d;
}

static uint64_t bytes_of(const fixture *f, const uint32_t *from, const uint32_t *to)
{
    uint64_t b = 0;
    uint32_t k, j;
    for (k = 0; k < f->t.num_trees; ++k)
        for (j = from ? from[k] : 0; j < to[k]; ++j) b += f->size[f->first[k] + j];
    return b;
}

/* The best distortion any choice reaches within the budget. */
static double brute_force(const fixture *f, uint64_t budget)
{
    uint32_t count[MAX_TREES] = {0}, k;
    double best = 1e300;
    for (;;) {
        if (bytes_of(f, NULL, count) <= budget) {
            const double d = total_g(f, count, NULL);
            if (d < best) best = d;
        }
        for (k = 0; k < f->t.num_trees; ++k) {
            if (count[k] < f->n[k]) {
                ++count[k];
                break;
            }
            count[k] = 0;
        }
        if (k == f->t.num_trees) return best;
    }
}

static double greedy(const fixture *f, const uint32_t *held, uint64_t budget, uint32_t *target)
{
    uint8_t ws[4096];
    uint64_t spent = 0;
    assert_true(srm_select_workspace_size(f->t.num_trees, f->t.num_chunks) <= sizeof ws);
    assert_int_equal(srm_select(&f->t, NULL, held, budget, ws, sizeof ws, target, &spent), SRM_OK);
    assert_true(spent <= budget);
    assert_int_equal(spent, bytes_of(f, held, target));
    return total_g(f, target, NULL);
}

static void test_convex_tables_match_brute_force(void **state)
{
    int trial;
    (void)state;
    for (trial = 0; trial < 300; ++trial) {
        fixture f;
        uint64_t budget, all;
        uint32_t target[MAX_TREES], zero[MAX_TREES] = {0};
        make_tables(&f, 1 + rnd(MAX_TREES), 1);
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
 * A segment never exceeds its tree's stream, which bounds it here. */
static void test_any_tables_within_one_segment(void **state)
{
    int trial;
    (void)state;
    for (trial = 0; trial < 300; ++trial) {
        fixture f;
        uint64_t budget, all;
        uint32_t target[MAX_TREES], zero[MAX_TREES] = {0}, k, biggest = 0;
        make_tables(&f, 1 + rnd(MAX_TREES), 0);
        all = bytes_of(&f, zero, f.n);
        for (k = 0; k < f.t.num_trees; ++k) {
            uint32_t one[MAX_TREES] = {0};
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
        uint32_t target[MAX_TREES], zero[MAX_TREES] = {0};
        double last = 1e300;
        make_tables(&f, 1 + rnd(MAX_TREES), trial % 2);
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
        uint32_t a[MAX_TREES], b[MAX_TREES], c[MAX_TREES], zero[MAX_TREES] = {0}, k;
        uint64_t all, b1, b2;
        make_tables(&f, 1 + rnd(MAX_TREES), 1);
        all = bytes_of(&f, zero, f.n);
        b1 = 10 * rnd((unsigned)(all / 10 + 1));
        b2 = b1 + 10 * rnd((unsigned)(all / 10 + 1));
        greedy(&f, NULL, b1, a);
        greedy(&f, a, b2 - bytes_of(&f, zero, a), b); /* from what is held */
        greedy(&f, NULL, b2, c);
        for (k = 0; k < f.t.num_trees; ++k) {
            assert_true(b[k] >= a[k]); /* never asks again for what it has */
            if (b[k] != c[k]) fail_msg("trial %d tree %u: incremental %u, from scratch %u", trial, k, b[k], c[k]);
        }
    }
}

static void test_edge_cases(void **state)
{
    fixture f;
    uint8_t ws[4096];
    uint32_t target[MAX_TREES], held[MAX_TREES], n;
    uint64_t spent = 7;
    srm_range r[8];
    (void)state;
    g_seed = 99;
    make_tables(&f, 4, 1);
    assert_int_equal(srm_select(&f.t, NULL, NULL, 0, ws, sizeof ws, target, &spent), SRM_OK);
    assert_int_equal(spent, 0); /* zero budget: nothing */
    for (n = 0; n < 4; ++n) assert_int_equal(target[n], 0);
    assert_int_equal(srm_select(&f.t, NULL, NULL, 1000000, ws, 8, target, &spent), SRM_E_WORKSPACE_TOO_SMALL);
    memset(held, 0, sizeof held);
    held[0] = f.n[0] + 1;
    assert_int_equal(srm_select(&f.t, NULL, held, 100, ws, sizeof ws, target, &spent), SRM_E_INVALID_ARGUMENT);
    {
        float w[MAX_TREES] = {1, 1, 1, 1};
        w[2] = NAN;
        assert_int_equal(srm_select(&f.t, w, NULL, 100, ws, sizeof ws, target, &spent), SRM_E_INVALID_ARGUMENT);
        w[2] = -1;
        assert_int_equal(srm_select(&f.t, w, NULL, 100, ws, sizeof ws, target, &spent), SRM_E_INVALID_ARGUMENT);
    }
    /* Everything, then the ranges merge into one run from the first chunk. */
    assert_int_equal(srm_select(&f.t, NULL, NULL, 1u << 30, ws, sizeof ws, target, &spent), SRM_OK);
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, 8, &n), SRM_OK);
    assert_int_equal(n, 1);
    assert_int_equal(r[0].offset, 1000);
    assert_int_equal(r[0].size, spent);
    assert_int_equal(srm_select_ranges(&f.t, NULL, target, r, 0, &n), SRM_E_WORKSPACE_TOO_SMALL);
    assert_int_equal(n, 1);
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
    float w[MAX_TREES];
    uint8_t ws[4096];
    uint32_t target[MAX_TREES], k;
    srm_view v = ortho(0, 0, 1, SRM_MODE_VIEW);
    (void)state;
    make_tables(&f, 6, 1);
    /* Trees 0..2 face +z (towards the viewer), 3..5 face -z; all tilted so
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
    float w[MAX_TREES], w0[MAX_TREES];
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
    f.t.tree_spread = f.spread;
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
    f.t.tree_spread = NULL;
    assert_int_equal(srm_weights(&f.t, &v, w0), SRM_OK);
    assert_true(fabsf((w[5] - w0[5])) < 1e-6f);
    assert_true(fabsf((w[0] - 0.5f * 0.36f) - w0[0]) < 1e-5f);
    assert_true(fabsf(w[3] - 0.5f * 1.0f - (w0[3] - 0.5f * 0.64f)) < 1e-5f);
    /* Spreads outside [0, 1] are refused. */
    f.t.tree_spread = f.spread;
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
    float w[MAX_TREES];
    srm_view v = ortho(0, 0, 1, SRM_MODE_VIEW_LIGHT);
    (void)state;
    make_tables(&f, 2, 1);
    /* Both face the viewer at 45 degrees; the light lights tree 0 and
     * comes from behind tree 1. */
    f.normal[0] = 0.70710678f; f.normal[1] = 0; f.normal[2] = 0.70710678f;
    f.normal[3] = -0.70710678f; f.normal[4] = 0; f.normal[5] = 0.70710678f;
    v.light[0] = 1; v.light[1] = 0; v.light[2] = 0;
    assert_int_equal(srm_weights(&f.t, &v, w), SRM_OK);
    /* Tree 1 is lit from behind: only the screen term, lambda * 0.5. */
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
    float w[MAX_TREES];
    srm_view v;
    uint32_t k;
    (void)state;
    make_tables(&f, 4, 1);
    /* Tree k at x = k (centre), normals tilted towards +y, radius 0.1. */
    for (k = 0; k < 4; ++k) {
        f.normal[3 * k] = 0; f.normal[3 * k + 1] = 0.6f; f.normal[3 * k + 2] = 0.8f;
        f.center[3 * k] = 0; f.center[3 * k + 1] = 0; f.center[3 * k + 2] = -(float)k * 2.0f;
    }
    f.center[3 * 3] = 40.0f; /* tree 3 far to the side */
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
    float w[MAX_TREES];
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
        cmocka_unit_test(test_view_only_skips_back_faces),
        cmocka_unit_test(test_spread_widens_screen_term),
        cmocka_unit_test(test_light_rules),
        cmocka_unit_test(test_camera_culls_and_scales),
        cmocka_unit_test(test_bad_views),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
