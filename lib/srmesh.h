/*
 * srmesh.h - the srmesh decoder library (C99, no heap, no globals).
 *
 * srmesh streams triangle meshes progressively: a small base mesh, coded as a
 * Draco bitstream, plus wavelet details on a regular 1-to-4 subdivision
 * hierarchy. This header is the whole public interface of the embedded
 * library. The normative format is in spec/ of the source tree.
 *
 * Conventions used by every function here:
 *   - Memory: the library never allocates. Functions that need memory take a
 *     caller-provided workspace whose size is given by a *_workspace_size()
 *     query. Any alignment is accepted; the query includes the slack needed
 *     to align internally. Output arrays live inside that workspace and stay
 *     valid while the caller keeps it.
 *   - Errors: every function that can fail returns an srm_error. The values
 *     are pinned: they never change meaning between versions, new ones are
 *     only appended. srm_error_string() names each one.
 *   - Untrusted input: every decoder here is safe to call on arbitrary bytes.
 *     It reads only inside [src, src + size), never loops without consuming
 *     input or producing output, and reports malformed input as an error.
 *   - Threads: there is no global or static mutable state, so distinct
 *     workspaces may be used from distinct threads at the same time.
 */
#ifndef SRMESH_H
#define SRMESH_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SRM_VERSION_MAJOR 0
#define SRM_VERSION_MINOR 1
#define SRM_VERSION_PATCH 0

/* Error codes. Values are stable; see srm_error_string() for the text. */
typedef enum srm_error {
    SRM_OK = 0,

    /* Generic conditions (any input). */
    SRM_E_TRUNCATED = 1,          /* input ends inside a field it must hold */
    SRM_E_CORRUPT = 2,            /* a field holds an impossible value */
    SRM_E_TRAILING_BYTES = 3,     /* bytes remain after a complete stream */
    SRM_E_WORKSPACE_TOO_SMALL = 4,/* workspace smaller than the size query */
    SRM_E_INVALID_ARGUMENT = 5,   /* NULL pointer or contradictory argument */
    SRM_E_LIMIT = 6,              /* valid, but beyond this implementation */

    /* Draco base mesh: valid Draco streams outside the srmesh profile. */
    SRM_E_DRACO_MAGIC = 20,       /* does not start with "DRACO" */
    SRM_E_DRACO_VERSION = 21,     /* bitstream version other than 2.2 */
    SRM_E_DRACO_GEOMETRY = 22,    /* a point cloud, not a triangle mesh */
    SRM_E_DRACO_METHOD = 23,      /* connectivity method or traversal not in the profile */
    SRM_E_DRACO_METADATA = 24,    /* stream carries metadata */
    SRM_E_DRACO_ATTRIBUTES = 25,  /* not exactly one attribute */
    SRM_E_DRACO_ATTRIBUTE_TYPE = 26,   /* attribute is not POSITION float32x3 */
    SRM_E_DRACO_ATTRIBUTE_CODING = 27, /* attribute not quantized */
    SRM_E_DRACO_PREDICTION = 28,  /* prediction scheme not in the profile */
    SRM_E_DRACO_TRANSFORM = 29,   /* prediction transform other than wrap */
    SRM_E_DRACO_QUANTIZATION = 30,/* quantization bits outside 8..20 */

    /* Container. */
    SRM_E_MAGIC = 40,             /* not an srmesh container */
    SRM_E_VERSION = 41,           /* container or profile version unknown */
    SRM_E_CRC = 42,               /* a CRC-32 (or an index part's check byte) does not match: damaged data */
    SRM_E_CHUNK_ORDER = 43,       /* bytes that are not the next chunks */
    SRM_E_BASE_TOPOLOGY = 44      /* base mesh not an oriented manifold */
} srm_error;

/* A short English description of err; never NULL. Build the library with
 * SRM_STRIP_ERROR_STRINGS defined to replace all texts by "" (saves flash). */
const char *srm_error_string(srm_error err);

/* CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320, initial and final
 * XOR 0xFFFFFFFF: the one zlib and PNG use) of size bytes at data, continued
 * from crc (pass 0 to start). Used by the container and the test vectors. */
uint32_t srm_crc32(uint32_t crc, const void *data, size_t size);

