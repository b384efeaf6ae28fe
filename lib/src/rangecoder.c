/* rangecoder.c - adaptive binary range decoder (see rangecoder.h). */
#include "rangecoder.h"

void srm_rc_init(srm_rc *rc, const void *data, size_t size)
{
    /* An index part is far below 4 GiB (the header's sizes say so); a
     * larger size reads as its first 4 GiB. */
    rc->one.data = (const uint8_t *)data;
    rc->one.size = data ? (uint32_t)(size > 0xFFFFFFFFu ? 0xFFFFFFFFu : size) : 0u;
    srm_rc_init_pieces(rc, &rc->one, 1, 0);
}

uint32_t srm_rc_bit(srm_rc *rc, srm_prob *p)
{
    const uint32_t bit = srm_rc_decide(rc, *p, SRM_PROB_BITS);
    srm_prob_update(p, bit);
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

uint32_t srm_rice_k(uint32_t r)
{
    uint32_t k = 0;
    while (k < 31 && (r >> (k + 1))) ++k;
    return k;
}

srm_error srm_rc_rice(srm_rc *rc, uint32_t r, uint32_t *v)
{
    const uint32_t k = srm_rice_k(r);
    uint32_t q, i;
    srm_error e = srm_rc_uint_bypass(rc, &q);
    if (e != SRM_OK) return e;
    if (q > 0xFFFFFFFFu >> k) return SRM_E_CORRUPT;
    for (i = 0; i < k; ++i) q = (q << 1) | srm_rc_bypass(rc);
    *v = q;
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
