/*
 * fuzz_container.c - libFuzzer harness for the container decoder: header,
 * base mesh, index parts, feeding (ranges and front-to-back), the plan and
 * reconstruction.
 *
 * The input is a container or a prefix of one. One output level per input,
 * chosen by its last byte (0 or 1, so that a run stays short), and a
 * workspace cap keep it fast. Each input is decoded as it is, then with
 * every check made to match (the header's and part 0's CRCs, and each later
 * part's check byte as the walk reaches it), so that mutations reach the
 * code behind them.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "srmesh.h"

#define WORKSPACE_CAP ((size_t)8 << 20)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_mesh(const srm_mesh *m)
{
    uint32_t i;
    for (i = 0; i < 3 * m->num_faces; ++i)
        if (m->indices[i] >= m->num_vertices) abort();
    for (i = 0; i < 3 * m->num_vertices; ++i)
        if (m->grid_positions[i] > (1 << 29) || m->grid_positions[i] < -(1 << 29)) abort();
}

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

/* A varint at p[*at..n): 0 when it runs out. */
static int varint(const uint8_t *p, size_t n, size_t *at, uint32_t *v)
{
    uint32_t x = 0;
    int shift = 0;
    while (*at < n && shift < 35) {
        const uint8_t b = p[(*at)++];
        x |= (uint32_t)(b & 0x7F) << shift;
        shift += 7;
        if (!(b & 0x80)) {
            *v = x;
            return 1;
        }
    }
    return 0;
}

/* Makes a later index part's check byte (its last: the low byte of the
 * CRC-32 of the bytes before it) match. */
static void fix_check(uint8_t *part, uint64_t size)
{
    if (size >= 1) part[size - 1] = (uint8_t)srm_crc32(0, part, (size_t)size - 1);
}

/* Makes the header's and part 0's CRCs match their bytes. */
static void fix_head(uint8_t *p, size_t n)
{
    size_t at = 12;
    uint32_t v[6];
    int i;
    if (n < 12) return;
    for (i = 0; i < 6; ++i)
        if (!varint(p, n, &at, &v[i])) return;
    if (n - at < 4) return;
    put32(p + at, srm_crc32(0, p, at));
    at += 4;
    /* Part 0's CRC covers the base mesh and the part. */
    if (v[4] >= 4 && (uint64_t)at + v[3] + v[4] <= n)
        put32(p + at + v[3] + v[4] - 4, srm_crc32(0, p + at, (size_t)v[3] + v[4] - 4));
}

static void decode(uint8_t *data, size_t size, int fix)
{
    srm_info info;
    srm_decoder *dec = NULL;
    srm_mesh mesh;
    srm_status st;
    uint8_t *ws, *pws = NULL;
    uint32_t level, s, *target = NULL;
    size_t need;
    uint64_t taken = 0;
    int parts = 0;
    if (srm_read_header(data, size, &info) != SRM_OK) return;
    level = size ? data[size - 1] % 2u : 0;
    if (level > info.levels) level = info.levels;
    need = srm_decoder_workspace_size(&info, level);
    if (need == 0 || need > WORKSPACE_CAP) return;
    ws = (uint8_t *)malloc(need);
    if (!ws) return;
    if (srm_decoder_init(&dec, ws, need, data, size, level) != SRM_OK) goto done;
    /* Index parts as a client asks for them, by the plan, with a budget of
     * half the input, then the chunks it chooses. */
    need = srm_plan_workspace_size(srm_decoder_info(dec));
    if (need && need <= WORKSPACE_CAP) {
        uint64_t budget = size / 2;
        srm_plan plan;
        pws = (uint8_t *)malloc(need);
        target = (uint32_t *)malloc(sizeof(uint32_t) * (info.num_segments ? info.num_segments : 1));
        while (pws && target && ++parts < 6) { /* a few plans: each reads every table */
            srm_tables t;
            srm_range r[64];
            uint32_t n = 0, i;
            if (srm_decoder_plan(dec, NULL, budget, pws, need, target, &plan) != SRM_OK) break;
            if (plan.part_size) {
                if (plan.part_size > budget || plan.part_offset + plan.part_size > size) break;
                if (fix) fix_check(data + plan.part_offset, plan.part_size);
                if (srm_decoder_feed(dec, plan.part_offset, data + plan.part_offset, (size_t)plan.part_size) != SRM_OK)
                    break;
                budget -= plan.part_size;
                continue;
            }
            if (plan.bytes > budget) abort();
            if (plan.tail_size && (plan.tail_size > budget - plan.bytes || plan.tail_offset < info.head_size ||
                                   plan.tail_offset + plan.tail_size > info.file_size))
                abort(); /* the tail lies in the file, within what the choice leaves */
            if (srm_decoder_tables(dec, &t) != SRM_OK) abort();
            for (s = 0; s < t.num_segments; ++s)
                if (target[s] > t.seg_chunks[s] || target[s] < t.seg_held[s]) abort();
            if (srm_select_ranges(&t, NULL, target, r, 64, &n) == SRM_OK)
                for (i = 0; i < n; ++i) {
                    if (r[i].size == 0 || r[i].offset < info.head_size || r[i].offset + r[i].size > info.file_size)
                        abort();
                    if (r[i].offset + r[i].size <= size &&
                        srm_decoder_feed(dec, r[i].offset, data + r[i].offset, (size_t)r[i].size) != SRM_OK)
                        abort(); /* a chosen range of a valid index is always taken */
                }
            break;
        }
    }
    if (level == 1 && srm_decoder_reconstruct(dec, &mesh) == SRM_OK) check_mesh(&mesh);
    /* Then everything else the input holds, front to back, as a download
     * feeds it: from where the last call stopped; with fix set, each part's
     * check byte is made to match as the walk reaches it. */
    {
        uint64_t at = info.head_size;
        for (;;) {
            srm_decoder_status(dec, &st);
            if (fix && st.next_part_size >= 1 && st.next_part_offset + st.next_part_size <= size)
                fix_check(data + st.next_part_offset, st.next_part_size);
            {
                const srm_error e = srm_decoder_feed_stream(dec, at, data + at, size - (size_t)at, &taken);
                if (taken > size - at) abort();
                at += taken;
                /* A walk stops at a part whose check is not fixed yet: fix it
                 * and go on; any other stop ends the input. */
                if (!(fix && e == SRM_E_CRC && taken > 0) || at >= size) break;
            }
        }
    }
    srm_decoder_status(dec, &st);
    if (st.bytes_held > info.file_size || st.prefix_held > st.bytes_held || st.parts_held > info.layers) abort();
    for (s = 0; s < info.num_segments; ++s) {
        srm_segment_info si;
        if (srm_decoder_segment(dec, s, &si) != SRM_OK || si.held > si.num_chunks || si.num_chunks > info.layers)
            abort();
    }
    if (srm_decoder_reconstruct(dec, &mesh) == SRM_OK) check_mesh(&mesh);
done:
    free(target);
    free(pws);
    free(ws);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    uint8_t *copy = (uint8_t *)malloc(size ? size : 1);
    if (!copy) return 0;
    memcpy(copy, data, size);
    decode(copy, size, 0);
    memcpy(copy, data, size);
    fix_head(copy, size);
    decode(copy, size, 1);
    free(copy);
    return 0;
}
