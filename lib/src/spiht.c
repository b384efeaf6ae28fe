/* spiht.c - set partitioning in hierarchical trees (see spiht.h). */
#include <string.h>

#include "spiht.h"

#define TYPE_B 0x80000000u /* LIS entry for L(i) rather than D(i) */

size_t srm_spiht_scratch_size(uint32_t num_trees, uint32_t stride)
{
    /* LIP and LSP hold each node at most once; the LIS can see up to twice
     * the nodes in one pass because removed entries are compacted lazily. */
    return srm_ws_add(srm_ws_array((size_t)num_trees * stride * 4u, sizeof(uint32_t)),
                      srm_ws_array(SRM_SPIHT_CONTEXTS, sizeof(srm_ctx)));
}

uint32_t srm_coef_magnitude(const srm_coef *c)
{
    if (!c->sig) return 0;
    return c->mag + (c->plane > 0 ? 1u << (c->plane - 1) : 0u);
}

int32_t srm_coef_value(const srm_coef *c, uint32_t scale_q16)
{
    uint64_t a, v;
    int32_t m;
    if (!c->sig) return 0; /* most along-surface values: no division */
    a = srm_coef_magnitude(c);
    v = (a * 65536u + scale_q16 / 2) / scale_q16; /* a <= 2^31 - 1 + 2^29 */
    m = (int32_t)(v > 0x7FFFFFFFu ? 0x7FFFFFFFu : v);
    return c->neg ? -m : m;
}

void srm_coef_wavelet(const srm_coef *c, uint32_t scale_q16, int32_t out[3])
{
    uint32_t cx = c->cx, cy = c->cy;
    if (!c->sig) {
        out[0] = out[1] = out[2] = 0;
        return;
    }
    if (c->bits < c->full) {
        const uint32_t shift = (uint32_t)c->full - c->bits, mid = 1u << (shift - 1);
        cx = cx << shift | mid;
        cy = cy << shift | mid;
    }
    srm_wavelet_vector(srm_coef_magnitude(c), c->neg, c->full, cx, cy, scale_q16, out);
}

/* Always inlined where the compiler allows it: the decoder's SPIHT below
 * then decodes its bits without a call per symbol. */
#if defined(__GNUC__)
#define SRM_ALWAYS_INLINE static inline __attribute__((always_inline))
#else
#define SRM_ALWAYS_INLINE static inline
#endif

SRM_ALWAYS_INLINE int32_t read_symbol(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits,
                                      srm_ctx *c)
{
    srm_rc *rc = (srm_rc *)ctx;
    uint32_t n, v = 0;
    (void)node;
    (void)plane;
    if (kind == SRM_SYM_PASS_END) return 0;
    if (c) {
        if (rc->past && !srm_rc_decided(rc, (rc->range >> SRM_CTX_BITS) * c->p)) return -1;
        return (int32_t)srm_rc_ctx_bit(rc, c);
    }
    n = kind == SRM_SYM_TOP ? 5u : bits;
    while (n--) {
        if (rc->past && !srm_rc_decided(rc, rc->range >> 1)) return -1;
        v = v << 1 | srm_rc_bypass(rc);
    }
    return (int32_t)v;
}

int32_t srm_spiht_rc_symbol(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits, srm_ctx *c)
{
    return read_symbol(ctx, kind, node, plane, bits, c);
}

typedef int32_t (*symbol_fn)(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits, srm_ctx *c);

#define SHAPE(f, n) ((f)->shapes[(f)->boundary[SRM_NODE_TREE(n)]])
#define COEF(f, coef, n) (&(coef)[(size_t)SRM_NODE_TREE(n) * (f)->stride + SRM_NODE_INDEX(n)])

/* A node's parent state (section 7.1): 0 for a root, 1 for a parent not
 * significant, 2 for one that is; and the parent's coefficient, if any. */
SRM_ALWAYS_INLINE uint32_t parent_state(const srm_forest *f, const srm_coef *coef, const srm_shape *s,
                                        uint32_t node, const srm_coef **pc)
{
    const uint32_t i = SRM_NODE_INDEX(node);
    if (i == 0) {
        *pc = 0;
        return 0;
    }
    *pc = COEF(f, coef, (node & ~0xFFFFu) | s->parent[i]);
    return 1u + (*pc)->sig;
}

/* Reads sign and direction of a node found significant at `plane`.
 * Returns 0 when the stream ended (the node stays insignificant). */
