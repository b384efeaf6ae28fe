/* reader.c - bounds-checked little-endian reader (see reader.h). */
#include <string.h>

#include "reader.h"

void srm_rd_init(srm_rd *r, const void *data, size_t size)
{
    r->data = (const uint8_t *)data;
    r->size = data ? size : 0;
    r->pos = 0;
}

size_t srm_rd_left(const srm_rd *r) { return r->size - r->pos; }

const uint8_t *srm_rd_ptr(const srm_rd *r) { return r->data + r->pos; }

srm_error srm_rd_skip(srm_rd *r, size_t n)
{
    if (srm_rd_left(r) < n) return SRM_E_TRUNCATED;
    r->pos += n;
    return SRM_OK;
}

srm_error srm_rd_uint_n(srm_rd *r, unsigned n, uint32_t *v)
{
    uint32_t x = 0;
    unsigned i;
    if (n < 1 || n > 4) return SRM_E_INVALID_ARGUMENT;
    if (srm_rd_left(r) < n) return SRM_E_TRUNCATED;
    for (i = 0; i < n; ++i) x |= (uint32_t)r->data[r->pos + i] << (8 * i);
    r->pos += n;
    *v = x;
    return SRM_OK;
}

srm_error srm_rd_u8(srm_rd *r, uint8_t *v)
{
    if (srm_rd_left(r) < 1) return SRM_E_TRUNCATED;
    *v = r->data[r->pos++];
    return SRM_OK;
}

srm_error srm_rd_u16(srm_rd *r, uint16_t *v)
{
    uint32_t x;
    srm_error e = srm_rd_uint_n(r, 2, &x);
    if (e == SRM_OK) *v = (uint16_t)x;
    return e;
}

srm_error srm_rd_u32(srm_rd *r, uint32_t *v) { return srm_rd_uint_n(r, 4, v); }

srm_error srm_rd_u64(srm_rd *r, uint64_t *v)
{
    uint64_t x = 0;
    unsigned i;
    if (srm_rd_left(r) < 8) return SRM_E_TRUNCATED;
    for (i = 0; i < 8; ++i) x |= (uint64_t)r->data[r->pos + i] << (8 * i);
    r->pos += 8;
    *v = x;
    return SRM_OK;
}

int32_t srm_u32_to_i32(uint32_t u)
{
    /* Values >= 2^31 map to negative numbers; avoid the implementation-defined
     * unsigned-to-signed conversion by going through a negation. */
    if (u <= 0x7FFFFFFFu) return (int32_t)u;
    return -(int32_t)(~u) - 1;
}

srm_error srm_rd_i8(srm_rd *r, int8_t *v)
{
    uint8_t u;
    srm_error e = srm_rd_u8(r, &u);
    if (e == SRM_OK) *v = (int8_t)(u < 128 ? (int)u : (int)u - 256);
    return e;
}

srm_error srm_rd_i32(srm_rd *r, int32_t *v)
{
    uint32_t u;
    srm_error e = srm_rd_u32(r, &u);
    if (e == SRM_OK) *v = srm_u32_to_i32(u);
    return e;
}

srm_error srm_rd_f32(srm_rd *r, float *v)
{
    uint32_t u;
    srm_error e = srm_rd_u32(r, &u);
    if (e == SRM_OK) memcpy(v, &u, sizeof *v);
    return e;
}

int srm_f32_is_finite(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return ((u >> 23) & 0xFFu) != 0xFFu;
}

/* Shared by both widths: max_bytes groups of 7 bits, then a check that the
 * last group did not carry bits beyond value_bits. */
static srm_error rd_leb128(srm_rd *r, unsigned max_bytes, unsigned value_bits,
                           uint64_t *v)
{
    uint64_t x = 0;
    size_t p = r->pos;
    unsigned i;
    for (i = 0; i < max_bytes; ++i) {
        uint8_t b;
        unsigned shift = 7 * i;
        if (p >= r->size) return SRM_E_TRUNCATED;
        b = r->data[p++];
        if (shift + 7 > value_bits && ((uint64_t)(b & 0x7F) >> (value_bits - shift)) != 0)
            return SRM_E_CORRUPT;
        x |= (uint64_t)(b & 0x7F) << shift;
        if (!(b & 0x80)) {
            r->pos = p;
            *v = x;
            return SRM_OK;
        }
    }
    return SRM_E_CORRUPT; /* continuation bit on the last allowed byte */
}

srm_error srm_rd_var32(srm_rd *r, uint32_t *v)
{
    uint64_t x;
    srm_error e = rd_leb128(r, 5, 32, &x);
    if (e == SRM_OK) *v = (uint32_t)x;
    return e;
}

srm_error srm_rd_var64(srm_rd *r, uint64_t *v) { return rd_leb128(r, 10, 64, v); }
