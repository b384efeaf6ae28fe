/*
 * weights.c - per-tree weights of the distortion model for a view and a
 * light (container spec, section 9; the paper's Eqs. 8-21).
 *
 * D_k = F_k G_k with, for unit vectors N (segment normal), V (towards the
 * viewer), L (towards the light) and H = (L + V) / |L + V|:
 *   screen  = a |N x V|^2,                a = 1 if N.V > 0 else 0   (Eq. 19)
 *   widened to the segment's support: with s the sine of the half-angle
 *   alpha of its normal cone (seg_spread), 0 when the whole cone faces
 *   away (N.V <= -s), 1 when the cone holds a direction at right angles to
 *   V (a silhouette may cross it, N.V <= s), else sin^2(angle(N, V) + alpha);
 *   s = 0 gives Eq. 19.
 *   light   = b C_k (c1 N.L + c2 N.H)^2,  b = max(N.V, 0)           (Eq. 20)
 *   c1 = I_d k_d,  c2 = I_s k_s m max(N.H, 0)^(m - 1),
 *   light = 0 when N.L <= 0 (only the ambient term, which no normal moves)
 *   F = lambda screen + light, times (1 / (z tan(fov_y / 2)))^2 for a camera
 *   at depth z, and 0 outside its frustum.
 * This file alone in the decoder uses libm.
 */
#include <math.h>
#include <string.h>

#include "../srmesh.h"

