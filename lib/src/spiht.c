/* spiht.c - set partitioning in hierarchical trees (see spiht.h). */
#include <string.h>

#include "spiht.h"

#define TYPE_B 0x80000000u /* LIS entry for L(i) rather than D(i) */

size_t srm_spiht_scratch_size(const srm_shape *s)
{
    /* LIP and LSP hold each node at most once; the LIS can see up to twice
     * the nodes in one pass because removed entries are compacted lazily. */
    return srm_ws_array((size_t)s->count * 4u, sizeof(uint32_t));
}

uint32_t srm_coef_magnitude(const srm_coef *c)
{
    if (!c->sig) return 0;
    return c->mag + (c->plane > 0 ? 1u << (c->plane - 1) : 0u);
}

void srm_bit_reader_init(srm_bit_reader *r, const void *data, size_t size)
{
    r->data = (const uint8_t *)data;
    r->bits = (uint64_t)size * 8u;
    r->pos = 0;
}

/* Always inlined where the compiler allows it: the decoder's SPIHT below
 * then reads its bits without a call per symbol. */
#if defined(__GNUC__)
#define SRM_ALWAYS_INLINE static inline __attribute__((always_inline))
#else
#define SRM_ALWAYS_INLINE static inline
#endif

SRM_ALWAYS_INLINE int32_t read_symbol(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits)
{
    srm_bit_reader *r = (srm_bit_reader *)ctx;
    uint32_t n, v = 0, i;
    uint64_t pos = r->pos;
    (void)node;
    (void)plane;
    if (kind == SRM_SYM_PASS_END) return 0;
    n = kind == SRM_SYM_TOP ? 5u : (kind == SRM_SYM_DIR_X || kind == SRM_SYM_DIR_Y) ? bits : 1u;
    if (r->bits - pos < n) {
        r->pos = r->bits;
        return -1;
    }
    if (n == 1) {
        v = (r->data[pos >> 3] >> (7 - (pos & 7))) & 1u;
    } else if (n == 0) {
        v = 0;
    } else if (n <= 25) {
        /* The bytes that hold bits [pos, pos + n), at most four, all inside
         * the stream; then the n bits from their top. */
        const uint64_t first = pos >> 3, last = (pos + n - 1) >> 3;
        uint64_t b;
        uint32_t w = 0;
        for (b = first; b <= last; ++b) w = (w << 8) | r->data[b];
        v = (w >> ((uint32_t)(last - first + 1) * 8u - (uint32_t)(pos & 7) - n)) & ((1u << n) - 1u);
    } else {
        uint64_t q = pos;
        for (i = 0; i < n; ++i, ++q) v = (v << 1) | ((r->data[q >> 3] >> (7 - (q & 7))) & 1u);
    }
    r->pos = pos + n;
    return (int32_t)v;
}

int32_t srm_bit_reader_symbol(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits)
{
    return read_symbol(ctx, kind, node, plane, bits);
}

typedef int32_t (*symbol_fn)(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits);

/* Reads sign and direction of a node found significant at `plane`.
 * Returns 0 when the stream ended (the node stays insignificant). */
SRM_ALWAYS_INLINE int make_significant(symbol_fn symbol, void *ctx, srm_coef *c, uint32_t node,
                                     uint32_t plane, uint32_t max_dir_bits)
{
    const uint32_t bits = srm_direction_bits(plane, max_dir_bits);
    int32_t sign, x, y;
    if ((sign = symbol(ctx, SRM_SYM_SIGN, node, plane, 1)) < 0) return 0;
    if ((x = symbol(ctx, SRM_SYM_DIR_X, node, plane, bits)) < 0) return 0;
    if ((y = symbol(ctx, SRM_SYM_DIR_Y, node, plane, bits)) < 0) return 0;
    c->sig = 1;
    c->neg = (uint8_t)sign;
    c->bits = (uint8_t)bits;
    c->cx = (uint16_t)x;
    c->cy = (uint16_t)y;
    c->mag = 1u << plane;
    c->plane = (uint8_t)plane;
    return 1;
}

/* The one implementation of the passes; inlined into both entry points, so
 * that the decoder's calls to read_symbol are direct. */
