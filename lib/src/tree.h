/*
 * tree.h - edge-based trees (container spec, section 5).
 *
 * Tree k grows from base edge k. A node is the midpoint of a lattice edge;
 * its children are the midpoints of the edge's two halves and of the edges
 * parallel to it in the one or two triangles beside it. Nodes are numbered
 * breadth first, children in the order: first half, second half, left
 * parallel, right parallel. The shape depends only on whether the base edge
 * is on the boundary, so two shapes serve every tree.
 */
#ifndef SRM_TREE_H
#define SRM_TREE_H

#include "lattice.h"


typedef struct srm_shape {
    uint32_t levels;
    uint32_t count;                        /* nodes through level `levels` */
    uint32_t through[SRM_MAX_LEVELS + 1];  /* nodes of level <= l */
    uint32_t *first_child;                 /* per node */
    uint8_t *num_children;                 /* per node: 0, 3 or 4 */
    uint8_t *level;                        /* per node: 1..levels */
    uint32_t *vnode;                       /* frame shapes: per node, vertex node * 4 + component */
    uint16_t *parent;                      /* per node: its parent (the root: 0) */
    uint8_t *klass;                        /* per node: SPIHT's context class (section 7.1) */
} srm_shape;

/* Nodes of one tree of `levels` levels (boundary: its base edge has one face). */
uint32_t srm_shape_count(uint32_t levels, int boundary);
size_t srm_shape_workspace_size(uint32_t levels, int boundary);
srm_error srm_shape_build(srm_shape *s, uint32_t levels, int boundary, srm_arena *ws);

/* The frame shape of a tree (section 5.1): three nodes per node of v, one
 * per component of its wavelet in its local frame. The children of a node's
 * normal component are the normal components of its children, then its two
 * other components; those have none. Numbered
 * breadth first; vnode says which node and component each is. */
size_t srm_shape_frame_workspace_size(uint32_t levels, int boundary);
srm_error srm_shape_build_frame(srm_shape *s, const srm_shape *v, srm_arena *ws);

/* Vertex numbers, at output level `out_level`, of the first
 * shape->through[out_level] nodes of tree `tree`. The scratch needs
 * srm_tree_scratch_size(shape, out_level) bytes. */
size_t srm_tree_scratch_size(const srm_shape *s, uint32_t out_level);
void srm_tree_vids(const srm_topo *t, uint32_t tree, const srm_shape *s, uint32_t out_level,
                   void *scratch, uint32_t *vids);

#endif
