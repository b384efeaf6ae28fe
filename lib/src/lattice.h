/*
 * lattice.h - the semi-regular mesh as one triangular lattice per base face
 * (container spec, sections 4.2 to 4.5).
 *
 * At output level l every base face (c0, c1, c2) carries the points
 * b = (b0, b1, b2), b0 + b1 + b2 = n = 2^l, b_k >= 0: the point of weight
 * b_k / n on corner k. Points on a base edge belong to both faces of the
 * edge and points at corners to every face around the vertex; srm_pt_vid()
 * gives each point its one vertex number.
 */
#ifndef SRM_LATTICE_H
#define SRM_LATTICE_H

#include "topology.h"
#include "unroll.h"

#define SRM_MAX_VALENCE 16 /* largest valence with a tabled butterfly rule */

typedef struct srm_pt {
    uint32_t f;   /* base face whose frame b is in */
    int32_t b[3]; /* barycentric lattice coordinates, sum n */
} srm_pt;

/* p += s * R_dir, R_0..R_5 the lattice directions counter-clockwise from
 * corner 0 towards corner 1. */
void srm_pt_step(srm_pt *p, int dir, int32_t s);

/* Direction index of (q - p) / s, or -1 if it is not a lattice direction. */
int srm_pt_dir(const srm_pt *p, const srm_pt *q, int32_t s);

/* Brings a point just outside its face (one negative coordinate) into the
 * face across that edge. Returns 1 if the point exists, 0 if it lies beyond
 * the mesh boundary or further than one face away. */
int srm_pt_normalize(const srm_topo *t, srm_pt *p);

/* Vertex number of a point of the level-n lattice (inside its face). */
uint32_t srm_pt_vid(const srm_topo *t, uint32_t n, const srm_pt *p);

/* srm_face_vid() of a point on the face's border: a base vertex or an
 * edge point. */
static inline uint32_t srm_border_vid(const srm_topo *t, uint32_t n, uint32_t f, int32_t b0, int32_t b1, int32_t b2)
{
    /* Two weights 0: the corner of the third, a base vertex. One weight 0,
     * say b_k: a point on the edge opposite corner k, half-edge
     * h = 3f + (k + 1) % 3, at weight `along` of h's head. */
    uint32_t h, along, e, idx;
    if (b0 == 0) {
        if (b1 == 0) return t->faces[3 * f + 2];
        if (b2 == 0) return t->faces[3 * f + 1];
        h = 3 * f + 1;
        along = (uint32_t)b2;
    } else if (b1 == 0) {
        if (b2 == 0) return t->faces[3 * f];
        h = 3 * f + 2;
        along = (uint32_t)b0;
    } else if (b2 == 0) {
        h = 3 * f;
        along = (uint32_t)b1;
    } else { /* no weight 0 (callers pass border points): as before, the edge opposite corner 0 */
        h = 3 * f + 1;
        along = (uint32_t)b2;
    }
    e = t->edge_of[h];
    idx = t->edge_he[e] == h ? along : n - along;
    return t->num_vertices + e * (n - 1) + idx - 1;
}

/* The point (n - i - j, i, j) of a face inside it (i, j > 0, i + j < n),
 * from the number of the face's first such point, face_first =
 * num_vertices + num_edges (n - 1) + f (n - 1) (n - 2) / 2 (the vertices,
 * then the edge points, then each face's inner points column by column):
 * for the hot loops, which keep face_first in a local. */
static inline uint32_t srm_face_first(const srm_topo *t, uint32_t n, uint32_t f)
{
    return t->num_vertices + t->num_edges * (n - 1) + f * ((n - 1) * (n - 2) / 2);
}
static inline uint32_t srm_inner_vid(uint32_t face_first, uint32_t n, uint32_t i, uint32_t j)
{
    return face_first + (i - 1) * (n - 1) - (i - 1) * i / 2 + (j - 1);
}

/* srm_pt_vid() of the point (b0, b1, b2) of face f (non-negative weights
 * summing to n), for the hot loops, inline: points inside the face, most
 * of them, through srm_inner_vid(); those on its border (base vertices and
 * edge points) through srm_border_vid(), inline too, so that a caller's
 * weights known to be 0 leave its tests out. srm_face_vid_at() takes
 * srm_face_first() of f from a caller's loop, which keeps it in a local. */
