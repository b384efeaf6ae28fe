/* tree.c - edge-based tree shapes and their vertices (see tree.h). */
#include "tree.h"

enum { KIND_BOUNDARY = 0, KIND_INTERIOR = 1, KIND_FACE = 2 };

uint32_t srm_shape_count(uint32_t levels, int boundary)
{
    /* Per level: boundary-edge nodes double and each adds one face node;
     * interior-edge nodes double and add two; face nodes make four. */
    uint64_t b = boundary ? 1 : 0, i = boundary ? 0 : 1, f = 0, total = 0;
    uint32_t l;
    for (l = 1; l <= levels; ++l) {
        uint64_t nb, ni, nf;
        total += b + i + f;
        nb = 2 * b;
        ni = 2 * i;
        nf = b + 2 * i + 4 * f;
        b = nb;
        i = ni;
        f = nf;
    }
    return total > 0x7FFFFFFFu ? 0 : (uint32_t)total;
}

size_t srm_shape_workspace_size(uint32_t levels, int boundary)
{
    const uint32_t n = srm_shape_count(levels, boundary);
    size_t w = srm_ws_array(n, sizeof(uint32_t));
    w = srm_ws_add(w, srm_ws_array(n, 1));
    w = srm_ws_add(w, srm_ws_array(n, 1));
    w = srm_ws_add(w, srm_ws_array(n, sizeof(uint16_t)));
    w = srm_ws_add(w, srm_ws_array(n, 1));
    return srm_ws_add(w, srm_ws_array(n, 1)); /* kinds, temporary */
}

srm_error srm_shape_build(srm_shape *s, uint32_t levels, int boundary, srm_arena *ws)
{
    const uint32_t n = srm_shape_count(levels, boundary);
    uint8_t *kind;
    uint32_t i, next = 1, l;
    size_t mark;
    if (levels < 1 || levels > SRM_MAX_LEVELS || n == 0) return SRM_E_LIMIT;
    /* So n <= 21845 (8 levels): parents fit 16 bits. */
    s->levels = levels;
    s->count = n;
    s->vnode = 0;
    s->first_child = (uint32_t *)srm_arena_alloc(ws, (size_t)n * sizeof(uint32_t));
    s->num_children = (uint8_t *)srm_arena_alloc(ws, n);
    s->level = (uint8_t *)srm_arena_alloc(ws, n);
    s->parent = (uint16_t *)srm_arena_alloc(ws, (size_t)n * sizeof(uint16_t));
    s->klass = (uint8_t *)srm_arena_alloc(ws, n);
    mark = srm_arena_mark(ws);
    kind = (uint8_t *)srm_arena_alloc(ws, n);
    if (!s->first_child || !s->num_children || !s->level || !s->parent || !s->klass || !kind)
        return SRM_E_WORKSPACE_TOO_SMALL;
    kind[0] = boundary ? KIND_BOUNDARY : KIND_INTERIOR;
    s->level[0] = 1;
    s->parent[0] = 0;
    for (i = 0; i < n; ++i) {
        const uint8_t k = kind[i];
        uint8_t c, nc = s->level[i] < levels ? (k == KIND_BOUNDARY ? 3 : 4) : 0;
        s->first_child[i] = next;
        s->num_children[i] = nc;
        for (c = 0; c < nc; ++c) {
            /* Halves keep the kind; parallel edges lie inside a face. */
            kind[next] = c < 2 ? k : (uint8_t)KIND_FACE;
            s->level[next] = (uint8_t)(s->level[i] + 1);
            s->parent[next] = (uint16_t)i;
            ++next;
        }
        s->klass[i] = (uint8_t)(3u * (s->level[i] - 1u));
    }
    s->through[0] = 0;
    for (l = 1; l <= SRM_MAX_LEVELS; ++l) {
        uint32_t c = 0;
        for (i = 0; i < n; ++i) c += s->level[i] <= l;
        s->through[l] = c;
    }
    srm_arena_reset(ws, mark);
    return SRM_OK;
}

size_t srm_shape_frame_workspace_size(uint32_t levels, int boundary)
{
    const size_t n = 3 * (size_t)srm_shape_count(levels, boundary);
    size_t w = srm_ws_array(n, sizeof(uint32_t));
    w = srm_ws_add(w, srm_ws_array(n, 1));
    w = srm_ws_add(w, srm_ws_array(n, 1));
    w = srm_ws_add(w, srm_ws_array(n, sizeof(uint16_t)));
    w = srm_ws_add(w, srm_ws_array(n, 1));
    return srm_ws_add(w, srm_ws_array(n, sizeof(uint32_t)));
}

