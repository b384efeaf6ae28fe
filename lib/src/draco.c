/*
 * draco.c - the Draco base-mesh profile: header, sequential connectivity,
 * the quantized POSITION attribute, and the dispatch to the edgebreaker
 * method (draco_edgebreaker.c, draco_sequencer.c, draco_prediction.c).
 * spec/base-mesh.md is the normative text; section numbers in comments
 * refer to it.
 */
#include <string.h>

#include "arena.h"
#include "draco_edgebreaker.h"
#include "draco_internal.h"
#include "draco_prediction.h"
#include "draco_sequencer.h"
#include "reader.h"
#include "symbols.h"

enum {
    GEOMETRY_POINT_CLOUD = 0,
    GEOMETRY_TRIANGULAR_MESH = 1,
    METHOD_SEQUENTIAL = 0,
    METHOD_EDGEBREAKER = 1,
    FLAG_METADATA = 0x8000,
    ATTRIBUTE_POSITION = 0,
    DATA_TYPE_FLOAT32 = 9,
    DATA_TYPE_COUNT = 12,
    CODER_GENERIC = 0,
    CODER_INTEGER = 1,
    CODER_QUANTIZATION = 2,
    CODER_NORMALS = 3,
    PREDICTION_NONE = SRM_PRED_NONE,
    PREDICTION_DIFFERENCE = SRM_PRED_DIFFERENCE,
    PREDICTION_COUNT = SRM_PRED_COUNT,
    MESH_VERTEX_ATTRIBUTE = 0,
    TRANSFORM_WRAP = 1,
    TRANSFORM_COUNT = 4,
    MIN_GRID_BITS = 8,
    MAX_GRID_BITS = 20
};

/* 3.1: the 11-byte header. */
static srm_error read_header(srm_rd *r, srm_draco_info *info)
{
    static const char magic[5] = {'D', 'R', 'A', 'C', 'O'};
    uint8_t type;
    size_t n = srm_rd_left(r) < 5 ? srm_rd_left(r) : 5;
    srm_error e;
    if (n > 0 && memcmp(srm_rd_ptr(r), magic, n) != 0) return SRM_E_DRACO_MAGIC;
    if ((e = srm_rd_skip(r, 5)) != SRM_OK) return e;
    if ((e = srm_rd_u8(r, &info->version_major)) != SRM_OK) return e;
    if ((e = srm_rd_u8(r, &info->version_minor)) != SRM_OK) return e;
    if ((e = srm_rd_u8(r, &type)) != SRM_OK) return e;
    if ((e = srm_rd_u8(r, &info->method)) != SRM_OK) return e;
    if ((e = srm_rd_u16(r, &info->flags)) != SRM_OK) return e;
    /* Type first: point clouds have version numbers of their own (2.3). */
    if (type == GEOMETRY_POINT_CLOUD) return SRM_E_DRACO_GEOMETRY;
    if (type != GEOMETRY_TRIANGULAR_MESH) return SRM_E_CORRUPT;
    if (info->version_major != 2 || info->version_minor != 2) return SRM_E_DRACO_VERSION;
    if (info->method != METHOD_SEQUENTIAL && info->method != METHOD_EDGEBREAKER) return SRM_E_CORRUPT;
    if (info->flags & FLAG_METADATA) return SRM_E_DRACO_METADATA;
    return SRM_OK;
}

/* 3.2: face and point counts of the sequential method. */
static srm_error read_counts(srm_rd *r, srm_draco_info *info)
{
    srm_error e;
    if ((e = srm_rd_var32(r, &info->num_faces)) != SRM_OK) return e;
    if ((e = srm_rd_var32(r, &info->num_points)) != SRM_OK) return e;
    /* 3 * faces must fit 32 bits (as in libdraco). libdraco also demands 3
     * input bytes per face here, which rejects well-compressed streams its
     * own encoder writes; we check the bytes where they are read instead. */
    if (info->num_faces > 0xFFFFFFFFu / 3) return SRM_E_CORRUPT;
    if (info->num_points > 0xFFFFFFFFu / 3) return SRM_E_LIMIT;
    return SRM_OK;
}

