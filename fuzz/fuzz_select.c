/*
 * fuzz_select.c - libFuzzer harness for chunk selection: tables, a view, a
 * light, held chunks and a budget all come from the input. Weights must be
 * refused or finite; a selection must stay in its budget, never go below
 * what is held, and its ranges must add up to what it spent.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "srmesh.h"

#define MAX_TREES 64
#define MAX_PER_TREE 12

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

typedef struct cursor {
    const uint8_t *p;
    size_t left;
} cursor;

static uint32_t take(cursor *c, unsigned bytes)
{
    uint32_t v = 0;
    unsigned i;
    for (i = 0; i < bytes; ++i) {
        v = v << 8 | (c->left ? *c->p : 0);
        if (c->left) {
            ++c->p;
            --c->left;
        }
    }
    return v;
}

static float take_float(cursor *c)
{
    const uint32_t u = take(c, 4);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static uint32_t n[MAX_TREES], first[MAX_TREES], offset[MAX_TREES], held[MAX_TREES], target[MAX_TREES];
    static uint32_t sizes[MAX_TREES * MAX_PER_TREE];
    static float g0[MAX_TREES], g[MAX_TREES * MAX_PER_TREE], normal[3 * MAX_TREES], c[MAX_TREES];
    static float center[3 * MAX_TREES], radius[MAX_TREES], spread[MAX_TREES], w[MAX_TREES];
    static uint8_t ws[1 << 16];
    cursor cur = {data, size};
    srm_tables t;
    srm_view v;
    srm_range ranges[MAX_TREES];
    uint32_t trees = take(&cur, 1) % (MAX_TREES + 1), k, j, chunks = 0, off = 0, nr = 0;
    uint64_t budget, spent = 0, sum = 0;
    int use_weights;
    for (k = 0; k < trees; ++k) {
        float gg = (float)(take(&cur, 2) + 1);
        n[k] = take(&cur, 1) % (MAX_PER_TREE + 1);
        first[k] = chunks;
        offset[k] = off;
        g0[k] = n[k] ? gg : 0.0f;
        for (j = 0; j < n[k]; ++j) {
            sizes[chunks + j] = 1 + take(&cur, 1);
            off += sizes[chunks + j];
            gg -= gg * (float)(take(&cur, 1) % 101) / 100.0f; /* non-increasing */
            g[chunks + j] = j + 1 == n[k] ? 0.0f : gg;
        }
        chunks += n[k];
        held[k] = n[k] ? take(&cur, 1) % (n[k] + 1) : 0;
        for (j = 0; j < 3; ++j) {
            normal[3 * k + j] = take_float(&cur);
            center[3 * k + j] = take_float(&cur);
        }
        c[k] = take_float(&cur);
        radius[k] = take_float(&cur);
        spread[k] = take_float(&cur);
    }
    memset(&t, 0, sizeof t);
    t.num_trees = trees;
    t.num_chunks = chunks;
    t.tree_chunks = n;
    t.tree_first = first;
    t.tree_g0 = g0;
    t.tree_normal = normal;
    t.tree_c = c;
    t.tree_center = center;
    t.tree_radius = radius;
    t.tree_spread = take(&cur, 1) & 1 ? spread : NULL;
    t.tree_offset = offset;
    t.chunk_size = sizes;
    t.chunk_g = g;
    t.streams_offset = take(&cur, 2);
    memset(&v, 0, sizeof v);
    v.mode = (srm_mode)(take(&cur, 1) % 4);
    v.perspective = (int)(take(&cur, 1) & 1);
    for (j = 0; j < 3; ++j) {
        v.view[j] = take_float(&cur);
        v.eye[j] = take_float(&cur);
        v.forward[j] = take_float(&cur);
        v.up[j] = take_float(&cur);
        v.light[j] = take_float(&cur);
    }
    v.fov_y = take_float(&cur);
    v.aspect = take_float(&cur);
    v.lambda = take_float(&cur);
    budget = take(&cur, 3);
    use_weights = srm_weights(&t, &v, w) == SRM_OK;
    if (use_weights)
        for (k = 0; k < trees; ++k)
            if (!(w[k] >= 0.0f) || w[k] > 3.4e38f) abort();
    if (srm_select_workspace_size(trees, chunks) > sizeof ws) abort();
    if (srm_select(&t, use_weights ? w : NULL, held, budget, ws, sizeof ws, target, &spent) != SRM_OK) abort();
    if (spent > budget) abort();
    for (k = 0; k < trees; ++k)
        if (target[k] < held[k] || target[k] > n[k]) abort();
    if (srm_select_ranges(&t, held, target, ranges, MAX_TREES, &nr) != SRM_OK) abort();
    for (k = 0; k < nr; ++k) sum += ranges[k].size;
    if (sum != spent) abort();
    return 0;
}
