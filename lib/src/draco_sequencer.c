/*
 * draco_sequencer.c - attribute traversals (see draco_sequencer.h).
 *
 * Both start a walk at corner 0 of every face not yet visited and report
 * each vertex the first time they meet it, with the corner they met it at.
 * The depth-first walk turns right around new interior vertices and keeps a
 * stack of corners where it could go both ways; the prediction-degree walk
 * keeps three stacks and prefers faces whose tip is already known or known
 * from more than one side, so that more vertices get a full parallelogram.
 */
#include <string.h>

#include "draco_sequencer.h"

typedef struct walk {
    const srm_corners *ct;
    uint8_t *face_seen, *vertex_seen;
    srm_sequence *seq;
    uint32_t num_faces;
} walk;

static int face_seen(const walk *w, uint32_t corner)
{
    return corner == SRM_NONE || w->face_seen[corner / 3u];
}

/* Reports v, reached at corner, if it is new. */
static srm_error visit(walk *w, uint32_t v, uint32_t corner)
{
    if (v >= w->ct->num_vertices) return SRM_E_CORRUPT;
    if (w->vertex_seen[v]) return SRM_OK;
    w->vertex_seen[v] = 1;
    w->seq->v2d[v] = w->seq->num_values;
    w->seq->d2c[w->seq->num_values++] = corner;
    return SRM_OK;
}

/* ---- depth first ------------------------------------------------------- */

static srm_error depth_first(walk *w, uint32_t start, uint32_t *stack)
{
    const srm_corners *ct = w->ct;
    uint32_t depth = 0, steps = 0;
    srm_error e;
    if (face_seen(w, start)) return SRM_OK;
    stack[depth++] = start;
    if (srm_ct_vertex(ct, srm_ct_next(start)) == SRM_NONE || srm_ct_vertex(ct, srm_ct_prev(start)) == SRM_NONE)
        return SRM_E_CORRUPT;
    if ((e = visit(w, srm_ct_vertex(ct, srm_ct_next(start)), srm_ct_next(start))) != SRM_OK) return e;
    if ((e = visit(w, srm_ct_vertex(ct, srm_ct_prev(start)), srm_ct_prev(start))) != SRM_OK) return e;
    while (depth > 0) {
        uint32_t c = stack[depth - 1];
        if (face_seen(w, c)) {
            --depth;
            continue;
        }
        for (;;) {
            uint32_t v, right, left;
            /* Each pass marks a face or a vertex: bounded by both counts. */
            if (++steps > w->num_faces + ct->num_vertices + 1u) return SRM_E_CORRUPT;
            if (c == SRM_NONE) return SRM_E_CORRUPT;
            w->face_seen[c / 3u] = 1;
            v = srm_ct_vertex(ct, c);
            if (v >= ct->num_vertices) return SRM_E_CORRUPT;
            if (!w->vertex_seen[v]) {
                const int boundary = srm_ct_on_boundary(ct, v);
                if ((e = visit(w, v, c)) != SRM_OK) return e;
                if (!boundary) {
                    c = srm_ct_right_corner(ct, c);
                    continue;
                }
            }
            right = srm_ct_right_corner(ct, c);
            left = srm_ct_left_corner(ct, c);
            if (face_seen(w, right)) {
                if (face_seen(w, left)) {
                    --depth;
                    break;
                }
                c = left;
            } else if (face_seen(w, left)) {
                c = right;
            } else {
                if (depth >= w->num_faces + 1u) return SRM_E_CORRUPT;
                stack[depth - 1] = left;
                stack[depth++] = right;
                break;
            }
        }
    }
    return SRM_OK;
}

/* ---- prediction degree --------------------------------------------------- */

#define NUM_PRIORITIES 3

typedef struct degree_walk {
    uint32_t *stack[NUM_PRIORITIES];
    uint32_t depth[NUM_PRIORITIES];
    uint32_t capacity;
    uint32_t best;
    uint32_t *degree; /* per vertex: faces seen that would predict it */
} degree_walk;

static uint32_t priority_of(walk *w, degree_walk *g, uint32_t corner)
{
    const uint32_t v = srm_ct_vertex(w->ct, corner);
    if (v >= w->ct->num_vertices || w->vertex_seen[v]) return 0;
    return ++g->degree[v] > 1 ? 1 : 2;
}

static srm_error push(degree_walk *g, uint32_t corner, uint32_t priority)
{
    if (g->depth[priority] >= g->capacity) return SRM_E_CORRUPT;
    g->stack[priority][g->depth[priority]++] = corner;
    if (priority < g->best) g->best = priority;
    return SRM_OK;
}

static uint32_t pop(degree_walk *g)
{
    uint32_t i;
    for (i = g->best; i < NUM_PRIORITIES; ++i)
        if (g->depth[i] > 0) {
            g->best = i;
            return g->stack[i][--g->depth[i]];
        }
    return SRM_NONE;
}