srm_error srm_draco_probe(const void *src, size_t size, srm_draco_info *info)
{
    srm_rd r;
    srm_error e;
    if (!info || (!src && size)) return SRM_E_INVALID_ARGUMENT;
    memset(info, 0, sizeof *info);
    info->prediction = PREDICTION_NONE;
    srm_rd_init(&r, src, size);
    if ((e = read_header(&r, info)) != SRM_OK) return e;
    return info->method == METHOD_EDGEBREAKER ? srm_eb_read_counts(&r, info) : read_counts(&r, info);
}

static size_t sequential_workspace_size(uint32_t num_faces, uint32_t num_points)
{
    const uint32_t most = num_faces > num_points ? num_faces : num_points;
    size_t n = srm_ws_array((size_t)num_faces * 3u, sizeof(uint32_t));
    n = srm_ws_add(n, srm_ws_array((size_t)num_points * 3u, sizeof(int32_t)));
    return srm_ws_add(n, srm_symbols_workspace_size(most * 3u));
}

/* Faces, positions, the corner table and traversal, and the values in
 * coding order. The attribute traversal is named after the connectivity,
 * so room is kept for the larger of the two. */
static size_t edgebreaker_workspace_size(const srm_draco_info *info)
{
    const uint32_t v = srm_eb_max_vertices(info);
    size_t n = srm_ws_array((size_t)info->num_faces * 3u, sizeof(uint32_t));
    n = srm_ws_add(n, srm_ws_array((size_t)v * 3u, sizeof(int32_t)));
    n = srm_ws_add(n, srm_eb_connectivity_workspace_size(info));
    n = srm_ws_add(n, srm_sequence_workspace_size(info->num_faces, v, SRM_SEQ_PREDICTION_DEGREE));
    n = srm_ws_add(n, srm_ws_array((size_t)v * 3u, sizeof(int32_t)));
    return srm_ws_add(n, srm_symbols_workspace_size(v * 3u));
}

size_t srm_draco_workspace_bound(uint32_t num_faces, uint32_t num_points)
{
    srm_draco_info info;
    size_t a, b;
    if (num_faces > 0xFFFFFFFFu / 3 || num_points > 0xFFFFFFFFu / 3) return 0;
    memset(&info, 0, sizeof info);
    info.method = METHOD_EDGEBREAKER;
    info.traversal = SRM_EB_TRAVERSAL_VALENCE;
    info.num_faces = num_faces;
    info.num_points = num_points;
    /* A valid stream counts its vertices as the decoder ends up with them,
     * and has at most one split symbol and one split event a face. */
    info.num_encoded_vertices = num_points;
    info.num_symbols = num_faces;
    info.num_split_symbols = num_faces;
    info.num_topology_splits = num_faces;
    a = sequential_workspace_size(num_faces, num_points);
    b = edgebreaker_workspace_size(&info);
    if (a == 0 || b == 0) return 0;
    return srm_ws_add(a > b ? a : b, SRM_ALIGN);
}

size_t srm_draco_workspace_size(const srm_draco_info *info)
{
    size_t n;
    if (!info || info->num_faces > 0xFFFFFFFFu / 3 || info->num_points > 0xFFFFFFFFu / 3)
        return 0;
    n = info->method == METHOD_EDGEBREAKER ? edgebreaker_workspace_size(info)
                                           : sequential_workspace_size(info->num_faces, info->num_points);
    return srm_ws_add(n, SRM_ALIGN); /* slack for aligning the workspace */
}

