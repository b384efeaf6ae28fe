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

/* G = g_max * 2^(-code / 8) (section 3.3), as the decoder computes it. */
float srm_g_from_code(float g_max, uint32_t code);

#ifdef __cplusplus
}
#endif

#endif
