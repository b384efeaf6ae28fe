/* grid.c - integer grid to float conversion (srm_grid_to_float). */
#include "../srmesh.h"

void srm_grid_to_float(const srm_grid *grid, const int32_t *in, size_t count,
                       float *out)
{
    /* Two statements per value on purpose: C allows a compiler to fuse
     * a*b+c into one fused multiply-add only inside one expression, and a
     * fused result would differ from libdraco's in the last bit. A vertex
     * at a time, so that no value needs its axis found by a division. */
    /* Then one multiplication by 2^-shift (a float, exactly), as the spec
     * says: halving step by step would round differently on a subnormal
     * step. Each assignment rounds to float. */
    float step = grid->range / (float)((1u << (grid->bits - grid->shift)) - 1u);
    const float o0 = grid->origin[0], o1 = grid->origin[1], o2 = grid->origin[2];
    size_t i;
    step = step * (1.0f / (float)(1u << grid->shift));
    for (i = 0; i < count; ++i, in += 3, out += 3) {
        const float x = (float)in[0] * step, y = (float)in[1] * step, z = (float)in[2] * step;
        out[0] = x + o0;
        out[1] = y + o1;
        out[2] = z + o2;
    }
}