static srm_error prediction_degree(walk *w, degree_walk *g, uint32_t start)
{
    const srm_corners *ct = w->ct;
    uint32_t c, steps = 0;
    srm_error e;
    if ((e = push(g, start, 0)) != SRM_OK) return e;
    g->best = 0;
    if ((e = visit(w, srm_ct_vertex(ct, srm_ct_next(start)), srm_ct_next(start))) != SRM_OK) return e;
    if ((e = visit(w, srm_ct_vertex(ct, srm_ct_prev(start)), srm_ct_prev(start))) != SRM_OK) return e;
    if ((e = visit(w, srm_ct_vertex(ct, start), start)) != SRM_OK) return e;
    while ((c = pop(g)) != SRM_NONE) {
        if (w->face_seen[c / 3u]) continue;
        for (;;) {
            uint32_t right, left;
            int right_seen, left_seen;
            if (++steps > w->num_faces + 1u) return SRM_E_CORRUPT;
            w->face_seen[c / 3u] = 1;
            if ((e = visit(w, srm_ct_vertex(ct, c), c)) != SRM_OK) return e;
            right = srm_ct_right_corner(ct, c);
            left = srm_ct_left_corner(ct, c);
            right_seen = face_seen(w, right);
            left_seen = face_seen(w, left);
            if (!left_seen) {
                const uint32_t p = priority_of(w, g, left);
                if (right_seen && p <= g->best) {
                    c = left;
                    continue;
                }
                if ((e = push(g, left, p)) != SRM_OK) return e;
            }
            if (!right_seen) {
                const uint32_t p = priority_of(w, g, right);
                if (p <= g->best) {
                    c = right;
                    continue;
                }
                if ((e = push(g, right, p)) != SRM_OK) return e;
            }
            break;
        }
    }
    return SRM_OK;
}

size_t srm_sequence_workspace_size(uint32_t num_faces, uint32_t num_vertices, int method)
{
    size_t n = srm_ws_array(num_vertices, sizeof(uint32_t));                /* v2d */
    n = srm_ws_add(n, srm_ws_array(num_vertices, sizeof(uint32_t)));        /* d2c */
    n = srm_ws_add(n, srm_ws_array(num_faces, 1));
    n = srm_ws_add(n, srm_ws_array(num_vertices, 1));
    if (method == SRM_SEQ_DEPTH_FIRST)
        return srm_ws_add(n, srm_ws_array((size_t)num_faces + 1u, sizeof(uint32_t)));
    n = srm_ws_add(n, srm_ws_array(num_vertices, sizeof(uint32_t)));        /* degrees */
    /* A walk pushes its start and at most two corners a face it enters. */
    return srm_ws_add(n, srm_ws_array(((size_t)num_faces * 2u + 1u) * NUM_PRIORITIES, sizeof(uint32_t)));
}

srm_error srm_sequence_build(const srm_corners *ct, int method, srm_sequence *seq, srm_arena *ws)
{
    const uint32_t num_faces = ct->num_corners / 3u, nv = ct->num_vertices;
    size_t mark;
    walk w;
    uint32_t f, *stack = 0;
    degree_walk g;
    srm_error e = SRM_OK;
    seq->num_values = 0;
    seq->v2d = (uint32_t *)srm_arena_alloc(ws, (size_t)nv * sizeof(uint32_t));
    seq->d2c = (uint32_t *)srm_arena_alloc(ws, (size_t)nv * sizeof(uint32_t));
    if (!seq->v2d || !seq->d2c) return SRM_E_WORKSPACE_TOO_SMALL;
    mark = srm_arena_mark(ws);
    w.ct = ct;
    w.seq = seq;
    w.num_faces = num_faces;
    w.face_seen = (uint8_t *)srm_arena_alloc(ws, num_faces);
    w.vertex_seen = (uint8_t *)srm_arena_alloc(ws, nv);
    if (!w.face_seen || !w.vertex_seen) return SRM_E_WORKSPACE_TOO_SMALL;
    memset(w.face_seen, 0, num_faces);
    memset(w.vertex_seen, 0, nv);
    memset(&g, 0, sizeof g);
    if (method == SRM_SEQ_DEPTH_FIRST) {
        stack = (uint32_t *)srm_arena_alloc(ws, ((size_t)num_faces + 1u) * sizeof(uint32_t));
        if (!stack) return SRM_E_WORKSPACE_TOO_SMALL;
    } else {
        uint32_t i;
        g.capacity = num_faces * 2u + 1u;
        g.degree = (uint32_t *)srm_arena_alloc(ws, (size_t)nv * sizeof(uint32_t));
        g.stack[0] = (uint32_t *)srm_arena_alloc(ws, (size_t)g.capacity * NUM_PRIORITIES * sizeof(uint32_t));
        if (!g.degree || !g.stack[0]) return SRM_E_WORKSPACE_TOO_SMALL;
        for (i = 1; i < NUM_PRIORITIES; ++i) g.stack[i] = g.stack[0] + (size_t)i * g.capacity;
        memset(g.degree, 0, (size_t)nv * sizeof(uint32_t));
    }
    /* With no vertex at all the prediction-degree walk does nothing. */
    for (f = 0; f < num_faces && e == SRM_OK && nv > 0; ++f)
        e = method == SRM_SEQ_DEPTH_FIRST ? depth_first(&w, 3u * f, stack) : prediction_degree(&w, &g, 3u * f);
    srm_arena_reset(ws, mark);
    if (e != SRM_OK) return e;
    /* Every vertex needs a value: the stream holds one per vertex reached. */
    if (seq->num_values != nv) return SRM_E_CORRUPT;
    return SRM_OK;
}
