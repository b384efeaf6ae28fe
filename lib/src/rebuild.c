/*
 * rebuild.c - the mesh from the chunks held (spec/container.md, sections 6
 * to 8.3): each segment's held chunks are one SPIHT stream over its trees;
 * every wavelet lands on its vertex, and level by level each new vertex is
 * its prediction plus its wavelet.
 */
#include <string.h>

#include "container.h"
#include "decoder.h"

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

#define BIT(bits, v) ((bits)[(v) >> 3] >> ((v) & 7u) & 1u)

static void wavelet_scales(const srm_decoder *d, uint32_t *scale)
{
    const int scaled = (d->info.flags & SRM_FLAG_SCALED) != 0;
    uint32_t l;
    for (l = 0; l <= SRM_MAX_LEVELS; ++l) scale[l] = l <= d->info.levels ? srm_scale_q16(l, d->info.levels, scaled) : 65536u;
}

/* 7 and 6 for segment s: its held prefix to wavelets, stored at their
 * vertices in w (vectors, or in a local frame the three values (normal,
 * along, across) that 8.3 turns into one); with `only`, at the vertices
 * whose bit is set alone. energy (or null): per level 1..d->level, the
 * sum of the squares of the values (kept in single precision). zeroed: w
 * holds 0 at every node's value already. */
static srm_error segment_wavelets(srm_decoder *d, uint32_t s, const uint32_t *scale, int32_t *w, const uint8_t *only,
                                  float *energy, int zeroed)
{
    const uint32_t G = d->info.segment_trees, C = d->comps, k0 = s * G;
    const srm_forest f = srm_segment_forest(d, s);
    const uint32_t nt = f.num_trees, np = srm_segment_pieces(d, s, d->pieces);
    const srm_error e = srm_spiht_decode(&f, d->info.dir_bits, d->pieces, np, d->coef, d->spiht_scratch);
    double sum[SRM_MAX_LEVELS], inv[SRM_MAX_LEVELS + 1];
    uint32_t t, l, shift[SRM_MAX_LEVELS + 1][3];
    if (e != SRM_OK) return e;
    for (l = 0; l < SRM_MAX_LEVELS; ++l) sum[l] = 0;
    for (l = 0; l <= SRM_MAX_LEVELS; ++l) {
        uint32_t c;
        inv[l] = 1.0 / (double)scale[l];
        for (c = 0; c < 3; ++c)
            shift[l][c] = l >= 1 && l <= d->info.levels ? srm_value_shift(c, l, d->info.levels, d->info.tangent_shift) : 0;
    }
    for (t = 0; t < nt; ++t) {
        const srm_shape *sh = &d->shape[f.boundary[t]];
        const srm_coef *coef = d->coef + (size_t)t * d->forest_stride;
        const uint32_t count = sh->through[d->level];
        uint32_t i;
        srm_tree_vids(&d->topo, k0 + t, sh, d->level, d->tree_scratch, d->vids);
        if (C == 1) {
            for (i = 0; i < count; ++i) {
                int32_t v[3], *x = w + 3 * (size_t)d->vids[i];
                if (only && !BIT(only, d->vids[i])) continue;
                srm_coef_wavelet(&coef[i], scale[sh->level[i]], v);
                x[0] = v[0];
                x[1] = v[1];
                x[2] = v[2];
                if (energy) sum[sh->level[i] - 1] += (double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2];
            }
        } else {
            /* Node j of the frame shape is component vnode & 3 of node vnode >> 2. */
            const srm_shape *fs = f.shapes[f.boundary[t]];
            const uint32_t *vnode = fs->vnode, *vids = d->vids;
            const uint8_t *level = fs->level;
            const uint32_t nodes = fs->count; /* a local: the stores to w may alias fs->count */
            const int every = !only && count == sh->count; /* each node's vertex is rebuilt */
            if (every) {
                /* Most coefficients are not significant and stand for 0;
                 * which are is about as likely as not to be mispredicted
                 * node by node. So every value is set to 0 (unless zeroed:
                 * the caller did) and the significant nodes listed,
                 * without a branch (in SPIHT's scratch, free once the
                 * stream is decoded), then only those computed: in node
                 * order still, so that the energies sum the same terms in
                 * the same order (a 0 adds nothing). */
                uint32_t *sig = (uint32_t *)d->spiht_scratch, k = 0, j;
                if (zeroed) {
                    for (i = 0; i < nodes; ++i) {
                        sig[k] = i;
                        k += coef[i].sig;
                    }
                } else {
                    for (i = 0; i < nodes; ++i) {
                        w[3 * (size_t)vids[vnode[i] >> 2] + (vnode[i] & 3u)] = 0;
                        sig[k] = i;
                        k += coef[i].sig;
                    }
                }
                for (j = 0; j < k; ++j) {
                    const uint32_t n = sig[j], c = vnode[n] & 3u, li = level[n];
                    const int32_t value = srm_coef_value_by(&coef[n], scale[li], inv[li], shift[li][c]);
                    w[3 * (size_t)vids[vnode[n] >> 2] + c] = value;
                    if (energy) sum[li - 1] += (double)value * value;
                }
                continue;
            }
            for (i = 0; i < nodes; ++i) {
                const uint32_t v = vnode[i] >> 2, c = vnode[i] & 3u, li = level[i];
                int32_t *x, value;
                if (!every && (v >= count || (only && !BIT(only, vids[v])))) continue;
                x = &w[3 * (size_t)vids[v] + c];
                /* Most coefficients are not significant, and stand for 0
                 * (srm_coef_value_by's value for them), without energy. */
                if (!coef[i].sig) {
                    *x = 0;
                    continue;
                }
                *x = value = srm_coef_value_by(&coef[i], scale[li], inv[li], shift[li][c]);
                if (energy) sum[li - 1] += (double)value * value;
            }
        }
    }
    if (energy)
        for (l = 0; l < d->level; ++l) energy[l] = (float)sum[l];
    return SRM_OK;
}

