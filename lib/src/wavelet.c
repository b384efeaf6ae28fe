/* wavelet.c - coefficient to wavelet vector (see wavelet.h). */
#include <math.h>

#include "wavelet.h"
#include "lattice.h"

/* The frame's steps are small and run once or twice per vertex: inlined
 * where the compiler allows it, so that their vectors stay in registers;
 * left to the compiler in a build for size. */
#if defined(__GNUC__) && !defined(__OPTIMIZE_SIZE__)
#define SRM_INLINE static inline __attribute__((always_inline))
#else
#define SRM_INLINE static inline
#endif

/* round(65536 * sqrt((5 * 4^d + 1) / 6)) for d = levels - level. */
static const uint32_t kScale[8] = {65536, 122607, 240795, 479355, 957588,
                                               1914616, 3828952, 7657763};

uint32_t srm_scale_q16(uint32_t level, uint32_t levels, int scaled)
{
    const uint32_t d = levels - level;
    return scaled && d < 8 ? kScale[d] : 65536u;
}

uint32_t srm_value_shift(uint32_t c, uint32_t level, uint32_t levels, uint32_t tangent_shift)
{
    /* The last level's vertices lie on their frame's normal but where that
     * would turn a face: their along-surface values keep the grid's step. */
    return tangent_shift & (0u - ((uint32_t)(c != 0) & (uint32_t)(level < levels)));
}

uint64_t srm_weight6(uint32_t level, uint32_t levels)
{
    return 5u * ((uint64_t)1 << (2 * (levels - level))) + 1u;
}

uint32_t srm_direction_bits(uint32_t plane, uint32_t max_bits)
{
    return plane + 2 < max_bits ? plane + 2 : max_bits;
}

/* The hardware square root of the nearest double (within a unit or two of
 * the answer for any 64-bit v), then made exact in integers, so the result
 * is floor(sqrt(v)) whatever the rounding of the estimate. */
SRM_INLINE uint64_t isqrt64(uint64_t v)
{
    uint64_t r;
    double y;
    if (v < 2) return v;
    y = sqrt((double)v);
    /* Below 2^32 a signed conversion gives the same, without the steps of
     * an unsigned one. */
    r = y >= 4294967295.0 ? 0xFFFFFFFFu : (uint64_t)(int64_t)y;
    while (r * r > v) --r;
    while (r < 0xFFFFFFFFu && (r + 1) * (r + 1) <= v) ++r;
    return r;
}

uint64_t srm_isqrt64(uint64_t v) { return isqrt64(v); }

/* round(num / den) for den > 0, halves away from zero. */
static int64_t div_round(int64_t num, int64_t den)
{
    return num >= 0 ? (num + den / 2) / den : -((-num + den / 2) / den);
}

void srm_wavelet_vector(uint32_t mag, int negative, uint32_t bits, uint32_t cx, uint32_t cy,
                        uint32_t scale_q16, int32_t out[3])
{
    /* Octahedral code on the half-space x >= 0: x, y are odd lattice values
     * in [-q, q]; their sum and difference halves are the y and z parts. */
    const int64_t q = ((int64_t)1 << bits) - 1;
    const int64_t x = 2 * (int64_t)cx - q, y = 2 * (int64_t)cy - q;
    const int64_t ax = x < 0 ? -x : x, ay = y < 0 ? -y : y;
    int64_t n[3], len, n2;
    int c;
    n[0] = q - (ax > ay ? ax : ay);
    n[1] = (x + y) / 2;
    n[2] = (x - y) / 2;
    n2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    len = (int64_t)srm_isqrt64((uint64_t)n2 << 30); /* |n| in Q15 */
    for (c = 0; c < 3; ++c) {
        const int64_t u = div_round(n[c] * ((int64_t)1 << 30), len);                  /* unit vector, Q15 */
        const int64_t w = div_round((int64_t)mag * u * 2, (int64_t)scale_q16); /* / sqrt(W) */
        const int64_t v = negative ? -w : w;
        out[c] = (int32_t)(v > 0x7FFFFFFF ? 0x7FFFFFFF : v < -0x7FFFFFFF ? -0x7FFFFFFF : v);
    }
}

/* floor(v / 2^k) for |v| < 2^61: v moved up by 2^61, a multiple of 2^k,
 * so that an unsigned shift floors it without a branch on the sign. */
