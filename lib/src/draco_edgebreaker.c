/*
 * draco_edgebreaker.c - edgebreaker connectivity (see draco_edgebreaker.h).
 *
 * The decoder replays the encoder's symbols backwards: every symbol adds one
 * face to the active edge on top of a stack of open edges (C closes a fan,
 * L and R extend it with one new vertex, S joins two open edges and merges
 * two vertices, E opens a new piece with three new vertices). Then every
 * edge still on the stack gets a start face, interior or a boundary, and the
 * vertices merged away by S are removed by moving the last vertices into
 * their numbers. Section numbers refer to spec/base-mesh.md.
 */
#include <string.h>

#include "draco_bits.h"
#include "draco_edgebreaker.h"
#include "symbols.h"

/* Symbol codes as the standard traversal's bits spell them (9.4). */
enum { SYM_C = 0, SYM_S = 1, SYM_L = 3, SYM_R = 5, SYM_E = 7 };

#define NUM_CONTEXTS 6 /* valences 2..7 */
#define MIN_VALENCE 2u
#define MAX_VALENCE 7u

srm_error srm_eb_read_counts(srm_rd *r, srm_draco_info *info)
{
    uint8_t traversal, num_attribute_data;
    uint32_t n;
    srm_error e;
    if ((e = srm_rd_u8(r, &traversal)) != SRM_OK) return e;
    if (traversal == SRM_EB_TRAVERSAL_PREDICTIVE) return SRM_E_DRACO_METHOD;
    if (traversal != SRM_EB_TRAVERSAL_STANDARD && traversal != SRM_EB_TRAVERSAL_VALENCE)
        return SRM_E_CORRUPT;
    info->traversal = traversal;
    if ((e = srm_rd_var32(r, &info->num_encoded_vertices)) != SRM_OK) return e;
    if ((e = srm_rd_var32(r, &info->num_faces)) != SRM_OK) return e;
    if (info->num_faces > 0xFFFFFFFFu / 3) return SRM_E_CORRUPT;
    if ((e = srm_rd_u8(r, &num_attribute_data)) != SRM_OK) return e;
    /* Connectivity of a second attribute (seams): more than one attribute. */
    if (num_attribute_data != 0) return SRM_E_DRACO_ATTRIBUTES;
    if ((e = srm_rd_var32(r, &info->num_symbols)) != SRM_OK) return e;
    /* Each symbol makes one face, each start face one more; a start face
     * needs at least three symbols around it. */
    if (info->num_symbols > info->num_faces) return SRM_E_CORRUPT;
    if (info->num_faces - info->num_symbols > info->num_symbols / 3) return SRM_E_CORRUPT;
    if ((e = srm_rd_var32(r, &info->num_split_symbols)) != SRM_OK) return e;
    if (info->num_split_symbols > info->num_symbols) return SRM_E_CORRUPT;
    /* Every vertex lies on a face. */
    if (info->num_encoded_vertices > 3u * info->num_faces) return SRM_E_CORRUPT;
    if ((e = srm_rd_var32(r, &n)) != SRM_OK) return e;
    if (n > info->num_faces) return SRM_E_CORRUPT;
    info->num_topology_splits = n;
    info->num_points = info->num_encoded_vertices; /* until decoded */
    return SRM_OK;
}

uint32_t srm_eb_max_vertices(const srm_draco_info *info)
{
    const uint64_t n = (uint64_t)info->num_encoded_vertices + info->num_split_symbols;
    const uint64_t cap = 3u * (uint64_t)info->num_faces;
    return (uint32_t)(n < cap ? n : cap);
}