/* ------------------------------------------------------------------------ */
/* The integer grid.                                                         */
/*                                                                           */
/* Positions are integers q in [0, 2^bits - 1] per axis. To get floats, a    */
/* decoder computes, in IEEE single precision, in this order:                */
/*     step = range / (float)(2^(bits - shift) - 1)                          */
/*     step = step * 2^-shift          (rounded to float: exact unless tiny) */
/*     f    = (float)q * step          (rounded to float)                    */
/*     f    = f + origin[axis]         (rounded to float)                    */
/* With shift 0 that is exactly what libdraco does, so the floats match it   */
/* bit for bit. A container's grid is its base mesh's with shift more bits   */
/* (the base coded coarser than the wavelets): the base's integers times     */
/* 2^shift, and the same floats for them.                                    */
/* ------------------------------------------------------------------------ */
typedef struct srm_grid {
    float origin[3];  /* position of grid point (0, 0, 0) */
    float range;      /* length covered by (2^(bits - shift) - 1) 2^shift grid steps (> 0) */
    uint32_t bits;    /* grid bits per axis */
    uint32_t shift;   /* bits the grid has past its base mesh's: 0 for a Draco mesh,
                         at most 8, and bits - shift at least 1 */
} srm_grid;

/* Converts count grid points (3 * count integers, xyz interleaved) to floats
 * (3 * count floats) by the rule above. in and out must not overlap. */
void srm_grid_to_float(const srm_grid *grid, const int32_t *in, size_t count,
                       float *out);

/* ------------------------------------------------------------------------ */
/* Draco base-mesh decoder (the profile is defined in spec/base-mesh.md).    */
/* ------------------------------------------------------------------------ */

/* Symbol coding of one section of a Draco stream. */
enum {
    SRM_DRACO_CODING_TAGGED = 0, /* rANS-coded bit lengths plus raw bits */
    SRM_DRACO_CODING_RAW = 1,    /* rANS-coded values */
    SRM_DRACO_CODING_PLAIN = 2,  /* values stored as little-endian integers */
    SRM_DRACO_CODING_NONE = 3    /* section is empty */
};

typedef struct srm_draco_info {
    uint8_t version_major;    /* 2 */
    uint8_t version_minor;    /* 2 */
    uint8_t method;           /* 0 = sequential, 1 = edgebreaker */
    uint8_t index_coding;     /* SRM_DRACO_CODING_* of the face indices;
                                 edgebreaker: of the valence traversal's
                                 symbols (NONE for the standard one) */
    uint8_t position_coding;  /* SRM_DRACO_CODING_* of the positions */
    int8_t prediction;        /* set by decode: -2 none, 0 difference,
                                 1 parallelogram, 4 constrained
                                 multi-parallelogram (edgebreaker only) */
    uint16_t flags;           /* header flags */
    uint32_t num_faces;
    uint32_t num_points;      /* edgebreaker: the encoder's vertex count
                                 after the probe, the decoded one after
                                 decode (they differ only when the encoder
                                 split or dropped vertices) */
    /* Edgebreaker only (method 1), read by the probe: */
    uint8_t traversal;        /* 0 standard, 2 valence */
    uint8_t sequencer;        /* set by decode: order of the positions,
                                 0 depth-first, 1 prediction degree */
    uint32_t num_encoded_vertices;
    uint32_t num_symbols;     /* edgebreaker symbols (faces less start faces) */
    uint32_t num_split_symbols;
    uint32_t num_topology_splits;
} srm_draco_info;

/* Reads the stream header and the mesh counts, enough to size a workspace.
 * Returns SRM_OK, or the error that decoding would return for these bytes
 * (an out-of-profile feature, truncation, an impossible count). Only the
 * first bytes are read (for edgebreaker at most 38: the 11-byte header, the
 * traversal and attribute-data bytes and five varints); a stream that probes
 * fine may still fail to decode. */
srm_error srm_draco_probe(const void *src, size_t size, srm_draco_info *info);

/* Workspace bytes srm_draco_decode() needs for the stream described by info
 * (from srm_draco_probe). Returns 0 if that does not fit in a size_t. */
size_t srm_draco_workspace_size(const srm_draco_info *info);

typedef struct srm_draco_mesh {
    srm_draco_info info;       /* header, counts and the codings found */
    srm_grid grid;             /* quantization parameters of POSITION */
    const uint32_t *indices;   /* 3 * num_faces vertex indices, in workspace */
    const int32_t *positions;  /* 3 * num_points grid coordinates, in workspace */
} srm_draco_mesh;

