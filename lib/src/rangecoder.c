/* rangecoder.c - adaptive binary range decoder (see rangecoder.h). */
#include "rangecoder.h"

#define TOP (1u << 24)

static uint32_t next_byte(srm_rc *rc)
{
    const uint32_t b = rc->pos < rc->size ? rc->data[rc->pos] : 0u;
    ++rc->pos;
    return b;
}

void srm_rc_init(srm_rc *rc, const void *data, size_t size)
{
    int i;
    rc->data = (const uint8_t *)data;
    rc->size = data ? size : 0;
    rc->pos = 0;
    rc->range = 0xFFFFFFFFu;
    rc->code = 0;
    for (i = 0; i < 4; ++i) rc->code = (rc->code << 8) | next_byte(rc);
}

static void normalize(srm_rc *rc)
{
    while (rc->range < TOP) {
        rc->range <<= 8;
        rc->code = (rc->code << 8) | next_byte(rc);
    }
}

uint32_t srm_rc_bit(srm_rc *rc, srm_prob *p)
{
    const uint32_t bound = (rc->range >> SRM_PROB_BITS) * *p;
    uint32_t bit;
    if (rc->code < bound) {
        rc->range = bound;
        bit = 0;
    } else {
        rc->code -= bound;
        rc->range -= bound;
        bit = 1;
    }
    srm_prob_update(p, bit);
    normalize(rc);
    return bit;
}

uint32_t srm_rc_bypass(srm_rc *rc)
{
    uint32_t bit = 0;
    rc->range >>= 1;
    if (rc->code >= rc->range) {
        rc->code -= rc->range;
        bit = 1;
    }
    normalize(rc);
    return bit;
}

void srm_uctx_init(srm_uctx *c)
{
    int i;
    for (i = 0; i < SRM_UCODE_PREFIX; ++i) c->prefix[i] = SRM_PROB_INIT;
}

srm_error srm_rc_uint(srm_rc *rc, srm_uctx *c, uint32_t *v)
{
    uint32_t k = 0, x = 1, i;
    while (srm_rc_bit(rc, &c->prefix[k < SRM_UCODE_PREFIX ? k : SRM_UCODE_PREFIX - 1]))
        if (++k > 31) return SRM_E_CORRUPT;
    for (i = 0; i < k; ++i) x = (x << 1) | srm_rc_bypass(rc);
    *v = x - 1;
    return SRM_OK;
}

srm_error srm_rc_uint_bypass(srm_rc *rc, uint32_t *v)
{
    uint32_t k = 0, x = 1, i;
    while (srm_rc_bypass(rc))
        if (++k > 31) return SRM_E_CORRUPT;
    for (i = 0; i < k; ++i) x = (x << 1) | srm_rc_bypass(rc);
    *v = x - 1;
    return SRM_OK;
}

srm_error srm_rc_sint(srm_rc *rc, srm_uctx *c, int32_t *v)
{
    uint32_t u;
    srm_error e = srm_rc_uint(rc, c, &u);
    if (e != SRM_OK) return e;
    /* u even: u / 2; odd: -(u + 1) / 2, without overflow for u = 2^32 - 2. */
    *v = (u & 1u) ? -(int32_t)(u >> 1) - 1 : (int32_t)(u >> 1);
    return SRM_OK;
}