SRM_INLINE int64_t floor_pow2(int64_t v, int k)
{
    const uint64_t bias = (uint64_t)1 << 61;
    return (int64_t)(((uint64_t)v + bias) >> k) - (int64_t)(bias >> k);
}

/* The number of bits of m > 0. */
SRM_INLINE int bit_length(uint64_t m)
{
#if defined(__GNUC__)
    return 64 - __builtin_clzll(m);
#else
    int n = 0;
    if (m >> 32) { m >>= 32; n += 32; }
    if (m >> 16) { m >>= 16; n += 16; }
    if (m >> 8) { m >>= 8; n += 8; }
    if (m >> 4) { m >>= 4; n += 4; }
    if (m >> 2) { m >>= 2; n += 2; }
    if (m >> 1) { m >>= 1; n += 1; }
    return n + (int)m;
#endif
}

/* v scaled by a power of two so that its largest |component| is in
 * [2^14, 2^15] (section 6.2); 0 if v is 0. */
SRM_INLINE int scale15(const int64_t v[3], int64_t out[3])
{
    int64_t m = 0;
    int c, b;
    SRM_UNROLL(3) for (c = 0; c < 3; ++c) {
        const int64_t a = v[c] < 0 ? -v[c] : v[c];
        if (a > m) m = a;
    }
    if (m == 0) return 0;
    b = bit_length((uint64_t)m);
    if (b > 15) {
        /* div_round by 2^(b - 15), in shifts: halves away from zero is
         * floor((v + half) / 2^k) for v >= 0 and floor((v + half - 1) / 2^k)
         * below, without a branch on the sign. */
        const int k = b - 15;
        const int64_t half = (int64_t)1 << (k - 1);
        SRM_UNROLL(3) for (c = 0; c < 3; ++c) out[c] = floor_pow2(v[c] + half - (v[c] < 0), k);
        return 1;
    }
    SRM_UNROLL(3) for (c = 0; c < 3; ++c) out[c] = v[c] * ((int64_t)1 << (15 - b));
    return 1;
}

/* v / |v| in Q15 through one reciprocal; 0 if v is 0. |v|^2 must fit 64
 * bits and |v_c| 2^31. */
SRM_INLINE int unit15(const int64_t v[3], int32_t out[3])
{
    const uint64_t len = isqrt64((uint64_t)(v[0] * v[0]) + (uint64_t)(v[1] * v[1]) + (uint64_t)(v[2] * v[2]));
    int64_t inv;
    int c;
    if (len == 0) return 0;
    inv = (int64_t)(((uint64_t)1 << 47) / len);
    SRM_UNROLL(3) for (c = 0; c < 3; ++c) out[c] = (int32_t)floor_pow2(v[c] * inv + ((int64_t)1 << 31), 32);
    return 1;
}

/* The normal axis (axes[0..2]) and the edge scaled to 15 bits (es); 0 for
 * the grid's axes instead (a degenerate edge, side or normal). */
SRM_INLINE int frame_normal(const int32_t *pos, const uint32_t st[4], int32_t axes[9], int64_t es[3])
{
    const int32_t *p = pos + 3 * (size_t)st[0], *q = pos + 3 * (size_t)st[1];
    int64_t e[3], f[3], fs[3], n[3];
    int c, sides = 1;
    if (st[2] != SRM_NO_VERTEX && st[3] != SRM_NO_VERTEX) { /* most edges */
        const int32_t *l = pos + 3 * (size_t)st[2], *r = pos + 3 * (size_t)st[3];
        SRM_UNROLL(3) for (c = 0; c < 3; ++c) {
            e[c] = (int64_t)q[c] - p[c];
            f[c] = (int64_t)l[c] - r[c];
        }
    } else if (st[2] != SRM_NO_VERTEX || st[3] != SRM_NO_VERTEX) {
        /* A missing side is the other one mirrored through the edge's
         * midpoint: l - r = 2 l - (p + q), or (p + q) - 2 r. */
        const int32_t *o = pos + 3 * (size_t)(st[2] != SRM_NO_VERTEX ? st[2] : st[3]);
        const int64_t sign = st[2] != SRM_NO_VERTEX ? 1 : -1;
        SRM_UNROLL(3) for (c = 0; c < 3; ++c) {
            e[c] = (int64_t)q[c] - p[c];
            f[c] = sign * (2 * (int64_t)o[c] - ((int64_t)p[c] + q[c]));
        }
    } else {
        sides = 0;
    }
    if (sides && scale15(e, es) && scale15(f, fs)) {
        n[0] = es[1] * fs[2] - es[2] * fs[1];
        n[1] = es[2] * fs[0] - es[0] * fs[2];
        n[2] = es[0] * fs[1] - es[1] * fs[0];
        if (unit15(n, axes)) return 1;
    }
    for (c = 0; c < 9; ++c) axes[c] = c % 4 == 0 ? 32768 : 0;
    return 0;
}

