/*
 * rangecoder.h - the adaptive binary range decoder of the container
 * (spec/container.md, section 3), and the value codes built on it.
 *
 * One coder reads one byte string; past its end it reads zero bytes, so an
 * encoder may drop trailing zeros and any prefix decodes to something. A
 * probability is the chance of a 0 in 12 bits; it moves 1/16 of the way
 * towards each bit seen. The update below is the one both sides run: the
 * host encoder includes this header for it.
 */
#ifndef SRM_RANGECODER_H
#define SRM_RANGECODER_H

#include "../srmesh.h"

#define SRM_PROB_BITS 12
#define SRM_PROB_ONE (1u << SRM_PROB_BITS)
#define SRM_PROB_INIT (SRM_PROB_ONE / 2)
#define SRM_PROB_SHIFT 4

typedef uint16_t srm_prob;

/* The probability of a 0 after coding `bit` with probability *p. */
static inline void srm_prob_update(srm_prob *p, uint32_t bit)
{
    if (bit) *p = (srm_prob)(*p - (*p >> SRM_PROB_SHIFT));
    else *p = (srm_prob)(*p + ((SRM_PROB_ONE - *p) >> SRM_PROB_SHIFT));
}

typedef struct srm_rc {
    const uint8_t *data;
    size_t size, pos;  /* pos counts bytes read, zeros past the end included */
    uint32_t range, code;
} srm_rc;

void srm_rc_init(srm_rc *rc, const void *data, size_t size);

/* One bit with probability *p of a 0, which then adapts. */
uint32_t srm_rc_bit(srm_rc *rc, srm_prob *p);

/* One bit of probability 1/2 (no adaptation). */
uint32_t srm_rc_bypass(srm_rc *rc);

/* The value codes of section 3.2. A context set for them: */
#define SRM_UCODE_PREFIX 16
typedef struct srm_uctx {
    srm_prob prefix[SRM_UCODE_PREFIX];
} srm_uctx;

void srm_uctx_init(srm_uctx *c);

/* Exp-Golomb with an adaptive unary prefix: k ones (prefix bit i with
 * context min(i, 15)) and a zero, then the k bits of v + 1 below its
 * leading one, bypass, most significant first (so v < 2^32 - 1).
 * SRM_E_CORRUPT when k would exceed 31. */
srm_error srm_rc_uint(srm_rc *rc, srm_uctx *c, uint32_t *v);

/* The same code with every bit bypass (no context). */
srm_error srm_rc_uint_bypass(srm_rc *rc, uint32_t *v);

/* A signed value as the unsigned code of its zigzag form (0, -1, 1, -2, 2,
 * ... as 0, 1, 2, 3, 4, ...). */
srm_error srm_rc_sint(srm_rc *rc, srm_uctx *c, int32_t *v);

#endif