/* Decodes a complete Draco stream of exactly size bytes (bytes after the
 * stream are an error: SRM_E_TRAILING_BYTES). Faces and points come in the
 * order libdraco decodes them: the stream's order for the sequential method,
 * the edgebreaker decoder's numbering otherwise. Every index is < num_points
 * and every coordinate lies in [0, 2^bits - 1]. On error *out is left
 * zeroed. */
srm_error srm_draco_decode(const void *src, size_t size, void *workspace,
                           size_t workspace_size, srm_draco_mesh *out);

/* ------------------------------------------------------------------------ */
/* Container decoder (the format is spec/container.md).                       */
/*                                                                            */
/* A container is a header, the base mesh, and then, layer by layer, an index */
/* part and the chunks it describes. The wavelets of each group of base edges */
/* (a segment) form one progressive stream, cut into one chunk per layer, so  */
/* the file read front to back improves layer by layer, and a client can also */
/* fetch any segment's next chunks on their own by byte ranges.               */
/*                                                                            */
/* A client reads the head (header, base mesh, index part 0: srm_info.        */
/* head_size bytes), then feeds index parts and chunks as it gets them: index */
/* parts in order, each segment's chunks in order, segments in any order.     */
/* It can rebuild the mesh from whatever it holds at any time.                */
/* ------------------------------------------------------------------------ */

#define SRM_CONTAINER_VERSION 3 /* the container version this decoder reads */
#define SRM_HEADER_MAX 48   /* no header is longer; fetch this much first */
#define SRM_MAX_LEVELS 8    /* most subdivision levels a container has */
#define SRM_MAX_LAYERS 64   /* most layers (and index parts) a container has */
#define SRM_MAX_BASE_SHIFT 8 /* most grid bits past the base mesh's */
#define SRM_MAX_TANGENT_SHIFT 3 /* most bits the along-surface values of a frame are coarser by */
#define SRM_FLAG_SCALED 1u  /* wavelets scaled by sqrt(W_l) (paper Eq. 6) */
#define SRM_FLAG_FRAME 2u   /* wavelets as three scalars in a local frame, not vectors */
#define SRM_FLAG_CREASES 4u /* some base edges are creases (index part 0 starts with their bits) */

typedef struct srm_info {
    uint32_t version;            /* container version: SRM_CONTAINER_VERSION */
    uint32_t profile;            /* base-mesh profile version: 1 or 2 */
    uint32_t flags;              /* SRM_FLAG_* */
    uint32_t levels;             /* subdivision levels L, 1..8 */
    uint32_t dir_bits;           /* direction bits per axis, at most (0 with SRM_FLAG_FRAME) */
    uint32_t tangent_shift;      /* with SRM_FLAG_FRAME: the along and across values are
                                    2^tangent_shift times coarser than the normal one,
                                    0..SRM_MAX_TANGENT_SHIFT; else 0 */
    uint32_t segment_trees;      /* trees (base edges) per segment */
    uint32_t layers;             /* layers, and index parts: 1..64 */
    uint32_t base_shift;         /* grid bits past the base mesh's: 0..SRM_MAX_BASE_SHIFT */
    uint32_t num_base_vertices, num_base_faces;
    uint32_t num_trees;          /* = base edges */
    uint32_t num_segments;       /* ceil(num_trees / segment_trees) */
    uint32_t header_size;        /* bytes of the header */
    uint32_t base_size;          /* bytes of the base mesh */
    uint32_t part0_size;         /* bytes of index part 0 */
    uint64_t head_size;          /* header + base mesh + index part 0 */
    uint64_t file_size;          /* the whole container */
    srm_grid grid;               /* the base mesh's grid: zero from
                                    srm_read_header, set in srm_decoder_info */
} srm_info;

/* Parses and checks the header at src (the file's first bytes; at most
 * SRM_HEADER_MAX are read). SRM_E_TRUNCATED if size is too short to hold
 * it, SRM_E_MAGIC if it is not a container. */
srm_error srm_read_header(const void *src, size_t size, srm_info *info);

/* Vertex and face counts of the mesh at a level (0 = base, up to levels). */
uint64_t srm_level_vertices(const srm_info *info, uint32_t level);
uint64_t srm_level_faces(const srm_info *info, uint32_t level);

