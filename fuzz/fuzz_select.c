/*
 * fuzz_select.c - libFuzzer harness for chunk selection: tables, a view, a
 * light, held chunks and a budget all come from the input. Weights must be
 * refused or finite; a selection must stay in its budget, never go below
 * what is held nor past the chunks known, spend what its chunks take, and
 * give the same answer with the held counts in the tables; its ranges must
 * add up to what it spent, hold no empty range, and, where the offsets are
 * laid out as a container lays them out, be in file order and cover every
 * chunk chosen.
 *
 * Input, bytes in order (missing bytes read as 0):
 *   segments (mod 65), flags: bit 0 segment s's entries from s * 12 (as a
 *   decoder's tables have them) rather than back to back, bit 1 offsets
 *   from the input rather than layer-major, bit 2 spreads, bit 3 open
 *   flags, bit 4 spare entries after the last segment;
 *   per segment: G0 (2), chunks (1, mod 13), per chunk size (1; 0 is an
 *   empty chunk, which keeps G unless the G byte's top bit is set) and a G
 *   drop in percent (1, mod 101); held (1), open (1), normal, centre (3 x
 *   2 floats interleaved), C, radius, spread (floats, 4 bytes big-endian);
 *   offsets: layer-major, the first chunk's offset (2) and the bytes of the
 *   index part before each later layer (1 each, 11); or from the input,
 *   every chunk's offset (2, in the segments' order);
 *   the view: mode (1), perspective (1), view, eye, forward, up, light
 *   (5 x 3 floats interleaved), fov_y, aspect, lambda; the budget (3).
 *
 * It also checks that no target ends on an empty chunk that lowers nothing
 * (a decoder counts an empty chunk as held only once a later one arrives).
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "srmesh.h"

#define MAX_SEGS 64
#define MAX_PER_SEG 12 /* also the stride of the decoder-like layout */
#define MAX_ALL (MAX_SEGS * MAX_PER_SEG)
#define SPARE 5        /* entries past the last segment with flag bit 4 */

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
    static uint32_t n[MAX_SEGS], first[MAX_SEGS], held[MAX_SEGS], target[MAX_SEGS], target2[MAX_SEGS];
    static uint32_t sizes[MAX_ALL + SPARE], offsets[MAX_ALL + SPARE];
    static float g0[MAX_SEGS], g[MAX_ALL + SPARE], normal[3 * MAX_SEGS], c[MAX_SEGS];
    static float center[3 * MAX_SEGS], radius[MAX_SEGS], spread[MAX_SEGS], w[MAX_SEGS];
    static uint8_t open[MAX_SEGS];
    static uint8_t ws[1 << 16];
    static srm_range ranges[MAX_ALL], ranges2[MAX_ALL];
    cursor cur = {data, size};
    srm_tables t, th;
    srm_view v;
    const uint32_t segs = take(&cur, 1) % (MAX_SEGS + 1), flags = take(&cur, 1);
    const int stride = flags & 1, layered = !(flags & 2);
    uint32_t k, j, chunks = 0, nr = 0, nr2 = 0, fresh = 0;
    uint64_t budget, spent = 0, spent2 = 0, sum = 0, bytes = 0;
    size_t need;
    int use_weights;
    /* Entries no segment owns: a selection that read them would find a huge
     * gain for a byte. */
    for (j = 0; j < MAX_ALL + SPARE; ++j) {
        sizes[j] = 1;
        g[j] = -1e30f;
        offsets[j] = 0xFFFFFFFFu;
    }
    for (k = 0; k < segs; ++k) {
        float gg = (float)(take(&cur, 2) + 1);
        n[k] = take(&cur, 1) % (MAX_PER_SEG + 1);
        first[k] = stride ? k * MAX_PER_SEG : chunks;
        g0[k] = n[k] ? gg : 0.0f;
        for (j = 0; j < n[k]; ++j) {
            const uint32_t s = take(&cur, 1), d = take(&cur, 1);
            sizes[first[k] + j] = s;
            if (s || (d & 0x80)) gg -= gg * (float)(d % 101) / 100.0f; /* non-increasing */
            g[first[k] + j] = j + 1 == n[k] ? 0.0f : gg;
        }
        chunks += n[k];
        held[k] = n[k] ? take(&cur, 1) % (n[k] + 1) : 0;
        open[k] = (uint8_t)(take(&cur, 1) & 1);
        for (j = 0; j < 3; ++j) {
            normal[3 * k + j] = take_float(&cur);
            center[3 * k + j] = take_float(&cur);
        }
        c[k] = take_float(&cur);
        radius[k] = take_float(&cur);
        spread[k] = take_float(&cur);
    }
    if (stride) chunks = segs * MAX_PER_SEG;
    if (flags & 16) chunks += SPARE;
    if (layered) {
        /* As a container: layer j's chunks segment by segment (an empty one
         * takes no bytes), its index part before it. */
        uint32_t at = take(&cur, 2);
        for (j = 0; j < MAX_PER_SEG; ++j) {
            if (j > 0) at += take(&cur, 1);
            for (k = 0; k < segs; ++k)
                if (j < n[k]) {
                    offsets[first[k] + j] = at;
                    at += sizes[first[k] + j];
                }
        }
    } else {
        for (k = 0; k < segs; ++k)
            for (j = 0; j < n[k]; ++j) offsets[first[k] + j] = take(&cur, 2);
    }
    memset(&t, 0, sizeof t);
    t.num_segments = segs;
    t.num_chunks = chunks;
    t.seg_chunks = n;
    t.seg_first = first;
    t.seg_g0 = g0;
    t.seg_normal = normal;
    t.seg_c = c;
    t.seg_center = center;
    t.seg_radius = radius;
    t.seg_spread = flags & 4 ? spread : NULL;
    t.seg_open = flags & 8 ? open : NULL;
    t.chunk_size = sizes;
    t.chunk_offset = offsets;
    t.chunk_g = g;
    th = t;
    th.seg_held = held;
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
        for (k = 0; k < segs; ++k)
            if (!(w[k] >= 0.0f) || w[k] > 3.4e38f) abort();
    need = srm_select_workspace_size(segs, chunks);
    if (need > sizeof ws) abort();
    if (srm_select(&t, use_weights ? w : NULL, held, budget, ws, sizeof ws, target, &spent) != SRM_OK) abort();
    if (spent > budget) abort();
    for (k = 0; k < segs; ++k) {
        if (target[k] < held[k] || target[k] > n[k]) abort();
        for (j = held[k]; j < target[k]; ++j) {
            bytes += sizes[first[k] + j];
            fresh += sizes[first[k] + j] != 0;
        }
        if (target[k] > held[k] && sizes[first[k] + target[k] - 1] == 0 &&
            !(g[first[k] + target[k] - 1] < (target[k] >= 2 ? g[first[k] + target[k] - 2] : g0[k])))
            abort();
    }
    if (bytes != spent) abort();
    /* The held counts from the tables: the same choice. */
    if (srm_select(&th, use_weights ? w : NULL, NULL, budget, ws, sizeof ws, target2, &spent2) != SRM_OK) abort();
    if (spent2 != spent || memcmp(target, target2, segs * sizeof *target) != 0) abort();
    if (need > 0 && srm_select(&t, NULL, held, budget, ws, need - 1, target2, &spent2) != SRM_E_WORKSPACE_TOO_SMALL)
        abort();

    if (srm_select_ranges(&t, held, target, ranges, MAX_ALL, &nr) != SRM_OK) abort();
    if (nr > fresh) abort();
    for (k = 0; k < nr; ++k) {
        if (ranges[k].size == 0) abort();
        if (k > 0 && ranges[k].offset == ranges[k - 1].offset + ranges[k - 1].size) abort(); /* not merged */
        if (layered && k > 0 && ranges[k].offset < ranges[k - 1].offset + ranges[k - 1].size) abort(); /* order */
        sum += ranges[k].size;
    }
    if (sum != spent) abort();
    if (layered) {
        /* Every chunk chosen inside a range, walking both in file order. */
        uint32_t i = 0;
        for (j = 0; j < MAX_PER_SEG; ++j)
            for (k = 0; k < segs; ++k) {
                uint64_t from, to;
                if (j < held[k] || j >= target[k] || !sizes[first[k] + j]) continue;
                from = offsets[first[k] + j];
                to = from + sizes[first[k] + j];
                while (i < nr && ranges[i].offset + ranges[i].size < to) ++i;
                if (i == nr || from < ranges[i].offset) abort();
            }
    }
    /* Too few ranges, held counts from the tables: the same count, and the
     * ranges that fit. */
    if (srm_select_ranges(&th, NULL, target, nr ? ranges2 : NULL, nr ? nr - 1 : 0, &nr2) !=
        (nr ? SRM_E_WORKSPACE_TOO_SMALL : SRM_OK))
        abort();
    if (nr2 != nr) abort();
    for (k = 0; k + 1 < nr; ++k)
        if (ranges2[k].offset != ranges[k].offset || ranges2[k].size != ranges[k].size) abort();
    return 0;
}