SRM_ALWAYS_INLINE int make_significant(symbol_fn symbol, void *ctx, const srm_forest *f, srm_coef *coef,
                                       srm_ctx *cx, uint32_t node, uint32_t plane, uint32_t max_dir_bits)
{
    const uint32_t full = srm_direction_bits(plane, max_dir_bits);
    const uint32_t bits = full < SRM_DIR_FIRST_BITS ? full : SRM_DIR_FIRST_BITS;
    const srm_shape *s = SHAPE(f, node);
    const srm_coef *pc;
    srm_coef *c = COEF(f, coef, node);
    const uint32_t ps = parent_state(f, coef, s, node, &pc);
    const uint32_t sc = ps == 2 ? 1u + pc->neg : 0u; /* the parent's sign, if known */
    srm_ctx *k = &cx[SRM_CTX_SIGN + 3u * (s->klass[SRM_NODE_INDEX(node)] % 3u) + sc];
    int32_t sign, x, y;
    if ((sign = symbol(ctx, SRM_SYM_SIGN, node, plane, 1, k)) < 0) return 0;
    x = y = 0;
    if (full && (x = symbol(ctx, SRM_SYM_DIR_X, node, plane, bits, 0)) < 0) return 0;
    if (full && (y = symbol(ctx, SRM_SYM_DIR_Y, node, plane, bits, 0)) < 0) return 0;
    c->sig = 1;
    c->neg = (uint8_t)sign;
    c->bits = (uint8_t)bits;
    c->full = (uint8_t)full;
    c->cx = (uint16_t)x;
    c->cy = (uint16_t)y;
    c->mag = 1u << plane;
    c->plane = (uint8_t)plane;
    if (pc) ++COEF(f, coef, (node & ~0xFFFFu) | s->parent[SRM_NODE_INDEX(node)])->sig_children;
    return 1;
}

/* The one implementation of the passes; inlined into both entry points, so
 * that the decoder's calls to read_symbol are direct. */
