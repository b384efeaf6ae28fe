/* draco_prediction.c - position predictions (see draco_prediction.h). */
#include "draco_prediction.h"

srm_error srm_wrap_read(srm_rd *r, srm_wrap *w)
{
    srm_error e;
    if ((e = srm_rd_i32(r, &w->lo)) != SRM_OK) return e;
    if ((e = srm_rd_i32(r, &w->hi)) != SRM_OK) return e;
    if (w->lo > w->hi) return SRM_E_CORRUPT;
    if ((int64_t)w->hi - (int64_t)w->lo >= 0x7FFFFFFF) return SRM_E_CORRUPT;
    w->span = w->hi - w->lo + 1;
    return SRM_OK;
}

/* One coordinate: the prediction clamped into the bounds, plus the
 * correction modulo 2^32, folded back into the bounds once. */
static int32_t wrap(const srm_wrap *w, int32_t pred, int32_t corr)
{
    int32_t p = pred > w->hi ? w->hi : pred < w->lo ? w->lo : pred;
    int32_t o = srm_u32_to_i32((uint32_t)p + (uint32_t)corr);
    if (o > w->hi) o -= w->span;
    else if (o < w->lo) o += w->span;
    return o;
}

void srm_undo_difference(const srm_wrap *w, int32_t *v, uint32_t num_values)
{
    int32_t prev[3] = {0, 0, 0};
    uint32_t i, c;
    for (i = 0; i < num_values; ++i)
        for (c = 0; c < 3; ++c) {
            v[3 * i + c] = wrap(w, prev[c], v[3 * i + c]);
            prev[c] = v[3 * i + c];
        }
}

/* The parallelogram across the edge opposite corner c, for value p: the
 * three vertices of the face over that edge must all have values before p. */
static int parallelogram(const srm_corners *ct, const srm_sequence *seq, const int32_t *v, uint32_t p,
                         uint32_t c, int32_t out[3])
{
    const uint32_t o = srm_ct_opp(ct, c);
    uint32_t a, b, d, k;
    if (o == SRM_NONE) return 0;
    /* Vertices are checked once, after decoding: all below num_vertices. */
    a = seq->v2d[ct->c2v[o]];
    b = seq->v2d[ct->c2v[srm_ct_next(o)]];
    d = seq->v2d[ct->c2v[srm_ct_prev(o)]];
    if (a >= p || b >= p || d >= p) return 0;
    for (k = 0; k < 3; ++k) /* next + prev - opposite, modulo 2^32 */
        out[k] = srm_u32_to_i32((uint32_t)v[3 * b + k] + (uint32_t)v[3 * d + k] - (uint32_t)v[3 * a + k]);
    return 1;
}

srm_error srm_undo_parallelogram(const srm_wrap *w, const srm_corners *ct, const srm_sequence *seq,
                                 int32_t *v)
{
    uint32_t p, k;
    for (p = 0; p < seq->num_values; ++p) {
        int32_t pred[3] = {0, 0, 0};
        if (p > 0 && !parallelogram(ct, seq, v, p, seq->d2c[p], pred))
            for (k = 0; k < 3; ++k) pred[k] = v[3 * (p - 1) + k];
        for (k = 0; k < 3; ++k) v[3 * p + k] = wrap(w, pred[k], v[3 * p + k]);
    }
    return SRM_OK;
}

srm_error srm_creases_read(srm_rd *r, srm_creases *c, uint32_t num_corners)
{
    uint32_t i;
    srm_error e;
    for (i = 0; i < SRM_MAX_PARALLELOGRAMS; ++i) {
        if ((e = srm_rd_var32(r, &c->left[i])) != SRM_OK) return e;
        if (c->left[i] > num_corners) return SRM_E_CORRUPT;
        if (c->left[i] > 0 && (e = srm_rabs_start(r, &c->flags[i])) != SRM_OK) return e;
    }
    return SRM_OK;
}

srm_error srm_undo_constrained_multi_parallelogram(const srm_wrap *w, const srm_corners *ct,
                                                   const srm_sequence *seq, srm_creases *creases,
                                                   int32_t *v)
{
    uint32_t p, k;
    for (p = 0; p < seq->num_values; ++p) {
        int32_t pred[SRM_MAX_PARALLELOGRAMS][3], mean[3] = {0, 0, 0};
        uint32_t n = 0, used = 0, i, steps = 0;
        if (p > 0) {
            /* Around the vertex: left from the corner it was reached at,
             * then right from there if a boundary stopped the first pass. */
            const uint32_t start = seq->d2c[p];
            uint32_t c = start;
            int first_pass = 1;
            while (c != SRM_NONE) {
                if (++steps > ct->num_corners) return SRM_E_CORRUPT;
                if (parallelogram(ct, seq, v, p, c, pred[n]) && ++n == SRM_MAX_PARALLELOGRAMS) break;
                c = first_pass ? srm_ct_swing_left(ct, c) : srm_ct_swing_right(ct, c);
                if (c == start) break;
                if (c == SRM_NONE && first_pass) {
                    first_pass = 0;
                    c = srm_ct_swing_right(ct, start);
                }
            }
        }
        if (n > 0) {
            uint32_t sum[3] = {0, 0, 0};
            srm_rabs *flags = &creases->flags[n - 1];
            for (i = 0; i < n; ++i) {
                uint32_t crease;
                srm_error e;
                if (creases->left[n - 1] == 0) return SRM_E_CORRUPT;
                --creases->left[n - 1];
                if ((e = srm_rabs_read(flags, &crease)) != SRM_OK) return e;
                if (crease) continue;
                ++used;
                for (k = 0; k < 3; ++k) sum[k] += (uint32_t)pred[i][k];
            }
            /* Integer division, truncating towards zero (libdraco's). */
            if (used > 0)
                for (k = 0; k < 3; ++k) mean[k] = srm_u32_to_i32(sum[k]) / (int32_t)used;
        }
        if (used == 0) {
            if (p > 0)
                for (k = 0; k < 3; ++k) mean[k] = v[3 * (p - 1) + k];
        }
        for (k = 0; k < 3; ++k) v[3 * p + k] = wrap(w, mean[k], v[3 * p + k]);
    }
    return SRM_OK;
}