/* 7 and 6: every segment's held prefix to wavelets, stored at their
 * vertices (base vertices excepted). */
srm_error srm_decoder_wavelets(srm_decoder *d, int32_t *w)
{
    uint32_t s, scale[SRM_MAX_LEVELS + 1];
    wavelet_scales(d, scale);
    for (s = 0; s < d->S; ++s) {
        const srm_error e = segment_wavelets(d, s, scale, w, 0, 0, 0);
        if (e != SRM_OK) return e;
    }
    return SRM_OK;
}

/* A midpoint whose prediction reads a dirty vertex is dirty, and so is
 * the lattice of every face it lies in. */
static void mark_vertex(void *ctx, uint32_t vid, uint32_t face, int edge)
{
    srm_decoder *d = (srm_decoder *)ctx;
    d->dirty[vid >> 3] |= (uint8_t)(1u << (vid & 7u));
    d->face_dirty[face] = 1;
    if (edge >= 0) {
        const int32_t o = d->topo.twin[3 * face + (uint32_t)edge];
        if (o >= 0) d->face_dirty[(uint32_t)o / 3] = 1;
    }
}

/* Faces to walk: those with a dirty face among the faces around their
 * corners (every vertex a prediction in the face reads lies in one). */
static void faces_to_walk(srm_decoder *d)
{
    const srm_topo *t = &d->topo;
    uint32_t f, c, e;
    for (f = 0; f < t->num_faces; ++f) {
        uint8_t walk = d->face_dirty[f];
        for (c = 0; c < 3 && !walk; ++c) {
            const uint32_t x = t->faces[3 * f + c];
            for (e = t->ring_start[x]; e < t->ring_start[x + 1] && !walk; ++e) {
                const int32_t r = t->ring[e];
                walk = d->face_dirty[(uint32_t)(r >= 0 ? r : -1 - r) / 3];
            }
        }
        d->face_walk[f] = walk;
    }
}

/* Whether a vertex of segment s's trees is dirty (only trees beside a
 * dirty face can have one: a tree's vertices lie in the faces beside its
 * base edge). */
static int segment_touched(srm_decoder *d, uint32_t s)
{
    const uint32_t G = d->info.segment_trees, k0 = s * G;
    const uint32_t k1 = d->info.num_trees - k0 < G ? d->info.num_trees : k0 + G;
    uint32_t k, i;
    for (k = k0; k < k1; ++k) {
        const uint32_t h = d->topo.edge_he[k];
        const srm_shape *sh = &d->shape[d->tree_boundary[k]];
        if (!d->face_dirty[h / 3] && !(d->topo.twin[h] >= 0 && d->face_dirty[(uint32_t)d->topo.twin[h] / 3])) continue;
        srm_tree_vids(&d->topo, k, sh, d->level, d->tree_scratch, d->vids);
        for (i = 0; i < sh->through[d->level]; ++i)
            if (BIT(d->dirty, d->vids[i])) return 1;
    }
    return 0;
}

/* A rebuild after the first: the segments whose streams changed give new
 * wavelets to their trees' vertices; level by level, a vertex whose
 * prediction reads one of those, or a vertex found so, moves too (the
 * butterfly reaches a ring of coarse vertices around an edge, so the
 * region grows by about one ring a level). Only those vertices are
 * rebuilt, from their segments' streams decoded again, in the order of a
 * full rebuild: every other vertex keeps its position, which a full
 * rebuild would give it again. */