static int finite3(const float v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* Unit vector of v, or 0 if v is not finite or has no length. */
static int unit(const float v[3], double out[3])
{
    double len;
    if (!finite3(v)) return 0;
    len = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
    if (!(len > 1e-30)) return 0;
    out[0] = v[0] / len;
    out[1] = v[1] / len;
    out[2] = v[2] / len;
    return 1;
}

/* x^e; exponents that are small whole numbers (Blinn-Phong's usual m) by
 * squaring, which is several times faster than pow(). */
static double power(double x, double e)
{
    if (e >= 0 && e <= 256 && e == floor(e)) {
        unsigned n = (unsigned)e;
        double r = 1.0;
        while (n) {
            if (n & 1u) r *= x;
            x *= x;
            n >>= 1;
        }
        return r;
    }
    return pow(x, e);
}

static void cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

srm_error srm_weights(const srm_tables *t, const srm_view *view, float *weights)
{
    srm_material mat;
    double V[3] = {0, 0, 1}, L[3] = {0, 0, 1}, eye[3] = {0, 0, 0}, fwd[3] = {0, 0, 1}, up[3] = {0, 1, 0};
    double right[3] = {1, 0, 0};
    double tan_y = 0, tan_x = 0, c1, lambda;
    uint32_t k;
    if (!t || !view || !weights || (t->num_segments && (!t->seg_normal || !t->seg_c))) return SRM_E_INVALID_ARGUMENT;
    if (view->mode == SRM_MODE_UNIFORM) {
        for (k = 0; k < t->num_segments; ++k) weights[k] = 1.0f;
        return SRM_OK;
    }
    if (view->mode != SRM_MODE_VIEW && view->mode != SRM_MODE_VIEW_LIGHT) return SRM_E_INVALID_ARGUMENT;
    mat = view->material;
    if (mat.ia == 0 && mat.id == 0 && mat.is == 0 && mat.ka == 0 && mat.kd == 0 && mat.ks == 0 && mat.m == 0) {
        mat.ia = mat.id = mat.is = 1.0f;
        mat.ka = 0.2f;
        mat.kd = 0.8f;
        mat.ks = 1.0f;
        mat.m = 10.0f;
    }
    if (!(mat.ia >= 0 && mat.id >= 0 && mat.is >= 0 && mat.ka >= 0 && mat.kd >= 0 && mat.ks >= 0) ||
        !(mat.m >= 1) || !isfinite(mat.ia + mat.id + mat.is + mat.ka + mat.kd + mat.ks + mat.m))
        return SRM_E_INVALID_ARGUMENT;
    lambda = view->lambda;
    if (!(lambda >= 0) || !isfinite(lambda)) return SRM_E_INVALID_ARGUMENT;
    if (view->mode == SRM_MODE_VIEW_LIGHT && !unit(view->light, L)) return SRM_E_INVALID_ARGUMENT;
    if (view->perspective) {
        if (!finite3(view->eye) || !unit(view->forward, fwd) || !unit(view->up, up)) return SRM_E_INVALID_ARGUMENT;
        if (!(view->fov_y > 0 && view->fov_y < 3.14159f) || !(view->aspect > 0) || !isfinite(view->aspect))
            return SRM_E_INVALID_ARGUMENT;
        cross(fwd, up, right);
        if (dot(right, right) < 1e-12) return SRM_E_INVALID_ARGUMENT; /* up along forward */
        {
            const double rl = sqrt(dot(right, right));
            right[0] /= rl;
            right[1] /= rl;
            right[2] /= rl;
            cross(right, fwd, up); /* orthonormal up */
        }
        eye[0] = view->eye[0];
        eye[1] = view->eye[1];
        eye[2] = view->eye[2];
        tan_y = tan(0.5 * view->fov_y);
        tan_x = tan_y * view->aspect;
    } else if (!unit(view->view, V)) {
        return SRM_E_INVALID_ARGUMENT;
    }
    if (t->num_segments && view->perspective && (!t->seg_center || !t->seg_radius)) return SRM_E_INVALID_ARGUMENT;
    c1 = (double)mat.id * mat.kd;
    /* Tables a caller fills itself must make sense too. */
    for (k = 0; k < t->num_segments; ++k) {
        if (!finite3(t->seg_normal + 3 * (size_t)k) || !isfinite(t->seg_c[k]) || t->seg_c[k] < 0)
            return SRM_E_INVALID_ARGUMENT;
        if (t->seg_spread && !(t->seg_spread[k] >= 0.0f && t->seg_spread[k] <= 1.0f)) return SRM_E_INVALID_ARGUMENT;
        if (view->perspective && (!finite3(t->seg_center + 3 * (size_t)k) || !isfinite(t->seg_radius[k]) ||
                                  t->seg_radius[k] < 0))
            return SRM_E_INVALID_ARGUMENT;
    }
    for (k = 0; k < t->num_segments; ++k) {
        const float *nf = t->seg_normal + 3 * (size_t)k;
        const double N[3] = {nf[0], nf[1], nf[2]};
        double scale = 1.0, screen, light = 0.0, nv, nn;
        if (view->perspective) {
            const float *cf = t->seg_center + 3 * (size_t)k;
            const double r = t->seg_radius[k];
            const double q[3] = {cf[0] - eye[0], cf[1] - eye[1], cf[2] - eye[2]};
            const double z = dot(q, fwd), x = dot(q, right), y = dot(q, up), d = sqrt(dot(q, q));
            const double sx = sqrt(1 + tan_x * tan_x), sy = sqrt(1 + tan_y * tan_y);
            /* Culled unless the bounding sphere meets the frustum: in front of
             * the eye and inside all four side planes. */
            if (z < -r || z * tan_x - x < -r * sx || z * tan_x + x < -r * sx || z * tan_y - y < -r * sy ||
                z * tan_y + y < -r * sy) {
                weights[k] = 0.0f;
                continue;
            }
            if (d > 0) {
                V[0] = -q[0] / d;
                V[1] = -q[1] / d;
                V[2] = -q[2] / d;
            } else {
                V[0] = -fwd[0];
                V[1] = -fwd[1];
                V[2] = -fwd[2];
            }
            /* Screen-space lengths shrink as 1 / depth; depth is kept at least
             * the segment's radius so that a segment at the eye stays finite. */
            {
                const double zz = z > r ? z : (r > 0 ? r : 1e-6);
                scale = 1.0 / (zz * tan_y * zz * tan_y);
            }
        }
        nn = dot(N, N);
        nv = dot(N, V);
        if (nn < 1e-12) { /* a degenerate segment: no orientation, count it as a silhouette */
            screen = 1.0;
        } else {
            const double sa = t->seg_spread ? t->seg_spread[k] : 0.0, ca = sqrt(1.0 - sa * sa);
            if (nv <= -sa && sa < 1.0) {
                screen = 0.0; /* every normal of the support faces away */
            } else if (nv <= sa) {
                screen = 1.0; /* the support may hold a silhouette */
            } else {
                double c[3], q;
                cross(N, V, c);
                q = sqrt(dot(c, c)) * ca + nv * sa; /* sin(angle(N, V) + alpha) */
                screen = q * q;
            }
        }
        if (view->mode == SRM_MODE_VIEW_LIGHT && nn >= 1e-12 && nv > 0) {
            const double nl = dot(N, L);
            if (nl > 0) {
                double H[3] = {L[0] + V[0], L[1] + V[1], L[2] + V[2]}, nh, c2, s;
                const double hl = sqrt(dot(H, H));
                if (hl > 1e-9) {
                    H[0] /= hl;
                    H[1] /= hl;
                    H[2] /= hl;
                } else { /* light straight behind the object: no half vector, use V */
                    H[0] = V[0];
                    H[1] = V[1];
                    H[2] = V[2];
                }
                nh = dot(N, H);
                c2 = nh > 0 ? (double)mat.is * mat.ks * mat.m * power(nh, (double)mat.m - 1.0) : 0.0;
                s = c1 * nl + c2 * (nh > 0 ? nh : 0.0);
                light = nv * t->seg_c[k] * s * s;
            }
        }
        {
            const double f = view->mode == SRM_MODE_VIEW ? screen : lambda * screen + light;
            const double w = f * scale;
            weights[k] = (float)(w < 3.0e38 ? w : 3.0e38);
        }
    }
    return SRM_OK;
}
