/*
 * rangecoder.h - the adaptive binary range decoder of the container
 * (spec/container.md, section 3.2), and the value codes built on it.
 *
 * One coder reads one byte string, which may lie in pieces (a segment's
 * chunks, each where it was stored). Past its end it reads zero bytes, so
 * an encoder may drop trailing zeros. A coder reading a prefix of a longer
 * string is *strict*: it counts the bytes it reads past the end (`past`),
 * and its reader takes a decision only when every value those bytes could
 * have gives the same bit (srm_rc_decided), so that every decision it takes
 * is the one the whole string gives (section 3.2).
 *
 * Two context kinds: the index's (12 bits, 1/16 of the way towards each
 * bit) and SPIHT's (15 bits, a rate that starts at 1/2 and slows to 1/32
 * as the context sees bits, so that a context seen a few times in a short
 * stream still learns). The updates below are the ones both sides run: the
 * host encoder includes this header for them.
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

/* A SPIHT context: the chance of a 0 in 15 bits, and how many bits it has
 * seen (up to SRM_CTX_SEEN_MAX). */
#define SRM_CTX_BITS 15
#define SRM_CTX_ONE (1u << SRM_CTX_BITS)
#define SRM_CTX_SEEN_MAX 15u
typedef struct srm_ctx {
    uint16_t p, seen;
} srm_ctx;

static inline void srm_ctx_init(srm_ctx *c)
{
    c->p = (uint16_t)(SRM_CTX_ONE / 2);
    c->seen = 0;
}

/* Rate 2^-(1 + floor(log2(seen + 1))): 1/2, 1/4, 1/4, 1/8 (x4), 1/16 (x8),
 * then 1/32. */
static inline void srm_ctx_update(srm_ctx *c, uint32_t bit)
{
    /* By seen: the rate's shift in the low byte, and seen + 1 up to
     * SRM_CTX_SEEN_MAX in the high one (a look-up, cheaper in the decoder's
     * hot loops than the comparison; one table, one load). */
#define SRM_RATE(shift, next) ((shift) | (next) << 8)
    static const uint16_t rate[SRM_CTX_SEEN_MAX + 1] = {
        SRM_RATE(1, 1),  SRM_RATE(2, 2),  SRM_RATE(2, 3),  SRM_RATE(3, 4),  SRM_RATE(3, 5),  SRM_RATE(3, 6),
        SRM_RATE(3, 7),  SRM_RATE(4, 8),  SRM_RATE(4, 9),  SRM_RATE(4, 10), SRM_RATE(4, 11), SRM_RATE(4, 12),
        SRM_RATE(4, 13), SRM_RATE(4, 14), SRM_RATE(4, 15), SRM_RATE(5, 15)};
#undef SRM_RATE
    const uint32_t r = rate[c->seen], shift = r & 0xFFu, p = c->p, mask = 0u - bit;
    /* bit ? p - (p >> shift) : p + ((SRM_CTX_ONE - p) >> shift), without a
     * branch the predictor would miss on every unlikely bit. */
    c->p = (uint16_t)(p + (((SRM_CTX_ONE - p) >> shift) & ~mask) - ((p >> shift) & mask));
    c->seen = (uint16_t)(r >> 8);
}

/* A byte string in pieces. */
typedef struct srm_piece {
    const uint8_t *data;
    uint32_t size;
} srm_piece;

typedef struct srm_rc {
    const uint8_t *p, *end;            /* unread bytes of the current piece */
    const srm_piece *next, *last;      /* pieces still to load: [next, last) */
    srm_piece one;                     /* the piece of srm_rc_init */
    uint32_t range, code;
    uint32_t strict, past;             /* past: bytes read past the end (strict only) */
} srm_rc;

/* One contiguous string, zeros past its end. */
void srm_rc_init(srm_rc *rc, const void *data, size_t size);


