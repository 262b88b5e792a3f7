/* env_blob.c — sampling a compact source as the probe volume shows it
 * (spec/environment1d.md §7.2): in the slices environment1D reads towards the
 * source from a shading point, the 7×7 texels around the source's direction
 * hold its image (a bilinear blob). A texel is picked in proportion to its
 * luminance (blended between the two slices as the lookup blends them) and
 * the direction is drawn from that texel's bilinear tent, so the density is
 * exactly the bilinear interpolation of the window's luminance over its
 * total — proportional to environment1D itself near the source. Where the
 * window would cross a pole of a latlong slice or an edge of an octahedral
 * one, the light falls back to its tent-shaped cone. */
#include <math.h>
#include <string.h>

#include "env_internal.h"
#include "pseq_env_light.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"

#define BLOB 7 /* texels a side */

typedef struct blob {
    uint32_t k0, k1;
    float t;
    int32_t x0, y0; /* the window's first texel; x of latlong windows may lie off the image (it wraps) */
    double total;
    int rotated;   /* depth mode: query directions d are read at R·d */
    float rot[9];  /* R (row-major), volume frame */
    float w[BLOB * BLOB];
    float cdf[BLOB * BLOB];
} blob_t;

_Static_assert(sizeof(blob_t) <= PSEQ_LIGHT_SOURCE_STATE, "blob state must fit the light point");

static int blob_prepare(const void *ctx, const double P[3], const double axis[3], void *state)
{
    const pseq_env1d_t *e = ctx;
    const pseq_env_volume_t *v = pseq_env1d_volume(e);
    const pseq_volume_t *r = &v->rec;
    blob_t *b = state;
    double pv[3], dv[3], u, w;
    env1d_to_volume(e, P, axis, pv, dv);
    double A[3], u0[3];
    b->rotated = env1d_depth_ray(e, pv, dv, A, u0);
    if (b->rotated) {
        /* the depth lookup reads direction d at u(d); near the cone's axis
         * that is the rotation R taking the axis to u0 (Rodrigues), exact in
         * solid angle, so sampling and density stay consistent */
        double k[3], c = pseq_dot3(dv, u0), R[9];
        pseq_cross3(dv, u0, k);
        double s2 = pseq_dot3(k, k), f = s2 > 1e-24 ? (1 - c) / s2 : 0;
        double K[9] = { 0, -k[2], k[1], k[2], 0, -k[0], -k[1], k[0], 0 };
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double kk = 0;
                for (int m = 0; m < 3; m++)
                    kk += K[3 * i + m] * K[3 * m + j];
                R[3 * i + j] = (i == j) + K[3 * i + j] + f * kk;
            }
        for (int i = 0; i < 9; i++)
            b->rot[i] = (float)R[i];
        memcpy(pv, A, sizeof A);
        memcpy(dv, u0, sizeof u0);
    }
    env1d_slices(e, pv, dv, &b->k0, &b->k1, &b->t);
    pseq_mapping_position(r->mapping, dv, &u, &w);
    int32_t W = (int32_t)r->width, H = (int32_t)r->height;
    b->x0 = (int32_t)floor(u * W) - BLOB / 2;
    b->y0 = (int32_t)floor(w * H) - BLOB / 2;
    /* a texel of margin: the tents reach one texel past the window */
    if (b->y0 < 1 || b->y0 + BLOB + 1 > H || W < 2 * BLOB + 2)
        return 0;
    if (r->mapping != PSEQ_MAP_LATLONG && (b->x0 < 1 || b->x0 + BLOB + 1 > W))
        return 0;
    double acc = 0;
    for (int j = 0; j < BLOB; j++)
        for (int i = 0; i < BLOB; i++) {
            int32_t x = ((b->x0 + i) % W + W) % W;
            size_t index = (size_t)(b->y0 + j) * (size_t)W + (size_t)x;
            float c0[3], c1[3];
            env_texel(v, b->k0, index, c0);
            env_texel(v, b->k1, index, c1);
            double y = (1 - b->t) * pseq_luminance(c0) + b->t * pseq_luminance(c1);
            b->w[j * BLOB + i] = (float)(y > 0 && isfinite(y) ? y : 0);
            acc += b->w[j * BLOB + i];
            b->cdf[j * BLOB + i] = (float)acc;
        }
    b->total = acc;
    return acc > 0;
}