/* 3.3: face indices, either entropy-coded differences or plain integers. */
static srm_error read_connectivity(srm_rd *r, srm_draco_info *info,
                                   uint32_t *idx, srm_arena *ws)
{
    const uint32_t count = info->num_faces * 3u;
    uint8_t method;
    uint32_t i;
    srm_error e;
    if ((e = srm_rd_u8(r, &method)) != SRM_OK) return e;
    if (method == 0) {
        uint32_t last = 0;
        if ((e = srm_symbols_decode(r, count, 1, idx, ws, &info->index_coding)) != SRM_OK)
            return e;
        for (i = 0; i < count; ++i) {
            uint32_t v = idx[i], diff = v >> 1;
            if (v & 1u) {
                if (diff > last) return SRM_E_CORRUPT;
                last -= diff;
            } else {
                if (diff > 0x7FFFFFFFu - last) return SRM_E_CORRUPT;
                last += diff;
            }
            idx[i] = last;
        }
    } else if (method == 1) {
        const uint32_t p = info->num_points;
        const unsigned width = p < 256u ? 1 : p < 65536u ? 2 : p < (1u << 21) ? 0 : 4;
        info->index_coding = count ? SRM_DRACO_CODING_PLAIN : SRM_DRACO_CODING_NONE;
        if (width && srm_rd_left(r) / width < count) return SRM_E_TRUNCATED;
        for (i = 0; i < count; ++i) {
            e = width ? srm_rd_uint_n(r, width, &idx[i]) : srm_rd_var32(r, &idx[i]);
            if (e) return e;
        }
    } else {
        return SRM_E_CORRUPT;
    }
    for (i = 0; i < count; ++i)
        if (idx[i] >= info->num_points) return SRM_E_CORRUPT;
    return SRM_OK;
}

/* 3.4 (and 10.1 for edgebreaker): the attribute descriptor; the profile
 * allows exactly one. */
static srm_error read_attribute_header(srm_rd *r, const srm_draco_info *info, int *sequencer)
{
    uint8_t num_decoders, type, data_type, components, normalized, coder;
    uint32_t num_attributes, unique_id;
    srm_error e;
    if ((e = srm_rd_u8(r, &num_decoders)) != SRM_OK) return e;
    if (num_decoders != 1) return SRM_E_DRACO_ATTRIBUTES;
    if (info->method == METHOD_EDGEBREAKER) {
        int8_t data_id;
        uint8_t decoder_type, traversal;
        /* Which connectivity the decoder uses (-1: the positions'), per
         * vertex or per corner, and the traversal giving the value order. */
        if ((e = srm_rd_i8(r, &data_id)) != SRM_OK) return e;
        if ((e = srm_rd_u8(r, &decoder_type)) != SRM_OK) return e;
        if ((e = srm_rd_u8(r, &traversal)) != SRM_OK) return e;
        if (data_id != -1 || decoder_type != MESH_VERTEX_ATTRIBUTE) return SRM_E_CORRUPT;
        if (traversal != SRM_SEQ_DEPTH_FIRST && traversal != SRM_SEQ_PREDICTION_DEGREE) return SRM_E_CORRUPT;
        *sequencer = traversal;
    }
    if ((e = srm_rd_var32(r, &num_attributes)) != SRM_OK) return e;
    if (num_attributes == 0) return SRM_E_CORRUPT;
    if (num_attributes != 1) return SRM_E_DRACO_ATTRIBUTES;
    if ((e = srm_rd_u8(r, &type)) != SRM_OK) return e;
    if ((e = srm_rd_u8(r, &data_type)) != SRM_OK) return e;
    if ((e = srm_rd_u8(r, &components)) != SRM_OK) return e;
    if ((e = srm_rd_u8(r, &normalized)) != SRM_OK) return e;
    if ((e = srm_rd_var32(r, &unique_id)) != SRM_OK) return e;
    if ((e = srm_rd_u8(r, &coder)) != SRM_OK) return e;
    if (data_type == 0 || data_type >= DATA_TYPE_COUNT) return SRM_E_CORRUPT;
    if (type != ATTRIBUTE_POSITION || data_type != DATA_TYPE_FLOAT32 || components != 3)
        return SRM_E_DRACO_ATTRIBUTE_TYPE;
    if (coder > CODER_NORMALS) return SRM_E_CORRUPT;
    if (coder != CODER_QUANTIZATION) return SRM_E_DRACO_ATTRIBUTE_CODING;
    (void)normalized;
    (void)unique_id;
    return SRM_OK;
}