/* The next byte, 0 past the end (counted in a strict coder). Inline, so
 * that a decoder's state can live in registers. */
static inline uint32_t srm_rc_byte(srm_rc *rc)
{
    while (rc->p == rc->end) {
        if (rc->next == rc->last) {
            if (rc->strict && rc->past < 4u) ++rc->past;
            return 0;
        }
        rc->p = rc->next->data;
        rc->end = rc->p + rc->next->size;
        ++rc->next;
    }
    return *rc->p++;
}

/* The concatenation of pieces; strict: a prefix (see above). Inline, so
 * that a decoder's coder never has its address taken and can live in
 * registers. */
static inline void srm_rc_init_pieces(srm_rc *rc, const srm_piece *pieces, uint32_t num_pieces, uint32_t strict)
{
    int i;
    rc->p = rc->end = 0;
    rc->next = pieces;
    rc->last = pieces ? pieces + num_pieces : pieces;
    rc->strict = strict;
    rc->past = 0;
    rc->range = 0xFFFFFFFFu;
    rc->code = 0;
    for (i = 0; i < 4; ++i) rc->code = (rc->code << 8) | srm_rc_byte(rc);
}

static inline void srm_rc_normalize(srm_rc *rc)
{
    while (rc->range < (1u << 24)) {
        rc->range <<= 8;
        rc->code = (rc->code << 8) | srm_rc_byte(rc);
    }
}

/* Whether the bytes held decide a comparison of the code with `bound`: the
 * code's low 8 * past bits stand for bytes not held (read as 0), so the bit
 * is known when the code is at least bound already, or stays below it
 * whatever those bits are. */
static inline int srm_rc_decided(const srm_rc *rc, uint32_t bound)
{
    const uint32_t unknown = rc->past >= 4u ? 0xFFFFFFFFu : (1u << (8u * rc->past)) - 1u;
    return rc->code >= bound || bound - rc->code > unknown;
}

/* One bit with the chance p0 / 2^k of a 0. */
static inline uint32_t srm_rc_decide(srm_rc *rc, uint32_t p0, uint32_t k)
{
    const uint32_t bound = (rc->range >> k) * p0;
    uint32_t bit;
    if (rc->code < bound) {
        rc->range = bound;
        bit = 0;
    } else {
        rc->code -= bound;
        rc->range -= bound;
        bit = 1;
    }
    srm_rc_normalize(rc);
    return bit;
}

/* One bit with probability *p of a 0, which then adapts. */
uint32_t srm_rc_bit(srm_rc *rc, srm_prob *p);

/* One bit with a SPIHT context, which then adapts. */
static inline uint32_t srm_rc_ctx_bit(srm_rc *rc, srm_ctx *c)
{
    const uint32_t bit = srm_rc_decide(rc, c->p, SRM_CTX_BITS);
    srm_ctx_update(c, bit);
    return bit;
}

/* One bit of probability 1/2 (no adaptation). */
static inline uint32_t srm_rc_bypass(srm_rc *rc)
{
    uint32_t bit = 0;
    rc->range >>= 1;
    if (rc->code >= rc->range) {
        rc->code -= rc->range;
        bit = 1;
    }
    srm_rc_normalize(rc);
    return bit;
}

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

/* A value near a reference r, Rice-coded with parameter k = the bit
 * length of r less 1 (0 for r < 2): q = v >> k by srm_rc_uint_bypass's
 * code, then the k bits of v below, bypass, most significant first.
 * SRM_E_CORRUPT when v would exceed 2^32 - 1. */
uint32_t srm_rice_k(uint32_t r);
srm_error srm_rc_rice(srm_rc *rc, uint32_t r, uint32_t *v);

/* A signed value as the unsigned code of its zigzag form (0, -1, 1, -2, 2,
 * ... as 0, 1, 2, 3, 4, ...). */
srm_error srm_rc_sint(srm_rc *rc, srm_uctx *c, int32_t *v);

#endif