size_t srm_eb_connectivity_workspace_size(const srm_draco_info *info)
{
    const size_t f = info->num_faces, v = srm_eb_max_vertices(info), s = info->num_symbols;
    size_t n = srm_ws_array(3 * f, sizeof(uint32_t));              /* opp */
    n = srm_ws_add(n, srm_ws_array(v, sizeof(uint32_t)));          /* vc */
    n = srm_ws_add(n, srm_ws_array(s, sizeof(uint32_t)));          /* active stack */
    n = srm_ws_add(n, srm_ws_array(s, sizeof(uint32_t)));          /* split corners */
    n = srm_ws_add(n, srm_ws_array(s, sizeof(uint32_t)));          /* merged vertices */
    n = srm_ws_add(n, srm_ws_array(info->num_topology_splits, 2 * sizeof(uint32_t) + 1));
    if (info->traversal == SRM_EB_TRAVERSAL_VALENCE) {
        n = srm_ws_add(n, srm_ws_array(v, sizeof(uint32_t)));      /* valences */
        n = srm_ws_add(n, srm_ws_array(s, sizeof(uint32_t)));      /* context symbols */
        n = srm_ws_add(n, srm_symbols_workspace_size(info->num_symbols));
    }
    return n;
}

/* ---- symbol sources --------------------------------------------------- */

typedef struct valence_state {
    uint32_t *valence;             /* per vertex */
    const uint32_t *symbols;       /* the contexts, one after the other */
    uint32_t first[NUM_CONTEXTS];  /* where each context starts in symbols */
    uint32_t left[NUM_CONTEXTS];   /* symbols not yet used, read from the back */
    uint32_t last_symbol;
    int context;                   /* -1 before the first symbol */
} valence_state;

typedef struct eb_decoder {
    srm_corners *ct;
    srm_draco_info *info;
    srm_bits bits;                 /* standard traversal */
    valence_state val;             /* valence traversal */
    int valence;
    srm_rabs start_faces;
    uint32_t *stack;               /* active corners */
    uint32_t depth;
    uint32_t *split_corner;        /* by decoder symbol id */
    uint32_t *split_source, *split_symbol;
    uint8_t *split_edge;
    uint32_t splits_left;
    uint32_t *merged;              /* vertices merged away by S */
    uint32_t num_merged;
    uint32_t num_faces;            /* faces made so far */
} eb_decoder;

static const uint32_t valence_symbol[5] = {SYM_C, SYM_S, SYM_L, SYM_R, SYM_E};

static srm_error next_symbol(eb_decoder *d, uint32_t *sym)
{
    srm_error e;
    if (!d->valence) {
        uint32_t b, suffix;
        if ((e = srm_bits_read(&d->bits, 1, &b)) != SRM_OK) return e;
        if (b == SYM_C) {
            *sym = SYM_C;
            return SRM_OK;
        }
        if ((e = srm_bits_read(&d->bits, 2, &suffix)) != SRM_OK) return e;
        *sym = 1u | (suffix << 1);
        return SRM_OK;
    }
    if (d->val.context < 0) {
        *sym = SYM_E; /* the first symbol decoded (the encoder's last) */
    } else {
        const int k = d->val.context;
        uint32_t id;
        if (d->val.left[k] == 0) return SRM_E_CORRUPT;
        id = d->val.symbols[d->val.first[k] + --d->val.left[k]];
        if (id > 4) return SRM_E_CORRUPT;
        *sym = valence_symbol[id];
    }
    d->val.last_symbol = *sym;
    return SRM_OK;
}

static srm_error add_valence(valence_state *v, const srm_corners *ct, uint32_t vertex, uint32_t n)
{
    if (vertex >= ct->num_vertices) return SRM_E_CORRUPT;
    v->valence[vertex] += n;
    return SRM_OK;
}

/* The valence traversal picks the context of the next symbol from the
 * valence so far of the vertex after the new active corner (9.5). */
static srm_error active_corner_reached(eb_decoder *d, uint32_t corner)
{
    const srm_corners *ct = d->ct;
    const uint32_t v0 = srm_ct_vertex(ct, corner), v1 = srm_ct_vertex(ct, srm_ct_next(corner));
    const uint32_t v2 = srm_ct_vertex(ct, srm_ct_prev(corner));
    uint32_t a = 0, b = 0, c = 0, val;
    srm_error e;
    if (!d->valence) return SRM_OK;
    switch (d->val.last_symbol) {
    case SYM_C: case SYM_S: b = 1; c = 1; break;
    case SYM_R: a = 1; b = 1; c = 2; break;
    case SYM_L: a = 1; b = 2; c = 1; break;
    default: a = 2; b = 2; c = 2; break; /* E */
    }
    if ((e = add_valence(&d->val, ct, v0, a)) != SRM_OK) return e;
    if ((e = add_valence(&d->val, ct, v1, b)) != SRM_OK) return e;
    if ((e = add_valence(&d->val, ct, v2, c)) != SRM_OK) return e;
    val = d->val.valence[v1];
    val = val < MIN_VALENCE ? MIN_VALENCE : val > MAX_VALENCE ? MAX_VALENCE : val;
    d->val.context = (int)(val - MIN_VALENCE);
    return SRM_OK;
}