SRM_ALWAYS_INLINE srm_error spiht(const srm_forest *f, uint32_t max_dir_bits, symbol_fn symbol, void *ctx,
                                  srm_coef *coef, void *scratch)
{
    const uint32_t count = f->num_trees * f->stride;
    uint32_t *lip = (uint32_t *)scratch, *lsp = lip + count, *lis = lsp + count;
    srm_ctx *cx = (srm_ctx *)((char *)scratch + srm_ws_array((size_t)count * 4u, sizeof(uint32_t)));
    uint32_t nlip = 0, nlsp = 0, nlis = 0, t;
    int32_t top, plane;
    memset(coef, 0, (size_t)count * sizeof *coef);
    for (t = 0; t < SRM_SPIHT_CONTEXTS; ++t) srm_ctx_init(&cx[t]);
    if ((top = symbol(ctx, SRM_SYM_TOP, 0, 0, 5, 0)) < 0) return SRM_OK;
    if (top > SRM_MAX_PLANE) return SRM_E_CORRUPT;
    for (t = 0; t < f->num_trees; ++t) lip[nlip++] = SRM_NODE(t, 0);
    for (t = 0; t < f->num_trees; ++t)
        if (f->shapes[f->boundary[t]]->num_children[0]) lis[nlis++] = SRM_NODE(t, 0);
    for (plane = top; plane >= 0; --plane) {
        const uint32_t p = (uint32_t)plane, refine = nlsp;
        uint32_t r, w;
        int32_t bit;
        /* Sorting pass, 1: single coefficients still insignificant. */
        for (r = w = 0; r < nlip; ++r) {
            const uint32_t i = lip[r];
            const srm_shape *s = SHAPE(f, i);
            const srm_coef *pc;
            const uint32_t ps = parent_state(f, coef, s, i, &pc);
            srm_ctx *c = &cx[SRM_CTX_LIP + 3u * s->klass[SRM_NODE_INDEX(i)] + ps];
            if ((bit = symbol(ctx, SRM_SYM_COEF, i, p, 1, c)) < 0) return SRM_OK;
            if (bit) {
                if (!make_significant(symbol, ctx, f, coef, cx, i, p, max_dir_bits)) return SRM_OK;
                lsp[nlsp++] = i;
            } else {
                lip[w++] = i;
            }
        }
        nlip = w;
        /* Sorting pass, 2: sets. Entries appended here are visited in this
         * same pass, after the ones already listed. */
        for (r = w = 0; r < nlis; ++r) {
            const uint32_t e = lis[r], i = e & ~TYPE_B, tree = i & ~0xFFFFu;
            const srm_shape *s = SHAPE(f, i);
            const uint32_t ii = SRM_NODE_INDEX(i), c0 = s->first_child[ii], nc = s->num_children[ii];
            const uint32_t isig = COEF(f, coef, i)->sig;
            uint32_t c;
            if (!(e & TYPE_B)) {
                const uint32_t root = ii == 0;
                uint32_t found = 0; /* significant children so far */
                srm_ctx *k = &cx[SRM_CTX_DESC + 6u * s->klass[ii] + 3u * isig + !root];
                if ((bit = symbol(ctx, SRM_SYM_DESC, i, p, 1, k)) < 0) return SRM_OK;
                if (!bit) {
                    lis[w++] = e;
                    continue;
                }
                for (c = c0; c < c0 + nc; ++c) {
                    const uint32_t node = tree | c;
                    /* The last child of a set with none found yet is
                     * likely the one that made the set significant. */
                    const uint32_t sib = found == 0 && c + 1 == c0 + nc ? 3u : found != 0;
                    k = &cx[SRM_CTX_CHILD + 8u * s->klass[c] + 4u * isig + sib];
                    if ((bit = symbol(ctx, SRM_SYM_COEF, node, p, 1, k)) < 0) return SRM_OK;
                    if (bit) {
                        if (!make_significant(symbol, ctx, f, coef, cx, node, p, max_dir_bits)) return SRM_OK;
                        lsp[nlsp++] = node;
                        ++found;
                    } else {
                        lip[nlip++] = node;
                    }
                }
                /* L(i) is not empty when the children have children. */
                if (s->num_children[c0]) lis[nlis++] = i | TYPE_B;
            } else {
                const uint32_t sc = COEF(f, coef, i)->sig_children;
                srm_ctx *k = &cx[SRM_CTX_GRAND + 4u * s->klass[ii] + (sc < 3 ? sc : 3)];
                if ((bit = symbol(ctx, SRM_SYM_GRAND, i, p, 1, k)) < 0) return SRM_OK;
                if (!bit) {
                    lis[w++] = e;
                    continue;
                }
                for (c = c0; c < c0 + nc; ++c)
                    if (s->num_children[c]) lis[nlis++] = tree | c;
            }
        }
        /* Compact: the kept entries are at [0, w), appended ones were moved
         * down as they were visited. */
        nlis = w;
        symbol(ctx, SRM_SYM_PASS_END, 0, p, 0, 0);
        /* Refinement pass: coefficients significant before this plane, each
         * with its next direction bit per axis while it has fewer than all
         * (both or neither). */
        for (r = 0; r < refine; ++r) {
            const uint32_t i = lsp[r];
            srm_coef *c = COEF(f, coef, i);
            const uint32_t first = (c->mag >> (p + 1)) == 1u;
            srm_ctx *k = &cx[SRM_CTX_REFINE + 2u * SHAPE(f, i)->klass[SRM_NODE_INDEX(i)] + first];
            if ((bit = symbol(ctx, SRM_SYM_REFINE, i, p, 1, k)) < 0) return SRM_OK;
            c->mag |= (uint32_t)bit << p;
            c->plane = (uint8_t)p;
            if (c->bits < c->full) {
                int32_t x, y;
                if ((x = symbol(ctx, SRM_SYM_DIR_X, i, p, 1, 0)) < 0) return SRM_OK;
                if ((y = symbol(ctx, SRM_SYM_DIR_Y, i, p, 1, 0)) < 0) return SRM_OK;
                c->cx = (uint16_t)(c->cx << 1 | (uint32_t)x);
                c->cy = (uint16_t)(c->cy << 1 | (uint32_t)y);
                ++c->bits;
            }
        }
        symbol(ctx, SRM_SYM_PASS_END, 1, p, 0, 0);
    }
    return SRM_OK;
}

srm_error srm_spiht_run(const srm_forest *f, uint32_t max_dir_bits, const srm_spiht_io *io, srm_coef *coef,
                        void *scratch)
{
    return spiht(f, max_dir_bits, io->symbol, io->ctx, coef, scratch);
}

srm_error srm_spiht_decode(const srm_forest *f, uint32_t max_dir_bits, const srm_piece *pieces,
                           uint32_t num_pieces, srm_coef *coef, void *scratch)
{
    srm_rc rc;
    srm_rc_init_pieces(&rc, pieces, num_pieces, 1);
    return spiht(f, max_dir_bits, read_symbol, &rc, coef, scratch);
}
