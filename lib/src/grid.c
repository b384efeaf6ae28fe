/* grid.c - integer grid to float conversion (srm_grid_to_float). */
#include "../srmesh.h"

void srm_grid_to_float(const srm_grid *grid, const int32_t *in, size_t count,
                       float *out)
{
    /* Two statements per value on purpose: C allows a compiler to fuse
     * a*b+c into one fused multiply-add only inside one expression, and a
     * fused result would differ from libdraco's in the last bit. */
    const float step = grid->range / (float)((1u << grid->bits) - 1u);
    size_t i;
    for (i = 0; i < 3 * count; ++i) {
        float f = (float)in[i] * step;
        out[i] = f + grid->origin[i % 3];
    }
}
