/*
 * fuzz_container.c - libFuzzer harness for the container decoder: header,
 * base mesh, index, chunk feeding and reconstruction.
 *
 * The input is a container or a prefix of one. The harness rebuilds at a
 * level no finer than 3 (to keep runs fast), feeds the streams it has in
 * two ways (chunk by chunk from the last tree back, then everything), and
 * reconstructs after each; selection runs on the way. Workspaces are capped.
 */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "srmesh.h"

#define WORKSPACE_CAP ((size_t)64 << 20)

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_mesh(const srm_mesh *m)
{
    uint32_t i;
    for (i = 0; i < 3 * m->num_faces; ++i)
        if (m->indices[i] >= m->num_vertices) abort();
    for (i = 0; i < 3 * m->num_vertices; ++i)
        if (m->grid_positions[i] > (1 << 29) || m->grid_positions[i] < -(1 << 29)) abort();
}

static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static void decode(const uint8_t *data, size_t size);

/* Mutated bytes rarely keep their CRCs, which would stop every input at the
 * first check; so each input is also decoded with its CRCs recomputed, to
 * reach the base mesh, index and stream code behind them. */
int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    decode(data, size);
    if (size >= SRM_HEADER_SIZE) {
        uint8_t *copy = (uint8_t *)malloc(size);
        const uint64_t base = le32(data + 52), index = le32(data + 56);
        if (!copy) return 0;
        memcpy(copy, data, size);
        if (SRM_HEADER_SIZE + base + index <= size) {
            put32(copy + 64, srm_crc32(0, copy + SRM_HEADER_SIZE, (size_t)base));
            put32(copy + 68, srm_crc32(0, copy + SRM_HEADER_SIZE + base, (size_t)index));
        }
        put32(copy + 76, srm_crc32(0, copy, SRM_HEADER_SIZE - 4));
        decode(copy, size);
        free(copy);
    }
    return 0;
}

static void decode(const uint8_t *data, size_t size)
{
    srm_info info;
    srm_decoder *dec = NULL;
    srm_mesh mesh;
    uint8_t *ws, *sws = NULL;
    uint32_t level, k, *target = NULL;
    size_t need;
    if (srm_read_header(data, size, &info) != SRM_OK) return;
    level = info.levels < 3 ? info.levels : 3;
    need = srm_decoder_workspace_size(&info, level);
    if (need == 0 || need > WORKSPACE_CAP) return;
    ws = (uint8_t *)malloc(need);
    if (!ws) return;
    if (srm_decoder_init(&dec, ws, need, data, size, level) == SRM_OK) {
        if (srm_decoder_reconstruct(dec, &mesh) == SRM_OK) check_mesh(&mesh);
        /* Trees from the last to the first, one chunk each where present. */
        for (k = info.num_trees; k-- > 0;) {
            srm_tree_info t;
            uint32_t sz;
            uint64_t off;
            if (srm_decoder_tree(dec, k, &t) != SRM_OK || t.num_chunks == 0) continue;
            if (srm_decoder_chunk(dec, k, 0, &sz, &off, NULL) != SRM_OK) abort();
            if (off + sz <= size) srm_decoder_feed(dec, off, data + off, sz);
        }
        if (srm_decoder_reconstruct(dec, &mesh) == SRM_OK) check_mesh(&mesh);
        need = srm_select_workspace_size(info.num_trees, info.num_chunks);
        if (need <= WORKSPACE_CAP) {
            sws = (uint8_t *)malloc(need);
            target = (uint32_t *)malloc(sizeof(uint32_t) * (info.num_trees ? info.num_trees : 1));
            if (sws && target) {
                uint64_t spent = 0;
                srm_tables t;
                if (srm_decoder_tables(dec, &t) != SRM_OK) abort();
                if (srm_select(&t, NULL, NULL, size / 3, sws, need, target, &spent) == SRM_OK &&
                    spent > size / 3)
                    abort();
            }
        }
        if (size >= info.file_size)
            srm_decoder_feed(dec, info.head_size, data + info.head_size, info.streams_size);
        if (srm_decoder_reconstruct(dec, &mesh) == SRM_OK) check_mesh(&mesh);
    }
    free(target);
    free(sws);
    free(ws);
}