/* Workspace bytes for a decoder that rebuilds the mesh at `level`
 * (0..info->levels); 0 if that does not fit in a size_t or the mesh has
 * 2^31 vertices or more (srm_decoder_init then gives SRM_E_LIMIT). It holds
 * room for every chunk of the file, so its size depends on the header
 * alone. */
size_t srm_decoder_workspace_size(const srm_info *info, uint32_t level);

typedef struct srm_decoder srm_decoder;

/* Checks the head (header, base mesh, index part 0, and the CRCs of the
 * header and of base mesh with part 0) and sets up
 * a decoder inside workspace. head must hold at least info.head_size bytes
 * (more are ignored); the decoder keeps no pointer to it. *out points into
 * workspace. */
srm_error srm_decoder_init(srm_decoder **out, void *workspace, size_t workspace_size,
                           const void *head, size_t head_size, uint32_t level);

/* The header's fields, and the grid. */
const srm_info *srm_decoder_info(const srm_decoder *dec);

/* Feeds bytes [file_offset, file_offset + size) of the container: whole
 * units (index parts and chunks), in file order, each one the decoder can
 * place (a part once the part before it is held, a chunk once its layer's
 * part is held) and each one the next it needs (the next index part, or the
 * next chunk of its segment; units already held are skipped). The walk
 * stops at the first unit that is none of these (SRM_E_CHUNK_ORDER), that
 * runs past the range (SRM_E_CHUNK_ORDER) or that is a damaged index part
 * (SRM_E_CRC, or SRM_E_CORRUPT where it disagrees with the parts before it
 * or the file's size); the units before it stay taken. A range
 * past the end of the file is refused whole; an empty one takes nothing. */
srm_error srm_decoder_feed(srm_decoder *dec, uint64_t file_offset, const void *bytes, size_t size);

/* The same for bytes as they arrive in a front-to-back read: takes the
 * whole units at the start of the range, stops before the first one that
 * does not fit in it, and sets *taken to the bytes they span. If that one
 * is the next chunk of its segment, its bytes in the range are kept too and
 * decode as its start (a stream's prefix decodes), until it is fed whole.
 * A client keeps bytes [file_offset + *taken, ...) and feeds them again
 * with what follows. The range must start where a unit starts
 * (SRM_E_CHUNK_ORDER). */
srm_error srm_decoder_feed_stream(srm_decoder *dec, uint64_t file_offset, const void *bytes, size_t size,
                                  uint64_t *taken);

typedef struct srm_segment_info {
    uint32_t first_tree, num_trees; /* its trees (base edges) */
    float normal[3];        /* segment normal N (unit, or 0 if degenerate) */
    float c;                /* C = S / E^2 of Eq. 21 (dimensionless) */
    float g0;               /* distortion G with no chunk */
    uint32_t num_chunks;    /* chunks whose index entries are held */
    uint32_t held;          /* chunks held */
    uint32_t complete;      /* 1 once its last chunk is among the known ones */
    uint64_t bytes;         /* bytes of its known chunks */
} srm_segment_info;

srm_error srm_decoder_segment(const srm_decoder *dec, uint32_t segment, srm_segment_info *out);

/* Size of chunk `chunk` (its layer) of a segment, its file offset, and the
 * distortion G once chunks 0..chunk are decoded. The chunk's entry must be
 * held (chunk < num_chunks of srm_segment_info). */
srm_error srm_decoder_chunk(const srm_decoder *dec, uint32_t segment, uint32_t chunk, uint32_t *size,
                            uint64_t *offset, float *g);

typedef struct srm_status {
    uint32_t parts_held;          /* index parts held, 1..layers */
    uint32_t parts_known;         /* index parts placed: the ones held and up to
                                     4 after them (srm_decoder_part) */
    uint64_t next_part_offset;    /* the next index part (0, 0 when all are held) */
    uint64_t next_part_size;
    uint64_t bytes_held;          /* head, parts and chunks held */
    uint64_t prefix_held;         /* length of the longest prefix of the file held */
    uint32_t chunks_held;         /* non-empty chunks held */
    uint32_t partial_bytes;       /* bytes of the chunk a front-to-back read
                                     ends inside, decoded with its segment
                                     but not held (0: none) */
} srm_status;

srm_error srm_decoder_status(const srm_decoder *dec, srm_status *out);

