/*
 * draco_sequencer.h - the order in which an edgebreaker stream codes the
 * positions: the attribute traversal over the decoded corner table
 * (spec/base-mesh.md, section 10). Value i of the attribute belongs to the
 * i-th vertex the traversal reaches.
 */
#ifndef SRM_DRACO_SEQUENCER_H
#define SRM_DRACO_SEQUENCER_H

#include "arena.h"
#include "draco_corners.h"

enum {
    SRM_SEQ_DEPTH_FIRST = 0,       /* Draco's MESH_TRAVERSAL_DEPTH_FIRST */
    SRM_SEQ_PREDICTION_DEGREE = 1  /* MESH_TRAVERSAL_PREDICTION_DEGREE */
};

typedef struct srm_sequence {
    uint32_t *v2d;        /* per vertex: its value index */
    uint32_t *d2c;        /* per value: the corner it was reached from */
    uint32_t num_values;
} srm_sequence;

size_t srm_sequence_workspace_size(uint32_t num_faces, uint32_t num_vertices, int method);

/* Traverses every face of ct in order; v2d and d2c come from ws and stay.
 * Fails (SRM_E_CORRUPT) when the table is not one a stream can make or when
 * some vertex is not reached. */
srm_error srm_sequence_build(const srm_corners *ct, int method, srm_sequence *seq, srm_arena *ws);

#endif