srm_error srm_shape_build_frame(srm_shape *s, const srm_shape *v, srm_arena *ws)
{
    const uint32_t n = 3 * v->count;
    uint32_t j, next = 1, l;
    /* Node numbers have 16 bits in SPIHT's lists (spiht.h): 3 * 21845 nodes
     * at 8 levels is the most there is, and fits. */
    if (v->count == 0 || n > 0x10000u) return SRM_E_LIMIT;
    s->levels = v->levels;
    s->count = n;
    s->first_child = (uint32_t *)srm_arena_alloc(ws, (size_t)n * sizeof(uint32_t));
    s->num_children = (uint8_t *)srm_arena_alloc(ws, n);
    s->level = (uint8_t *)srm_arena_alloc(ws, n);
    s->vnode = (uint32_t *)srm_arena_alloc(ws, (size_t)n * sizeof(uint32_t));
    s->parent = (uint16_t *)srm_arena_alloc(ws, (size_t)n * sizeof(uint16_t));
    s->klass = (uint8_t *)srm_arena_alloc(ws, n);
    if (!s->first_child || !s->num_children || !s->level || !s->vnode || !s->parent || !s->klass)
        return SRM_E_WORKSPACE_TOO_SMALL;
    s->vnode[0] = 0;
    s->parent[0] = 0;
    for (j = 0; j < n; ++j) {
        const uint32_t i = s->vnode[j] >> 2, first = next;
        uint32_t c;
        s->level[j] = v->level[i];
        s->klass[j] = (uint8_t)(3u * (v->level[i] - 1u) + ((s->vnode[j] & 3u) != 0));
        s->first_child[j] = next;
        s->num_children[j] = 0;
        if (s->vnode[j] & 3u) continue;
        /* Children with children first: SPIHT asks the first child whether
         * a node has grandchildren (section 7). */
        for (c = v->first_child[i]; c < v->first_child[i] + v->num_children[i]; ++c) s->vnode[next++] = c << 2;
        s->vnode[next++] = i << 2 | 1u;
        s->vnode[next++] = i << 2 | 2u;
        s->num_children[j] = (uint8_t)(2 + v->num_children[i]);
        for (c = first; c < next; ++c) s->parent[c] = (uint16_t)j;
    }
    /* Nodes of level <= l, though not the first ones: the vertex shape's
     * through[] says which vertex nodes an output level has. */
    for (l = 0; l <= SRM_MAX_LEVELS; ++l) s->through[l] = 3 * v->through[l];
    return SRM_OK;
}

/* Set in a walked edge's face number for an edge on the base edge (the
 * root, and the halves of such edges): its midpoint is a point of the base
 * edge. Every other node's midpoint lies inside a face (inside a lattice
 * triangle of it), so the walk numbers each from what it is, without a
 * test of its weights (face numbers are below 2^31: srm_topo_build). */
#define ON_EDGE 0x80000000u

/* An edge of the walk: one end and half the vector to the other, in the
 * end's frame (its face holds the edge's left triangle). The midpoint is
 * then one addition away, and the children's halves one halving. */
typedef struct tedge {
    srm_pt p;
    int32_t h[3];
} tedge;

static void set_edge(tedge *e, uint32_t f, int32_t p0, int32_t p1, int32_t p2, int32_t h0, int32_t h1, int32_t h2)
{
    e->p.f = f;
    e->p.b[0] = p0;
    e->p.b[1] = p1;
    e->p.b[2] = p2;
    e->h[0] = h0;
    e->h[1] = h1;
    e->h[2] = h2;
}

size_t srm_tree_scratch_size(const srm_shape *s, uint32_t out_level)
{
    return srm_ws_array(s->through[out_level], sizeof(tedge));
}

/* A walk's numbering (srm_face_vid()'s): of the points inside a face, and
 * of the base edge's (from the weight at the edge's head, corner j + 1:
 * the edge is numbered from its first half-edge, 3 f0 + j). In a local,
 * which the stores to vids cannot alias. */
typedef struct walk {
    uint32_t n, j, first_inner, inner, edge_first;
} walk;

/* The vertex of a node's midpoint m: the base edge's point (on) or the
 * face's, by a mask (the face's number is meaningless, and unused, for a
 * point on the edge). */
static inline uint32_t node_vid(const walk *w, uint32_t f, uint32_t on, int32_t m0, int32_t m1, int32_t m2)
{
    const int32_t mh = w->j == 0 ? m1 : w->j == 1 ? m2 : m0;
    const uint32_t vin = srm_inner_vid(w->first_inner + f * w->inner, w->n, (uint32_t)m1, (uint32_t)m2);
    return vin ^ ((vin ^ (w->edge_first + (uint32_t)mh)) & (0u - (on >> 31)));
}

/* Node k, the edge from p by 2 h: its vertex, and its edge queued when the
 * walk goes on to its children. */
static inline void walk_child(const walk *w, tedge *q, uint32_t *vids, uint32_t k, int queue, uint32_t f, uint32_t on,
                              int32_t p0, int32_t p1, int32_t p2, int32_t h0, int32_t h1, int32_t h2)
{
    vids[k] = node_vid(w, f, on, p0 + h0, p1 + h1, p2 + h2);
    if (queue) set_edge(&q[k], f | on, p0, p1, p2, h0, h1, h2);
}

