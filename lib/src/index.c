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
    c->empty = c->chunk = c->last = SRM_PROB_INIT;
    srm_uctx_init(&c->g0);
    srm_uctx_init(&c->slope);
    srm_uctx_init(&c->rise);
    srm_uctx_init(&c->length[0]);
    srm_uctx_init(&c->length[1]);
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
    /* Scratch for the segments' running state: the chunk slots of layer j
     * are unused until the part is taken, the rest lives in three arrays
     * past the decoder's own (see container.c). */
    uint16_t *code = d->seg_code + S;
    uint8_t *state = d->seg_state + S;
    srm_index_ctx ctx = d->ctx;
    uint32_t s, next = 0;
    int32_t prev_g0 = 0, slope = d->slope, delta;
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
    memcpy(state, d->seg_state, S);
    srm_rc_init(&rc, part, size);
    /* 3.4: the slope code of this layer. */
    if ((e = srm_rc_sint(&rc, &ctx.slope, &delta)) != SRM_OK) return e;
    if ((int64_t)slope + delta < -32768 || (int64_t)slope + delta > 32767) return SRM_E_CORRUPT;
    slope += delta;
    for (s = 0; s < S; ++s) {
        const uint32_t c = s * J + j;
        uint32_t b, u, i, last, rise = 0;
        int64_t pred;
        if (j == 0) {
            /* 3.3: the segment's G0. */
            if (srm_rc_bit(&rc, &ctx.empty)) {
                state[s] = SEG_EMPTY;
            } else {
                if ((e = srm_rc_sint(&rc, &ctx.g0, &delta)) != SRM_OK) return e;
                if ((int64_t)prev_g0 + delta < 0 || (int64_t)prev_g0 + delta > (int64_t)SRM_CODE_MAX)
                    return SRM_E_CORRUPT;
                prev_g0 += delta;
                code[s] = (uint16_t)prev_g0;
                state[s] = SEG_OPEN;
            }
            d->seg_g0_code[s] = code[s];
        }
        d->chunk_size[c] = 0;
        d->chunk_g[c] = 0.0f; /* no entry: the segment has no data, or its stream ended */
        if (state[s] != SEG_OPEN) continue;
        /* 3.4: a chunk in this layer? Its end, its G, then its size, as a
         * bit length against the one the slope code predicts from G. */
        if (j + 1 < J && !srm_rc_bit(&rc, &ctx.chunk)) { /* an empty chunk leaves G as it was */
            d->chunk_g[c] = srm_g_from_code(g_max, code[s]);
            continue;
        }
        last = j + 1 == J ? 1u : srm_rc_bit(&rc, &ctx.last);
        if (!last) {
            if ((e = srm_rc_uint(&rc, &ctx.rise, &rise)) != SRM_OK) return e;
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
            d->chunk_g[c] = srm_g_from_code(g_max, code[s]);
        }
    }
    if (j + 1 < J) {
        if ((e = srm_rc_uint_bypass(&rc, &next)) != SRM_OK) return e;
        if (next > 0xFFFFFFFFu - 4) return SRM_E_CORRUPT;
        next += 4;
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
    if (j + 1 < J) {
        if (next > d->info.file_size - end) return SRM_E_CORRUPT;
    } else {
        for (s = 0; s < S; ++s)
            if (state[s] == SEG_OPEN) return SRM_E_CORRUPT; /* a stream without an end */
        if (end != d->info.file_size) return SRM_E_CORRUPT;
    }
    /* Valid: take it. A segment open before this part has one entry more
     * (the one of this layer); a segment whose stream ended has none after
     * its last chunk, and one without data none at all. */
    for (s = 0; s < S; ++s) {
        if (d->seg_state[s] == SEG_OPEN || (j == 0 && state[s] != SEG_EMPTY)) d->seg_chunks[s] = j + 1;
        if (j == 0) d->seg_g0[s] = state[s] == SEG_EMPTY ? 0.0f : srm_g_from_code(g_max, d->seg_g0_code[s]);
    }
    memcpy(d->seg_code, code, S * sizeof *code);
    memcpy(d->seg_state, state, S);
    for (s = 0; s < S; ++s) d->seg_open[s] = state[s] == SEG_OPEN;
    d->ctx = ctx;
    d->g_max = g_max;
    d->slope = slope;
    d->layer_end[j] = end;
    d->parts_held = j + 1;
    if (j + 1 < J) {
        d->part_offset[j + 1] = end;
        d->part_size[j + 1] = next;
    }
    return SRM_OK;
}