/* ---- the corner table ---------------------------------------------------- */

static void set_opposite(srm_corners *ct, uint32_t a, uint32_t b)
{
    if (a < ct->num_corners) ct->opp[a] = b;
    if (b < ct->num_corners) ct->opp[b] = a;
}

static void set_vertex(srm_corners *ct, uint32_t c, uint32_t v) { ct->c2v[c] = v; }

static void set_left_most(srm_corners *ct, uint32_t v, uint32_t c)
{
    if (v < ct->num_vertices) ct->vc[v] = c;
}

static srm_error new_vertex(srm_corners *ct, uint32_t *v)
{
    /* Vertices only grow during the symbols, so going past the most the
     * stream announces is an error now as it would be at the end. */
    if (ct->num_vertices >= ct->max_vertices) return SRM_E_CORRUPT;
    ct->vc[ct->num_vertices] = SRM_NONE;
    *v = ct->num_vertices++;
    return SRM_OK;
}

/* ---- the symbols (9.6) ------------------------------------------------- */

static srm_error symbol_c(eb_decoder *d, uint32_t corner)
{
    srm_corners *ct = d->ct;
    uint32_t a, x, b, va_prev;
    if (d->depth == 0) return SRM_E_CORRUPT;
    a = d->stack[d->depth - 1];
    x = srm_ct_vertex(ct, srm_ct_next(a));
    b = srm_ct_next(srm_ct_left_most(ct, x));
    set_opposite(ct, a, corner + 1);
    set_opposite(ct, b, corner + 2);
    set_vertex(ct, corner, x);
    set_vertex(ct, corner + 1, srm_ct_vertex(ct, srm_ct_next(b)));
    va_prev = srm_ct_vertex(ct, srm_ct_prev(a));
    set_vertex(ct, corner + 2, va_prev);
    set_left_most(ct, va_prev, corner + 2);
    d->stack[d->depth - 1] = corner;
    return SRM_OK;
}

static srm_error symbol_lr(eb_decoder *d, uint32_t corner, uint32_t sym)
{
    srm_corners *ct = d->ct;
    uint32_t a, opp, l, r, v, vr;
    srm_error e;
    if (d->depth == 0) return SRM_E_CORRUPT;
    a = d->stack[d->depth - 1];
    if (sym == SYM_R) {
        opp = corner + 2; l = corner + 1; r = corner;
    } else {
        opp = corner + 1; l = corner; r = corner + 2;
    }
    set_opposite(ct, opp, a);
    if ((e = new_vertex(ct, &v)) != SRM_OK) return e;
    set_vertex(ct, opp, v);
    set_left_most(ct, v, opp);
    vr = srm_ct_vertex(ct, srm_ct_prev(a));
    set_vertex(ct, r, vr);
    set_left_most(ct, vr, r);
    set_vertex(ct, l, srm_ct_vertex(ct, srm_ct_next(a)));
    d->stack[d->depth - 1] = corner;
    return SRM_OK;
}

