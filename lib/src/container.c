/*
 * container.c - opening a container, feeding it index parts and chunks, and
 * the tables a client chooses from (spec/container.md; section numbers in
 * comments refer to it). The header is header.c, the index parts index.c,
 * the rebuilding rebuild.c; the base mesh is decoded by draco.c.
 */
#include <string.h>

#include "arena.h"
#include "container.h"
#include "decoder.h"
#include "draco_internal.h"
#include "reader.h"

static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* 8.1: the base mesh section, checked against the header. */
static srm_error init_base(srm_decoder *d, const uint8_t *base, srm_arena *ws)
{
    srm_draco_mesh m;
    srm_draco_info probe;
    size_t mark = srm_arena_mark(ws), need = srm_draco_workspace_bound(d->info.num_base_faces,
                                                                         d->info.num_base_vertices);
    void *tmp = srm_arena_alloc(ws, need);
    srm_error e;
    size_t i;
    if (!tmp) return SRM_E_WORKSPACE_TOO_SMALL;
    if ((e = srm_draco_probe(base, d->info.base_size, &probe)) != SRM_OK) return e;
    /* A base whose stream asks for more than its counts allow is damaged. */
    if (srm_draco_workspace_size(&probe) > need) return SRM_E_CORRUPT;
    e = srm_draco_decode(base, d->info.base_size, tmp, need, &m);
    if (e != SRM_OK) return e;
    if (m.info.num_faces != d->info.num_base_faces || m.info.num_points != d->info.num_base_vertices)
        return SRM_E_CORRUPT;
    /* 2: the grid is the base's with base_shift more bits, at most 20. */
    if (m.grid.bits + d->info.base_shift > 20) return SRM_E_CORRUPT;
    d->info.grid = m.grid;
    d->info.grid.bits += d->info.base_shift;
    d->info.grid.shift = d->info.base_shift;
    memcpy(d->base_faces, m.indices, (size_t)m.info.num_faces * 3u * sizeof(uint32_t));
    for (i = 0; i < 3u * (size_t)m.info.num_points; ++i)
        d->base_positions[i] = (int32_t)((uint32_t)m.positions[i] << d->info.base_shift);
    srm_arena_reset(ws, mark);
    e = srm_topo_build(&d->topo, d->base_faces, d->info.num_base_faces, d->info.num_base_vertices, ws);
    if (e == SRM_E_CORRUPT) return SRM_E_BASE_TOPOLOGY;
    if (e != SRM_OK) return e;
    if (d->topo.num_edges != d->info.num_trees) return SRM_E_CORRUPT;
    return SRM_OK;
}

/* sqrt by 40 steps of Newton's method, for a normal's length (no libm).
 * Each step is a function of the last value only, so once the values repeat
 * (one value, or two in turn) the 40th is known without the steps left. */
float srm_sqrt_f(float v)
{
    float r, prev = 0.0f;
    uint32_t u;
    int i;
    if (!(v > 0.0f)) return 0.0f;
    /* Start from half the exponent: a few steps then reach the value a
     * start from max(v, 1) would have reached after many. */
    memcpy(&u, &v, sizeof u);
    u = (u >> 1) + 0x1FBD1DF5u;
    memcpy(&r, &u, sizeof r);
    if (!(r > 0.0f) || r != r || r > 3.0e38f) r = v > 1.0f ? v : 1.0f;
    for (i = 0; i < 40; ++i) {
        const float next = 0.5f * (r + v / r); /* step i + 1 */
        if (next == r) return r;
        if (i > 0 && next == prev) return (40 - i) % 2 ? prev : r; /* r_(i-1), r_i, r_(i-1), ... */
        prev = r;
        r = next;
    }
    return r;
}

/* A base vertex as floats: the output array, whose first vertices are the
 * base's, holds them from init on. */
static void base_point(const srm_decoder *d, uint32_t v, float out[3])
{
    memcpy(out, d->floats + 3 * (size_t)v, 3 * sizeof(float));
}

/* A face's unit normal (0 if degenerate), its area and the sum of 1/length
 * of its edges. */