/* Where index part `part` is, for part < parts_known: a client may fetch
 * the next few at once, and feed them in order. */
srm_error srm_decoder_part(const srm_decoder *dec, uint32_t part, uint64_t *offset, uint64_t *size);

typedef struct srm_mesh {
    uint32_t level;
    uint32_t num_vertices, num_faces;
    const int32_t *grid_positions; /* 3 per vertex, on the integer grid */
    const float *positions;        /* 3 per vertex (srm_grid_to_float) */
    const uint32_t *indices;       /* 3 per face */
    /* Per level 1..level (index level - 1): the sum over the level's new
     * vertices of the squared components of their decoded wavelets, in grid
     * units (after inverse scaling; in a local frame, of its three values):
     * how much detail each level adds. Summed per segment in single
     * precision, then over the segments. */
    double wavelet_energy[SRM_MAX_LEVELS];
} srm_mesh;

/* Rebuilds the mesh at the decoder's level from the chunks it holds. The
 * arrays live in the workspace and are overwritten by the next call. The
 * first call rebuilds every vertex; later calls start from the last
 * mesh and rebuild only the vertices that the segments fed since can move
 * (their trees' vertices, and the finer vertices whose predictions read
 * those), with the same result, bit for bit, as a full rebuild. */
srm_error srm_decoder_reconstruct(srm_decoder *dec, srm_mesh *out);

/* ------------------------------------------------------------------------ */
/* Choosing chunks: the rate-distortion tables, weights for a view and a     */
/* light (the paper's Eqs. 19-21), and greedy allocation under a budget.     */
/* Not normative: any choice of chunks decodes.                              */
/* ------------------------------------------------------------------------ */

/* The tables allocation reads. A decoder provides them (srm_decoder_tables);
 * a server or a test may fill one itself. Per segment s: the chunks whose
 * entries are known, n_s, and the index of its first chunk in the per-chunk
 * arrays (its chunks are the n_s entries from there; sum of n_s at most
 * num_chunks), G with no chunk, the segment normal N, C, a bounding sphere
 * of the segment (float units, as the decoded positions), and the spread of
 * its support's normals. Per chunk: size in bytes (0: an empty chunk, which
 * leaves G as it is), file offset, and G once decoded. */
typedef struct srm_tables {
    uint32_t num_segments, num_chunks;
    const uint32_t *seg_chunks;
    const uint32_t *seg_first;
    const float *seg_g0;
    const float *seg_normal;   /* 3 per segment, unit (or 0 for a degenerate segment) */
    const float *seg_c;
    const float *seg_center;   /* 3 per segment */
    const float *seg_radius;
    const float *seg_spread;   /* sine of the half-angle of the normal cone of
                                  the segment's support, in [0, 1] (NULL: all 0) */
    const uint32_t *seg_held;  /* chunks held (may be NULL: none) */
    const uint8_t *seg_open;   /* 1 where the segment has chunks beyond the n_s
                                  known, whose entries are in index parts not
                                  held yet (may be NULL: none) */
    const uint32_t *chunk_size;
    const uint32_t *chunk_offset;
    const float *chunk_g;
} srm_tables;

/* The decoder's tables; valid while the decoder lives (they follow what it
 * is fed: seg_chunks grows as index parts arrive). */
srm_error srm_decoder_tables(const srm_decoder *dec, srm_tables *out);

typedef enum srm_mode {
    SRM_MODE_UNIFORM = 0,    /* view-independent: every weight 1 */
    SRM_MODE_VIEW = 1,       /* screen-space error only (Eq. 19 widened: spec 9) */
    SRM_MODE_VIEW_LIGHT = 2  /* lambda * screen-space + illumination (Eqs. 19, 20) */
} srm_mode;

/* Blinn-Phong material and light intensities; all zero means the paper's
 * values: I_a = I_d = I_s = 1, k_a = 0.2, k_d = 0.8, k_s = 1, m = 10. */
typedef struct srm_material {
    float ia, id, is, ka, kd, ks, m;
} srm_material;

