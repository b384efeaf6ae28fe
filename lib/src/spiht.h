/*
 * spiht.h - SPIHT on one edge-based tree (container spec, section 7).
 *
 * One implementation of the set-partitioning logic serves both sides: it
 * asks a `srm_spiht_io` for every symbol in stream order. The decoder's io
 * reads bits; the encoder's io knows the coefficients, answers with the
 * right symbol and writes it. The lists and their order are thus identical
 * on both sides by construction.
 */
#ifndef SRM_SPIHT_H
#define SRM_SPIHT_H

#include "tree.h"
#include "wavelet.h"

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

typedef struct srm_spiht_io {
    /* Returns the symbol's value (>= 0), or -1 when the stream ends. */
    int32_t (*symbol)(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits);
    void *ctx;
} srm_spiht_io;

typedef struct srm_coef {
    uint32_t mag;   /* known bits of the scaled magnitude */
    uint8_t plane;  /* lowest known bit plane (valid when significant) */
    uint8_t sig;    /* significant with sign and direction read */
    uint8_t neg;
    uint8_t bits;   /* direction bits per axis */
    uint16_t cx, cy;
} srm_coef;

size_t srm_spiht_scratch_size(const srm_shape *s);

/* Runs SPIHT over a tree of shape s, filling coef (s->count entries).
 * Returns SRM_E_CORRUPT for a top plane above SRM_MAX_PLANE, else SRM_OK,
 * also when the stream ends early (a prefix is a valid stream). */
srm_error srm_spiht_run(const srm_shape *s, uint32_t max_dir_bits, const srm_spiht_io *io,
                        srm_coef *coef, void *scratch);

/* srm_spiht_run() with the bit reader below over data[0, size): the same
 * result, faster. */
srm_error srm_spiht_decode(const srm_shape *s, uint32_t max_dir_bits, const void *data, size_t size,
                           srm_coef *coef, void *scratch);

/* The reconstruction magnitude of a coefficient (0 if not significant):
 * its known bits plus half the step below the lowest known plane. */
uint32_t srm_coef_magnitude(const srm_coef *c);

/* MSB-first bit reader over a stream prefix, as an srm_spiht_io. */
typedef struct srm_bit_reader {
    const uint8_t *data;
    uint64_t bits, pos;
} srm_bit_reader;
void srm_bit_reader_init(srm_bit_reader *r, const void *data, size_t size);
int32_t srm_bit_reader_symbol(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits);

#endif
