/*
 * wavelet.h - from decoded coefficient to wavelet vector (container spec,
 * section 6): inverse scaling by sqrt(W_l) of the paper's Eq. 6 in fixed
 * point, and the octahedral direction code of vector wavelets.
 */
#ifndef SRM_WAVELET_H
#define SRM_WAVELET_H

#include "../srmesh.h"

#define SRM_MAX_DIR_BITS 12
#define SRM_MAX_PLANE 30

/* round(65536 * sqrt(W)), W = (5 * 4^(levels - level) + 1) / 6, when scaled;
 * 65536 (no scaling) otherwise. */
uint32_t srm_scale_q16(uint32_t level, uint32_t levels, int scaled);

/* The bits by which a local frame's value c (0 normal, 1 along, 2 across)
 * of a node at `level` is coarser (section 6.2): the header's
 * tangent_shift for an along or across value below the last level, else
 * 0. */
uint32_t srm_value_shift(uint32_t c, uint32_t level, uint32_t levels, uint32_t tangent_shift);

/* 6 * W_l = 5 * 4^(levels - level) + 1: the integer distortion weight. */
uint64_t srm_weight6(uint32_t level, uint32_t levels);

/* Direction bits per axis for a coefficient found significant at plane p. */
uint32_t srm_direction_bits(uint32_t plane, uint32_t max_bits);

/* floor(sqrt(v)). */
uint64_t srm_isqrt64(uint64_t v);

/* The wavelet of magnitude `mag` (scaled units), sign `negative`, and
 * direction code (cx, cy) of `bits` bits each, with scale s (Q16). */
void srm_wavelet_vector(uint32_t mag, int negative, uint32_t bits, uint32_t cx, uint32_t cy,
                        uint32_t scale_q16, int32_t out[3]);

/* The local frame (section 6.2) of the edge whose stencil is st = {p, q,
 * left, right} (srm_edge_stencil(); SRM_NO_VERTEX for a missing side),
 * from the coarse positions in pos: three unit vectors in Q15, the normal
 * (q - p) x (left - right), the edge's direction, and the normal times the
 * edge; the grid axes where that normal is zero. */
void srm_frame_axes(const int32_t *pos, const uint32_t st[4], int32_t axes[9]);

/* out = div(sum_k v[k] axes[k], 2^15) per component, saturated. */
void srm_frame_apply(const int32_t axes[9], const int32_t v[3], int32_t out[3]);

/* srm_frame_apply of (v, 0, 0): the normal axis alone. */
void srm_frame_apply_normal(const int32_t axes[3], int32_t v, int32_t out[3]);

/* Section 8.3's new vertex, as the level walk's callback (an srm_pred_fn,
 * ctx an srm_rebuild): the vertex's wavelet, held at its place in the
 * positions, plus its prediction, clamped to within 2^29 of the origin. In
 * a local frame the wavelet is the frame values (normal, along, across) of
 * the edge of stencil st, from the coarse positions around it:
 * srm_frame_axes() and srm_frame_apply(), or for a value with no
 * along-surface part (most) the normal axis alone and
 * srm_frame_apply_normal(), which give the same without either tangent.
 * One function with the frame's steps inlined, so that a vertex costs one
 * call. */
#define SRM_POSITION_LIMIT (1 << 29)
typedef struct srm_rebuild {
    int32_t *positions;
    int frame; /* the wavelets are in local frames */
} srm_rebuild;
void srm_rebuild_vertex(void *ctx, uint32_t vid, const int32_t pred[3], const uint32_t st[4]);

#endif