/* 3.5: the quantized values, before prediction is undone. */
static srm_error read_values(srm_rd *r, srm_draco_info *info, uint32_t *v,
                             uint32_t count, srm_arena *ws)
{
    uint8_t compressed, nbytes;
    uint32_t i;
    srm_error e;
    /* libdraco reads this byte whatever the prediction, NONE included. */
    if ((e = srm_rd_u8(r, &compressed)) != SRM_OK) return e;
    if (compressed) return srm_symbols_decode(r, count, 3, v, ws, &info->position_coding);
    if ((e = srm_rd_u8(r, &nbytes)) != SRM_OK) return e;
    if (nbytes < 1 || nbytes > 4) return SRM_E_CORRUPT;
    info->position_coding = count ? SRM_DRACO_CODING_PLAIN : SRM_DRACO_CODING_NONE;
    if (srm_rd_left(r) / nbytes < count) return SRM_E_TRUNCATED;
    for (i = 0; i < count; ++i)
        if ((e = srm_rd_uint_n(r, nbytes, &v[i])) != SRM_OK) return e;
    return SRM_OK;
}

/* 3.7: quantization parameters, which follow the values. */
static srm_error read_grid(srm_rd *r, srm_grid *g)
{
    uint8_t bits;
    int c;
    srm_error e;
    for (c = 0; c < 3; ++c)
        if ((e = srm_rd_f32(r, &g->origin[c])) != SRM_OK) return e;
    if ((e = srm_rd_f32(r, &g->range)) != SRM_OK) return e;
    if ((e = srm_rd_u8(r, &bits)) != SRM_OK) return e;
    if (bits > 31) return SRM_E_CORRUPT;
    if (bits < MIN_GRID_BITS || bits > MAX_GRID_BITS) return SRM_E_DRACO_QUANTIZATION;
    g->bits = bits;
    g->shift = 0;
    for (c = 0; c < 3; ++c)
        if (!srm_f32_is_finite(g->origin[c])) return SRM_E_CORRUPT;
    if (!srm_f32_is_finite(g->range) || !(g->range > 0.0f)) return SRM_E_CORRUPT;
    return SRM_OK;
}

/* The connectivity an edgebreaker stream's positions are predicted over. */
typedef struct mesh_order {
    srm_corners ct;
    srm_sequence seq;
} mesh_order;

/* 3.4 to 3.7 (11 for edgebreaker). With an edgebreaker mesh the values come
 * in traversal order and are put back in vertex order into q. */
static srm_error read_positions(srm_rd *r, srm_draco_info *info, int32_t *q,
                                srm_grid *grid, mesh_order *mo, srm_arena *ws)
{
    const int eb = info->method == METHOD_EDGEBREAKER;
    const uint32_t count = info->num_points * 3u;
    int8_t prediction, transform;
    int sequencer = SRM_SEQ_DEPTH_FIRST;
    uint32_t i, top;
    int32_t *v = q;
    srm_wrap w;
    srm_creases creases;
    srm_error e;
    if ((e = read_attribute_header(r, info, &sequencer)) != SRM_OK) return e;
    if ((e = srm_rd_i8(r, &prediction)) != SRM_OK) return e;
    if (prediction < PREDICTION_NONE || prediction >= PREDICTION_COUNT) return SRM_E_CORRUPT;
    /* The mesh predictions need the edgebreaker corner table; libdraco's
     * sequential encoder falls back to difference rather than write them. */
    if (prediction != PREDICTION_NONE && prediction != PREDICTION_DIFFERENCE &&
        !(eb && (prediction == SRM_PRED_PARALLELOGRAM || prediction == SRM_PRED_CONSTRAINED_MULTI_PARALLELOGRAM)))
        return SRM_E_DRACO_PREDICTION;
    info->prediction = prediction;
    if (prediction != PREDICTION_NONE) {
        if ((e = srm_rd_i8(r, &transform)) != SRM_OK) return e;
        if (transform < -1 || transform >= TRANSFORM_COUNT) return SRM_E_CORRUPT;
        if (transform != TRANSFORM_WRAP) return SRM_E_DRACO_TRANSFORM;
    }
    if (eb) {
        info->sequencer = (uint8_t)sequencer;
        if ((e = srm_sequence_build(&mo->ct, sequencer, &mo->seq, ws)) != SRM_OK) return e;
        v = (int32_t *)srm_arena_alloc(ws, (size_t)count * sizeof *v);
        if (!v) return SRM_E_WORKSPACE_TOO_SMALL;
    }
    /* Symbols are decoded in place: uint32 and int32 share the array. */
    if ((e = read_values(r, info, (uint32_t *)v, count, ws)) != SRM_OK) return e;
    for (i = 0; i < count; ++i) { /* zig-zag: 0, -1, 1, -2, ... */
        uint32_t u = (uint32_t)v[i];
        v[i] = (u & 1u) ? -srm_u32_to_i32(u >> 1) - 1 : srm_u32_to_i32(u >> 1);
    }
    if (prediction == SRM_PRED_CONSTRAINED_MULTI_PARALLELOGRAM &&
        (e = srm_creases_read(r, &creases, mo->ct.num_corners)) != SRM_OK)
        return e;
    if (prediction != PREDICTION_NONE && (e = srm_wrap_read(r, &w)) != SRM_OK) return e;
    if (prediction == PREDICTION_DIFFERENCE) srm_undo_difference(&w, v, info->num_points);
    else if (prediction == SRM_PRED_PARALLELOGRAM) e = srm_undo_parallelogram(&w, &mo->ct, &mo->seq, v);
    else if (prediction == SRM_PRED_CONSTRAINED_MULTI_PARALLELOGRAM)
        e = srm_undo_constrained_multi_parallelogram(&w, &mo->ct, &mo->seq, &creases, v);
    if (e != SRM_OK) return e;
    if ((e = read_grid(r, grid)) != SRM_OK) return e;
    if (eb)
        for (i = 0; i < info->num_points; ++i)
            memcpy(q + 3 * (size_t)i, v + 3 * (size_t)mo->seq.v2d[i], 3 * sizeof *q);
    top = (1u << grid->bits) - 1u;
    for (i = 0; i < count; ++i)
        if (q[i] < 0 || (uint32_t)q[i] > top) return SRM_E_CORRUPT;
    return SRM_OK;
}

