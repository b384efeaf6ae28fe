/*
 * draco_prediction.h - undoing the position predictions of the profile:
 * difference, parallelogram and constrained multi-parallelogram, all with
 * the wrap transform (spec/base-mesh.md, sections 3.6 and 11).
 *
 * Values are int32 triples in coding order; each function turns the
 * corrections in place into grid coordinates.
 */
#ifndef SRM_DRACO_PREDICTION_H
#define SRM_DRACO_PREDICTION_H

#include "draco_bits.h"
#include "draco_corners.h"
#include "draco_sequencer.h"

enum {
    SRM_PRED_NONE = -2,
    SRM_PRED_DIFFERENCE = 0,
    SRM_PRED_PARALLELOGRAM = 1,
    SRM_PRED_MULTI_PARALLELOGRAM = 2,      /* deprecated, outside the profile */
    SRM_PRED_CONSTRAINED_MULTI_PARALLELOGRAM = 4,
    SRM_PRED_COUNT = 7
};

/* The wrap transform's bounds (3.6). */
typedef struct srm_wrap {
    int32_t lo, hi, span;
} srm_wrap;

srm_error srm_wrap_read(srm_rd *r, srm_wrap *w);

/* Crease flags of the constrained multi-parallelogram, one binary-rANS
 * stream for each number of parallelograms (1..4) (11.3). The bits are
 * read when needed, straight from the input. */
#define SRM_MAX_PARALLELOGRAMS 4
typedef struct srm_creases {
    srm_rabs flags[SRM_MAX_PARALLELOGRAMS];
    uint32_t left[SRM_MAX_PARALLELOGRAMS];
} srm_creases;

srm_error srm_creases_read(srm_rd *r, srm_creases *c, uint32_t num_corners);

/* Each value predicted by the one before it (the first by 0). */
void srm_undo_difference(const srm_wrap *w, int32_t *v, uint32_t num_values);

/* Each value predicted across the opposite edge of the corner it was
 * reached from, or by the one before it when that parallelogram is not
 * complete yet. */
srm_error srm_undo_parallelogram(const srm_wrap *w, const srm_corners *ct, const srm_sequence *seq,
                                 int32_t *v);

/* The mean of up to four parallelograms around the vertex, less those the
 * crease flags drop. */
srm_error srm_undo_constrained_multi_parallelogram(const srm_wrap *w, const srm_corners *ct,
                                                   const srm_sequence *seq, srm_creases *creases,
                                                   int32_t *v);

#endif
