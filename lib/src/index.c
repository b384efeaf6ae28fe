/*
 * index.c - index parts (spec/container.md, section 3): the sizes and
 * distortions of one layer's chunks, range coded, and where the next part
 * is. Parts arrive in order; the coder's contexts carry from one to the
 * next. A part is decoded into scratch first and taken only if all of it
 * is valid, so a damaged part changes nothing.
 */
#include <string.h>

#include "decoder.h"
#include "reader.h"

float srm_g_from_code(float g_max, uint32_t code)
{
    float f = 0.917004043f; /* 2^(-1/8) */
    while (code) {
        if (code & 1u) g_max *= f;
        f *= f;
        code >>= 1;
    }
    return g_max;
}

/* round(8 log2(1 - 2^(-r/8))) for r = 1..36, and -40 for r = 0: the size a
 * chunk's distortion drop predicts, in eighths of a bit, relative to the
 * whole G before it (3.4). 0 for larger r. */
static const int8_t kDrop[37] = {-40, -29, -21, -17, -14, -12, -10, -9, -8, -7, -6, -6, -5,
                                 -5,  -4,  -4,  -3,  -3,  -3,  -2,  -2, -2, -2, -2, -2, -1,
                                 -1,  -1,  -1,  -1,  -1,  -1,  -1,  -1, -1, -1, -1};

void srm_index_ctx_init(srm_index_ctx *c)
{
    int i;
    for (i = 0; i < 6; ++i) c->chunk[i] = SRM_PROB_INIT;
    c->last = SRM_PROB_INIT;
    srm_uctx_init(&c->slope);
    srm_uctx_init(&c->g0);
    for (i = 0; i < 4; ++i) srm_uctx_init(&c->rise[i]);
    srm_uctx_init(&c->length[0]);
    srm_uctx_init(&c->length[1]);
}

uint32_t srm_index_chunk_context(uint32_t state, uint32_t had_chunk, uint32_t neighbour_chunk)
{
    return state == SEG_WAITING ? neighbour_chunk : 2u + 2u * had_chunk + neighbour_chunk;
}

uint32_t srm_index_rise_context(uint32_t last_rise)
{
    return last_rise == 0 ? 0u : last_rise < 4 ? 1u : last_rise < 12 ? 2u : 3u;
}

uint32_t srm_index_predict_length(int32_t slope, uint32_t code, uint32_t last, uint32_t rise)
{
    int64_t pred = (int64_t)slope - code;
    if (!last) pred += (rise < 37 ? kDrop[rise] : 0) - 16; /* non-last chunks count units of 4 bytes */
    return pred >= 0 ? (uint32_t)(pred / 8 + 1) : 1u;
}

