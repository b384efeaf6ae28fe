/*
 * symbols.h - Draco's entropy-coded symbol arrays (DecodeSymbols).
 *
 * A symbol section is one scheme byte followed by either the tagged scheme
 * (rANS-coded bit lengths, then the values as raw bits) or the raw scheme
 * (rANS-coded values). spec/base-mesh.md gives the byte layout; this file is
 * its only implementation.
 */
#ifndef SRM_SYMBOLS_H
#define SRM_SYMBOLS_H

#include "arena.h"
#include "reader.h"

/* Decodes num_values symbols into out (num_values entries). The tagged scheme
 * codes one bit length per group of num_components values; num_values must be
 * a multiple of num_components. Zero values read nothing (libdraco writes no
 * scheme byte then) and set *coding to SRM_DRACO_CODING_NONE. Temporary
 * tables come from ws and are released before returning. */
srm_error srm_symbols_decode(srm_rd *r, uint32_t num_values,
                             uint32_t num_components, uint32_t *out,
                             srm_arena *ws, uint8_t *coding);

/* Workspace bytes srm_symbols_decode() may need for num_values symbols. */
size_t srm_symbols_workspace_size(uint32_t num_values);

#endif
