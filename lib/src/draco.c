/*
 * draco.c - the Draco base-mesh profile: header, sequential connectivity and
 * the quantized POSITION attribute. spec/base-mesh.md is the normative text;
 * section numbers in comments refer to it.
 */
#include <string.h>

#include "arena.h"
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
    PREDICTION_NONE = -2,
    PREDICTION_DIFFERENCE = 0,
    PREDICTION_COUNT = 7,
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
    if (info->method == METHOD_EDGEBREAKER) return SRM_E_DRACO_METHOD;
    if (info->method != METHOD_SEQUENTIAL) return SRM_E_CORRUPT;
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
    return read_counts(&r, info);
}

size_t srm_draco_workspace_size(const srm_draco_info *info)
{
    size_t n;
    uint32_t most;
    if (!info || info->num_faces > 0xFFFFFFFFu / 3 || info->num_points > 0xFFFFFFFFu / 3)
        return 0;
    most = info->num_faces > info->num_points ? info->num_faces : info->num_points;
    n = srm_ws_array((size_t)info->num_faces * 3u, sizeof(uint32_t));
    n = srm_ws_add(n, srm_ws_array((size_t)info->num_points * 3u, sizeof(int32_t)));
    n = srm_ws_add(n, srm_symbols_workspace_size(most * 3u));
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

/* 3.4: the attribute descriptor; the profile allows exactly one. */
static srm_error read_attribute_header(srm_rd *r)
{
    uint8_t num_decoders, type, data_type, components, normalized, coder;
    uint32_t num_attributes, unique_id;
    srm_error e;
    if ((e = srm_rd_u8(r, &num_decoders)) != SRM_OK) return e;
    if (num_decoders != 1) return SRM_E_DRACO_ATTRIBUTES;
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

/* 3.6: the difference prediction with the wrap transform. */
static srm_error undo_difference(srm_rd *r, int32_t *q, uint32_t num_points)
{
    int32_t lo, hi, span, prev[3] = {0, 0, 0};
    uint32_t i, c;
    srm_error e;
    if ((e = srm_rd_i32(r, &lo)) != SRM_OK) return e;
    if ((e = srm_rd_i32(r, &hi)) != SRM_OK) return e;
    if (lo > hi) return SRM_E_CORRUPT;
    if ((int64_t)hi - (int64_t)lo >= 0x7FFFFFFF) return SRM_E_CORRUPT;
    span = hi - lo + 1;
    for (i = 0; i < num_points; ++i) {
        for (c = 0; c < 3; ++c) {
            int32_t p = prev[c] > hi ? hi : prev[c] < lo ? lo : prev[c];
            int32_t o = srm_u32_to_i32((uint32_t)p + (uint32_t)q[3 * i + c]);
            if (o > hi) o -= span;
            else if (o < lo) o += span;
            q[3 * i + c] = o;
            prev[c] = o;
        }
    }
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
    for (c = 0; c < 3; ++c)
        if (!srm_f32_is_finite(g->origin[c])) return SRM_E_CORRUPT;
    if (!srm_f32_is_finite(g->range) || !(g->range > 0.0f)) return SRM_E_CORRUPT;
    return SRM_OK;
}

static srm_error read_positions(srm_rd *r, srm_draco_info *info, int32_t *q,
                                srm_grid *grid, srm_arena *ws)
{
    const uint32_t count = info->num_points * 3u;
    int8_t prediction, transform;
    uint32_t i, top;
    srm_error e;
    if ((e = read_attribute_header(r)) != SRM_OK) return e;
    if ((e = srm_rd_i8(r, &prediction)) != SRM_OK) return e;
    if (prediction < PREDICTION_NONE || prediction >= PREDICTION_COUNT) return SRM_E_CORRUPT;
    if (prediction != PREDICTION_NONE && prediction != PREDICTION_DIFFERENCE)
        return SRM_E_DRACO_PREDICTION;
    info->prediction = prediction;
    if (prediction != PREDICTION_NONE) {
        if ((e = srm_rd_i8(r, &transform)) != SRM_OK) return e;
        if (transform < -1 || transform >= TRANSFORM_COUNT) return SRM_E_CORRUPT;
        if (transform != TRANSFORM_WRAP) return SRM_E_DRACO_TRANSFORM;
    }
    /* Symbols are decoded in place: uint32 and int32 share the array. */
    if ((e = read_values(r, info, (uint32_t *)q, count, ws)) != SRM_OK) return e;
    for (i = 0; i < count; ++i) { /* zig-zag: 0, -1, 1, -2, ... */
        uint32_t u = (uint32_t)q[i];
        q[i] = (u & 1u) ? -srm_u32_to_i32(u >> 1) - 1 : srm_u32_to_i32(u >> 1);
    }
    if (prediction == PREDICTION_DIFFERENCE &&
        (e = undo_difference(r, q, info->num_points)) != SRM_OK)
        return e;
    if ((e = read_grid(r, grid)) != SRM_OK) return e;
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
    uint32_t *idx;
    int32_t *pos;
    srm_error e;
    if (!out) return SRM_E_INVALID_ARGUMENT;
    memset(out, 0, sizeof *out);
    memset(&m, 0, sizeof m);
    if (!src && size) return SRM_E_INVALID_ARGUMENT;
    if ((e = srm_draco_probe(src, size, &m.info)) != SRM_OK) return e;
    if (workspace_size < srm_draco_workspace_size(&m.info)) return SRM_E_WORKSPACE_TOO_SMALL;
    if ((e = srm_arena_init(&ws, workspace, workspace_size)) != SRM_OK) return e;
    idx = (uint32_t *)srm_arena_alloc(&ws, (size_t)m.info.num_faces * 3u * sizeof *idx);
    pos = (int32_t *)srm_arena_alloc(&ws, (size_t)m.info.num_points * 3u * sizeof *pos);
    if (!idx || !pos) return SRM_E_WORKSPACE_TOO_SMALL;
    srm_rd_init(&r, src, size);
    if ((e = read_header(&r, &m.info)) != SRM_OK) return e;
    if ((e = read_counts(&r, &m.info)) != SRM_OK) return e;
    if ((e = read_connectivity(&r, &m.info, idx, &ws)) != SRM_OK) return e;
    if ((e = read_positions(&r, &m.info, pos, &m.grid, &ws)) != SRM_OK) return e;
    if (srm_rd_left(&r) != 0) return SRM_E_TRAILING_BYTES;
    m.indices = idx;
    m.positions = pos;
    *out = m;
    return SRM_OK;
}