SRM_INLINE void frame_axes(const int32_t *pos, const uint32_t st[4], int32_t axes[9])
{
    int64_t es[3], t[3];
    int c;
    if (!frame_normal(pos, st, axes, es)) return;
    if (!unit15(es, axes + 3)) { /* not reached: scale15 made es non-zero */
        for (c = 0; c < 9; ++c) axes[c] = c % 4 == 0 ? 32768 : 0;
        return;
    }
    t[0] = (int64_t)axes[1] * axes[5] - (int64_t)axes[2] * axes[4];
    t[1] = (int64_t)axes[2] * axes[3] - (int64_t)axes[0] * axes[5];
    t[2] = (int64_t)axes[0] * axes[4] - (int64_t)axes[1] * axes[3];
    SRM_UNROLL(3) for (c = 0; c < 3; ++c) axes[6 + c] = (int32_t)floor_pow2(t[c] + 16384, 15);
}

void srm_frame_axes(const int32_t *pos, const uint32_t st[4], int32_t axes[9]) { frame_axes(pos, st, axes); }

/* The axes and the two products of a frame are inlined into
 * srm_rebuild_vertex(), which runs once a vertex; the exported functions
 * wrap them. */
SRM_INLINE void frame_apply(const int32_t axes[9], const int32_t v[3], int32_t out[3])
{
    int c;
    SRM_UNROLL(3) for (c = 0; c < 3; ++c) {
        const int64_t s = (int64_t)v[0] * axes[0 + c] + (int64_t)v[1] * axes[3 + c] + (int64_t)v[2] * axes[6 + c];
        const int64_t w = floor_pow2(s + 16384, 15);
        out[c] = (int32_t)(w > 0x7FFFFFFF ? 0x7FFFFFFF : w < -0x7FFFFFFF ? -0x7FFFFFFF : w);
    }
}

SRM_INLINE void frame_apply_normal(const int32_t axes[3], int32_t v, int32_t out[3])
{
    int c;
    SRM_UNROLL(3) for (c = 0; c < 3; ++c) {
        const int64_t w = floor_pow2((int64_t)v * axes[c] + 16384, 15);
        out[c] = (int32_t)(w > 0x7FFFFFFF ? 0x7FFFFFFF : w < -0x7FFFFFFF ? -0x7FFFFFFF : w);
    }
}

void srm_frame_apply(const int32_t axes[9], const int32_t v[3], int32_t out[3]) { frame_apply(axes, v, out); }

void srm_frame_apply_normal(const int32_t axes[3], int32_t v, int32_t out[3]) { frame_apply_normal(axes, v, out); }

SRM_INLINE int32_t clamp_position(int64_t v)
{
    return (int32_t)(v > SRM_POSITION_LIMIT ? SRM_POSITION_LIMIT : v < -SRM_POSITION_LIMIT ? -SRM_POSITION_LIMIT : v);
}

void srm_rebuild_vertex(void *ctx, uint32_t vid, const int32_t pred[3], const uint32_t st[4])
{
    const srm_rebuild *r = (const srm_rebuild *)ctx;
    int32_t *x = r->positions + 3 * (size_t)vid;
    int c;
    if (r->frame && (x[0] | x[1] | x[2])) {
        const int32_t v[3] = {x[0], x[1], x[2]};
        int32_t axes[9];
        int64_t es[3];
        if (v[1] | v[2]) {
            frame_axes(r->positions, st, axes);
            frame_apply(axes, v, x);
        } else {
            /* Most values: the normal one alone, which needs neither tangent. */
            frame_normal(r->positions, st, axes, es);
            frame_apply_normal(axes, v[0], x);
        }
    }
    SRM_UNROLL(3) for (c = 0; c < 3; ++c) x[c] = clamp_position((int64_t)pred[c] + x[c]);
}
