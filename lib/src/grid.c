/* grid.c - integer grid to float conversion (srm_grid_to_float). */
#include "../srmesh.h"
#include "unroll.h"

void srm_grid_to_float(const srm_grid *grid, const int32_t *in, size_t count,
                       float *out)
{
    /* Two statements per value on purpose: C allows a compiler to fuse
     * a*b+c into one fused multiply-add only inside one expression, and a
     * fused result would differ from libdraco's in the last bit. Whole
     * vertices at a time, so that no value needs its axis found by a
     * division. */
    /* Then one multiplication by 2^-shift (a float, exactly), as the spec
     * says: halving step by step would round differently on a subnormal
     * step. Each assignment rounds to float. */
    float step = grid->range / (float)((1u << (grid->bits - grid->shift)) - 1u);
    const float o0 = grid->origin[0], o1 = grid->origin[1], o2 = grid->origin[2];
    /* Four vertices at a time, as twelve values in a row with the origin
     * repeated to match: loops a compiler can run on vectors, with the same
     * two roundings per value as the vertex at a time after them. */
    const float o4[12] = {o0, o1, o2, o0, o1, o2, o0, o1, o2, o0, o1, o2};
    size_t i;
    step = step * (1.0f / (float)(1u << grid->shift));
    for (i = 0; i + 4 <= count; i += 4, in += 12, out += 12) {
        float x[12];
        int k;
        SRM_UNROLL(12) for (k = 0; k < 12; ++k) x[k] = (float)in[k] * step;
        SRM_UNROLL(12) for (k = 0; k < 12; ++k) out[k] = x[k] + o4[k];
    }
    for (; i < count; ++i, in += 3, out += 3) {
        const float x = (float)in[0] * step, y = (float)in[1] * step, z = (float)in[2] * step;
        out[0] = x + o0;
        out[1] = y + o1;
        out[2] = z + o2;
    }
}