/* What the viewer sees. Zero-initialise, then set what you need. */
typedef struct srm_view {
    srm_mode mode;
    int perspective;       /* 0: orthographic along `view`; 1: a camera */
    float view[3];         /* orthographic: direction from the object to the viewer */
    float eye[3];          /* camera position */
    float forward[3];      /* camera: direction it looks along */
    float up[3];           /* camera: up, not parallel to forward */
    float fov_y;           /* camera: vertical field of view, radians, (0, pi) */
    float aspect;          /* camera: width / height, > 0 */
    float light[3];        /* direction from the object to a directional light */
    srm_material material;
    float lambda;          /* weight of the screen-space term, >= 0 (paper: 0.5) */
} srm_view;

/* Per-segment weights F_s of the distortion model D_s = F_s G_s (container
 * spec, section 9), each finite and >= 0: SRM_E_INVALID_ARGUMENT for a NaN,
 * infinite or zero-length vector, a field of view or aspect out of range, a
 * negative lambda or material value, m < 1, or tables with a non-finite
 * normal, centre or radius or a negative C or radius. */
srm_error srm_weights(const srm_tables *t, const srm_view *view, float *weights);

typedef struct srm_range {
    uint64_t offset; /* file offset */
    uint64_t size;   /* bytes */
} srm_range;

/* Workspace bytes for srm_select() on tables of these counts. */
size_t srm_select_workspace_size(uint32_t num_segments, uint32_t num_chunks);

/* Picks, for every segment, how many chunks to hold (target[s] >= held[s])
 * so that sum_s weights[s] * G_s drops the most while the new chunks take
 * at most `budget` bytes (a segment's known chunks must add up to less than
 * 4 GiB: SRM_E_INVALID_ARGUMENT). weights NULL: all 1. held NULL: the tables' held
 * counts (none if those are NULL too). *spent (may be NULL) receives the
 * bytes chosen. Greedy over each segment's lower convex hull, O((segments +
 * chunks) log segments); it never asks for a chunk already held, and only
 * for chunks whose entries the tables hold. Reentrant. */
srm_error srm_select(const srm_tables *t, const float *weights, const uint32_t *held, uint64_t budget,
                     void *workspace, size_t workspace_size, uint32_t *target, uint64_t *spent);

/* The byte ranges that bring every segment from held[s] (NULL as above) to
 * target[s] chunks: chunk j of every segment, then chunk j + 1 (the file's
 * order for a container's layers), empty chunks left out, a range merged
 * with the one before when it starts where that one ends. Writes at most
 * max_ranges; *num_ranges is the number needed (SRM_E_WORKSPACE_TOO_SMALL if
 * more than max_ranges). */
srm_error srm_select_ranges(const srm_tables *t, const uint32_t *held, const uint32_t *target,
                            srm_range *ranges, uint32_t max_ranges, uint32_t *num_ranges);

/* ------------------------------------------------------------------------ */
/* A client's next step: index parts or chunks (container spec, section 9).   */
/* ------------------------------------------------------------------------ */

typedef struct srm_plan {
    uint64_t part_offset;  /* part_size > 0: fetch bytes [part_offset, +part_size), */
    uint64_t part_size;    /* the next index part; feed it; plan again with the
                              budget less part_size */
    uint64_t bytes;        /* part_size == 0: chunk bytes chosen into target */
    uint64_t tail_offset;  /* part_size == 0 and tail_size > 0: the budget's last */
    uint64_t tail_size;    /* bytes, the start of the chunk that comes next for one
                              segment after target (at most budget - bytes); once
                              target's ranges are fed, feed these with
                              srm_decoder_feed_stream, which keeps them (a stream's
                              prefix decodes). A client may ignore them. */
} srm_plan;

/* Workspace bytes for srm_decoder_plan() on this container. */
size_t srm_plan_workspace_size(const srm_info *info);

/* What `budget` more bytes buy under `view` (NULL: view-independent), from
 * what the decoder holds. The chunks of weight whose entries are held come
 * first; once the budget exceeds all of them, the next index part is worth
 * its bytes, and *out names it (target is then untouched). Otherwise target
 * (num_segments entries) receives srm_select()'s choice, and
 * srm_select_ranges() gives its byte ranges; the bytes the choice leaves
 * go to the start of one more chunk (out->tail_*): the next of the segment
 * whose next chunk lowers the weighted distortion most per byte.
 * Reentrant: the decoder is only read. */
srm_error srm_decoder_plan(const srm_decoder *dec, const srm_view *view, uint64_t budget, void *workspace,
                           size_t workspace_size, uint32_t *target, srm_plan *out);

#ifdef __cplusplus
}
#endif

#endif /* SRMESH_H */