static srm_error symbol_s(eb_decoder *d, uint32_t corner, uint32_t symbol_id)
{
    srm_corners *ct = d->ct;
    uint32_t a, b, p, vb_prev, n, vn, steps;
    if (d->depth == 0) return SRM_E_CORRUPT;
    b = d->stack[--d->depth];
    /* The other edge is either the one below on the stack or the one a
     * topology split left for this symbol. */
    if (d->split_corner[symbol_id] != SRM_NONE) d->stack[d->depth++] = d->split_corner[symbol_id];
    if (d->depth == 0) return SRM_E_CORRUPT;
    a = d->stack[d->depth - 1];
    set_opposite(ct, a, corner + 2);
    set_opposite(ct, b, corner + 1);
    p = srm_ct_vertex(ct, srm_ct_prev(a));
    set_vertex(ct, corner, p);
    set_vertex(ct, corner + 1, srm_ct_vertex(ct, srm_ct_next(a)));
    vb_prev = srm_ct_vertex(ct, srm_ct_prev(b));
    set_vertex(ct, corner + 2, vb_prev);
    set_left_most(ct, vb_prev, corner + 2);
    n = srm_ct_next(b);
    vn = srm_ct_vertex(ct, n);
    if (d->valence && p < ct->num_vertices && vn < ct->num_vertices)
        d->val.valence[p] += d->val.valence[vn];
    set_left_most(ct, p, srm_ct_left_most(ct, vn));
    /* Every corner of n, going left, now belongs to p. */
    for (steps = 0; n != SRM_NONE; ++steps) {
        if (steps >= ct->num_corners) return SRM_E_CORRUPT;
        set_vertex(ct, n, p);
        n = srm_ct_swing_left(ct, n);
    }
    set_left_most(ct, vn, SRM_NONE);
    d->merged[d->num_merged++] = vn;
    d->stack[d->depth - 1] = corner;
    return SRM_OK;
}

static srm_error symbol_e(eb_decoder *d, uint32_t corner)
{
    srm_corners *ct = d->ct;
    uint32_t v[3], i;
    srm_error e;
    for (i = 0; i < 3; ++i) {
        if ((e = new_vertex(ct, &v[i])) != SRM_OK) return e;
        set_vertex(ct, corner + i, v[i]);
        set_left_most(ct, v[i], corner + i);
    }
    d->stack[d->depth++] = corner;
    return SRM_OK;
}

/* After an L, R or E: the split events whose source is this symbol leave an
 * edge of the new face for a later S (9.3). */
static srm_error topology_splits(eb_decoder *d, uint32_t symbol_id)
{
    const uint32_t encoder_id = d->info->num_symbols - symbol_id - 1u;
    while (d->splits_left > 0) {
        const uint32_t k = d->splits_left - 1;
        uint32_t top, corner;
        if (d->split_source[k] > encoder_id) return SRM_E_CORRUPT; /* an event was missed */
        if (d->split_source[k] != encoder_id) break;
        top = d->stack[d->depth - 1];
        corner = d->split_edge[k] ? srm_ct_next(top) : srm_ct_prev(top);
        d->split_corner[d->info->num_symbols - d->split_symbol[k] - 1u] = corner;
        d->splits_left = k;
    }
    return SRM_OK;
}

/* A start face closes the piece around an edge left on the stack (9.6). */
static srm_error start_face(eb_decoder *d, uint32_t corner)
{
    srm_corners *ct = d->ct;
    uint32_t interior, b, c, vn, vx, vp, nc;
    srm_error e;
    if ((e = srm_rabs_read(&d->start_faces, &interior)) != SRM_OK) return e;
    if (!interior) return SRM_OK; /* the piece starts on a boundary */
    if (d->num_faces >= d->info->num_faces) return SRM_E_CORRUPT;
    vn = srm_ct_vertex(ct, srm_ct_next(corner));
    b = srm_ct_next(srm_ct_left_most(ct, vn));
    vx = srm_ct_vertex(ct, srm_ct_next(b));
    c = srm_ct_next(srm_ct_left_most(ct, vx));
    vp = srm_ct_vertex(ct, srm_ct_next(c));
    nc = 3u * d->num_faces++;
    set_opposite(ct, nc, corner);
    set_opposite(ct, nc + 1, b);
    set_opposite(ct, nc + 2, c);
    set_vertex(ct, nc, vx);
    set_vertex(ct, nc + 1, vp);
    set_vertex(ct, nc + 2, vn);
    return SRM_OK;
}

/* Vertices merged away leave holes in the numbering: the last vertices in
 * use move into them, in the order of the merges (9.6). */
