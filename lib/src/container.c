/*
 * container.c - the srmesh container: header, index, chunk feeding and
 * reconstruction (spec/container.md; section numbers in comments refer to
 * it). The base mesh is decoded by draco.c, the wavelets by spiht.c.
 */
#include <string.h>

#include "arena.h"
#include "container.h"
#include "draco_internal.h"
#include "reader.h"
#include "spiht.h"
#include "symbols.h"
#include "tree.h"

#define POSITION_LIMIT (1 << 29) /* reconstructed coordinates are clamped here */

static const uint8_t kMagic[8] = {0x89, 'S', 'R', 'M', 0x0D, 0x0A, 0x1A, 0x0A};

struct srm_decoder {
    srm_info info;
    uint32_t level, n;          /* output level and its lattice size 2^level */
    uint32_t num_vertices, num_faces;
    uint32_t max_nodes;         /* nodes of the larger tree shape */
    srm_topo topo;
    uint32_t *base_faces;
    int32_t *base_positions;
    uint32_t *tree_offset;      /* per tree: offset of its stream in the streams */
    uint32_t *tree_first;       /* per tree: its first chunk */
    uint32_t *held;             /* per tree: chunks held */
    uint32_t *tree_chunks;      /* per tree: chunks */
    float *tree_g0, *tree_c;    /* per tree: G with no chunk, C_k */
    float *tree_normal;         /* per tree: N^k, 3 floats */
    float *tree_center;         /* per tree: segment centre, 3 floats */
    float *tree_radius;         /* per tree: radius of a sphere holding the segment */
    float *tree_spread;         /* per tree: sine of its support's normal cone half-angle */
    uint32_t *chunk_bytes;      /* per chunk, trees in order */
    float *chunk_g;             /* per chunk: G once it is decoded */
    uint8_t *streams;           /* streams_size bytes, filled as chunks come */
    srm_shape shape[2];         /* 0: interior base edge, 1: boundary */
    srm_coef *coef;
    void *spiht_scratch;
    void *tree_scratch;
    void *predict_scratch;
    uint32_t *vids;
    int32_t *positions;
    float *floats;
    uint32_t *indices;
};

