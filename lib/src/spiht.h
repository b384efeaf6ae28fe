/*
 * spiht.h - SPIHT over one segment: a forest of edge-based trees (container
 * spec, section 7).
 *
 * One implementation of the set-partitioning logic serves both sides: it
 * asks a `srm_spiht_io` for every symbol in stream order. The decoder's io
 * reads bits; the encoder's io knows the coefficients, answers with the
 * right symbol and writes it. The lists and their order are thus identical
 * on both sides by construction.
 *
 * A node is named by the tree it is in (its place in the segment, t) and
 * its number in that tree's shape (i), packed as SRM_NODE(t, i); its
 * coefficient is coef[t * stride + i].
 */
#ifndef SRM_SPIHT_H
#define SRM_SPIHT_H

#include "tree.h"
#include "wavelet.h"
#include "rangecoder.h"

#define SRM_NODE(t, i) ((uint32_t)(t) << 16 | (uint32_t)(i))
#define SRM_NODE_TREE(n) (((n) >> 16) & 0x7FFFu)
#define SRM_NODE_INDEX(n) ((n) & 0xFFFFu)
#define SRM_MAX_SEGMENT_TREES 255

/* What a symbol is, for the encoder's io. */
enum {
    SRM_SYM_TOP = 0,     /* 5 bits: the top bit plane */
    SRM_SYM_COEF = 1,    /* 1 bit: is node significant at plane? */
    SRM_SYM_DESC = 2,    /* 1 bit: any descendant significant? */
    SRM_SYM_GRAND = 3,   /* 1 bit: any descendant below the children? */
    SRM_SYM_SIGN = 4,    /* 1 bit: 1 = negative */
    SRM_SYM_DIR_X = 5,   /* `bits` bits: first direction code */
    SRM_SYM_DIR_Y = 6,   /* `bits` bits: second direction code */
    SRM_SYM_REFINE = 7,  /* 1 bit: bit `plane` of the magnitude */
    SRM_SYM_PASS_END = 8 /* no bits: node 0 = sorting pass ended, 1 = refinement */
};

/* SPIHT's contexts (section 7.1), one array per segment stream, each
 * starting at srm_ctx_init. A node's class is 3 (level - 1), plus 1 for
 * an along-surface value of a frame shape. Parent state: 0 for a root, 1
 * for a parent not significant, 2 for one that is. */
#define SRM_KLASSES 24
enum {
    SRM_CTX_LIP = 0,                                 /* class * 3 + parent state */
    SRM_CTX_CHILD = SRM_CTX_LIP + 3 * SRM_KLASSES,   /* class * 8 + set significant * 4 + siblings (7.1) */
    SRM_CTX_DESC = SRM_CTX_CHILD + 8 * SRM_KLASSES,  /* class * 6 + significant * 3 + not a root */
    SRM_CTX_GRAND = SRM_CTX_DESC + 6 * SRM_KLASSES,  /* class * 4 + significant children, at most 3 */
    SRM_CTX_SIGN = SRM_CTX_GRAND + 4 * SRM_KLASSES,  /* (class mod 3) * 3 + the parent's sign (0: unknown) */
    SRM_CTX_REFINE = SRM_CTX_SIGN + 3 * SRM_KLASSES, /* class * 2 + first refinement */
    SRM_SPIHT_CONTEXTS = SRM_CTX_REFINE + 2 * SRM_KLASSES
};

typedef struct srm_spiht_io {
    /* Returns the symbol's value (>= 0), or -1 when the stream ends. A
     * one-bit symbol comes with its context c, which the io codes it with
     * and updates (srm_ctx_update); TOP and direction bits have none and are
     * coded as bypass bits, most significant first. */
    int32_t (*symbol)(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits, srm_ctx *c);
    void *ctx;
} srm_spiht_io;

/* SPIHT fills a coefficient's fields when it turns significant: before
 * that only sig (0) and sig_children are set, and the others are left as
 * they were (see srm_spiht_run). */
typedef struct srm_coef {
    uint32_t mag;   /* known bits of the scaled magnitude */
    uint8_t sig;    /* significant with sign and direction read */
    uint8_t sig_children; /* children significant so far (a type-B set's context) */
    uint8_t plane;  /* lowest known bit plane (valid when significant) */
    uint8_t neg;
    uint8_t bits;   /* direction bits per axis known so far */
    uint8_t full;   /* direction bits per axis in all (B of section 6) */
    uint16_t cx, cy;/* their codes: the leading `bits` bits of the full codes */
} srm_coef;