static srm_error remove_merged(eb_decoder *d, uint32_t *count)
{
    srm_corners *ct = d->ct;
    uint32_t n = ct->num_vertices, i;
    for (i = 0; i < d->num_merged; ++i) {
        const uint32_t hole = d->merged[i];
        uint32_t src, start, c, steps = 0;
        int left = 1;
        if (n == 0) return SRM_E_CORRUPT;
        src = n - 1;
        while (srm_ct_left_most(ct, src) == SRM_NONE) {
            if (--n == 0) return SRM_E_CORRUPT;
            src = n - 1;
        }
        if (src < hole) continue;
        /* Every corner of src, left from its left-most one, then right. */
        start = c = srm_ct_left_most(ct, src);
        while (c != SRM_NONE) {
            if (++steps > ct->num_corners) return SRM_E_CORRUPT;
            set_vertex(ct, c, hole);
            if (left) {
                c = srm_ct_swing_left(ct, c);
                if (c == SRM_NONE) {
                    c = srm_ct_swing_right(ct, start);
                    left = 0;
                } else if (c == start) {
                    c = SRM_NONE;
                }
            } else {
                c = srm_ct_swing_right(ct, c);
            }
        }
        set_left_most(ct, hole, start);
        set_left_most(ct, src, SRM_NONE);
        --n;
    }
    *count = n;
    return SRM_OK;
}

/* 9.3: topology split events. */
static srm_error read_splits(srm_rd *r, eb_decoder *d)
{
    const uint32_t n = d->info->num_topology_splits;
    uint32_t i, last = 0;
    srm_bits bits;
    srm_error e;
    for (i = 0; i < n; ++i) {
        uint32_t delta, back;
        if ((e = srm_rd_var32(r, &delta)) != SRM_OK) return e;
        if (delta >= d->info->num_symbols - last) return SRM_E_CORRUPT;
        d->split_source[i] = last + delta;
        if ((e = srm_rd_var32(r, &back)) != SRM_OK) return e;
        if (back > d->split_source[i]) return SRM_E_CORRUPT;
        d->split_symbol[i] = d->split_source[i] - back;
        last = d->split_source[i];
    }
    if (n == 0) return SRM_OK;
    srm_bits_init(&bits, srm_rd_ptr(r), srm_rd_left(r));
    for (i = 0; i < n; ++i) {
        uint32_t edge;
        if (srm_bits_read(&bits, 1, &edge) != SRM_OK) return SRM_E_TRUNCATED;
        d->split_edge[i] = (uint8_t)edge;
    }
    d->splits_left = n;
    return srm_rd_skip(r, srm_bits_bytes(&bits));
}

/* 9.4 and 9.5: the symbols and start-face bits of either traversal. */
static srm_error read_traversal(srm_rd *r, eb_decoder *d, srm_arena *ws)
{
    srm_error e;
    if (!d->valence) {
        uint64_t size;
        if ((e = srm_rd_var64(r, &size)) != SRM_OK) return e;
        if (size > srm_rd_left(r)) return SRM_E_TRUNCATED;
        srm_bits_init(&d->bits, srm_rd_ptr(r), (size_t)size);
        if ((e = srm_rd_skip(r, (size_t)size)) != SRM_OK) return e;
        return srm_rabs_start(r, &d->start_faces);
    }
    if ((e = srm_rabs_start(r, &d->start_faces)) != SRM_OK) return e;
    {
        uint32_t *symbols = (uint32_t *)srm_arena_alloc(ws, (size_t)d->info->num_symbols * sizeof(uint32_t));
        uint32_t k, total = 0;
        if (!symbols) return SRM_E_WORKSPACE_TOO_SMALL;
        for (k = 0; k < NUM_CONTEXTS; ++k) {
            uint32_t n;
            uint8_t coding;
            if ((e = srm_rd_var32(r, &n)) != SRM_OK) return e;
            if (n > d->info->num_faces) return SRM_E_CORRUPT;
            /* An encoder writes one symbol for every symbol but the first. */
            if (n > d->info->num_symbols - total) return SRM_E_LIMIT;
            d->val.first[k] = total;
            d->val.left[k] = n;
            if ((e = srm_symbols_decode(r, n, 1, symbols + total, ws, &coding)) != SRM_OK) return e;
            if (d->info->index_coding == SRM_DRACO_CODING_NONE) d->info->index_coding = coding;
            total += n;
        }
        d->val.symbols = symbols;
        d->val.context = -1;
    }
    return SRM_OK;
}

