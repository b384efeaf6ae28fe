/*
 * header.c - the container header (spec/container.md, section 2), the mesh
 * counts it implies and the decoder's workspace size.
 */
#include <string.h>

#include "arena.h"
#include "decoder.h"
#include "draco_internal.h"
#include "reader.h"

static const uint8_t kMagic[4] = {0x89, 'S', 'R', 'M'};

#define FIXED_BYTES 12

static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* The fields in order, without judging their values; returns the header's
 * length, or 0 with *err set when the bytes end first or a varint is too
 * long. */
uint32_t srm_header_parse(const uint8_t *p, size_t size, srm_info *info, srm_error *err)
{
    uint32_t *const var[6] = {&info->num_base_vertices, &info->num_base_faces, &info->num_trees,
                              &info->base_size, &info->part0_size, 0};
    uint32_t file_size = 0;
    srm_rd r;
    int i;
    if (size < FIXED_BYTES) {
        *err = SRM_E_TRUNCATED;
        return 0;
    }
    info->version = p[4];
    info->profile = p[5];
    info->flags = p[6];
    info->levels = p[7];
    info->dir_bits = p[6] & SRM_FLAG_FRAME ? 0u : p[8]; /* byte 8 is the form's parameter */
    info->tangent_shift = p[6] & SRM_FLAG_FRAME ? p[8] : 0u;
    info->segment_trees = p[9];
    info->layers = p[10];
    info->base_shift = p[11];
    srm_rd_init(&r, p + FIXED_BYTES, size - FIXED_BYTES);
    for (i = 0; i < 6; ++i)
        if ((*err = srm_rd_var32(&r, var[i] ? var[i] : &file_size)) != SRM_OK) return 0;
    info->file_size = file_size;
    if (srm_rd_left(&r) < 4) {
        *err = SRM_E_TRUNCATED;
        return 0;
    }
    *err = SRM_OK;
    return (uint32_t)(FIXED_BYTES + r.pos + 4);
}

srm_error srm_read_header(const void *src, size_t size, srm_info *info)
{
    const uint8_t *p = (const uint8_t *)src;
    uint32_t n;
    srm_error e;
    if (!info || (!src && size)) return SRM_E_INVALID_ARGUMENT;
    memset(info, 0, sizeof *info);
    if (memcmp(p, kMagic, size < 4 ? size : 4) != 0) return SRM_E_MAGIC;
    if (size > SRM_HEADER_MAX) size = SRM_HEADER_MAX;
    if ((n = srm_header_parse(p, size, info, &e)) == 0) {
        memset(info, 0, sizeof *info);
        return e;
    }
    if (srm_crc32(0, p, n - 4) != le32(p + n - 4)) {
        memset(info, 0, sizeof *info);
        return SRM_E_CRC;
    }
    info->header_size = n;
    if (info->version != SRM_CONTAINER_VERSION || (info->profile != 1 && info->profile != 2)) return SRM_E_VERSION;
    if (info->flags & ~(SRM_FLAG_SCALED | SRM_FLAG_FRAME | SRM_FLAG_CREASES)) return SRM_E_CORRUPT;
    if (info->base_shift > SRM_MAX_BASE_SHIFT) return SRM_E_CORRUPT;
    if (info->levels < 1 || info->levels > SRM_MAX_LEVELS) return SRM_E_CORRUPT;
    if (info->flags & SRM_FLAG_FRAME ? info->tangent_shift > SRM_MAX_TANGENT_SHIFT
                                     : info->dir_bits < 1 || info->dir_bits > SRM_MAX_DIR_BITS)
        return SRM_E_CORRUPT;
    if (info->segment_trees < 1 || info->layers < 1 || info->layers > SRM_MAX_LAYERS) return SRM_E_CORRUPT;
    if (info->num_base_vertices < 3 || info->num_base_faces == 0 || info->num_base_faces > 0x0FFFFFFFu)
        return SRM_E_CORRUPT;
    if (info->num_trees < 3 || info->num_trees > 3u * info->num_base_faces) return SRM_E_CORRUPT;
    /* The base mesh is a stream; part 0 holds at least g_max and its CRC. */
    if (info->base_size < 1 || info->part0_size < 8 + srm_crease_bytes(info)) return SRM_E_CORRUPT;
    info->num_segments = (info->num_trees + info->segment_trees - 1) / info->segment_trees;
    info->head_size = (uint64_t)n + info->base_size + info->part0_size;
    if (info->file_size < info->head_size) return SRM_E_CORRUPT;
    return SRM_OK;
}

