/* spiht.c - set partitioning in hierarchical trees (see spiht.h). */

#include "spiht.h"

#define TYPE_B 0x80000000u /* LIS entry for L(i) rather than D(i) */

size_t srm_spiht_scratch_size(uint32_t num_trees, uint32_t stride)
{
    /* LIP and LSP hold each node at most once; the LIS can see up to twice
     * the nodes in one pass because removed entries are compacted lazily. */
    return srm_ws_add(srm_ws_array((size_t)num_trees * stride * 4u, sizeof(uint32_t)),
                      srm_ws_array(SRM_SPIHT_CONTEXTS, sizeof(srm_ctx)));
}

int32_t srm_coef_value(const srm_coef *c, uint32_t scale_q16, uint32_t shift)
{
    return srm_coef_value_by(c, scale_q16, 1.0 / (double)scale_q16, shift);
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
 * then runs its passes without a call per step. */
#if defined(__GNUC__)
#define SRM_ALWAYS_INLINE static inline __attribute__((always_inline))
#else
#define SRM_ALWAYS_INLINE static inline
#endif

/* srm_spiht_decode's range decoder, split for the passes' loops: what
 * every decision touches (range, code, the current piece's bytes, a copy
 * of the count of bytes read past the end) in a struct whose address never
 * escapes, so that the compiler keeps it in registers; the rest (the
 * pieces after this one, that count) in the srm_rc it was started as,
 * which only a used-up piece reaches. */
typedef struct fast_rc {
    uint32_t range, code;
    const uint8_t *p, *end;
    uint32_t past; /* rest->past, copied when a used-up piece can change it */
    srm_rc *rest;
} fast_rc;

#if defined(__GNUC__)
#define SRM_NOINLINE __attribute__((noinline))
#else
#define SRM_NOINLINE
#endif

/* The decoder's decisions: inlined into each of the passes' reads in a
 * build for speed, one function in a build for size. */
#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define SRM_HOT static inline __attribute__((always_inline))
#else
#define SRM_HOT static
#endif

/* srm_rc_byte() once the current piece is used up. */
static SRM_NOINLINE uint32_t rest_byte(srm_rc *rest)
{
    rest->p = rest->end;
    return srm_rc_byte(rest);
}

SRM_HOT void fast_normalize(fast_rc *r)
{
    while (r->range < (1u << 24)) {
        uint32_t b;
        if (r->p != r->end) {
            b = *r->p++;
        } else {
            b = rest_byte(r->rest);
            r->p = r->rest->p;
            r->end = r->rest->end;
            r->past = r->rest->past;
        }
        r->range <<= 8;
        r->code = r->code << 8 | b;
    }
}

/* srm_rc_decided() of the code against bound. */
SRM_HOT int fast_decided(const fast_rc *r, uint32_t bound)
{
    const uint32_t past = r->past;
    const uint32_t unknown = past >= 4u ? 0xFFFFFFFFu : (1u << (8u * past)) - 1u;
    return r->code >= bound || bound - r->code > unknown;
}

SRM_HOT int32_t read_fast(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits, srm_ctx *c)
{
    fast_rc *r = (fast_rc *)ctx;
    uint32_t n, v = 0;
    (void)node;
    (void)plane;
    if (kind == SRM_SYM_PASS_END) return 0;
    if (c) {
        const uint32_t bound = (r->range >> SRM_CTX_BITS) * c->p;
        uint32_t bit, mask;
        if (r->past && !fast_decided(r, bound)) return -1;
        if (kind == SRM_SYM_REFINE || kind == SRM_SYM_SIGN) {
            /* About a coin toss, which a branch would miss half the time:
             * masks instead (1: code and range lose bound; 0: range
             * becomes bound). */
            bit = r->code >= bound;
            mask = 0u - bit;
            r->code -= bound & mask;
            r->range = bound + ((r->range - 2u * bound) & mask);
            srm_ctx_update(c, bit);
        } else if (r->code < bound) {
            /* Mostly one way: a branch, whose predicted path leaves the
             * next decision less to wait for than masks would. Each side
             * updates the context with its bit a constant, which leaves
             * one of the update's two terms. */
            r->range = bound;
            bit = 0;
            srm_ctx_update(c, 0);
        } else {
            r->code -= bound;
            r->range -= bound;
            bit = 1;
            srm_ctx_update(c, 1);
        }
        fast_normalize(r);
        return (int32_t)bit;
    }
    n = kind == SRM_SYM_TOP ? 5u : bits;
    while (n--) {
        if (r->past && !fast_decided(r, r->range >> 1)) return -1;
        r->range >>= 1;
        v <<= 1;
        if (r->code >= r->range) {
            r->code -= r->range;
            v |= 1u;
        }
        fast_normalize(r);
    }
    return (int32_t)v;
}

/* The same reader over a caller's srm_rc (the vector generator and the
 * stream study trace the symbols through it): its hot state moved into a
 * fast_rc for the one symbol and back. */
int32_t srm_spiht_rc_symbol(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits, srm_ctx *c)
{
    srm_rc *rc = (srm_rc *)ctx;
    fast_rc r;
    int32_t v;
    r.range = rc->range;
    r.code = rc->code;
    r.p = rc->p;
    r.end = rc->end;
    r.past = rc->past;
    r.rest = rc;
    v = read_fast(&r, kind, node, plane, bits, c);
    rc->range = r.range;
    rc->code = r.code;
    rc->p = r.p;
    rc->end = r.end;
    return v;
}

typedef int32_t (*symbol_fn)(void *ctx, int kind, uint32_t node, uint32_t plane, uint32_t bits, srm_ctx *c);

/* The forest as the passes read it: every table in a local, so that the
 * compiler need not reload them after each store to a coefficient (byte
 * stores may alias anything reached through a pointer). */
typedef struct forest_view {
    const uint8_t *boundary;
    const uint8_t *klass[2];
    const uint16_t *parent[2];
    const uint32_t *first_child[2];
    const uint8_t *num_children[2];
    srm_coef *coef;
    uint32_t stride;
} forest_view;

SRM_ALWAYS_INLINE void view_init(forest_view *v, const srm_forest *f, srm_coef *coef)
{
    int b;
    v->boundary = f->boundary;
    for (b = 0; b < 2; ++b) {
        v->klass[b] = f->shapes[b]->klass;
        v->parent[b] = f->shapes[b]->parent;
        v->first_child[b] = f->shapes[b]->first_child;
        v->num_children[b] = f->shapes[b]->num_children;
    }
    v->coef = coef;
    v->stride = f->stride;
}

/* Node n's shape (0 or 1) and coefficient. */
#define NODE_SHAPE(v, n) ((v)->boundary[SRM_NODE_TREE(n)])
#define NODE_COEF(v, n) (&(v)->coef[(size_t)SRM_NODE_TREE(n) * (v)->stride + SRM_NODE_INDEX(n)])

/* Node n's parent's coefficient (n not a root), with shape b. */
SRM_ALWAYS_INLINE srm_coef *parent_coef(const forest_view *v, uint32_t b, uint32_t n)
{
    return &v->coef[(size_t)SRM_NODE_TREE(n) * v->stride + v->parent[b][SRM_NODE_INDEX(n)]];
}

/* Reads sign and direction of a node found significant at `plane` (full:
 * its direction bits per axis, srm_direction_bits()), with shape b and
 * parent coefficient pc (null for a root). Returns 0 when the stream ended
 * (the node stays insignificant). */
SRM_ALWAYS_INLINE int make_significant(symbol_fn symbol, void *ctx, const forest_view *v, srm_ctx *cx,
                                       uint32_t node, uint32_t b, srm_coef *pc, uint32_t plane, uint32_t full)
{
    const uint32_t bits = full < SRM_DIR_FIRST_BITS ? full : SRM_DIR_FIRST_BITS;
    srm_coef *c = NODE_COEF(v, node);
    /* By class: 3 (class mod 3), a look-up rather than a division. */
    static const uint8_t sign_base[SRM_KLASSES] = {0, 3, 6, 0, 3, 6, 0, 3, 6, 0, 3, 6, 0, 3, 6, 0, 3, 6, 0, 3, 6, 0, 3, 6};
    /* The parent's sign, if known (section 7.1): 1 + neg when significant,
     * without a branch on it (neg is 0 or 1 then, and masked out by sig,
     * 0, when it holds what the array held). */
    const uint32_t sc = pc ? (uint32_t)pc->sig + ((uint32_t)pc->sig & pc->neg) : 0u;
    srm_ctx *k = &cx[SRM_CTX_SIGN + sign_base[v->klass[b][SRM_NODE_INDEX(node)]] + sc];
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
    if (pc) ++pc->sig_children;
    return 1;
}

/* Sorting pass, 1: the single coefficients still insignificant, each
 * tested at plane p; those found significant move to the LSP. Returns 0
 * when the stream ended. */
SRM_ALWAYS_INLINE int lip_pass(symbol_fn symbol, void *ctx, const forest_view *v, srm_ctx *cx, uint32_t *lip,
                               uint32_t *nlip, uint32_t *lsp, uint32_t *nlsp, uint32_t p, uint32_t full)
{
    uint32_t r, w, n = *nlsp;
    int32_t bit;
    for (r = w = 0; r < *nlip; ++r) {
        const uint32_t i = lip[r], b = NODE_SHAPE(v, i), ii = SRM_NODE_INDEX(i);
        srm_coef *pc = ii ? parent_coef(v, b, i) : 0;
        const uint32_t ps = pc ? 1u + pc->sig : 0u; /* parent state (7.1) */
        if ((bit = symbol(ctx, SRM_SYM_COEF, i, p, 1, &cx[SRM_CTX_LIP + 3u * v->klass[b][ii] + ps])) < 0) break;
        if (bit) {
            if (!make_significant(symbol, ctx, v, cx, i, b, pc, p, full)) break;
            lsp[n++] = i;
        } else {
            lip[w++] = i;
        }
    }
    *nlsp = n;
    if (r < *nlip) return 0;
    *nlip = w;
    return 1;
}

/* One child of a set found significant, with sib its siblings' part of its
 * context: tested, then moved to the LSP or the LIP. Returns 0 when the
 * stream ended. */
SRM_ALWAYS_INLINE int split_child(symbol_fn symbol, void *ctx, const forest_view *v, srm_ctx *cx, uint32_t node,
                                  uint32_t b, srm_coef *pc, uint32_t kbase, uint32_t sib, uint32_t *lip,
                                  uint32_t *nlip, uint32_t *lsp, uint32_t *nlsp, uint32_t p, uint32_t full,
                                  uint32_t *found)
{
    const int32_t bit = symbol(ctx, SRM_SYM_COEF, node, p, 1, &cx[kbase + sib]);
    if (bit < 0) return 0;
    if (bit) {
        if (!make_significant(symbol, ctx, v, cx, node, b, pc, p, full)) return 0;
        lsp[(*nlsp)++] = node;
        ++*found;
    } else {
        lip[(*nlip)++] = node;
    }
    return 1;
}

/* The children of a type-A set found significant: each tested, then moved
 * to the LSP or the LIP. A set has two children or more, so the last two
 * are taken on their own, after a loop over the others, rather than
 * testing every child for the last: the loop then runs 0 to 4 times,
 * the same for most sets of a level, which a predictor learns. The
 * last child of a set with none found yet is likely the one that made the
 * set significant. Returns 0 when the stream ended. */
SRM_ALWAYS_INLINE int split_children(symbol_fn symbol, void *ctx, const forest_view *v, srm_ctx *cx, uint32_t i,
                                     uint32_t b, uint32_t isig, uint32_t *lip, uint32_t *nlip, uint32_t *lsp,
                                     uint32_t *nlsp, uint32_t p, uint32_t full)
{
    const uint32_t tree = i & ~0xFFFFu, ii = SRM_NODE_INDEX(i);
    const uint32_t c0 = v->first_child[b][ii], last = c0 + v->num_children[b][ii] - 1u;
    const uint8_t *klass = v->klass[b];
    const uint32_t base = SRM_CTX_CHILD + 4u * isig;
    srm_coef *pc = NODE_COEF(v, i);
    uint32_t c, found = 0; /* significant children so far */
#if defined(__OPTIMIZE_SIZE__)
    /* A build for size: one child's code, in a loop over all. */
    for (c = c0; c <= last; ++c)
        if (!split_child(symbol, ctx, v, cx, tree | c, b, pc, base + 8u * klass[c],
                         found == 0 && c == last ? 3u : found != 0, lip, nlip, lsp, nlsp, p, full, &found))
            return 0;
    return 1;
#else
    for (c = c0; c + 1u < last; ++c)
        if (!split_child(symbol, ctx, v, cx, tree | c, b, pc, base + 8u * klass[c], found != 0, lip, nlip, lsp,
                         nlsp, p, full, &found))
            return 0;
    if (!split_child(symbol, ctx, v, cx, tree | c, b, pc, base + 8u * klass[c], found != 0, lip, nlip, lsp, nlsp,
                     p, full, &found))
        return 0;
    return split_child(symbol, ctx, v, cx, tree | last, b, pc, base + 8u * klass[last], found == 0 ? 3u : 1u, lip,
                       nlip, lsp, nlsp, p, full, &found);
#endif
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
    forest_view v;
    view_init(&v, f, coef);
    /* What the passes read of a coefficient before it is significant;
     * make_significant() sets the rest. Two bytes a coefficient rather
     * than all sixteen, four coefficients a step in a build for speed. */
    SRM_UNROLL(4) for (t = 0; t < count; ++t) {
        coef[t].sig = 0;
        coef[t].sig_children = 0;
    }
    for (t = 0; t < SRM_SPIHT_CONTEXTS; ++t) srm_ctx_init(&cx[t]);
    if ((top = symbol(ctx, SRM_SYM_TOP, 0, 0, 5, 0)) < 0) return SRM_OK;
    if (top > SRM_MAX_PLANE) return SRM_E_CORRUPT;
    for (t = 0; t < f->num_trees; ++t) lip[nlip++] = SRM_NODE(t, 0);
    for (t = 0; t < f->num_trees; ++t)
        if (v.num_children[v.boundary[t]][0]) lis[nlis++] = SRM_NODE(t, 0);
    for (plane = top; plane >= 0; --plane) {
        const uint32_t p = (uint32_t)plane, refine = nlsp, full = srm_direction_bits(p, max_dir_bits);
        uint32_t r, w;
        int32_t bit;
        if (!lip_pass(symbol, ctx, &v, cx, lip, &nlip, lsp, &nlsp, p, full)) return SRM_OK;
        /* Sorting pass, 2: sets. Entries appended here are visited in this
         * same pass, after the ones already listed. */
        for (r = w = 0; r < nlis; ++r) {
            const uint32_t e = lis[r], i = e & ~TYPE_B, tree = i & ~0xFFFFu;
            const uint32_t b = NODE_SHAPE(&v, i), ii = SRM_NODE_INDEX(i);
            const uint32_t kl = v.klass[b][ii];
            const srm_coef *ic = NODE_COEF(&v, i);
            const uint32_t isig = ic->sig;
            uint32_t c;
            if (!(e & TYPE_B)) {
                srm_ctx *k = &cx[SRM_CTX_DESC + 6u * kl + 3u * isig + (ii != 0)];
                if ((bit = symbol(ctx, SRM_SYM_DESC, i, p, 1, k)) < 0) return SRM_OK;
                if (!bit) {
                    lis[w++] = e;
                    continue;
                }
                if (!split_children(symbol, ctx, &v, cx, i, b, isig, lip, &nlip, lsp, &nlsp, p, full))
                    return SRM_OK;
                /* L(i) is not empty when the children have children. */
                if (v.num_children[b][v.first_child[b][ii]]) lis[nlis++] = i | TYPE_B;
            } else {
                const uint32_t sc = ic->sig_children, c0 = v.first_child[b][ii], nc = v.num_children[b][ii];
                srm_ctx *k = &cx[SRM_CTX_GRAND + 4u * kl + (sc < 3 ? sc : 3)];
                if ((bit = symbol(ctx, SRM_SYM_GRAND, i, p, 1, k)) < 0) return SRM_OK;
                if (!bit) {
                    lis[w++] = e;
                    continue;
                }
                for (c = c0; c < c0 + nc; ++c)
                    if (v.num_children[b][c]) lis[nlis++] = tree | c;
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
            srm_coef *c = NODE_COEF(&v, i);
            const uint32_t first = (c->mag >> (p + 1)) == 1u;
            srm_ctx *k = &cx[SRM_CTX_REFINE + 2u * v.klass[NODE_SHAPE(&v, i)][SRM_NODE_INDEX(i)] + first];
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
    fast_rc r;
    srm_rc_init_pieces(&rc, pieces, num_pieces, 1);
    r.range = rc.range;
    r.code = rc.code;
    r.p = rc.p;
    r.end = rc.end;
    r.past = rc.past;
    r.rest = &rc;
    return spiht(f, max_dir_bits, read_fast, &r, coef, scratch);
}