/* A sample of the tent on [−1, 1] (the bilinear kernel of one texel). */
static double tent(double u)
{
    return u < 0.5 ? sqrt(2 * u) - 1 : 1 - sqrt(2 * (1 - u));
}

static void blob_sample(const void *ctx, const void *state, const double u[3], double d[3])
{
    const pseq_env1d_t *e = ctx;
    const pseq_volume_t *r = &pseq_env1d_volume(e)->rec;
    const blob_t *b = state;
    double x = u[2] * b->total;
    int c = 0;
    while (c < BLOB * BLOB - 1 && !(x < b->cdf[c]))
        c++;
    while (c > 0 && b->w[c] <= 0) /* rounding past the last texel with weight */
        c--;
    double xc = b->x0 + c % BLOB + 0.5 + tent(u[0]), yc = b->y0 + c / BLOB + 0.5 + tent(u[1]);
    double uu = xc / r->width, vv = yc / r->height, dv[3] = { 0, 0, 1 };
    if (r->mapping == PSEQ_MAP_LATLONG)
        uu -= floor(uu);
    pseq_mapping_direction(r->mapping, uu, vv, dv);
    if (b->rotated) { /* back from where the data is read to the query direction: Rᵀ */
        const float *m = b->rot;
        double q[3] = { m[0] * dv[0] + m[3] * dv[1] + m[6] * dv[2], m[1] * dv[0] + m[4] * dv[1] + m[7] * dv[2],
                        m[2] * dv[0] + m[5] * dv[1] + m[8] * dv[2] };
        memcpy(dv, q, sizeof q);
    }
    env1d_direction_to_scene(e, dv, d);
    pseq_normalize3(d);
}

static double blob_pdf(const void *ctx, const void *state, const double d[3])
{
    const pseq_env1d_t *e = ctx;
    const pseq_volume_t *r = &pseq_env1d_volume(e)->rec;
    const blob_t *b = state;
    double dv[3], u, w;
    env1d_to_volume(e, NULL, d, NULL, dv);
    if (b->rotated) {
        const float *m = b->rot;
        double q[3] = { m[0] * dv[0] + m[1] * dv[1] + m[2] * dv[2], m[3] * dv[0] + m[4] * dv[1] + m[5] * dv[2],
                        m[6] * dv[0] + m[7] * dv[1] + m[8] * dv[2] };
        memcpy(dv, q, sizeof q);
    }
    pseq_mapping_position(r->mapping, dv, &u, &w);
    /* position relative to the window's first texel centre, in texels */
    double p = u * r->width - (b->x0 + 0.5), q = w * r->height - (b->y0 + 0.5);
    if (r->mapping == PSEQ_MAP_LATLONG) /* the nearest copy of the wrapped window */
        p -= r->width * floor((p - BLOB / 2.0) / r->width + 0.5);
    if (!(p > -1 && p < BLOB && q > -1 && q < BLOB))
        return 0;
    int i0 = (int)floor(p), j0 = (int)floor(q);
    double fx = p - i0, fy = q - j0, val = 0;
    for (int dj = 0; dj < 2; dj++)
        for (int di = 0; di < 2; di++) {
            int i = i0 + di, j = j0 + dj;
            if (i < 0 || i >= BLOB || j < 0 || j >= BLOB)
                continue;
            val += b->w[j * BLOB + i] * (di ? fx : 1 - fx) * (dj ? fy : 1 - fy);
        }
    double jac = pseq_mapping_jacobian(r->mapping, u, w);
    if (!(val > 0) || !(jac > 0))
        return 0;
    /* per texel² val/total; per unit (u, v) times W·H; per steradian over the Jacobian */
    return val / b->total * r->width * r->height / jac;
}

void env_blob_sampler(const pseq_env1d_t *e, pseq_source_sampler_t *s)
{
    s->prepare = blob_prepare;
    s->sample = blob_sample;
    s->pdf = blob_pdf;
    s->ctx = e;
}