void srm_tree_vids(const srm_topo *t, uint32_t tree, const srm_shape *s, uint32_t out_level,
                   void *scratch, uint32_t *vids)
{
    const uint32_t n = 1u << out_level, count = s->through[out_level];
    /* Nodes whose children the walk numbers: those above the output
     * level, the first ones breadth first. Each numbers its children as it
     * makes them, and queues only those with children of their own. */
    const uint32_t parents = out_level ? s->through[out_level - 1] : 0;
    const uint32_t h = t->edge_he[tree], j = h % 3;
    const uint8_t *level = s->level, *num_children = s->num_children;
    tedge *q = (tedge *)scratch;
    uint32_t i, tail = 1;
    walk w;
    w.n = n;
    w.j = j;
    w.first_inner = srm_face_first(t, n, 0);
    w.inner = (n - 1) * (n - 2) / 2;
    w.edge_first = t->num_vertices + tree * (n - 1) - 1;
    if (count == 0) return;
    /* The root: base edge `tree` in the frame of its first half-edge's face,
     * which lies on the left of the edge's direction, from corner j to
     * corner j + 1. */
    q[0].p.f = h / 3 | ON_EDGE;
    q[0].p.b[0] = q[0].p.b[1] = q[0].p.b[2] = 0;
    q[0].h[0] = q[0].h[1] = q[0].h[2] = 0;
    q[0].p.b[j] = (int32_t)n;
    q[0].h[j] = -(int32_t)(n / 2);
    q[0].h[(j + 1) % 3] = (int32_t)(n / 2);
    vids[0] = node_vid(&w, h / 3, ON_EDGE, q[0].p.b[0] + q[0].h[0], q[0].p.b[1] + q[0].h[1], q[0].p.b[2] + q[0].h[2]);
    for (i = 0; i < parents; ++i) {
        /* The edge in locals: the children are written through q, which
         * the compiler cannot tell from q[i]. */
        const uint32_t on = q[i].p.f & ON_EDGE, f = q[i].p.f & ~ON_EDGE;
        const int32_t p0 = q[i].p.b[0], p1 = q[i].p.b[1], p2 = q[i].p.b[2];
        const int32_t h0 = q[i].h[0], h1 = q[i].h[1], h2 = q[i].h[2];
        const int32_t m0 = p0 + h0, m1 = p1 + h1, m2 = p2 + h2;
        const int queue = level[i] + 1u < out_level;
        int32_t g0, g1, g2; /* the children's half edges: a node with children has an even h */
        if (num_children[i] == 0) continue;
        g0 = h0 / 2;
        g1 = h1 / 2;
        g2 = h2 / 2;
        /* Halves. */
        walk_child(&w, q, vids, tail++, queue, f, on, p0, p1, p2, g0, g1, g2);
        walk_child(&w, q, vids, tail++, queue, f, on, m0, m1, m2, g0, g1, g2);
        /* Parallel edges: in the triangle (p, q, a) on the left, from the
         * midpoint of p-a to that of q-a, a half-length edge in the same
         * direction; then the same on the right, which for an edge on a base
         * edge lies in the next face. The step from p to the first is the
         * half edge turned 60 degrees counter-clockwise, (-h1, -h2, -h0)
         * (R_d to R_(d+1)), or clockwise, (-h2, -h0, -h1). */
        walk_child(&w, q, vids, tail++, queue, f, 0, p0 - h1, p1 - h2, p2 - h0, g0, g1, g2);
        if (num_children[i] == 4) {
            srm_pt a, b;
            a.f = b.f = f;
            a.b[0] = p0 - h2;
            a.b[1] = p1 - h0;
            a.b[2] = p2 - h1;
            b.b[0] = a.b[0] + h0;
            b.b[1] = a.b[1] + h1;
            b.b[2] = a.b[2] + h2;
            /* Only a point with a negative weight needs bringing across;
             * the half edge is then taken again in the frame it came to. */
            if (a.b[0] < 0 || a.b[1] < 0 || a.b[2] < 0 || b.b[0] < 0 || b.b[1] < 0 || b.b[2] < 0) {
                if (a.b[0] < 0 || a.b[1] < 0 || a.b[2] < 0) srm_pt_normalize(t, &a);
                if (b.b[0] < 0 || b.b[1] < 0 || b.b[2] < 0) srm_pt_normalize(t, &b);
                walk_child(&w, q, vids, tail++, queue, a.f, 0, a.b[0], a.b[1], a.b[2], (b.b[0] - a.b[0]) / 2,
                           (b.b[1] - a.b[1]) / 2, (b.b[2] - a.b[2]) / 2);
            } else {
                walk_child(&w, q, vids, tail++, queue, f, 0, a.b[0], a.b[1], a.b[2], g0, g1, g2);
            }
        }
    }
}