/* Direction bits per axis read with the significance; the rest come one
 * per axis with each refinement (section 7). */
#define SRM_DIR_FIRST_BITS 2u

/* The trees of one segment: tree t has shape shapes[boundary[t]]. */
typedef struct srm_forest {
    uint32_t num_trees;           /* 1..SRM_MAX_SEGMENT_TREES */
    const srm_shape *shapes[2];   /* 0: interior base edge, 1: boundary */
    const uint8_t *boundary;      /* per tree */
    uint32_t stride;              /* coefficients per tree: the larger count */
} srm_forest;

/* Scratch for the lists of a forest of n trees of `stride` nodes at most. */
size_t srm_spiht_scratch_size(uint32_t num_trees, uint32_t stride);

/* Runs SPIHT over the forest, filling coef (num_trees * stride entries):
 * vector coefficients, or with max_dir_bits 0 scalar ones (no direction).
 * A coefficient that is not significant has sig 0; its fields but
 * sig_children keep what the array held (a magnitude of 0 whatever they
 * are: srm_coef_magnitude).
 * Returns SRM_E_CORRUPT for a top plane above SRM_MAX_PLANE, else SRM_OK,
 * also when the stream ends early (a prefix is a valid stream). */
srm_error srm_spiht_run(const srm_forest *f, uint32_t max_dir_bits, const srm_spiht_io *io, srm_coef *coef,
                        void *scratch);

/* srm_spiht_run() with the range decoder over the pieces (a segment's
 * chunks, each where it was stored): the same result, faster. The stream
 * decodes as far as its bytes decide (section 7). */
srm_error srm_spiht_decode(const srm_forest *f, uint32_t max_dir_bits, const srm_piece *pieces,
                           uint32_t num_pieces, srm_coef *coef, void *scratch);

/* The range decoder as an srm_spiht_io (ctx: a strict srm_rc, from
 * srm_rc_init_pieces): once a decision would need a byte past the end, it
 * and every later read return -1. */
int32_t srm_spiht_rc_symbol(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits, srm_ctx *c);

/* The reconstruction magnitude of a coefficient (0 if not significant):
 * its known bits plus half the step below the lowest known plane. */
static inline uint32_t srm_coef_magnitude(const srm_coef *c)
{
    return c->sig ? c->mag + (c->plane > 0 ? 1u << (c->plane - 1) : 0u) : 0u;
}

/* The value a scalar coefficient stands for (section 6.2): its
 * reconstruction magnitude times 2^shift under scale s (Q16), signed; 0 if
 * not significant. shift: 0 for a normal value, the header's tangent shift
 * (at most SRM_MAX_TANGENT_SHIFT) for an along or across one. */
int32_t srm_coef_value(const srm_coef *c, uint32_t scale_q16, uint32_t shift);

/* The same with inv_scale = 1.0 / scale_q16, which a caller converting
 * many values of one level computes once: the quotient is taken by that
 * product and then made exact in integers, without a division (and
 * without a branch on whether the value is significant: a coefficient
 * that is not has magnitude 0, whose quotient is 0). */
static inline int32_t srm_coef_value_by(const srm_coef *c, uint32_t scale_q16, double inv_scale, uint32_t shift)
{
    /* The reconstruction magnitude a < 2^31 (planes up to SRM_MAX_PLANE),
     * so x < 2^51 is exact in a double and x / s < 2^35: the product is
     * within 2^-17 of it, and the floor one off at most. */
    const uint64_t a = srm_coef_magnitude(c);
    const uint64_t x = (a << (16 + shift)) + scale_q16 / 2, s = scale_q16;
    uint64_t q = (uint64_t)(int64_t)((double)(int64_t)x * inv_scale);
    int32_t m, neg;
    q -= (uint64_t)(q * s > x);
    q += (uint64_t)((q + 1) * s <= x);
    m = (int32_t)(q > 0x7FFFFFFFu ? 0x7FFFFFFFu : q);
    /* c->neg ? -m : m, without a branch on a sign as likely as not: neg is
     * 0 or -1, and int32_t is two's complement (C99 7.18.1.1). */
    neg = -(int32_t)c->neg;
    return (m ^ neg) - neg;
}

/* The wavelet a coefficient stands for (0 when not significant): its
 * reconstruction magnitude and its direction codes, the missing low bits
 * of a partly known code set to the middle of the codes it may still be
 * (section 6), under scale s (Q16). */
void srm_coef_wavelet(const srm_coef *c, uint32_t scale_q16, int32_t out[3]);

#endif