srm_error srm_draco_decode(const void *src, size_t size, void *workspace,
                           size_t workspace_size, srm_draco_mesh *out)
{
    srm_rd r;
    srm_arena ws;
    srm_draco_mesh m;
    mesh_order mo;
    uint32_t *idx;
    int32_t *pos;
    int eb;
    srm_error e;
    if (!out) return SRM_E_INVALID_ARGUMENT;
    memset(out, 0, sizeof *out);
    memset(&m, 0, sizeof m);
    if (!src && size) return SRM_E_INVALID_ARGUMENT;
    if ((e = srm_draco_probe(src, size, &m.info)) != SRM_OK) return e;
    if (workspace_size < srm_draco_workspace_size(&m.info)) return SRM_E_WORKSPACE_TOO_SMALL;
    if ((e = srm_arena_init(&ws, workspace, workspace_size)) != SRM_OK) return e;
    eb = m.info.method == METHOD_EDGEBREAKER;
    idx = (uint32_t *)srm_arena_alloc(&ws, (size_t)m.info.num_faces * 3u * sizeof *idx);
    pos = (int32_t *)srm_arena_alloc(&ws, (size_t)(eb ? srm_eb_max_vertices(&m.info) : m.info.num_points) * 3u *
                                              sizeof *pos);
    if (!idx || !pos) return SRM_E_WORKSPACE_TOO_SMALL;
    srm_rd_init(&r, src, size);
    memset(&mo, 0, sizeof mo);
    if ((e = read_header(&r, &m.info)) != SRM_OK) return e;
    if (eb) {
        if ((e = srm_eb_read_counts(&r, &m.info)) != SRM_OK) return e;
        mo.ct.c2v = idx;
        if ((e = srm_eb_decode_connectivity(&r, &m.info, &mo.ct, &ws)) != SRM_OK) return e;
    } else {
        if ((e = read_counts(&r, &m.info)) != SRM_OK) return e;
        if ((e = read_connectivity(&r, &m.info, idx, &ws)) != SRM_OK) return e;
    }
    if ((e = read_positions(&r, &m.info, pos, &m.grid, &mo, &ws)) != SRM_OK) return e;
    if (srm_rd_left(&r) != 0) return SRM_E_TRAILING_BYTES;
    m.indices = idx;
    m.positions = pos;
    *out = m;
    return SRM_OK;
}