static uint16_t le16(const uint8_t *p) { return (uint16_t)(p[0] | p[1] << 8); }
static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static float lef32(const uint8_t *p)
{
    const uint32_t u = le32(p);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

/* 2: the fixed header. */
srm_error srm_read_header(const void *src, size_t size, srm_info *info)
{
    const uint8_t *p = (const uint8_t *)src;
    int c;
    if (!info || (!src && size)) return SRM_E_INVALID_ARGUMENT;
    memset(info, 0, sizeof *info);
    if (memcmp(p, kMagic, size < 8 ? size : 8) != 0) return SRM_E_MAGIC;
    if (size < SRM_HEADER_SIZE) return SRM_E_TRUNCATED;
    if (srm_crc32(0, p, SRM_HEADER_SIZE - 4) != le32(p + 76)) return SRM_E_CRC;
    info->version = le16(p + 8);
    info->profile = le16(p + 10);
    if (info->version != 1 || (info->profile != 1 && info->profile != 2)) return SRM_E_VERSION;
    info->flags = le32(p + 12);
    info->levels = p[16];
    info->dir_bits = p[17];
    info->grid.bits = p[18];
    for (c = 0; c < 3; ++c) info->grid.origin[c] = lef32(p + 20 + 4 * c);
    info->grid.range = lef32(p + 32);
    info->num_base_vertices = le32(p + 36);
    info->num_base_faces = le32(p + 40);
    info->num_trees = le32(p + 44);
    info->num_chunks = le32(p + 48);
    info->base_size = le32(p + 52);
    info->index_size = le32(p + 56);
    info->streams_size = le32(p + 60);
    if (info->flags & ~SRM_FLAG_SCALED) return SRM_E_CORRUPT;
    if (p[19] != 0 || le32(p + 72) != 0) return SRM_E_CORRUPT;
    if (info->levels < 1 || info->levels > SRM_MAX_LEVELS) return SRM_E_CORRUPT;
    if (info->dir_bits < 1 || info->dir_bits > SRM_MAX_DIR_BITS) return SRM_E_CORRUPT;
    if (info->grid.bits < 8 || info->grid.bits > 20) return SRM_E_CORRUPT;
    if (info->num_base_faces == 0 || info->num_base_vertices < 3) return SRM_E_CORRUPT;
    if (info->num_base_faces > 0x0FFFFFFFu || info->num_trees > 3u * info->num_base_faces)
        return SRM_E_CORRUPT;
    /* The index holds at least its 4-byte largest G0; chunks need bytes. */
    if (info->index_size < 4 || info->num_chunks > info->streams_size) return SRM_E_CORRUPT;
    info->head_size = (uint64_t)SRM_HEADER_SIZE + info->base_size + info->index_size;
    info->file_size = info->head_size + info->streams_size;
    return SRM_OK;
}

uint64_t srm_level_vertices(const srm_info *info, uint32_t level)
{
    const uint64_t n = (uint64_t)1 << level;
    return info->num_base_vertices + (uint64_t)info->num_trees * (n - 1) +
           (uint64_t)info->num_base_faces * ((n - 1) * (n - 2) / 2);
}

uint64_t srm_level_faces(const srm_info *info, uint32_t level)
{
    return (uint64_t)info->num_base_faces << (2 * level);
}

static size_t index_scratch_size(const srm_info *info);

/* Room for a base of either method: the profile field names the lowest
 * profile that decodes the base, and a decoder of profile 2 decodes every
 * base (container.md, section 2). */
static size_t draco_size(const srm_info *info)
{
    return srm_draco_workspace_bound(info->num_base_faces, info->num_base_vertices);
}

size_t srm_decoder_workspace_size(const srm_info *info, uint32_t level)
{
    uint64_t v, f;
    size_t w, scratch;
    uint32_t nodes;
    if (!info || level > info->levels) return 0;
    v = srm_level_vertices(info, level);
    f = srm_level_faces(info, level);
    if (v > 0x7FFFFFFFu || f > 0x7FFFFFFFu / 3) return 0;
    nodes = srm_shape_count(info->levels, 0);
    if (nodes == 0) return 0;
    w = srm_ws_array(1, sizeof(srm_decoder));
    w = srm_ws_add(w, srm_ws_array((size_t)info->num_trees * 4u, sizeof(uint32_t)));
    w = srm_ws_add(w, srm_ws_array((size_t)info->num_trees * 10u, sizeof(float)));
    w = srm_ws_add(w, srm_ws_array(info->num_chunks, sizeof(uint32_t)));
    w = srm_ws_add(w, srm_ws_array(info->num_chunks, sizeof(float)));
    w = srm_ws_add(w, srm_ws_array(info->streams_size, 1));
    w = srm_ws_add(w, srm_ws_array((size_t)info->num_base_faces * 3u, sizeof(uint32_t)));
    w = srm_ws_add(w, srm_ws_array((size_t)v * 3u, sizeof(int32_t)));
    w = srm_ws_add(w, srm_ws_array((size_t)v * 3u, sizeof(float)));
    w = srm_ws_add(w, srm_ws_array((size_t)f * 3u, sizeof(uint32_t)));
    w = srm_ws_add(w, srm_ws_array(nodes, sizeof(srm_coef)));
    w = srm_ws_add(w, srm_ws_array(nodes, sizeof(uint32_t)));
    w = srm_ws_add(w, srm_shape_workspace_size(info->levels, 0));
    w = srm_ws_add(w, srm_shape_workspace_size(info->levels, 1));
    /* Scratch sized for the interior shape, the larger of the two. */
    w = srm_ws_add(w, srm_ws_array((size_t)nodes * 4u, sizeof(uint32_t)));
    w = srm_ws_add(w, srm_ws_array(nodes, 2 * sizeof(srm_pt)));
    w = srm_ws_add(w, srm_predict_scratch_size(1u << level, info->num_base_faces, info->num_base_vertices));
    /* The base mesh is decoded in temporary space, then the topology is
     * built; count both, they do not overlap in time but this is simpler. */
    scratch = srm_ws_add(draco_size(info), srm_topo_workspace_size(info->num_base_vertices,
                                                                     info->num_base_faces));
    scratch = srm_ws_add(scratch, index_scratch_size(info));
    w = srm_ws_add(w, scratch);
    return srm_ws_add(w, SRM_ALIGN);
}

/* 4.1: the base mesh section, checked against the header. */
static srm_error init_base(srm_decoder *d, const uint8_t *base, srm_arena *ws)
{
    srm_draco_mesh m;
    srm_draco_info probe;
    size_t mark = srm_arena_mark(ws), need = draco_size(&d->info);
    void *tmp = srm_arena_alloc(ws, need);
    srm_error e;
    if (!tmp) return SRM_E_WORKSPACE_TOO_SMALL;
    if ((e = srm_draco_probe(base, d->info.base_size, &probe)) != SRM_OK) return e;
    /* A base whose stream asks for more than its counts allow is damaged. */
    if (srm_draco_workspace_size(&probe) > need) return SRM_E_CORRUPT;
    e = srm_draco_decode(base, d->info.base_size, tmp, need, &m);
    if (e != SRM_OK) return e;
    if (m.info.num_faces != d->info.num_base_faces || m.info.num_points != d->info.num_base_vertices ||
        m.grid.bits != d->info.grid.bits || memcmp(m.grid.origin, d->info.grid.origin, sizeof m.grid.origin) ||
        memcmp(&m.grid.range, &d->info.grid.range, sizeof m.grid.range))
        return SRM_E_CORRUPT;
    memcpy(d->base_faces, m.indices, (size_t)m.info.num_faces * 3u * sizeof(uint32_t));
    memcpy(d->base_positions, m.positions, (size_t)m.info.num_points * 3u * sizeof(int32_t));
    srm_arena_reset(ws, mark);
    e = srm_topo_build(&d->topo, d->base_faces, d->info.num_base_faces, d->info.num_base_vertices, ws);
    if (e == SRM_E_CORRUPT) return SRM_E_BASE_TOPOLOGY;
    if (e != SRM_OK) return e;
    if (d->topo.num_edges != d->info.num_trees) return SRM_E_CORRUPT;
    return SRM_OK;
}

/* 3.2: codes of the index. */
#define C_CODE_ONE 128 /* C_k code of 1; 16 codes per octave */
#define NORMAL_MAX 255

/* x * 2^(-code / 64) by squaring, without libm; code 65535 is 0. */
static float scale_down(float x, uint32_t code)
{
    float f = 0.989228013f; /* 2^(-1/64) */
    if (code >= 65535u) return 0.0f;
    while (code) {
        if (code & 1u) x *= f;
        f *= f;
        code >>= 1;
    }
    return x;
}

float srm_g_from_code(float g0, uint32_t code) { return scale_down(g0, code); }

/* C_k = 2^((code - 128) / 16), code 0 meaning 0. */
static float c_from_code(uint32_t code)
{
    float c = 0.00390625f, f = 1.044273782f; /* 2^-8, 2^(1/16) */
    if (code == 0) return 0.0f;
    while (code) {
        if (code & 1u) c *= f;
        f *= f;
        code >>= 1;
    }
    return c;
}

/* sqrt by 40 steps of Newton's method, for a normal's length (no libm).
 * Each step is a function of the last value only, so once the values repeat
 * (one value, or two in turn) the 40th is known without the steps left. */
static float sqrt_f(float v)
{
    float r = v > 1.0f ? v : 1.0f, prev = 0.0f;
    int i;
    if (!(v > 0.0f)) return 0.0f;
    for (i = 0; i < 40; ++i) {
        const float next = 0.5f * (r + v / r); /* step i + 1 */
        if (next == r) return r;
        if (i > 0 && next == prev) return (40 - i) % 2 ? prev : r; /* r_(i-1), r_i, r_(i-1), ... */
        prev = r;
        r = next;
    }
    return r;
}

/* Octahedral normal of two 8-bit codes. */
static void normal_from_code(uint32_t u, uint32_t v, float out[3])
{
    float x = (float)u / NORMAL_MAX * 2.0f - 1.0f, y = (float)v / NORMAL_MAX * 2.0f - 1.0f;
    float z = 1.0f - (x < 0 ? -x : x) - (y < 0 ? -y : y), len;
    if (z < 0.0f) { /* the lower half is folded over the diagonals */
        const float ox = x;
        x = (1.0f - (y < 0 ? -y : y)) * (ox < 0 ? -1.0f : 1.0f);
        y = (1.0f - (ox < 0 ? -ox : ox)) * (y < 0 ? -1.0f : 1.0f);
    }
    len = sqrt_f(x * x + y * y + z * z);
    out[0] = len > 0 ? x / len : 0.0f;
    out[1] = len > 0 ? y / len : 0.0f;
    out[2] = len > 0 ? z / len : 0.0f;
}

static size_t index_scratch_size(const srm_info *info)
{
    const uint32_t most = info->num_chunks > 2 * info->num_trees ? info->num_chunks : 2 * info->num_trees;
    return srm_ws_add(srm_ws_array(most ? most : 1, sizeof(uint32_t)), srm_symbols_workspace_size(most));
}

/* 3: the index: the largest G0, then six symbol arrays. */
static srm_error init_index(srm_decoder *d, const uint8_t *index, srm_arena *ws)
{
    const uint32_t T = d->info.num_trees, C = d->info.num_chunks;
    const uint32_t most = C > 2 * T ? C : 2 * T;
    size_t mark = srm_arena_mark(ws);
    uint32_t *sym = (uint32_t *)srm_arena_alloc(ws, (size_t)(most ? most : 1) * sizeof(uint32_t));
    uint32_t k, j, first = 0, coded = 0, nonempty = 0;
    uint64_t offset = 0;
    float gmax;
    uint8_t coding;
    srm_rd r;
    srm_error e;
    if (!sym) return SRM_E_WORKSPACE_TOO_SMALL;
    srm_rd_init(&r, index, d->info.index_size);
    if ((e = srm_rd_f32(&r, &gmax)) != SRM_OK) return e;
    if (!srm_f32_is_finite(gmax) || gmax < 0.0f) return SRM_E_CORRUPT;
    /* 3.1: chunks per tree. */
    if ((e = srm_symbols_decode(&r, T, 1, sym, ws, &coding)) != SRM_OK) return e;
    for (k = 0; k < T; ++k) {
        if (sym[k] > 65535u || sym[k] > C - first) return SRM_E_CORRUPT;
        d->tree_chunks[k] = sym[k];
        d->tree_first[k] = first;
        d->held[k] = 0;
        first += sym[k];
        nonempty += sym[k] > 0;
    }
    if (first != C) return SRM_E_CORRUPT;
    /* 3.2: G0 per tree, as a code below the largest. */
    if ((e = srm_symbols_decode(&r, T, 1, sym, ws, &coding)) != SRM_OK) return e;
    for (k = 0; k < T; ++k) {
        if (sym[k] > 65535u) return SRM_E_CORRUPT;
        d->tree_g0[k] = scale_down(gmax, sym[k]);
    }
    /* 3.3: segment normals, two octahedral codes each. */
    if ((e = srm_symbols_decode(&r, 2 * T, 2, sym, ws, &coding)) != SRM_OK) return e;
    for (k = 0; k < T; ++k) {
        if (sym[2 * k] > NORMAL_MAX || sym[2 * k + 1] > NORMAL_MAX) return SRM_E_CORRUPT;
        normal_from_code(sym[2 * k], sym[2 * k + 1], d->tree_normal + 3 * (size_t)k);
    }
    /* 3.4: C_k. */
    if ((e = srm_symbols_decode(&r, T, 1, sym, ws, &coding)) != SRM_OK) return e;
    for (k = 0; k < T; ++k) {
        if (sym[k] > 255u) return SRM_E_CORRUPT;
        d->tree_c[k] = c_from_code(sym[k]);
    }
    /* 3.5: chunk sizes minus one, trees in order. */
    if ((e = srm_symbols_decode(&r, C, 1, sym, ws, &coding)) != SRM_OK) return e;
    for (k = 0; k < T; ++k) {
        d->tree_offset[k] = (uint32_t)offset;
        for (j = 0; j < d->tree_chunks[k]; ++j) {
            const uint32_t size = sym[d->tree_first[k] + j];
            if (size > 65534u) return SRM_E_CORRUPT;
            d->chunk_bytes[d->tree_first[k] + j] = size + 1;
            offset += size + 1;
        }
        if (offset > d->info.streams_size) return SRM_E_CORRUPT;
    }
    if (offset != d->info.streams_size) return SRM_E_CORRUPT;
    /* 3.6: distortion codes as rises over the previous chunk's (0 before the
     * first), for every chunk but each tree's last, whose G is 0. */
    if ((e = srm_symbols_decode(&r, C - nonempty, 1, sym, ws, &coding)) != SRM_OK) return e;
    for (k = 0; k < T; ++k) {
        uint32_t code = 0;
        for (j = 0; j < d->tree_chunks[k]; ++j) {
            if (j + 1 == d->tree_chunks[k]) {
                code = 65535u;
            } else {
                if (sym[coded] > 65534u - code) return SRM_E_CORRUPT;
                code += sym[coded++];
            }
            d->chunk_g[d->tree_first[k] + j] = scale_down(d->tree_g0[k], code);
        }
    }
    if (srm_rd_left(&r) != 0) return SRM_E_CORRUPT;
    srm_arena_reset(ws, mark);
    return SRM_OK;
}

/* The sine of the half-angle of the narrowest cone around N^k that holds
 * the normals of the segment's support: the faces beside its base edge and
 * the faces across their other edges. A tree's wavelets move the surface
 * over all of them (the butterfly stencils of its vertices reach that far),
 * so a segment whose own normal faces away may still move visible surface
 * or a silhouette (spec 9). 1 once a normal is 90 degrees or more off N^k,
 * or when N^k is zero. */
static float support_spread(const srm_decoder *d, uint32_t k)
{
    const srm_topo *t = &d->topo;
    const float *N = d->tree_normal + 3 * (size_t)k;
    const uint32_t h = t->edge_he[k];
    uint32_t face[8], nf = 0, n0, i, j;
    float most = 0.0f;
    if (N[0] == 0.0f && N[1] == 0.0f && N[2] == 0.0f) return 1.0f;
    face[nf++] = h / 3;
    if (t->twin[h] >= 0) face[nf++] = (uint32_t)t->twin[h] / 3;
    n0 = nf;
    for (i = 0; i < n0; ++i)
        for (j = 0; j < 3; ++j) {
            const int32_t o = t->twin[3 * (size_t)face[i] + j];
            uint32_t g, m;
            if (o < 0) continue;
            g = (uint32_t)o / 3;
            for (m = 0; m < nf && face[m] != g; ++m) {}
            if (m == nf) face[nf++] = g;
        }
    for (i = 0; i < nf; ++i) {
        float p[3][3], u[3], v[3], n[3], len, c, x[3];
        for (j = 0; j < 3; ++j)
            srm_grid_to_float(&d->info.grid, d->base_positions + 3 * (size_t)t->faces[3 * (size_t)face[i] + j], 1, p[j]);
        for (j = 0; j < 3; ++j) {
            u[j] = p[1][j] - p[0][j];
            v[j] = p[2][j] - p[0][j];
        }
        n[0] = u[1] * v[2] - u[2] * v[1];
        n[1] = u[2] * v[0] - u[0] * v[2];
        n[2] = u[0] * v[1] - u[1] * v[0];
        len = sqrt_f(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (!(len > 0.0f)) continue; /* a degenerate face has no normal to hold */
        for (j = 0; j < 3; ++j) n[j] /= len;
        c = N[0] * n[0] + N[1] * n[1] + N[2] * n[2];
        if (c <= 0.0f) return 1.0f;
        x[0] = N[1] * n[2] - N[2] * n[1];
        x[1] = N[2] * n[0] - N[0] * n[2];
        x[2] = N[0] * n[1] - N[1] * n[0];
        c = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
        if (c > most) most = c;
    }
    most = sqrt_f(most);
    return most < 1.0f ? most : 1.0f;
}

/* Each segment's centre (its base edge's midpoint), a radius that holds
 * the two triangles beside it, in decoded float units, for view culling;
 * and the spread of its support's normals. */
static void init_segments(srm_decoder *d)
{
    const srm_topo *t = &d->topo;
    uint32_t k;
    for (k = 0; k < d->info.num_trees; ++k) {
        const uint32_t h = t->edge_he[k];
        uint32_t v[4], nv = 3, i;
        float p[4][3], *c = d->tree_center + 3 * (size_t)k, r2 = 0;
        v[0] = t->faces[h];
        v[1] = t->faces[h - h % 3 + (h % 3 + 1) % 3];
        v[2] = t->faces[h - h % 3 + (h % 3 + 2) % 3];
        if (t->twin[h] >= 0) {
            const uint32_t g = (uint32_t)t->twin[h];
            v[3] = t->faces[g - g % 3 + (g % 3 + 2) % 3];
            nv = 4;
        }
        for (i = 0; i < nv; ++i) srm_grid_to_float(&d->info.grid, d->base_positions + 3 * (size_t)v[i], 1, p[i]);
        for (i = 0; i < 3; ++i) c[i] = 0.5f * (p[0][i] + p[1][i]);
        for (i = 0; i < nv; ++i) {
            const float dx = p[i][0] - c[0], dy = p[i][1] - c[1], dz = p[i][2] - c[2];
            const float q = dx * dx + dy * dy + dz * dz;
            if (q > r2) r2 = q;
        }
        d->tree_radius[k] = sqrt_f(r2);
        d->tree_spread[k] = support_spread(d, k);
    }
}

srm_error srm_decoder_init(srm_decoder **out, void *workspace, size_t workspace_size,
                           const void *head, size_t head_size, uint32_t level)
{
    const uint8_t *h = (const uint8_t *)head;
    srm_arena ws;
    srm_decoder *d;
    srm_info info;
    srm_error e;
    uint32_t nodes;
    if (!out) return SRM_E_INVALID_ARGUMENT;
    *out = 0;
    if ((e = srm_read_header(head, head_size, &info)) != SRM_OK) return e;
    if (level > info.levels) return SRM_E_INVALID_ARGUMENT;
    if (head_size < info.head_size) return SRM_E_TRUNCATED;
    if (workspace_size < srm_decoder_workspace_size(&info, level)) return SRM_E_WORKSPACE_TOO_SMALL;
    if ((e = srm_arena_init(&ws, workspace, workspace_size)) != SRM_OK) return e;
    if (srm_crc32(0, h + SRM_HEADER_SIZE, info.base_size) != le32(h + 64)) return SRM_E_CRC;
    if (srm_crc32(0, h + SRM_HEADER_SIZE + info.base_size, info.index_size) != le32(h + 68)) return SRM_E_CRC;

    d = (srm_decoder *)srm_arena_alloc(&ws, sizeof *d);
    if (!d) return SRM_E_WORKSPACE_TOO_SMALL;
    memset(d, 0, sizeof *d);
    d->info = info;
    d->level = level;
    d->n = 1u << level;
    d->num_vertices = (uint32_t)srm_level_vertices(&info, level);
    d->num_faces = (uint32_t)srm_level_faces(&info, level);
    nodes = srm_shape_count(info.levels, 0);
    d->max_nodes = nodes;
    d->tree_offset = (uint32_t *)srm_arena_alloc(&ws, (size_t)info.num_trees * 4u * sizeof(uint32_t));
    d->tree_g0 = (float *)srm_arena_alloc(&ws, (size_t)info.num_trees * 10u * sizeof(float));
    d->chunk_bytes = (uint32_t *)srm_arena_alloc(&ws, (size_t)info.num_chunks * sizeof(uint32_t));
    d->chunk_g = (float *)srm_arena_alloc(&ws, (size_t)info.num_chunks * sizeof(float));
    d->streams = (uint8_t *)srm_arena_alloc(&ws, info.streams_size);
    d->base_faces = (uint32_t *)srm_arena_alloc(&ws, (size_t)info.num_base_faces * 3u * sizeof(uint32_t));
    d->positions = (int32_t *)srm_arena_alloc(&ws, (size_t)d->num_vertices * 3u * sizeof(int32_t));
    d->floats = (float *)srm_arena_alloc(&ws, (size_t)d->num_vertices * 3u * sizeof(float));
    d->indices = (uint32_t *)srm_arena_alloc(&ws, (size_t)d->num_faces * 3u * sizeof(uint32_t));
    d->coef = (srm_coef *)srm_arena_alloc(&ws, (size_t)nodes * sizeof(srm_coef));
    d->vids = (uint32_t *)srm_arena_alloc(&ws, (size_t)nodes * sizeof(uint32_t));
    if (!d->tree_offset || !d->tree_g0 || !d->chunk_bytes || !d->chunk_g || !d->streams || !d->base_faces ||
        !d->positions || !d->floats || !d->indices || !d->coef || !d->vids)
        return SRM_E_WORKSPACE_TOO_SMALL;
    d->tree_first = d->tree_offset + info.num_trees;
    d->held = d->tree_first + info.num_trees;
    d->tree_chunks = d->held + info.num_trees;
    d->tree_c = d->tree_g0 + info.num_trees;
    d->tree_normal = d->tree_c + info.num_trees;
    d->tree_center = d->tree_normal + 3 * (size_t)info.num_trees;
    d->tree_radius = d->tree_center + 3 * (size_t)info.num_trees;
    d->tree_spread = d->tree_radius + info.num_trees;
    d->base_positions = d->positions; /* base vertices come first */
    if ((e = init_index(d, h + SRM_HEADER_SIZE + info.base_size, &ws)) != SRM_OK) return e;
    if ((e = srm_shape_build(&d->shape[0], info.levels, 0, &ws)) != SRM_OK) return e;
    if ((e = srm_shape_build(&d->shape[1], info.levels, 1, &ws)) != SRM_OK) return e;
    d->spiht_scratch = srm_arena_alloc(&ws, (size_t)nodes * 4u * sizeof(uint32_t));
    d->tree_scratch = srm_arena_alloc(&ws, (size_t)nodes * 2u * sizeof(srm_pt));
    d->predict_scratch =
        srm_arena_alloc(&ws, srm_predict_scratch_size(d->n, info.num_base_faces, info.num_base_vertices));
    if (!d->spiht_scratch || !d->tree_scratch || !d->predict_scratch) return SRM_E_WORKSPACE_TOO_SMALL;
    if ((e = init_base(d, h + SRM_HEADER_SIZE, &ws)) != SRM_OK) return e;
    init_segments(d);
    *out = d;
    return SRM_OK;
}

const srm_info *srm_decoder_info(const srm_decoder *dec) { return dec ? &dec->info : 0; }

static uint32_t chunk_size(const srm_decoder *d, uint32_t chunk) { return d->chunk_bytes[chunk]; }

static uint32_t tree_chunks(const srm_decoder *d, uint32_t k) { return d->tree_chunks[k]; }

/* The tree whose stream holds streams offset `off`: the last tree starting
 * at or before it (an empty tree starts where the next one does, so the last
 * is never an empty one, unless it is the very last tree). */
static uint32_t tree_at(const srm_decoder *d, uint32_t off)
{
    uint32_t lo = 0, hi = d->info.num_trees;
    while (hi - lo > 1) {
        const uint32_t mid = lo + (hi - lo) / 2;
        if (d->tree_offset[mid] <= off) lo = mid; else hi = mid;
    }
    return lo;
}

/* 8.2: walks the chunks of [off, off + size) of the streams; with apply 0
 * only checks that they are acceptable, with apply 1 takes them. */
static srm_error feed_walk(srm_decoder *d, uint32_t off, const uint8_t *bytes, uint32_t size, int apply)
{
    uint32_t pos = 0, prev_tree = 0xFFFFFFFFu, prev_j = 0;
    while (pos < size) {
        const uint32_t at = off + pos;
        uint32_t k, j, sz = 0;
        if (prev_tree != 0xFFFFFFFFu && prev_j + 1 < tree_chunks(d, prev_tree)) {
            /* The chunk after the last one, which ended at `at`. */
            k = prev_tree;
            j = prev_j + 1;
            sz = chunk_size(d, d->tree_first[k] + j);
        } else {
            const uint32_t count = tree_chunks(d, k = tree_at(d, at));
            uint32_t start = d->tree_offset[k];
            for (j = 0; j < count; ++j) {
                sz = chunk_size(d, d->tree_first[k] + j);
                if (start == at) break;
                start += sz;
                if (start > at) return SRM_E_CHUNK_ORDER; /* not on a chunk boundary */
            }
            if (j == count) return SRM_E_CHUNK_ORDER;
        }
        if (sz > size - pos) return SRM_E_CHUNK_ORDER;
        /* A range holds a tree's chunks in sequence, so only its first chunk
         * of each tree must not leave a gap. */
        if (k != prev_tree && j > d->held[k]) return SRM_E_CHUNK_ORDER;
        if (apply && j == d->held[k]) {
            memcpy(d->streams + at, bytes + pos, sz);
            d->held[k] = j + 1;
        }
        prev_tree = k;
        prev_j = j;
        pos += sz;
    }
    return SRM_OK;
}

srm_error srm_decoder_feed(srm_decoder *dec, uint64_t file_offset, const void *bytes, size_t size)
{
    uint64_t off;
    srm_error e;
    if (!dec || (!bytes && size)) return SRM_E_INVALID_ARGUMENT;
    if (file_offset < dec->info.head_size) return SRM_E_CHUNK_ORDER;
    off = file_offset - dec->info.head_size;
    if (off > dec->info.streams_size || size > dec->info.streams_size - off) return SRM_E_CHUNK_ORDER;
    if ((e = feed_walk(dec, (uint32_t)off, (const uint8_t *)bytes, (uint32_t)size, 0)) != SRM_OK) return e;
    return feed_walk(dec, (uint32_t)off, (const uint8_t *)bytes, (uint32_t)size, 1);
}

srm_error srm_decoder_tree(const srm_decoder *dec, uint32_t tree, srm_tree_info *out)
{
    uint32_t j;
    if (!dec || !out || tree >= dec->info.num_trees) return SRM_E_INVALID_ARGUMENT;
    memcpy(out->normal, dec->tree_normal + 3 * (size_t)tree, sizeof out->normal);
    out->num_chunks = dec->tree_chunks[tree];
    out->c = dec->tree_c[tree];
    out->g0 = dec->tree_g0[tree];
    out->held = dec->held[tree];
    out->offset = dec->info.head_size + dec->tree_offset[tree];
    out->size = 0;
    for (j = 0; j < out->num_chunks; ++j) out->size += chunk_size(dec, dec->tree_first[tree] + j);
    return SRM_OK;
}

srm_error srm_decoder_chunk(const srm_decoder *dec, uint32_t tree, uint32_t chunk, uint32_t *size,
                            uint64_t *offset, float *g)
{
    uint32_t j, rec;
    uint64_t off;
    if (!dec || tree >= dec->info.num_trees || chunk >= tree_chunks(dec, tree)) return SRM_E_INVALID_ARGUMENT;
    rec = dec->tree_first[tree] + chunk;
    if (size) *size = chunk_size(dec, rec);
    if (offset) {
        off = dec->info.head_size + dec->tree_offset[tree];
        for (j = 0; j < chunk; ++j) off += chunk_size(dec, dec->tree_first[tree] + j);
        *offset = off;
    }
    if (g) *g = srm_dec_g(dec, tree, chunk + 1);
    return SRM_OK;
}

uint32_t srm_dec_tree_chunks(const srm_decoder *d, uint32_t tree) { return tree_chunks(d, tree); }

uint32_t srm_dec_chunk_size(const srm_decoder *d, uint32_t tree, uint32_t chunk)
{
    return chunk_size(d, d->tree_first[tree] + chunk);
}

uint64_t srm_dec_tree_offset(const srm_decoder *d, uint32_t tree)
{
    return d->info.head_size + d->tree_offset[tree];
}

uint32_t srm_dec_held(const srm_decoder *d, uint32_t tree) { return d->held[tree]; }

float srm_dec_g(const srm_decoder *d, uint32_t tree, uint32_t r)
{
    if (r == 0) return d->tree_g0[tree];
    return d->chunk_g[d->tree_first[tree] + r - 1];
}

srm_error srm_decoder_tables(const srm_decoder *dec, srm_tables *out)
{
    if (!dec || !out) return SRM_E_INVALID_ARGUMENT;
    out->num_trees = dec->info.num_trees;
    out->num_chunks = dec->info.num_chunks;
    out->tree_chunks = dec->tree_chunks;
    out->tree_first = dec->tree_first;
    out->tree_g0 = dec->tree_g0;
    out->tree_normal = dec->tree_normal;
    out->tree_c = dec->tree_c;
    out->tree_center = dec->tree_center;
    out->tree_radius = dec->tree_radius;
    out->tree_spread = dec->tree_spread;
    out->tree_offset = dec->tree_offset;
    out->tree_held = dec->held;
    out->chunk_size = dec->chunk_bytes;
    out->chunk_g = dec->chunk_g;
    out->streams_offset = dec->info.head_size;
    return SRM_OK;
}

/* 7 and 6: every tree's held prefix to wavelet vectors, stored at their
 * vertices (base vertices excepted). */
srm_error srm_decoder_wavelets(srm_decoder *d, int32_t *w)
{
    uint32_t k, i;
    for (k = 0; k < d->info.num_trees; ++k) {
        const srm_shape *s = &d->shape[d->topo.twin[d->topo.edge_he[k]] < 0 ? 1 : 0];
        const uint32_t count = s->through[d->level];
        uint32_t size = 0, j;
        srm_error e;
        for (j = 0; j < d->held[k]; ++j) size += chunk_size(d, d->tree_first[k] + j);
        e = srm_spiht_decode(s, d->info.dir_bits, d->streams + d->tree_offset[k], size, d->coef, d->spiht_scratch);
        if (e != SRM_OK) return e;
        srm_tree_vids(&d->topo, k, s, d->level, d->tree_scratch, d->vids);
        for (i = 0; i < count; ++i) {
            const srm_coef *c = &d->coef[i];
            int32_t *out = w + 3 * (size_t)d->vids[i];
            if (c->sig) {
                srm_wavelet_vector(srm_coef_magnitude(c), c->neg, c->bits, c->cx, c->cy,
                                   srm_scale_q16(s->level[i], d->info.levels, d->info.flags & SRM_FLAG_SCALED),
                                   out);
            } else {
                out[0] = out[1] = out[2] = 0;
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

/* 4.4: a new vertex is its prediction plus its wavelet (stored there). */
static void rebuild_vertex(void *ctx, uint32_t vid, const int32_t pred[3])
{
    rebuild_ctx *r = (rebuild_ctx *)ctx;
    int32_t *x = r->d->positions + 3 * (size_t)vid;
    int c;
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