srm_error srm_eb_decode_connectivity(srm_rd *r, srm_draco_info *info, srm_corners *ct,
                                     srm_arena *ws)
{
    const uint32_t num_corners = 3u * info->num_faces, s = info->num_symbols;
    eb_decoder d;
    uint32_t i, count;
    srm_error e;
    memset(&d, 0, sizeof d);
    d.ct = ct;
    d.info = info;
    info->index_coding = SRM_DRACO_CODING_NONE;
    d.valence = info->traversal == SRM_EB_TRAVERSAL_VALENCE;
    ct->num_corners = num_corners;
    ct->num_vertices = 0;
    ct->max_vertices = srm_eb_max_vertices(info);
    ct->opp = (uint32_t *)srm_arena_alloc(ws, (size_t)num_corners * sizeof(uint32_t));
    ct->vc = (uint32_t *)srm_arena_alloc(ws, (size_t)ct->max_vertices * sizeof(uint32_t));
    d.stack = (uint32_t *)srm_arena_alloc(ws, (size_t)s * sizeof(uint32_t));
    d.split_corner = (uint32_t *)srm_arena_alloc(ws, (size_t)s * sizeof(uint32_t));
    d.merged = (uint32_t *)srm_arena_alloc(ws, (size_t)s * sizeof(uint32_t));
    d.split_source = (uint32_t *)srm_arena_alloc(ws, (size_t)info->num_topology_splits * (2 * sizeof(uint32_t) + 1));
    if (!ct->opp || !ct->vc || !d.stack || !d.split_corner || !d.merged || !d.split_source)
        return SRM_E_WORKSPACE_TOO_SMALL;
    d.split_symbol = d.split_source + info->num_topology_splits;
    d.split_edge = (uint8_t *)(d.split_symbol + info->num_topology_splits);
    memset(ct->c2v, 0xFF, (size_t)num_corners * sizeof(uint32_t));
    memset(ct->opp, 0xFF, (size_t)num_corners * sizeof(uint32_t));
    memset(d.split_corner, 0xFF, (size_t)s * sizeof(uint32_t));
    if (d.valence) {
        d.val.valence = (uint32_t *)srm_arena_alloc(ws, (size_t)ct->max_vertices * sizeof(uint32_t));
        if (!d.val.valence) return SRM_E_WORKSPACE_TOO_SMALL;
        memset(d.val.valence, 0, (size_t)ct->max_vertices * sizeof(uint32_t));
    }
    if ((e = read_splits(r, &d)) != SRM_OK) return e;
    if ((e = read_traversal(r, &d, ws)) != SRM_OK) return e;

    for (i = 0; i < s; ++i) {
        const uint32_t corner = 3u * d.num_faces++;
        uint32_t sym;
        if ((e = next_symbol(&d, &sym)) != SRM_OK) return e;
        switch (sym) {
        case SYM_C: e = symbol_c(&d, corner); break;
        case SYM_L: case SYM_R: e = symbol_lr(&d, corner, sym); break;
        case SYM_S: e = symbol_s(&d, corner, i); break;
        case SYM_E: e = symbol_e(&d, corner); break;
        default: e = SRM_E_CORRUPT; break;
        }
        if (e != SRM_OK) return e;
        if ((e = active_corner_reached(&d, d.stack[d.depth - 1])) != SRM_OK) return e;
        if ((sym == SYM_L || sym == SYM_R || sym == SYM_E) && (e = topology_splits(&d, i)) != SRM_OK)
            return e;
    }
    while (d.depth > 0)
        if ((e = start_face(&d, d.stack[--d.depth])) != SRM_OK) return e;
    if (d.num_faces != info->num_faces) return SRM_E_CORRUPT;
    if ((e = remove_merged(&d, &count)) != SRM_OK) return e;
    for (i = 0; i < num_corners; ++i)
        if (ct->c2v[i] >= count) return SRM_E_CORRUPT;
    ct->num_vertices = count;
    info->num_points = count;
    return SRM_OK;
}
