/*
 * topology.h - adjacency of the base mesh (container spec, section 4.1).
 *
 * Half-edge h = 3f + j runs from corner j to corner (j + 1) % 3 of face f.
 * Edges are numbered in order of first appearance when half-edges are
 * scanned in order; an edge's direction is that of its first half-edge.
 * Every vertex has a ring: its incident half-edges in counter-clockwise
 * order, which the butterfly rules and the tree layout walk.
 */
#ifndef SRM_TOPOLOGY_H
#define SRM_TOPOLOGY_H

#include "arena.h"

#define SRM_VERTEX_BOUNDARY 1u
#define SRM_VERTEX_CREASE 2u /* an end of a crease edge */

typedef struct srm_topo {
    uint32_t num_vertices, num_faces, num_edges;
    const uint32_t *faces;  /* 3 * num_faces vertex indices */
    int32_t *twin;          /* per half-edge: the opposite half-edge, or -1 */
    uint32_t *edge_of;      /* per half-edge: its edge */
    uint32_t *edge_he;      /* per edge: its first half-edge */
    uint32_t *ring_start;   /* num_vertices + 1 offsets into ring */
    int32_t *ring;          /* h: the vertex is the tail of h; -1 - h: its head */
    uint8_t *vflags;        /* SRM_VERTEX_BOUNDARY, SRM_VERTEX_CREASE */
    const uint8_t *crease;  /* per edge: 1 if a crease (section 4.1), or null: none */
} srm_topo;

/* Workspace srm_topo_build() keeps, and the most it uses while building. */
size_t srm_topo_workspace_size(uint32_t num_vertices, uint32_t num_faces);

/* Builds the adjacency; fails with SRM_E_CORRUPT unless the mesh is an
 * oriented 2-manifold, possibly with boundary: no repeated vertex in a face,
 * every edge used by one face or by two in opposite directions, the faces
 * around every vertex one fan. */
srm_error srm_topo_build(srm_topo *t, const uint32_t *faces, uint32_t num_faces,
                         uint32_t num_vertices, srm_arena *ws);

/* Marks the crease edges: per edge, 1 for a crease and 0 for not (the
 * array is kept, not copied). SRM_E_CORRUPT if a boundary edge is marked or
 * a value is neither. */
srm_error srm_topo_set_creases(srm_topo *t, const uint8_t *crease);

/* Whether the prediction treats half-edge h as the end of the surface: a
 * boundary or a crease (section 4.4). */
int srm_he_cut(const srm_topo *t, uint32_t h);

/* Tail and head vertex of a half-edge. */
uint32_t srm_he_tail(const srm_topo *t, uint32_t h);
uint32_t srm_he_head(const srm_topo *t, uint32_t h);

/* Number of edges at a vertex (its valence in the base mesh). */
uint32_t srm_vertex_valence(const srm_topo *t, uint32_t v);

#endif