uint32_t srm_crease_bytes(const srm_info *info)
{
    return info->flags & SRM_FLAG_CREASES ? (info->num_trees + 7u) / 8u : 0u;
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

/* Room for a base of either method: the profile field names the lowest
 * profile that decodes the base, and a decoder of profile 2 decodes every
 * base (section 2). */
static size_t draco_size(const srm_info *info)
{
    return srm_draco_workspace_bound(info->num_base_faces, info->num_base_vertices);
}

/* The trees of the largest segment. */
static uint32_t segment_trees(const srm_info *info)
{
    return info->segment_trees < info->num_trees ? info->segment_trees : info->num_trees;
}

size_t srm_decoder_workspace_size(const srm_info *info, uint32_t level)
{
    uint64_t v, f, chunks;
    size_t w, scratch;
    uint32_t nodes, S, G, C;
    if (!info || info->version != SRM_CONTAINER_VERSION || level > info->levels || info->num_segments == 0) return 0;
    v = srm_level_vertices(info, level);
    f = srm_level_faces(info, level);
    chunks = (uint64_t)info->num_segments * info->layers;
    if (v > 0x7FFFFFFFu || f > 0x7FFFFFFFu / 3 || chunks > 0x7FFFFFFFu) return 0;
    if (info->file_size - info->head_size > (uint64_t)(size_t)-1) return 0;
    nodes = srm_shape_count(info->levels, 0);
    if (nodes == 0) return 0;
    S = info->num_segments;
    G = segment_trees(info);
    C = info->flags & SRM_FLAG_FRAME ? 3u : 1u; /* coefficients per node */
    w = srm_ws_array(1, sizeof(srm_decoder));
    w = srm_ws_add(w, srm_ws_array((size_t)S * 10u, sizeof(float)));
    w = srm_ws_add(w, srm_ws_array((size_t)S * 3u, sizeof(uint32_t)));
    w = srm_ws_add(w, srm_ws_array((size_t)S * 6u, sizeof(uint16_t)));
    w = srm_ws_add(w, srm_ws_array((size_t)S * 3u, 1));
    w = srm_ws_add(w, srm_ws_array((size_t)chunks * 2u, sizeof(uint32_t)));
    w = srm_ws_add(w, srm_ws_array((size_t)chunks, sizeof(float)));
    w = srm_ws_add(w, srm_ws_array((size_t)(info->file_size - info->head_size), 1));
    w = srm_ws_add(w, srm_ws_array((size_t)info->num_base_faces * 3u, sizeof(uint32_t)));
    w = srm_ws_add(w, srm_ws_array((size_t)v * 3u, sizeof(int32_t)));
    w = srm_ws_add(w, srm_ws_array((size_t)v * 3u, sizeof(float)));
    w = srm_ws_add(w, srm_ws_array((size_t)f * 3u, sizeof(uint32_t)));
    w = srm_ws_add(w, srm_ws_array(info->num_trees, 1));
    if (info->flags & SRM_FLAG_CREASES) w = srm_ws_add(w, srm_ws_array(info->num_trees, 1));
    w = srm_ws_add(w, srm_ws_array((size_t)G * C * nodes, sizeof(srm_coef)));
    w = srm_ws_add(w, srm_ws_array(info->layers + 1u, sizeof(srm_piece)));
    w = srm_ws_add(w, srm_ws_array(nodes, sizeof(uint32_t)));
    w = srm_ws_add(w, srm_shape_workspace_size(info->levels, 0));
    w = srm_ws_add(w, srm_shape_workspace_size(info->levels, 1));
    if (C == 3) {
        w = srm_ws_add(w, srm_shape_frame_workspace_size(info->levels, 0));
        w = srm_ws_add(w, srm_shape_frame_workspace_size(info->levels, 1));
    }
    w = srm_ws_add(w, srm_spiht_scratch_size(G, C * nodes));
    w = srm_ws_add(w, srm_ws_array(nodes, 2 * sizeof(srm_pt)));
    w = srm_ws_add(w, srm_predict_scratch_size(1u << level, info->num_base_faces, info->num_base_vertices));
    /* The incremental rebuild: per segment a flag and its energy per level,
     * a bit per vertex, two flags per base face. */
    w = srm_ws_add(w, srm_ws_array(S, 1));
    w = srm_ws_add(w, srm_ws_array((size_t)S * (level ? level : 1u), sizeof(float)));
    w = srm_ws_add(w, srm_ws_array((size_t)(v + 7u) / 8u, 1));
    w = srm_ws_add(w, srm_ws_array((size_t)info->num_base_faces * 2u, 1));
    /* The base mesh is decoded in temporary space, then the topology is
     * built; count both, they do not overlap in time but this is simpler. */
    scratch = srm_ws_add(draco_size(info), srm_topo_workspace_size(info->num_base_vertices, info->num_base_faces));
    /* Face normals, areas and edge lengths while the segments are set up
     * (container.c: 5 floats a face). */
    scratch = srm_ws_add(scratch, srm_ws_array((size_t)info->num_base_faces * 5u, sizeof(float)));
    w = srm_ws_add(w, scratch);
    return srm_ws_add(w, SRM_ALIGN);
}
