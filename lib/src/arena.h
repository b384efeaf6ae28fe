/*
 * arena.h - carving typed arrays out of the caller's workspace.
 *
 * The workspace is used as a stack: srm_arena_alloc() hands out the next
 * aligned block, srm_arena_mark()/srm_arena_reset() free everything above a
 * mark. Every size the library asks for is computed beforehand by a
 * *_workspace_size() query that uses the same srm_ws_* helpers, so the two
 * can never disagree.
 */
#ifndef SRM_ARENA_H
#define SRM_ARENA_H

#include "../srmesh.h"

#define SRM_ALIGN 8u

typedef struct srm_arena {
    uint8_t *base; /* first aligned byte */
    size_t size;   /* usable bytes from base */
    size_t used;
} srm_arena;

/* Aligns the start of the memory internally; fails if nothing is left. */
srm_error srm_arena_init(srm_arena *a, void *mem, size_t size);

/* n bytes (rounded up to SRM_ALIGN) or NULL if they do not fit. */
void *srm_arena_alloc(srm_arena *a, size_t n);

size_t srm_arena_mark(const srm_arena *a);
void srm_arena_reset(srm_arena *a, size_t mark);

/* Size arithmetic for workspace queries. Each returns 0 on overflow and
 * propagates a 0 input, so a chain of them yields 0 if any step overflowed. */
size_t srm_ws_array(size_t count, size_t elem_size); /* rounded to SRM_ALIGN */
size_t srm_ws_add(size_t a, size_t b);

#endif
