/*
 * container.h - decoder internals the host encoder and the tests use: the
 * decoded wavelets themselves (for exact distortion tables) and the
 * distortion code of the index.
 */
#ifndef SRM_CONTAINER_H
#define SRM_CONTAINER_H

#include "../srmesh.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Writes the wavelet vector of every non-base vertex of the decoder's level,
 * decoded from the chunks it holds, into w (3 per vertex); base vertices
 * are left alone. */
srm_error srm_decoder_wavelets(srm_decoder *dec, int32_t *w);

/* G = g0 * 2^(-code / 64); code 65535 is exactly 0. */
float srm_g_from_code(float g0, uint32_t code);

/* Index access without bounds checks (the caller checked tree and chunk):
 * chunks of a tree, size of one, file offset of the tree's first chunk,
 * chunks held, and G_k after r chunks (r = 0: g0). */
uint32_t srm_dec_tree_chunks(const srm_decoder *d, uint32_t tree);
uint32_t srm_dec_chunk_size(const srm_decoder *d, uint32_t tree, uint32_t chunk);
uint64_t srm_dec_tree_offset(const srm_decoder *d, uint32_t tree);
uint32_t srm_dec_held(const srm_decoder *d, uint32_t tree);
float srm_dec_g(const srm_decoder *d, uint32_t tree, uint32_t r);

#ifdef __cplusplus
}
#endif

#endif
