/* draco_bits.c - plain bit strings and binary rANS (see draco_bits.h). */
#include "draco_bits.h"

#define RABS_L_BASE 4096u
#define RABS_IO_BASE 256u
#define RABS_PRECISION 256u

void srm_bits_init(srm_bits *b, const uint8_t *buf, size_t size)
{
    b->buf = buf;
    b->num_bits = (uint64_t)size * 8u;
    b->pos = 0;
}

srm_error srm_bits_read(srm_bits *b, uint32_t n, uint32_t *v)
{
    uint32_t x = 0, i;
    if (b->num_bits - b->pos < n) return SRM_E_CORRUPT;
    for (i = 0; i < n; ++i, ++b->pos)
        x |= (uint32_t)((b->buf[b->pos >> 3] >> (b->pos & 7u)) & 1u) << i;
    *v = x;
    return SRM_OK;
}

size_t srm_bits_bytes(const srm_bits *b) { return (size_t)((b->pos + 7u) / 8u); }

srm_error srm_rabs_start(srm_rd *r, srm_rabs *d)
{
    uint8_t p0;
    uint32_t size, x;
    const uint8_t *p;
    srm_error e;
    if ((e = srm_rd_u8(r, &p0)) != SRM_OK) return e;
    if ((e = srm_rd_var32(r, &size)) != SRM_OK) return e;
    if (size > srm_rd_left(r)) return SRM_E_TRUNCATED;
    if (size < 1) return SRM_E_CORRUPT;
    p = srm_rd_ptr(r);
    /* The top two bits of the last byte give the state's length: 1 to 3
     * bytes; 3 (4 bytes) is not used by this coder. */
    x = (uint32_t)(p[size - 1] >> 6);
    if (x == 3 || size < x + 1) return SRM_E_CORRUPT;
    if (x == 0) d->state = p[size - 1] & 0x3Fu;
    else if (x == 1) d->state = ((uint32_t)p[size - 2] | (uint32_t)p[size - 1] << 8) & 0x3FFFu;
    else d->state = ((uint32_t)p[size - 3] | (uint32_t)p[size - 2] << 8 | (uint32_t)p[size - 1] << 16) & 0x3FFFFFu;
    d->state += RABS_L_BASE;
    if (d->state >= RABS_L_BASE * RABS_IO_BASE) return SRM_E_CORRUPT;
    d->buf = p;
    d->offset = size - (x + 1);
    d->prob_zero = p0;
    return srm_rd_skip(r, size);
}

srm_error srm_rabs_read(srm_rabs *d, uint32_t *bit)
{
    const uint32_t p = RABS_PRECISION - d->prob_zero; /* probability of a one */
    uint32_t quot, rem, xn;
    if (d->state < RABS_L_BASE && d->offset > 0)
        d->state = d->state * RABS_IO_BASE + d->buf[--d->offset];
    if (d->state < RABS_L_BASE) return SRM_E_CORRUPT;
    quot = d->state / RABS_PRECISION;
    rem = d->state % RABS_PRECISION;
    xn = quot * p;
    if (rem < p) {
        d->state = xn + rem;
        *bit = 1;
    } else {
        d->state = d->state - xn - p;
        *bit = 0;
    }
    return SRM_OK;
}