SRM_ALWAYS_INLINE srm_error spiht(const srm_shape *s, uint32_t max_dir_bits, symbol_fn symbol, void *ctx,
                                  srm_coef *coef, void *scratch)
{
    uint32_t *lip = (uint32_t *)scratch, *lsp = lip + s->count, *lis = lsp + s->count;
    uint32_t nlip = 0, nlsp = 0, nlis = 0;
    int32_t top, plane;
    memset(coef, 0, (size_t)s->count * sizeof *coef);
    if ((top = symbol(ctx, SRM_SYM_TOP, 0, 0, 5)) < 0) return SRM_OK;
    if (top > SRM_MAX_PLANE) return SRM_E_CORRUPT;
    lip[nlip++] = 0;
    if (s->num_children[0]) lis[nlis++] = 0;
    for (plane = top; plane >= 0; --plane) {
        const uint32_t p = (uint32_t)plane, refine = nlsp;
        uint32_t r, w;
        int32_t bit;
        /* Sorting pass, 1: single coefficients still insignificant. */
        for (r = w = 0; r < nlip; ++r) {
            const uint32_t i = lip[r];
            if ((bit = symbol(ctx, SRM_SYM_COEF, i, p, 1)) < 0) return SRM_OK;
            if (bit) {
                if (!make_significant(symbol, ctx, &coef[i], i, p, max_dir_bits)) return SRM_OK;
                lsp[nlsp++] = i;
            } else {
                lip[w++] = i;
            }
        }
        nlip = w;
        /* Sorting pass, 2: sets. Entries appended here are visited in this
         * same pass, after the ones already listed. */
        for (r = w = 0; r < nlis; ++r) {
            const uint32_t e = lis[r], i = e & ~TYPE_B;
            const uint32_t c0 = s->first_child[i], nc = s->num_children[i];
            uint32_t c;
            if (!(e & TYPE_B)) {
                if ((bit = symbol(ctx, SRM_SYM_DESC, i, p, 1)) < 0) return SRM_OK;
                if (!bit) {
                    lis[w++] = e;
                    continue;
                }
                for (c = c0; c < c0 + nc; ++c) {
                    if ((bit = symbol(ctx, SRM_SYM_COEF, c, p, 1)) < 0) return SRM_OK;
                    if (bit) {
                        if (!make_significant(symbol, ctx, &coef[c], c, p, max_dir_bits)) return SRM_OK;
                        lsp[nlsp++] = c;
                    } else {
                        lip[nlip++] = c;
                    }
                }
                /* L(i) is not empty when the children have children. */
                if (s->num_children[c0]) lis[nlis++] = i | TYPE_B;
            } else {
                if ((bit = symbol(ctx, SRM_SYM_GRAND, i, p, 1)) < 0) return SRM_OK;
                if (!bit) {
                    lis[w++] = e;
                    continue;
                }
                for (c = c0; c < c0 + nc; ++c)
                    if (s->num_children[c]) lis[nlis++] = c;
            }
        }
        /* Compact: the kept entries are at [0, w), appended ones were moved
         * down as they were visited. */
        nlis = w;
        symbol(ctx, SRM_SYM_PASS_END, 0, p, 0);
        /* Refinement pass: coefficients significant before this plane. */
        for (r = 0; r < refine; ++r) {
            srm_coef *c = &coef[lsp[r]];
            if ((bit = symbol(ctx, SRM_SYM_REFINE, lsp[r], p, 1)) < 0) return SRM_OK;
            c->mag |= (uint32_t)bit << p;
            c->plane = (uint8_t)p;
        }
        symbol(ctx, SRM_SYM_PASS_END, 1, p, 0);
    }
    return SRM_OK;
}

srm_error srm_spiht_run(const srm_shape *s, uint32_t max_dir_bits, const srm_spiht_io *io,
                        srm_coef *coef, void *scratch)
{
    return spiht(s, max_dir_bits, io->symbol, io->ctx, coef, scratch);
}

srm_error srm_spiht_decode(const srm_shape *s, uint32_t max_dir_bits, const void *data, size_t size,
                           srm_coef *coef, void *scratch)
{
    srm_bit_reader r;
    srm_bit_reader_init(&r, data, size);
    return spiht(s, max_dir_bits, read_symbol, &r, coef, scratch);
}