static void face_frame(const srm_decoder *d, uint32_t f, float n[3], float *area, float *inv_len)
{
    float p[3][3], e[3][3], len;
    int i, c;
    for (i = 0; i < 3; ++i) base_point(d, d->topo.faces[3 * (size_t)f + (size_t)i], p[i]);
    for (i = 0; i < 3; ++i)
        for (c = 0; c < 3; ++c) e[i][c] = p[(i + 1) % 3][c] - p[i][c];
    n[0] = e[0][1] * -e[2][2] - e[0][2] * -e[2][1];
    n[1] = e[0][2] * -e[2][0] - e[0][0] * -e[2][2];
    n[2] = e[0][0] * -e[2][1] - e[0][1] * -e[2][0];
    len = srm_sqrt_f(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    *area = 0.5f * len;
    for (c = 0; c < 3; ++c) n[c] = len > 0.0f ? n[c] / len : 0.0f;
    *inv_len = 0.0f;
    for (i = 0; i < 3; ++i) {
        const float l = srm_sqrt_f(e[i][0] * e[i][0] + e[i][1] * e[i][1] + e[i][2] * e[i][2]);
        if (l > 0.0f) *inv_len += 1.0f / l;
    }
}

/* Section 9 (not normative): each segment's normal, C, bounding sphere and
 * the spread of its support's normals, from the base mesh. A tree's
 * segment normal is the sum of the unit normals of the faces beside its
 * base edge (a boundary edge's one face counted twice); a segment's, the
 * normalised sum over its trees. C is the mean over the trees of the
 * paper's Eq. 21 with the product the design corrects. */
typedef struct face_info {
    float n[3], area, inv_len;
} face_info;

static void init_segments(srm_decoder *d, face_info *fi)
{
    const srm_topo *t = &d->topo;
    const uint32_t G = d->info.segment_trees;
    uint32_t s, f;
    for (f = 0; f < t->num_faces; ++f) face_frame(d, f, fi[f].n, &fi[f].area, &fi[f].inv_len);
    for (s = 0; s < d->S; ++s) {
        const uint32_t k0 = s * G, k1 = k0 + G < t->num_edges ? k0 + G : t->num_edges;
        float *N = d->seg_normal + 3 * (size_t)s, *C = d->seg_center + 3 * (size_t)s;
        float sum[3] = {0, 0, 0}, cen[3] = {0, 0, 0}, len, radius2 = 0, most = 0, cs = 0;
        int away = 0;
        uint32_t k, i, c;
        for (k = k0; k < k1; ++k) {
            const uint32_t h = t->edge_he[k];
            const face_info *f1 = &fi[h / 3], *f2 = t->twin[h] >= 0 ? &fi[(uint32_t)t->twin[h] / 3] : f1;
            float p[2][3];
            if (f2 != f1) cs += (f1->area + f2->area) * (f1->inv_len + f2->inv_len) * (f1->inv_len + f2->inv_len) / 72.0f;
            else cs += f1->area * f1->inv_len * f1->inv_len / 9.0f;
            for (c = 0; c < 3; ++c) sum[c] += f1->n[c] + f2->n[c];
            base_point(d, srm_he_tail(t, h), p[0]);
            base_point(d, srm_he_head(t, h), p[1]);
            for (c = 0; c < 3; ++c) cen[c] += 0.5f * (p[0][c] + p[1][c]);
        }
        len = srm_sqrt_f(sum[0] * sum[0] + sum[1] * sum[1] + sum[2] * sum[2]);
        for (c = 0; c < 3; ++c) {
            N[c] = len > 0.0f ? sum[c] / len : 0.0f;
            C[c] = cen[c] / (float)(k1 - k0);
        }
        d->seg_c[s] = cs / (float)(k1 - k0);
        /* The sphere holds the faces beside every base edge; the support
         * (those faces and the faces across their other edges) sets the
         * spread. */
        for (k = k0; k < k1; ++k) {
            const uint32_t h = t->edge_he[k];
            uint32_t faces[8], nf = 0, m;
            faces[nf++] = h / 3;
            if (t->twin[h] >= 0) faces[nf++] = (uint32_t)t->twin[h] / 3;
            for (i = 0, m = nf; i < m; ++i)
                for (c = 0; c < 3; ++c) {
                    const int32_t o = t->twin[3 * faces[i] + c];
                    uint32_t g, q;
                    if (o < 0) continue;
                    g = (uint32_t)o / 3;
                    for (q = 0; q < nf && faces[q] != g; ++q) {}
                    if (q == nf) faces[nf++] = g;
                }
            for (i = 0; i < nf; ++i) {
                const float *n = fi[faces[i]].n;
                float x[3], dot;
                for (c = 0; c < 3; ++c) {
                    float p[3], dx, dy, dz, r2;
                    base_point(d, t->faces[3 * (size_t)faces[i] + c], p);
                    dx = p[0] - C[0];
                    dy = p[1] - C[1];
                    dz = p[2] - C[2];
                    r2 = dx * dx + dy * dy + dz * dz;
                    if (i < 2 && r2 > radius2) radius2 = r2;
                }
                if (!(fi[faces[i]].area > 0.0f)) continue; /* a degenerate face has no normal to hold */
                dot = N[0] * n[0] + N[1] * n[1] + N[2] * n[2];
                if (dot <= 0.0f) away = 1;
                x[0] = N[1] * n[2] - N[2] * n[1];
                x[1] = N[2] * n[0] - N[0] * n[2];
                x[2] = N[0] * n[1] - N[1] * n[0];
                dot = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
                if (dot > most) most = dot;
            }
        }
        /* The largest distance as the root of the largest square: one
         * root a segment rather than one a corner. */
        d->seg_radius[s] = srm_sqrt_f(radius2);
        most = srm_sqrt_f(most);
        d->seg_spread[s] = away || !(len > 0.0f) ? 1.0f : most < 1.0f ? most : 1.0f;
    }
}

srm_error srm_decoder_init(srm_decoder **out, void *workspace, size_t workspace_size, const void *head,
                           size_t head_size, uint32_t level)
{
    const uint8_t *h = (const uint8_t *)head;
    srm_arena ws;
    srm_decoder *d;
    srm_info info;
    srm_error e;
    uint32_t S, J, G, k, cb;
    size_t chunks, part0;
    if (!out) return SRM_E_INVALID_ARGUMENT;
    *out = 0;
    if ((e = srm_read_header(head, head_size, &info)) != SRM_OK) return e;
    if (level > info.levels) return SRM_E_INVALID_ARGUMENT;
    if (head_size < info.head_size) return SRM_E_TRUNCATED;
    /* 0: a mesh too large to number (2^31 vertices or more) or to size. */
    if (srm_decoder_workspace_size(&info, level) == 0) return SRM_E_LIMIT;
    if (workspace_size < srm_decoder_workspace_size(&info, level)) return SRM_E_WORKSPACE_TOO_SMALL;
    if ((e = srm_arena_init(&ws, workspace, workspace_size)) != SRM_OK) return e;
    /* 3.1: part 0's CRC covers the base mesh and the part. */
    part0 = (size_t)info.header_size + info.base_size;
    if (srm_crc32(0, h + info.header_size, (size_t)info.base_size + info.part0_size - 4) !=
        le32(h + part0 + info.part0_size - 4))
        return SRM_E_CRC;

    S = info.num_segments;
    J = info.layers;
    G = info.segment_trees < info.num_trees ? info.segment_trees : info.num_trees;
    chunks = (size_t)S * J;
    d = (srm_decoder *)srm_arena_alloc(&ws, sizeof *d);
    if (!d) return SRM_E_WORKSPACE_TOO_SMALL;
    memset(d, 0, sizeof *d);
    d->info = info;
    d->level = level;
    d->n = 1u << level;
    d->S = S;
    d->J = J;
    d->num_vertices = (uint32_t)srm_level_vertices(&info, level);
    d->num_faces = (uint32_t)srm_level_faces(&info, level);
    d->stride = srm_shape_count(info.levels, 0);
    d->seg_g0 = (float *)srm_arena_alloc(&ws, (size_t)S * 10u * sizeof(float));
    d->seg_first = (uint32_t *)srm_arena_alloc(&ws, (size_t)S * 3u * sizeof(uint32_t));
    d->seg_code = (uint16_t *)srm_arena_alloc(&ws, (size_t)S * 6u * sizeof(uint16_t));
    d->seg_state = (uint8_t *)srm_arena_alloc(&ws, (size_t)S * 3u);
    d->chunk_size = (uint32_t *)srm_arena_alloc(&ws, chunks * 2u * sizeof(uint32_t));
    d->chunk_g = (float *)srm_arena_alloc(&ws, chunks * sizeof(float));
    d->store = (uint8_t *)srm_arena_alloc(&ws, (size_t)(info.file_size - info.head_size));
    d->base_faces = (uint32_t *)srm_arena_alloc(&ws, (size_t)info.num_base_faces * 3u * sizeof(uint32_t));
    d->positions = (int32_t *)srm_arena_alloc(&ws, (size_t)d->num_vertices * 3u * sizeof(int32_t));
    d->floats = (float *)srm_arena_alloc(&ws, (size_t)d->num_vertices * 3u * sizeof(float));
    d->indices = (uint32_t *)srm_arena_alloc(&ws, (size_t)d->num_faces * 3u * sizeof(uint32_t));
    d->comps = info.flags & SRM_FLAG_FRAME ? 3u : 1u;
    d->forest_stride = d->comps * d->stride;
    d->tree_boundary = (uint8_t *)srm_arena_alloc(&ws, info.num_trees);
    d->coef = (srm_coef *)srm_arena_alloc(&ws, (size_t)G * d->forest_stride * sizeof(srm_coef));
    d->pieces = (srm_piece *)srm_arena_alloc(&ws, ((size_t)J + 1u) * sizeof(srm_piece));
    d->vids = (uint32_t *)srm_arena_alloc(&ws, (size_t)d->stride * sizeof(uint32_t));
    if (!d->seg_g0 || !d->seg_first || !d->seg_code || !d->seg_state || !d->chunk_size || !d->chunk_g ||
        (!d->store && info.file_size > info.head_size) || !d->base_faces || !d->positions || !d->floats ||
        !d->indices || !d->tree_boundary || !d->coef || !d->pieces || !d->vids)
        return SRM_E_WORKSPACE_TOO_SMALL;
    d->seg_c = d->seg_g0 + S;
    d->seg_radius = d->seg_c + S;
    d->seg_spread = d->seg_radius + S;
    d->seg_normal = d->seg_spread + S;
    d->seg_center = d->seg_normal + 3 * (size_t)S;
    d->seg_chunks = d->seg_first + S;
    d->seg_held = d->seg_chunks + S;
    /* index.c's scratch: S entries past the codes and past the states. */
    d->seg_g0_code = d->seg_code + 2 * (size_t)S;
    d->seg_rise = d->seg_code + 4 * (size_t)S;
    memset(d->seg_code, 0, (size_t)S * 6u * sizeof(uint16_t));
    d->seg_open = d->seg_state + 2 * (size_t)S;
    d->chunk_offset = d->chunk_size + chunks;
    d->base_positions = d->positions; /* base vertices come first */
    /* Entries of parts not held yet read as empty chunks. */
    memset(d->chunk_size, 0, chunks * 2u * sizeof(uint32_t));
    memset(d->chunk_g, 0, chunks * sizeof(float));
    for (k = 0; k < S; ++k) {
        d->seg_first[k] = k * J;
        d->seg_chunks[k] = d->seg_held[k] = 0;
        d->seg_state[k] = SEG_WAITING;
        d->seg_open[k] = 1;
    }
    if ((e = srm_shape_build(&d->shape[0], info.levels, 0, &ws)) != SRM_OK) return e;
    if ((e = srm_shape_build(&d->shape[1], info.levels, 1, &ws)) != SRM_OK) return e;
    if (d->comps == 3) {
        if ((e = srm_shape_build_frame(&d->fshape[0], &d->shape[0], &ws)) != SRM_OK) return e;
        if ((e = srm_shape_build_frame(&d->fshape[1], &d->shape[1], &ws)) != SRM_OK) return e;
    }
    d->spiht_scratch = srm_arena_alloc(&ws, srm_spiht_scratch_size(G, d->forest_stride));
    d->tree_scratch = srm_arena_alloc(&ws, (size_t)d->stride * 2u * sizeof(srm_pt));
    d->predict_scratch = srm_arena_alloc(&ws, srm_predict_scratch_size(d->n, info.num_base_faces,
                                                                       info.num_base_vertices));
    if (!d->spiht_scratch || !d->tree_scratch || !d->predict_scratch) return SRM_E_WORKSPACE_TOO_SMALL;
    d->seg_new = (uint8_t *)srm_arena_alloc(&ws, S);
    d->seg_energy = (float *)srm_arena_alloc(&ws, (size_t)S * (level ? level : 1u) * sizeof(float));
    d->dirty = (uint8_t *)srm_arena_alloc(&ws, ((size_t)d->num_vertices + 7u) / 8u);
    d->face_dirty = (uint8_t *)srm_arena_alloc(&ws, (size_t)info.num_base_faces * 2u);
    if (!d->seg_new || !d->seg_energy || !d->dirty || !d->face_dirty) return SRM_E_WORKSPACE_TOO_SMALL;
    d->face_walk = d->face_dirty + info.num_base_faces;
    memset(d->seg_new, 1, S);
    d->rebuilt = 0;
    if ((e = init_base(d, h + info.header_size, &ws)) != SRM_OK) return e;
    for (k = 0; k < info.num_trees; ++k) d->tree_boundary[k] = d->topo.twin[d->topo.edge_he[k]] < 0;
    cb = srm_crease_bytes(&info);
    if (cb) { /* 3.1: edge k's bit is bit k mod 8 of byte k / 8; the bits past the last edge are 0 */
        d->crease = (uint8_t *)srm_arena_alloc(&ws, info.num_trees);
        if (!d->crease) return SRM_E_WORKSPACE_TOO_SMALL;
        for (k = 0; k < info.num_trees; ++k) d->crease[k] = (uint8_t)(h[part0 + k / 8u] >> (k % 8u) & 1u);
        if (info.num_trees % 8u && h[part0 + cb - 1] >> (info.num_trees % 8u)) return SRM_E_CORRUPT;
        if ((e = srm_topo_set_creases(&d->topo, d->crease)) != SRM_OK) return e;
    }
    srm_grid_to_float(&d->info.grid, d->base_positions, info.num_base_vertices, d->floats);
    {
        const size_t mark = srm_arena_mark(&ws);
        face_info *fi = (face_info *)srm_arena_alloc(&ws, (size_t)info.num_base_faces * sizeof(face_info));
        if (!fi) return SRM_E_WORKSPACE_TOO_SMALL;
        init_segments(d, fi);
        srm_arena_reset(&ws, mark);
    }
    d->part_offset[0] = part0;
    d->part_size[0] = info.part0_size;
    d->parts_known = 1;
    srm_index_ctx_init(&d->ctx);
    if ((e = srm_index_part(d, 0, h + part0 + cb, (size_t)info.part0_size - 4 - cb)) != SRM_OK) return e;
    d->held_bytes = info.head_size;
    *out = d;
    return SRM_OK;
}

const srm_info *srm_decoder_info(const srm_decoder *dec) { return dec ? &dec->info : 0; }

/* ---- 8.2: feeding ------------------------------------------------------- */

enum { UNIT_PART = 0, UNIT_CHUNK = 1 };

typedef struct unit {
    int kind;
    uint32_t layer, segment;
    uint64_t size;
} unit;

/* The non-empty chunk of layer j that starts at `at` (layer j's part held):
 * the first segment whose chunk starts at or after it. */
static int chunk_at(const srm_decoder *d, uint32_t j, uint64_t at, unit *u)
{
    uint32_t lo = 0, hi = d->S, s;
    while (lo < hi) { /* first s with offset >= at */
        const uint32_t mid = lo + (hi - lo) / 2;
        if (d->chunk_offset[mid * d->J + j] < at) lo = mid + 1;
        else hi = mid;
    }
    for (s = lo; s < d->S && d->chunk_offset[s * d->J + j] == at; ++s)
        if (d->chunk_size[s * d->J + j]) {
            u->kind = UNIT_CHUNK;
            u->layer = j;
            u->segment = s;
            u->size = d->chunk_size[s * d->J + j];
            return 1;
        }
    return 0; /* inside a chunk */
}

/* The unit that starts at file offset `at`, among those the decoder can
 * place: parts up to the next one it needs, chunks of layers whose part it
 * holds. 0 if none starts there. Parts and layers lie in file order, so the
 * last part at or before `at` decides. */
static int locate(const srm_decoder *d, uint64_t at, unit *u)
{
    const uint32_t top = d->parts_held < d->J ? d->parts_held : d->J - 1; /* the last placeable part */
    uint32_t lo = 0, hi = top + 1, j;
    while (hi - lo > 1) { /* the last j <= top with part_offset[j] <= at */
        const uint32_t mid = lo + (hi - lo) / 2;
        if (d->part_offset[mid] <= at) lo = mid;
        else hi = mid;
    }
    j = lo;
    if (j > 0 && at == d->part_offset[j]) {
        u->kind = UNIT_PART;
        u->layer = j;
        u->segment = 0;
        u->size = d->part_size[j];
        return 1;
    }
    if (j < d->parts_held && at >= d->part_offset[j] + d->part_size[j] && at < d->layer_end[j])
        return chunk_at(d, j, at, u);
    return 0;
}

/* A held chunk, or the next one its segment needs: every chunk between
 * the ones held and it is empty. */
static int chunk_fits(const srm_decoder *d, uint32_t s, uint32_t j)
{
    uint32_t i;
    for (i = d->seg_held[s]; i < j; ++i)
        if (d->chunk_size[s * d->J + i]) return 0;
    return 1;
}

/* A later part ends with one check byte, the low byte of its CRC-32
 * (3.1): a CRC-32 of its own would be a third of a typical part. */
static srm_error take_part(srm_decoder *d, uint32_t j, const uint8_t *p, uint64_t size)
{
    if ((srm_crc32(0, p, (size_t)size - 1) & 0xFFu) != p[size - 1]) return SRM_E_CRC;
    return srm_index_part(d, j, p, (size_t)size - 1);
}

/* Walks the units of [off, off + size) in order, taking each. With `stream`
 * set, a unit that does not fit in the range ends the walk without an
 * error. *taken: the bytes of the units walked. */
static srm_error walk(srm_decoder *d, uint64_t off, const uint8_t *bytes, uint64_t size, int stream,
                      uint64_t *taken)
{
    uint64_t pos = 0;
    srm_error e = SRM_OK;
    while (pos < size) {
        unit u;
        if (!locate(d, off + pos, &u)) {
            e = SRM_E_CHUNK_ORDER;
            break;
        }
        if (u.size > size - pos) {
            if (!stream) {
                e = SRM_E_CHUNK_ORDER;
            } else if (u.kind == UNIT_CHUNK && u.layer >= d->seg_held[u.segment] &&
                       chunk_fits(d, u.segment, u.layer)) {
                /* The start of the next chunk of its segment: kept, not held. */
                const uint32_t c = u.segment * d->J + u.layer;
                memcpy(d->store + (d->chunk_offset[c] - d->info.head_size), bytes + pos, (size_t)(size - pos));
                if (d->partial_size) d->seg_new[d->partial_segment] = 1; /* it loses its partial chunk */
                d->seg_new[u.segment] = 1;
                d->partial_segment = u.segment;
                d->partial_layer = u.layer;
                d->partial_size = (uint32_t)(size - pos);
            }
            break;
        }
        if (u.kind == UNIT_PART) {
            if (u.layer == d->parts_held) {
                if ((e = take_part(d, u.layer, bytes + pos, u.size)) != SRM_OK) break;
                d->held_bytes += u.size;
            }
        } else {
            const uint32_t s = u.segment, j = u.layer;
            if (j >= d->seg_held[s]) {
                if (!chunk_fits(d, s, j)) {
                    e = SRM_E_CHUNK_ORDER;
                    break;
                }
                memcpy(d->store + (d->chunk_offset[s * d->J + j] - d->info.head_size), bytes + pos, (size_t)u.size);
                d->seg_held[s] = j + 1;
                d->seg_new[s] = 1;
                d->held_bytes += u.size;
                ++d->chunks_held;
                if (d->partial_size && d->partial_segment == s) d->partial_size = 0; /* now whole */
            }
        }
        pos += u.size;
    }
    if (taken) *taken = pos;
    return e;
}

srm_error srm_decoder_feed(srm_decoder *dec, uint64_t file_offset, const void *bytes, size_t size)
{
    if (!dec || (!bytes && size)) return SRM_E_INVALID_ARGUMENT;
    if (file_offset > dec->info.file_size || size > dec->info.file_size - file_offset) return SRM_E_CHUNK_ORDER;
    return walk(dec, file_offset, (const uint8_t *)bytes, size, 0, 0);
}

srm_error srm_decoder_feed_stream(srm_decoder *dec, uint64_t file_offset, const void *bytes, size_t size,
                                  uint64_t *taken)
{
    uint64_t n = size;
    if (taken) *taken = 0;
    if (!dec || !taken || (!bytes && size)) return SRM_E_INVALID_ARGUMENT;
    if (file_offset > dec->info.file_size) return SRM_E_CHUNK_ORDER;
    if (n > dec->info.file_size - file_offset) n = dec->info.file_size - file_offset;
    if (file_offset < dec->info.head_size) { /* the head: the decoder has it */
        const uint64_t skip = dec->info.head_size - file_offset;
        srm_error e;
        if (n <= skip) {
            *taken = n;
            return SRM_OK;
        }
        e = walk(dec, dec->info.head_size, (const uint8_t *)bytes + skip, n - skip, 1, taken);
        *taken += skip;
        return e;
    }
    return walk(dec, file_offset, (const uint8_t *)bytes, n, 1, taken);
}

/* ---- what the decoder holds --------------------------------------------- */

srm_error srm_decoder_segment(const srm_decoder *dec, uint32_t segment, srm_segment_info *out)
{
    const uint32_t G = dec ? dec->info.segment_trees : 0;
    uint32_t j;
    if (!dec || !out || segment >= dec->S) return SRM_E_INVALID_ARGUMENT;
    memset(out, 0, sizeof *out);
    out->first_tree = segment * G;
    out->num_trees = dec->info.num_trees - out->first_tree < G ? dec->info.num_trees - out->first_tree : G;
    memcpy(out->normal, dec->seg_normal + 3 * (size_t)segment, sizeof out->normal);
    out->c = dec->seg_c[segment];
    out->g0 = dec->seg_g0[segment];
    out->num_chunks = dec->seg_chunks[segment];
    out->held = dec->seg_held[segment];
    out->complete = dec->seg_state[segment] == SEG_COMPLETE || dec->seg_state[segment] == SEG_EMPTY;
    for (j = 0; j < out->num_chunks; ++j) out->bytes += dec->chunk_size[segment * dec->J + j];
    return SRM_OK;
}

srm_error srm_decoder_chunk(const srm_decoder *dec, uint32_t segment, uint32_t chunk, uint32_t *size,
                            uint64_t *offset, float *g)
{
    uint32_t c;
    if (!dec || segment >= dec->S || chunk >= dec->seg_chunks[segment]) return SRM_E_INVALID_ARGUMENT;
    c = segment * dec->J + chunk;
    if (size) *size = dec->chunk_size[c];
    if (offset) *offset = dec->chunk_offset[c];
    if (g) *g = dec->chunk_g[c];
    return SRM_OK;
}

srm_error srm_decoder_status(const srm_decoder *dec, srm_status *out)
{
    uint64_t at;
    uint32_t j, s;
    if (!dec || !out) return SRM_E_INVALID_ARGUMENT;
    memset(out, 0, sizeof *out);
    out->parts_held = dec->parts_held;
    out->parts_known = dec->parts_known;
    if (dec->parts_held < dec->J) {
        out->next_part_offset = dec->part_offset[dec->parts_held];
        out->next_part_size = dec->part_size[dec->parts_held];
    }
    out->bytes_held = dec->held_bytes;
    out->chunks_held = dec->chunks_held;
    out->partial_bytes = dec->partial_size;
    /* The longest prefix: the head, then layer after layer while every
     * chunk of it is held, and the part after it. */
    at = dec->info.head_size;
    for (j = 0; j < dec->parts_held; ++j) {
        if (j > 0) at = dec->part_offset[j] + dec->part_size[j];
        for (s = 0; s < dec->S; ++s) {
            const uint32_t c = s * dec->J + j;
            if (dec->chunk_size[c] && dec->seg_held[s] <= j) {
                out->prefix_held = dec->chunk_offset[c];
                return SRM_OK;
            }
        }
        at = dec->layer_end[j];
    }
    out->prefix_held = at;
    return SRM_OK;
}

srm_error srm_decoder_part(const srm_decoder *dec, uint32_t part, uint64_t *offset, uint64_t *size)
{
    if (!dec || part >= dec->parts_known) return SRM_E_INVALID_ARGUMENT;
    if (offset) *offset = dec->part_offset[part];
    if (size) *size = dec->part_size[part];
    return SRM_OK;
}

srm_error srm_decoder_tables(const srm_decoder *dec, srm_tables *out)
{
    if (!dec || !out) return SRM_E_INVALID_ARGUMENT;
    out->num_segments = dec->S;
    out->num_chunks = dec->S * dec->J;
    out->seg_chunks = dec->seg_chunks;
    out->seg_first = dec->seg_first;
    out->seg_g0 = dec->seg_g0;
    out->seg_normal = dec->seg_normal;
    out->seg_c = dec->seg_c;
    out->seg_center = dec->seg_center;
    out->seg_radius = dec->seg_radius;
    out->seg_spread = dec->seg_spread;
    out->seg_held = dec->seg_held;
    out->seg_open = dec->seg_open;
    out->chunk_size = dec->chunk_size;
    out->chunk_offset = dec->chunk_offset;
    out->chunk_g = dec->chunk_g;
    return SRM_OK;
}
