/*
 * draco_corners.h - the corner table the edgebreaker decoder builds and the
 * attribute traversal and mesh predictions walk (spec/base-mesh.md, 9.1).
 *
 * Corner c belongs to face c / 3; its vertex is c2v[c], the corner facing it
 * across the opposite edge opp[c], and the left-most corner of vertex v is
 * vc[v]. SRM_NONE marks "no corner" and "no vertex" everywhere, and every
 * operation maps SRM_NONE to SRM_NONE, so that walks over a damaged table
 * stay inside the arrays.
 */
#ifndef SRM_DRACO_CORNERS_H
#define SRM_DRACO_CORNERS_H

#include "../srmesh.h"

#define SRM_NONE 0xFFFFFFFFu

typedef struct srm_corners {
    uint32_t *c2v;          /* 3 * num_faces: vertex of each corner */
    uint32_t *opp;          /* 3 * num_faces: opposite corner */
    uint32_t *vc;           /* max_vertices: left-most corner of each vertex */
    uint32_t num_corners;
    uint32_t num_vertices;  /* vertices in use */
    uint32_t max_vertices;  /* room in vc */
} srm_corners;

static inline uint32_t srm_ct_next(uint32_t c)
{
    return c == SRM_NONE ? SRM_NONE : (c % 3u == 2u ? c - 2u : c + 1u);
}

static inline uint32_t srm_ct_prev(uint32_t c)
{
    return c == SRM_NONE ? SRM_NONE : (c % 3u == 0u ? c + 2u : c - 1u);
}

static inline uint32_t srm_ct_opp(const srm_corners *t, uint32_t c)
{
    return c < t->num_corners ? t->opp[c] : SRM_NONE;
}

static inline uint32_t srm_ct_vertex(const srm_corners *t, uint32_t c)
{
    return c < t->num_corners ? t->c2v[c] : SRM_NONE;
}

static inline uint32_t srm_ct_left_most(const srm_corners *t, uint32_t v)
{
    return v < t->num_vertices ? t->vc[v] : SRM_NONE;
}

/* The next corner of the same vertex counter-clockwise (left) and clockwise
 * (right), SRM_NONE at a boundary. */
static inline uint32_t srm_ct_swing_left(const srm_corners *t, uint32_t c)
{
    return srm_ct_next(srm_ct_opp(t, srm_ct_next(c)));
}

static inline uint32_t srm_ct_swing_right(const srm_corners *t, uint32_t c)
{
    return srm_ct_prev(srm_ct_opp(t, srm_ct_prev(c)));
}

/* Corners of the same vertex on the faces across the edges next to c. */
static inline uint32_t srm_ct_right_corner(const srm_corners *t, uint32_t c)
{
    return srm_ct_opp(t, srm_ct_next(c));
}

static inline uint32_t srm_ct_left_corner(const srm_corners *t, uint32_t c)
{
    return srm_ct_opp(t, srm_ct_prev(c));
}

/* A vertex is on a boundary when its left-most corner has nothing further
 * left. */
static inline int srm_ct_on_boundary(const srm_corners *t, uint32_t v)
{
    return srm_ct_swing_left(t, srm_ct_left_most(t, v)) == SRM_NONE;
}

#endif