static srm_error rebuild_changed(srm_decoder *d, const uint32_t *scale)
{
    const uint32_t G = d->info.segment_trees, L = d->level ? d->level : 1u;
    srm_level_mask mask;
    srm_rebuild rb;
    uint32_t s, l, i;
    srm_error e;
    memset(d->dirty, 0, ((size_t)d->num_vertices + 7u) / 8u);
    memset(d->face_dirty, 0, d->info.num_base_faces);
    for (s = 0; s < d->S; ++s) {
        const uint32_t k0 = s * G, nt = d->info.num_trees - k0 < G ? d->info.num_trees - k0 : G;
        uint32_t t;
        if (!d->seg_new[s]) continue;
        for (t = 0; t < nt; ++t) {
            const srm_shape *sh = &d->shape[d->tree_boundary[k0 + t]];
            const uint32_t h = d->topo.edge_he[k0 + t];
            srm_tree_vids(&d->topo, k0 + t, sh, d->level, d->tree_scratch, d->vids);
            for (i = 0; i < sh->through[d->level]; ++i) d->dirty[d->vids[i] >> 3] |= (uint8_t)(1u << (d->vids[i] & 7u));
            d->face_dirty[h / 3] = 1;
            if (d->topo.twin[h] >= 0) d->face_dirty[(uint32_t)d->topo.twin[h] / 3] = 1;
        }
    }
    /* Which vertices move, coarse to fine. */
    mask.dirty = d->dirty;
    mask.faces = d->face_walk;
    mask.mark = mark_vertex;
    for (l = 1; l <= d->level; ++l) {
        faces_to_walk(d);
        srm_predict_level_masked(&d->topo, d->n, 1u << (d->level - l + 1), d->positions, 0, d, d->predict_scratch,
                                 &mask);
    }
    /* Their wavelets: the streams of the segments they lie in. */
    for (s = 0; s < d->S; ++s) {
        if (d->seg_new[s]) e = segment_wavelets(d, s, scale, d->positions, 0, d->seg_energy + (size_t)s * L, 0);
        else if (segment_touched(d, s)) e = segment_wavelets(d, s, scale, d->positions, d->dirty, 0, 0);
        else continue;
        if (e != SRM_OK) return e;
    }
    mask.mark = 0;
    faces_to_walk(d);
    rb.positions = d->positions;
    rb.frame = d->comps == 3;
    for (l = 1; l <= d->level; ++l)
        srm_predict_level_masked(&d->topo, d->n, 1u << (d->level - l + 1), d->positions, srm_rebuild_vertex, &rb,
                                 d->predict_scratch, &mask);
    for (i = 0; i < (d->num_vertices + 7u) / 8u; ++i) {
        uint32_t b;
        if (!d->dirty[i]) continue;
        for (b = 0; b < 8; ++b)
            if (d->dirty[i] >> b & 1u)
                srm_grid_to_float(&d->info.grid, d->positions + 3 * ((size_t)i * 8u + b), 1,
                                  d->floats + 3 * ((size_t)i * 8u + b));
    }
    return SRM_OK;
}

/* The first rebuild: every vertex. */
static srm_error rebuild_all(srm_decoder *d, const uint32_t *scale)
{
    const uint32_t L = d->level ? d->level : 1u;
    /* At the finest level every vertex but the base ones is a node of a
     * tree: in local frames, all their values set to 0 at once, in order,
     * so that the segments write their significant ones alone. */
    const int zeroed = d->level == d->info.levels && d->comps == 3;
    srm_rebuild rb;
    uint32_t s, l;
    if (zeroed)
        memset(d->positions + 3 * (size_t)d->info.num_base_vertices, 0,
               3 * sizeof(int32_t) * ((size_t)d->num_vertices - d->info.num_base_vertices));
    for (s = 0; s < d->S; ++s) {
        const srm_error e = segment_wavelets(d, s, scale, d->positions, 0, d->seg_energy + (size_t)s * L, zeroed);
        if (e != SRM_OK) return e;
    }
    rb.positions = d->positions;
    rb.frame = d->comps == 3;
    for (l = 1; l <= d->level; ++l)
        srm_predict_level(&d->topo, d->n, 1u << (d->level - l + 1), d->positions, srm_rebuild_vertex, &rb,
                          d->predict_scratch);
    srm_grid_to_float(&d->info.grid, d->positions, d->num_vertices, d->floats);
    srm_lattice_triangles(&d->topo, d->n, d->indices);
    return SRM_OK;
}

srm_error srm_decoder_reconstruct(srm_decoder *dec, srm_mesh *out)
{
    uint32_t scale[SRM_MAX_LEVELS + 1], s, l, any = 0;
    const uint32_t L = dec ? (dec->level ? dec->level : 1u) : 0;
    srm_error e;
    if (!dec || !out) return SRM_E_INVALID_ARGUMENT;
    memset(out, 0, sizeof *out);
    wavelet_scales(dec, scale);
    for (s = 0; s < dec->S; ++s) any |= dec->seg_new[s];
    if (!dec->rebuilt) e = rebuild_all(dec, scale);
    else e = any ? rebuild_changed(dec, scale) : SRM_OK;
    if (e != SRM_OK) {
        dec->rebuilt = 0; /* the positions are half rebuilt: start again next time */
        return e;
    }
    dec->rebuilt = 1;
    memset(dec->seg_new, 0, dec->S);
    /* Each level's energy: the segments' sums, in segment order. */
    for (l = 0; l < dec->level; ++l)
        for (s = 0; s < dec->S; ++s) out->wavelet_energy[l] += (double)dec->seg_energy[(size_t)s * L + l];
    out->level = dec->level;
    out->num_vertices = dec->num_vertices;
    out->num_faces = dec->num_faces;
    out->grid_positions = dec->positions;
    out->positions = dec->floats;
    out->indices = dec->indices;
    return SRM_OK;
}
