/*
 * plan.c - a client's next step (spec/container.md, section 9; not
 * normative): fetch the next index part, or these chunks.
 *
 * A client holds the entries of the index parts it fetched. Choosing among
 * them alone would stop at the layers they describe; fetching parts ahead
 * would spend on entries it never uses. So a part is fetched once the budget
 * is more than every known chunk of weight would take: beyond that point
 * only chunks it describes can lower the distortion further.
 */
#include <string.h>

#include "arena.h"
#include "decoder.h"

size_t srm_plan_workspace_size(const srm_info *info)
{
    uint64_t chunks;
    if (!info) return 0;
    chunks = (uint64_t)info->num_segments * info->layers;
    if (chunks > 0xFFFFFFFFu) return 0;
    return srm_ws_add(srm_ws_add(srm_ws_array(info->num_segments, sizeof(float)),
                                 srm_select_workspace_size(info->num_segments, (uint32_t)chunks)),
                      SRM_ALIGN);
}

/* The bytes a choice leaves, `left`, as the start of one more chunk: for
 * each segment of weight, the first non-empty chunk after its target whose
 * entry is held (those between are empty), judged by its weighted drop per
 * byte; the steepest, the first segment on ties. A stream's prefix decodes
 * (spec 8.2), and a drop per byte is what the chunk's start buys, about. */
static void tail(const srm_tables *t, const float *w, const uint32_t *target, uint64_t left, srm_plan *out)
{
    float best = 0.0f;
    uint32_t s;
    if (left == 0) return;
    for (s = 0; s < t->num_segments; ++s) {
        const uint32_t first = t->seg_first[s];
        uint32_t r = target[s];
        float before, slope;
        if (!(w[s] > 0.0f)) continue;
        while (r < t->seg_chunks[s] && t->chunk_size[first + r] == 0) ++r;
        if (r >= t->seg_chunks[s]) continue;
        before = target[s] ? t->chunk_g[first + target[s] - 1] : t->seg_g0[s];
        slope = w[s] * (before - t->chunk_g[first + r]) / (float)t->chunk_size[first + r];
        if (slope > best) {
            best = slope;
            out->tail_offset = t->chunk_offset[first + r];
            out->tail_size = left < t->chunk_size[first + r] ? left : t->chunk_size[first + r];
        }
    }
}

srm_error srm_decoder_plan(const srm_decoder *dec, const srm_view *view, uint64_t budget, void *workspace,
                           size_t workspace_size, uint32_t *target, srm_plan *out)
{
    srm_tables t;
    srm_arena ws;
    srm_view uniform;
    float *w;
    uint64_t known = 0;
    uint32_t s, j;
    int more = 0;
    srm_error e;
    if (!dec || !target || !out) return SRM_E_INVALID_ARGUMENT;
    out->part_offset = out->part_size = out->bytes = out->tail_offset = out->tail_size = 0;
    if (workspace_size < srm_plan_workspace_size(&dec->info)) return SRM_E_WORKSPACE_TOO_SMALL;
    if ((e = srm_arena_init(&ws, workspace, workspace_size)) != SRM_OK) return e;
    if ((e = srm_decoder_tables(dec, &t)) != SRM_OK) return e;
    w = (float *)srm_arena_alloc(&ws, (size_t)t.num_segments * sizeof(float));
    if (!w) return SRM_E_WORKSPACE_TOO_SMALL;
    if (!view) {
        memset(&uniform, 0, sizeof uniform);
        uniform.mode = SRM_MODE_UNIFORM;
        view = &uniform;
    }
    if ((e = srm_weights(&t, view, w)) != SRM_OK) return e;
    for (s = 0; s < t.num_segments; ++s) {
        if (!(w[s] > 0.0f)) continue;
        for (j = t.seg_held[s]; j < t.seg_chunks[s]; ++j) known += t.chunk_size[t.seg_first[s] + j];
        more |= t.seg_open[s];
    }
    if (more && dec->parts_held < dec->J && budget >= known &&
        budget - known >= dec->part_size[dec->parts_held]) {
        out->part_offset = dec->part_offset[dec->parts_held];
        out->part_size = dec->part_size[dec->parts_held];
        return SRM_OK;
    }
    {
        const size_t need = srm_select_workspace_size(t.num_segments, t.num_chunks);
        void *sws = srm_arena_alloc(&ws, need);
        if (!sws) return SRM_E_WORKSPACE_TOO_SMALL;
        if ((e = srm_select(&t, w, 0, budget, sws, need, target, &out->bytes)) != SRM_OK) return e;
    }
    tail(&t, w, target, budget - out->bytes, out);
    return SRM_OK;
}
