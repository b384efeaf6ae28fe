/*
 * decoder.h - the container decoder's state, shared by the files that
 * implement it: header.c (section 2), index.c (section 3), container.c
 * (opening, feeding, tables) and rebuild.c (sections 6 to 8).
 */
#ifndef SRM_DECODER_H
#define SRM_DECODER_H

#include "container.h"
#include "rangecoder.h"
#include "spiht.h"
#include "topology.h"
#include "tree.h"

#define SRM_CODE_MAX 4095u   /* largest distortion code (section 3.3) */
#define SRM_CHUNK_UNIT 4u    /* chunks but a stream's last are multiples of this */
#define SRM_PARTS_AHEAD 4u   /* a part names the part this many after it (3.4) */

/* Segment states: before its first chunk (its G0 not known yet), between
 * its first and its last, after its last; without wavelets (known once the
 * last part is held and it never had a chunk). */
enum { SEG_WAITING = 0, SEG_OPEN = 1, SEG_COMPLETE = 2, SEG_EMPTY = 3 };

/* Range-coder contexts of the index, carried from part to part. */
typedef struct srm_index_ctx {
    srm_uctx slope;      /* 3.4: the part's slope code, difference to the part before */
    srm_prob chunk[6];   /* 3.4: a chunk in this layer (see srm_index_chunk_context) */
    srm_uctx g0;         /* 3.4: a segment's G0 code, difference to the last one read */
    srm_prob last;       /* 3.4: the chunk ends its segment's stream */
    srm_uctx rise[4];    /* 3.4: distortion code rise, by the segment's last rise */
    srm_uctx length[2];  /* 3.4: size bit length against its prediction; 1: a last chunk */
} srm_index_ctx;

struct srm_decoder {
    srm_info info;
    uint32_t level, n;            /* output level and its lattice size 2^level */
    uint32_t num_vertices, num_faces;
    uint32_t S, J;                /* segments, layers */
    uint32_t stride;              /* nodes of the larger tree shape */
    srm_topo topo;
    uint32_t *base_faces;
    int32_t *base_positions;
    /* Per segment. */
    float *seg_g0, *seg_c, *seg_normal, *seg_center, *seg_radius, *seg_spread;
    uint32_t *seg_first;          /* s * J: its chunks in the per-chunk arrays */
    uint32_t *seg_chunks;         /* chunks whose entries are held */
    uint32_t *seg_held;           /* chunks held */
    uint16_t *seg_code;           /* distortion code after its last known chunk */
    uint16_t *seg_g0_code;
    uint16_t *seg_rise;           /* its last rise (and S more: scratch) */
    uint8_t *seg_state;           /* SEG_* */
    uint8_t *seg_open;            /* 1 while SEG_OPEN (srm_tables) */
    /* Per chunk, s * J + j. */
    uint32_t *chunk_size, *chunk_offset;
    float *chunk_g;
    /* Index parts. */
    float g_max;
    int32_t slope;                /* the last part's slope code */
    int32_t last_g0;              /* the last G0 code read */
    uint32_t parts_held;          /* parts 0 .. parts_held - 1 are held */
    uint32_t parts_known;         /* parts 0 .. parts_known - 1 are placed */
    uint64_t part_offset[SRM_MAX_LAYERS];    /* of the parts known */
    uint64_t part_size[SRM_MAX_LAYERS];
    uint64_t layer_bytes[SRM_MAX_LAYERS];    /* chunk bytes of layer j, as announced (j >= 1) */
    uint64_t layer_end[SRM_MAX_LAYERS];      /* end of layer j's chunks, j < parts_held */
    srm_index_ctx ctx;
    /* Chunk bytes, stored at file offset - head_size. */
    uint8_t *store;
    uint64_t held_bytes;
    uint32_t chunks_held;
    /* A front-to-back read that ends inside the next chunk of a segment
     * keeps those bytes: they decode as the start of the chunk (8.2). */
    uint32_t partial_segment, partial_layer, partial_size; /* partial_size 0: none */
    /* Rebuilding. */
    srm_shape shape[2];           /* 0: interior base edge, 1: boundary */
    srm_shape fshape[2];          /* the same with three coefficients a node (section 5.1) */
    uint32_t comps;               /* coefficients per node: 3 in a local frame, else 1 */
    uint32_t forest_stride;       /* comps * stride: coefficients of a forest's tree */
    uint8_t *tree_boundary;       /* per tree */
    uint8_t *crease;              /* per tree (base edge): 1 on a crease; with SRM_FLAG_CREASES */
    srm_coef *coef;               /* segment_trees * forest_stride */
    srm_piece *pieces;            /* J */
    void *spiht_scratch;
    void *tree_scratch;
    void *predict_scratch;
    uint32_t *vids;               /* stride */
    int32_t *positions;
    float *floats;
    uint32_t *indices;
    /* Incremental rebuilding (rebuild.c): after a first full rebuild, a
     * rebuild redoes only the vertices that can have moved. */
    int rebuilt;                  /* positions, floats and indices hold the last rebuild */
    uint8_t *seg_new;             /* per segment: its stream changed since the last rebuild */
    float *seg_energy;            /* per segment, levels 1..max(level, 1): its wavelets' energy */
    uint8_t *dirty;               /* a bit per vertex: recomputed by this rebuild */
    uint8_t *face_dirty;          /* per base face: a vertex of its lattice is dirty */
    uint8_t *face_walk;           /* per base face: walked at this level */
};

/* 2: header fields, and the grid's floats from codes (no libm). */
uint32_t srm_header_parse(const uint8_t *p, size_t size, srm_info *info, srm_error *err);

/* 3.4: bytes of crease bits at the start of index part 0 (0 without
 * SRM_FLAG_CREASES). */
uint32_t srm_crease_bytes(const srm_info *info);

/* The contexts before part 0: every probability 1/2. */
void srm_index_ctx_init(srm_index_ctx *c);

/* 3.4: the bit length a chunk's size is predicted to have, from the part's
 * slope code, the segment's distortion code before the chunk, whether the
 * chunk ends the stream and its rise. */
uint32_t srm_index_predict_length(int32_t slope, uint32_t code, uint32_t last, uint32_t rise);

/* 3.4: which of the six `chunk` contexts codes segment s's flag: by its
 * state (waiting or open), whether its chunk of the layer before has bytes
 * (open only), and whether the segment before has a chunk in this layer. */
uint32_t srm_index_chunk_context(uint32_t state, uint32_t had_chunk, uint32_t neighbour_chunk);

/* 3.4: which of the four `rise` context sets codes a rise, from the
 * segment's last rise (0 before its first). */
uint32_t srm_index_rise_context(uint32_t last_rise);

/* 3: index part j (0: the one in the head) of `size` bytes at `part`
 * (part 0: from g_max, after its crease bits, to its CRC; a later part: up
 * to its check byte), the check already made. Fills the layer's chunk
 * entries and locates the next part. */
srm_error srm_index_part(srm_decoder *d, uint32_t j, const uint8_t *part, size_t size);

/* sqrt by Newton's method (no libm), for lengths of normals. */
float srm_sqrt_f(float v);

/* Segment s's forest of trees (section 7), pointing into the decoder. */
srm_forest srm_segment_forest(const srm_decoder *d, uint32_t s);

/* The stream segment s holds, as pieces (at most J + 1): its held chunks in
 * order and the start of the next one a front-to-back read ended inside
 * (8.2). Returns their number. */
uint32_t srm_segment_pieces(const srm_decoder *d, uint32_t s, srm_piece *pieces);

#endif