srm_error srm_index_part(srm_decoder *d, uint32_t j, const uint8_t *part, size_t size)
{
    const uint32_t S = d->S, J = d->J;
    /* Scratch for the segments' running state, taken only if the part is
     * valid: the chunk slots of layer j are unused until then, the rest
     * lives in arrays past the decoder's own (see container.c). */
    uint16_t *code = d->seg_code + S, *g0 = d->seg_g0_code + S, *rises = d->seg_rise + S;
    uint8_t *state = d->seg_state + S;
    srm_index_ctx ctx = d->ctx;
    uint32_t s, neighbour = 0, n_ahead = 0, i;
    uint64_t ahead_bytes[SRM_PARTS_AHEAD], ahead_size[SRM_PARTS_AHEAD], ahead_offset[SRM_PARTS_AHEAD];
    int32_t last_g0 = d->last_g0, slope = d->slope, delta;
    uint64_t at, end;
    float g_max = d->g_max;
    srm_rc rc;
    srm_error e;
    if (j == 0) {
        srm_rd r;
        srm_rd_init(&r, part, size);
        if ((e = srm_rd_f32(&r, &g_max)) != SRM_OK) return e;
        if (!srm_f32_is_finite(g_max) || g_max < 0.0f) return SRM_E_CORRUPT;
        part += 4;
        size -= 4;
    }
    memcpy(code, d->seg_code, S * sizeof *code);
    memcpy(g0, d->seg_g0_code, S * sizeof *g0);
    memcpy(rises, d->seg_rise, S * sizeof *rises);
    memcpy(state, d->seg_state, S);
    srm_rc_init(&rc, part, size);
    /* 3.4: the slope code of this layer. */
    if ((e = srm_rc_sint(&rc, &ctx.slope, &delta)) != SRM_OK) return e;
    if ((int64_t)slope + delta < -32768 || (int64_t)slope + delta > 32767) return SRM_E_CORRUPT;
    slope += delta;
    for (s = 0; s < S; ++s) {
        const uint32_t c = s * J + j;
        uint32_t b, u, i, last, rise = 0, has;
        int64_t pred;
        d->chunk_size[c] = 0;
        d->chunk_g[c] = 0.0f; /* no entry: the segment has no data, or its stream ended */
        if (state[s] == SEG_COMPLETE) {
            neighbour = 0;
            continue;
        }
        /* A chunk in this layer? An open segment has one in the last. */
        if (j + 1 == J && state[s] == SEG_OPEN) {
            has = 1;
        } else {
            const uint32_t had = state[s] == SEG_OPEN && j > 0 && d->chunk_size[c - 1] > 0;
            has = srm_rc_bit(&rc, &ctx.chunk[srm_index_chunk_context(state[s], had, neighbour)]);
        }
        neighbour = has;
        if (!has) { /* an empty chunk leaves G as it was */
            if (state[s] == SEG_OPEN) d->chunk_g[c] = srm_g_from_code(g_max, code[s]);
            continue;
        }
        if (state[s] == SEG_WAITING) { /* its first chunk: its G0 first */
            if ((e = srm_rc_sint(&rc, &ctx.g0, &delta)) != SRM_OK) return e;
            if ((int64_t)last_g0 + delta < 0 || (int64_t)last_g0 + delta > (int64_t)SRM_CODE_MAX) return SRM_E_CORRUPT;
            last_g0 += delta;
            g0[s] = code[s] = (uint16_t)last_g0;
            state[s] = SEG_OPEN;
        }
        /* Its end, its G, then its size, as a bit length against the one
         * the slope code predicts from G. */
        last = j + 1 == J ? 1u : srm_rc_bit(&rc, &ctx.last);
        if (!last) {
            if ((e = srm_rc_uint(&rc, &ctx.rise[srm_index_rise_context(rises[s])], &rise)) != SRM_OK) return e;
            if (rise > SRM_CODE_MAX - code[s]) return SRM_E_CORRUPT;
        }
        pred = srm_index_predict_length(slope, code[s], last, rise);
        if ((e = srm_rc_sint(&rc, &ctx.length[last], &delta)) != SRM_OK) return e;
        if (pred + delta < 1 || pred + delta > (last ? 32 : 30)) return SRM_E_CORRUPT;
        b = (uint32_t)(pred + delta);
        for (u = 1, i = 1; i < b; ++i) u = (u << 1) | srm_rc_bypass(&rc);
        d->chunk_size[c] = last ? u : u * SRM_CHUNK_UNIT;
        if (last) {
            state[s] = SEG_COMPLETE;
        } else {
            code[s] = (uint16_t)(code[s] + rise);
            rises[s] = (uint16_t)rise;
            d->chunk_g[c] = srm_g_from_code(g_max, code[s]);
        }
    }
    /* 3.4: the parts named ahead: part 0 names parts 1 .. K, part j the part
     * j + K, each by the chunk bytes of the layer before it (for part 1:
     * layer 0's, known already) and its size, Rice-coded around the value
     * of the same kind before it (layers grow by a steady ratio, and parts
     * are alike). */
    {
        const uint32_t first = j == 0 ? 1u : j + SRM_PARTS_AHEAD, last = j == 0 ? SRM_PARTS_AHEAD : first;
        uint32_t ref_bytes = 0, ref_size = 0;
        if (j == 0) {
            uint64_t layer0 = 0;
            for (s = 0; s < S; ++s) layer0 += d->chunk_size[s * J];
            ref_bytes = layer0 > 0xFFFFFFFFu ? 0xFFFFFFFFu : (uint32_t)layer0;
        } else if (first < J) {
            ref_bytes = (uint32_t)d->layer_bytes[first - 2];
            ref_size = (uint32_t)(d->part_size[first - 1] - 1);
        }
        for (i = first; i <= last && i < J; ++i) {
            uint32_t v;
            ahead_bytes[n_ahead] = 0;
            if (i >= 2) {
                if ((e = srm_rc_rice(&rc, ref_bytes, &v)) != SRM_OK) return e;
                ahead_bytes[n_ahead] = ref_bytes = v;
            }
            if ((e = srm_rc_rice(&rc, ref_size, &v)) != SRM_OK) return e;
            if (v > 0xFFFFFFFFu - 1) return SRM_E_CORRUPT;
            ahead_size[n_ahead++] = (uint64_t)v + 1;
            ref_size = v;
        }
    }
    /* The layer's chunks follow the part, segment by segment; the next part
     * follows them, and the last layer ends the file. */
    at = d->part_offset[j] + d->part_size[j];
    for (s = 0; s < S; ++s) {
        const uint32_t c = s * J + j;
        if (d->chunk_size[c] > d->info.file_size - at) return SRM_E_CORRUPT;
        d->chunk_offset[c] = (uint32_t)at;
        at += d->chunk_size[c];
    }
    end = at;
    /* A layer's bytes were named ahead (all but the first and the last,
     * which ends the file): they must be what its part says. */
    if (j > 0 && j + 1 < J && end - (d->part_offset[j] + d->part_size[j]) != d->layer_bytes[j]) return SRM_E_CORRUPT;
    if (j + 1 == J) {
        for (s = 0; s < S; ++s) {
            if (state[s] == SEG_OPEN) return SRM_E_CORRUPT; /* a stream without an end */
            if (state[s] == SEG_WAITING) state[s] = SEG_EMPTY;  /* never a chunk: no wavelets */
        }
        if (end != d->info.file_size) return SRM_E_CORRUPT;
    }
    /* The parts named ahead lie in the file: each starts where the layer
     * before it ends (the one just read, or one named ahead). */
    {
        uint32_t k = d->parts_known;
        uint64_t off = d->part_offset[k - 1], size = d->part_size[k - 1];
        for (i = 0; i < n_ahead; ++i, ++k) {
            const uint64_t bytes = k - 1 == j ? end - (d->part_offset[j] + d->part_size[j]) : ahead_bytes[i];
            if (bytes > d->info.file_size - (off + size)) return SRM_E_CORRUPT;
            off += size + bytes;
            size = ahead_size[i];
            if (size > d->info.file_size - off) return SRM_E_CORRUPT;
            ahead_bytes[i] = bytes;
            ahead_offset[i] = off;
        }
    }
    /* Valid: take it. A segment open before this part has one entry more
     * (this layer's); one that starts here has entries from layer 0 on, its
     * chunks before this one empty at G0; a segment whose stream ended has
     * none after its last chunk, and a waiting one none yet. */
    for (s = 0; s < S; ++s) {
        if (d->seg_state[s] == SEG_WAITING && (state[s] == SEG_OPEN || state[s] == SEG_COMPLETE)) {
            uint32_t i;
            d->seg_g0[s] = srm_g_from_code(g_max, g0[s]);
            for (i = 0; i < j; ++i) d->chunk_g[s * J + i] = d->seg_g0[s];
        }
        if (d->seg_state[s] == SEG_OPEN || (d->seg_state[s] == SEG_WAITING && state[s] != SEG_WAITING && state[s] != SEG_EMPTY))
            d->seg_chunks[s] = j + 1;
    }
    memcpy(d->seg_code, code, S * sizeof *code);
    memcpy(d->seg_g0_code, g0, S * sizeof *g0);
    memcpy(d->seg_rise, rises, S * sizeof *rises);
    memcpy(d->seg_state, state, S);
    for (s = 0; s < S; ++s) d->seg_open[s] = state[s] == SEG_OPEN || state[s] == SEG_WAITING;
    d->ctx = ctx;
    d->g_max = g_max;
    d->slope = slope;
    d->last_g0 = last_g0;
    d->layer_end[j] = end;
    d->parts_held = j + 1;
    for (i = 0; i < n_ahead; ++i) {
        const uint32_t k = d->parts_known++;
        d->layer_bytes[k - 1] = ahead_bytes[i];
        d->part_offset[k] = ahead_offset[i];
        d->part_size[k] = ahead_size[i];
    }
    return SRM_OK;
}
