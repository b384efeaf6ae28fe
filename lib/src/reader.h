/*
 * reader.h - bounds-checked reading of little-endian fields.
 *
 * Every read either succeeds and advances, or fails with SRM_E_TRUNCATED (not
 * enough bytes) or SRM_E_CORRUPT (a varint that does not fit its type) and
 * leaves the position where it was. Bounds are checked as "bytes left < n",
 * never as "pos + n > size", so no sum can overflow.
 */
#ifndef SRM_READER_H
#define SRM_READER_H

#include "../srmesh.h"

typedef struct srm_rd {
    const uint8_t *data;
    size_t size;
    size_t pos;
} srm_rd;

void srm_rd_init(srm_rd *r, const void *data, size_t size);

/* Bytes not yet read. */
size_t srm_rd_left(const srm_rd *r);

/* Pointer to the next unread byte (valid for srm_rd_left(r) bytes). */
const uint8_t *srm_rd_ptr(const srm_rd *r);

srm_error srm_rd_skip(srm_rd *r, size_t n);
srm_error srm_rd_u8(srm_rd *r, uint8_t *v);
srm_error srm_rd_u16(srm_rd *r, uint16_t *v);
srm_error srm_rd_u32(srm_rd *r, uint32_t *v);
srm_error srm_rd_u64(srm_rd *r, uint64_t *v);
srm_error srm_rd_i8(srm_rd *r, int8_t *v);
srm_error srm_rd_i32(srm_rd *r, int32_t *v);

/* IEEE-754 binary32, little-endian. */
srm_error srm_rd_f32(srm_rd *r, float *v);

/* Unsigned LEB128: 7 bits a byte, least significant group first, high bit
 * set on every byte but the last. At most 5 bytes for 32 bits and 10 for 64;
 * a value with bits beyond the type is SRM_E_CORRUPT. */
srm_error srm_rd_var32(srm_rd *r, uint32_t *v);
srm_error srm_rd_var64(srm_rd *r, uint64_t *v);

/* Little-endian unsigned integer of n bytes (1 <= n <= 4). */
srm_error srm_rd_uint_n(srm_rd *r, unsigned n, uint32_t *v);

/* Two's complement reinterpretation without implementation-defined casts. */
int32_t srm_u32_to_i32(uint32_t u);

/* 1 if the float is neither infinite nor NaN (no math.h needed). */
int srm_f32_is_finite(float f);

#endif
