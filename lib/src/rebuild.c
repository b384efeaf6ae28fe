/*
 * rebuild.c - the mesh from the chunks held (spec/container.md, sections 6
 * to 8.3): each segment's held chunks are one SPIHT stream over its trees;
 * every wavelet lands on its vertex, and level by level each new vertex is
 * its prediction plus its wavelet.
 */
#include <string.h>

#include "container.h"
#include "decoder.h"

#define POSITION_LIMIT (1 << 29) /* reconstructed coordinates are clamped here */

srm_forest srm_segment_forest(const srm_decoder *d, uint32_t s)
{
    const uint32_t G = d->info.segment_trees, k0 = s * G;
    srm_forest f;
    f.num_trees = d->info.num_trees - k0 < G ? d->info.num_trees - k0 : G;
    f.shapes[0] = d->comps == 3 ? &d->fshape[0] : &d->shape[0];
    f.shapes[1] = d->comps == 3 ? &d->fshape[1] : &d->shape[1];
    f.boundary = d->tree_boundary + k0;
    f.stride = d->forest_stride;
    return f;
}

uint32_t srm_segment_pieces(const srm_decoder *d, uint32_t s, srm_piece *pieces)
{
    const uint32_t J = d->J;
    uint32_t j, np = 0;
    for (j = 0; j < d->seg_held[s]; ++j) {
        const uint32_t c = s * J + j;
        if (!d->chunk_size[c]) continue;
        pieces[np].data = d->store + (d->chunk_offset[c] - d->info.head_size);
        pieces[np++].size = d->chunk_size[c];
    }
    if (d->partial_size && d->partial_segment == s && d->partial_layer >= d->seg_held[s]) {
        /* The start of its next chunk, from a front-to-back read (8.2);
         * the chunks between are empty. */
        const uint32_t c = s * J + d->partial_layer;
        pieces[np].data = d->store + (d->chunk_offset[c] - d->info.head_size);
        pieces[np++].size = d->partial_size;
    }
    return np;
}

/* 7 and 6: every segment's held prefix to wavelets, stored at their
 * vertices (base vertices excepted): vectors, or in a local frame the
 * three values (normal, along, across) that 8.3 turns into one. */
srm_error srm_decoder_wavelets(srm_decoder *d, int32_t *w)
{
    const uint32_t G = d->info.segment_trees, C = d->comps;
    const int scaled = (d->info.flags & SRM_FLAG_SCALED) != 0;
    uint32_t s, scale[SRM_MAX_LEVELS + 1], l;
    for (l = 0; l <= SRM_MAX_LEVELS; ++l) scale[l] = l <= d->info.levels ? srm_scale_q16(l, d->info.levels, scaled) : 65536u;
    for (s = 0; s < d->S; ++s) {
        const uint32_t k0 = s * G;
        const srm_forest f = srm_segment_forest(d, s);
        const uint32_t nt = f.num_trees, np = srm_segment_pieces(d, s, d->pieces);
        const srm_error e = srm_spiht_decode(&f, d->info.dir_bits, d->pieces, np, d->coef, d->spiht_scratch);
        uint32_t t;
        if (e != SRM_OK) return e;
        for (t = 0; t < nt; ++t) {
            const srm_shape *sh = &d->shape[f.boundary[t]];
            const srm_coef *coef = d->coef + (size_t)t * d->forest_stride;
            const uint32_t count = sh->through[d->level];
            uint32_t i;
            srm_tree_vids(&d->topo, k0 + t, sh, d->level, d->tree_scratch, d->vids);
            if (C == 1) {
                for (i = 0; i < count; ++i)
                    srm_coef_wavelet(&coef[i], scale[sh->level[i]], w + 3 * (size_t)d->vids[i]);
            } else {
                /* Node j of the frame shape is component vnode & 3 of node vnode >> 2. */
                const srm_shape *fs = f.shapes[f.boundary[t]];
                for (i = 0; i < fs->count; ++i) {
                    const uint32_t v = fs->vnode[i] >> 2;
                    if (v < count)
                        w[3 * (size_t)d->vids[v] + (fs->vnode[i] & 3u)] =
                            coef[i].sig ? srm_coef_value(&coef[i], scale[fs->level[i]]) : 0;
                }
            }
        }
    }
    return SRM_OK;
}

typedef struct rebuild_ctx {
    srm_decoder *d;
    double *energy; /* of the level being rebuilt */
} rebuild_ctx;

static int32_t clamp_position(int64_t v)
{
    return (int32_t)(v > POSITION_LIMIT ? POSITION_LIMIT : v < -POSITION_LIMIT ? -POSITION_LIMIT : v);
}

/* 8.3: a new vertex is its prediction plus its wavelet (stored there). */
static void rebuild_vertex(void *ctx, uint32_t vid, const int32_t pred[3], const uint32_t stencil[4])
{
    rebuild_ctx *r = (rebuild_ctx *)ctx;
    int32_t *x = r->d->positions + 3 * (size_t)vid;
    int c;
    if (r->d->comps == 3 && (x[0] | x[1] | x[2])) {
        /* Values in the frame of the coarse positions around the edge. */
        int32_t axes[9], v[3];
        v[0] = x[0];
        v[1] = x[1];
        v[2] = x[2];
        if (x[1] | x[2]) {
            srm_frame_axes(r->d->positions, stencil, axes);
            srm_frame_apply(axes, v, x);
        } else {
            /* Most values: the normal one alone, which needs neither
             * tangent (srm_frame_apply with the others 0). */
            srm_frame_normal(r->d->positions, stencil, axes);
            srm_frame_apply_normal(axes, v[0], x);
        }
    }
    for (c = 0; c < 3; ++c) {
        *r->energy += (double)x[c] * (double)x[c];
        x[c] = clamp_position((int64_t)pred[c] + x[c]);
    }
}

srm_error srm_decoder_reconstruct(srm_decoder *dec, srm_mesh *out)
{
    rebuild_ctx ctx;
    uint32_t l;
    srm_error e;
    if (!dec || !out) return SRM_E_INVALID_ARGUMENT;
    memset(out, 0, sizeof *out);
    if ((e = srm_decoder_wavelets(dec, dec->positions)) != SRM_OK) return e;
    ctx.d = dec;
    for (l = 1; l <= dec->level; ++l) {
        ctx.energy = &out->wavelet_energy[l - 1];
        srm_predict_level(&dec->topo, dec->n, 1u << (dec->level - l + 1), dec->positions, rebuild_vertex, &ctx,
                          dec->predict_scratch);
    }
    srm_grid_to_float(&dec->info.grid, dec->positions, dec->num_vertices, dec->floats);
    srm_lattice_triangles(&dec->topo, dec->n, dec->indices);
    out->level = dec->level;
    out->num_vertices = dec->num_vertices;
    out->num_faces = dec->num_faces;
    out->grid_positions = dec->positions;
    out->positions = dec->floats;
    out->indices = dec->indices;
    return SRM_OK;
}