static inline uint32_t srm_face_vid_at(const srm_topo *t, uint32_t n, uint32_t f, uint32_t face_first, int32_t b0,
                                       int32_t b1, int32_t b2)
{
    if (b0 > 0 && b1 > 0 && b2 > 0) return srm_inner_vid(face_first, n, (uint32_t)b1, (uint32_t)b2);
    return srm_border_vid(t, n, f, b0, b1, b2);
}
static inline uint32_t srm_face_vid(const srm_topo *t, uint32_t n, uint32_t f, int32_t b0, int32_t b1, int32_t b2)
{
    return srm_face_vid_at(t, n, f, srm_face_first(t, n, f), b0, b1, b2);
}

/* Vertices of the semi-regular mesh at level log2(n); 0 if > 2^31. */
uint32_t srm_lattice_vertex_count(const srm_topo *t, uint32_t n);

/* Prediction (section 4.4) of the vertex at the midpoint of lattice edge
 * p -> q, from the positions of the coarser vertices in pos (xyz per vertex
 * number). p and q are in the same face frame, which also holds the
 * triangle on the left of p -> q. */
void srm_predict(const srm_topo *t, uint32_t n, const int32_t *pos,
                 const srm_pt *p, const srm_pt *q, int32_t out[3]);

/* The frame stencil of lattice edge p -> q (as srm_predict() takes it):
 * out = {p, q, left, right}, the vertex numbers of its ends and of the
 * opposite vertices of its two triangles; SRM_NO_VERTEX for a side with no
 * triangle (a boundary edge). */
#define SRM_NO_VERTEX 0xFFFFFFFFu
void srm_edge_stencil(const srm_topo *t, uint32_t n, const srm_pt *p, const srm_pt *q, uint32_t out[4]);

/* Calls fn once for every edge of the sub-lattice of the given spacing (a
 * power of two, 2 <= spacing <= n), in the canonical order of section 4.3,
 * with the edge in a frame whose face holds its left triangle, and the vertex
 * number of its midpoint. With spacing 2^(l0 - l + 1), l0 = log2(n), these
 * midpoints are exactly the vertices that level l adds. */
typedef void (*srm_edge_fn)(void *ctx, const srm_pt *p, const srm_pt *q, uint32_t vid);
void srm_for_each_edge(const srm_topo *t, uint32_t n, uint32_t spacing, srm_edge_fn fn,
                       void *ctx);

/* The predictions of srm_for_each_edge() + srm_predict() for every edge of
 * the given spacing, in the same order, computed faster: the walks of
 * srm_predict() become look-ups in a table of each face's coarse points
 * (and of those one step beyond its edges) and of the base vertices' ring
 * points. fn gets the midpoint's vertex number, its prediction and the edge's
 * stencil (srm_edge_stencil()); pos is
 * read for coarser vertices only, so fn may write the midpoint's. The
 * scratch needs srm_predict_scratch_size() bytes for the base mesh's counts. */
typedef void (*srm_pred_fn)(void *ctx, uint32_t vid, const int32_t pred[3], const uint32_t stencil[4]);
size_t srm_predict_scratch_size(uint32_t n, uint32_t num_faces, uint32_t num_vertices);
void srm_predict_level(const srm_topo *t, uint32_t n, uint32_t spacing, const int32_t *pos,
                       srm_pred_fn fn, void *ctx, void *scratch);

/* srm_predict_level() restricted, for a rebuild that redoes only what
 * changed. faces: per base face, 0 to pass it over (null: walk every face).
 * dirty: a bit per vertex number (bit v & 7 of byte v >> 3), or null: no
 * restriction. Without mark, fn is called only for midpoints whose bit is
 * set. With mark, nothing is predicted: mark(ctx, vid, f, e) is called for
 * every midpoint whose bit is clear and whose prediction or frame stencil
 * may read a vertex whose bit is set (the test covers every vertex the
 * prediction can read, and a few more), with the face f whose walk met it
 * and the edge e of f it lies on (half-edge 3f + e), or -1 inside f. */
typedef void (*srm_mark_fn)(void *ctx, uint32_t vid, uint32_t face, int edge);
typedef struct srm_level_mask {
    const uint8_t *faces;
    const uint8_t *dirty;
    srm_mark_fn mark;
} srm_level_mask;
void srm_predict_level_masked(const srm_topo *t, uint32_t n, uint32_t spacing, const int32_t *pos,
                              srm_pred_fn fn, void *ctx, void *scratch, const srm_level_mask *mask);

/* Triangles of the level-n mesh, 3 vertex numbers each, face by face
 * (section 4.5): 3 * num_faces * n * n entries. */
void srm_lattice_triangles(const srm_topo *t, uint32_t n, uint32_t *out);

#endif
