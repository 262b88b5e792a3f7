/* check.c — see check.h. */
#include "check.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "pseq_pixel.h"

float *check_slice(const pseq_volume_t *v, uint32_t k)
{
    size_t n = (size_t)v->width * v->height;
    float *out = malloc(n * 3 * sizeof *out);
    const uint8_t *base = (const uint8_t *)v->pixels + (size_t)k * pseq_volume_slice_bytes(v);
    if (out && pseq_pixels_decode(v->pixel_type, 3, base, n, out)) {
        free(out);
        return NULL;
    }
    return out;
}

static int by_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

void check_accuracy(const synth_options_t *o, uint32_t mapping, uint32_t width, uint32_t height, const float *rgb,
                    const double q[4], double margin_rad, accuracy_t *acc)
{
    memset(acc, 0, sizeof *acc);
    /* The usable disc's edge, whatever the viewing: the angle from +z of
     * the direction seen just inside it. */
    pseq_sphere_view_t view;
    synth_sphere_view(o, &view);
    double edge[3] = { 0, 0, 1 };
    pseq_sphere_view_direction(&view, view.center_px[0] + (1 - o->rim_exclude) * view.radius_px * 0.9999,
                               view.center_px[1], edge);
    double theta_max = acos(edge[2]);
    double back[3][3];
    for (int c = 0; c < 3; c++) {
        double a[4], zc[3] = { 0, 0, -1 }, r1[3];
        synth_alignment(o, c, a);
        pseq_quat_rotate(a, zc, r1);
        pseq_quat_rotate(q, r1, back[c]);
    }
    size_t n = (size_t)width * height;
    double *errs = malloc(3 * n * sizeof *errs);
    size_t m = 0;
    double sum = 0;
    for (uint32_t y = 0; y < height; y++)
        for (uint32_t x = 0; x < width; x++) {
            double d[3];
            if (!pseq_mapping_direction(mapping, (x + 0.5) / width, (y + 0.5) / height, d))
                continue;
            int skip = 0;
            for (int c = 0; c < 3; c++) {
                double cosang = pseq_dot3(d, back[c]);
                double ang = acos(cosang > 1 ? 1 : cosang < -1 ? -1 : cosang);
                skip |= ang < (PSEQ_PI - theta_max) + margin_rad;
            }
            if (skip)
                continue;
            acc->texels++;
            for (int c = 0; c < 3; c++) {
                double L = synth_radiance(o, o->mono ? 1 : c, d);
                double e = fabs(rgb[3 * ((size_t)y * width + x) + (size_t)c] - L) / L;
                errs[m++] = e;
                sum += e;
            }
        }
    if (m) {
        qsort(errs, m, sizeof *errs, by_double);
        acc->median_rel = errs[m / 2];
        acc->p95_rel = errs[(size_t)(0.95 * (m - 1))];
        acc->max_rel = errs[m - 1];
        acc->mean_rel = sum / m;
    }
    free(errs);
}

void check_centroid(const synth_options_t *o, uint32_t mapping, uint32_t width, uint32_t height, const float *rgb,
                    int c, const double around[3], double radius_rad, double out[3])
{
    /* The spot over its analytic background (the same synthetic world with
     * no spot), weighted by solid angle. */
    synth_options_t bg = *o;
    bg.spot = 0;
    double sum[3] = { 0, 0, 0 };
    for (uint32_t y = 0; y < height; y++)
        for (uint32_t x = 0; x < width; x++) {
            double d[3];
            if (!pseq_mapping_direction(mapping, (x + 0.5) / width, (y + 0.5) / height, d))
                continue;
            double cosang = pseq_dot3(d, around);
            if (acos(cosang > 1 ? 1 : cosang) > radius_rad)
                continue;
            double w = rgb[3 * ((size_t)y * width + x) + (size_t)c] - synth_radiance(&bg, c, d);
            if (w < 0)
                w = 0;
            w *= pseq_mapping_texel_solid_angle(mapping, width, height, x, y);
            for (int k = 0; k < 3; k++)
                sum[k] += w * d[k];
        }
    memcpy(out, sum, sizeof sum);
    pseq_normalize3(out);
}
