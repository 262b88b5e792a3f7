/* image.c — bilinear lookups by direction and the area-correct resampler
 * shared by assembly, rendering and conversion (pseq_image.h;
 * spec/conventions.md §6). No allocation, no locks, no state. */
#include <float.h>
#include <math.h>

#include "mapping_geometry.h"
#include "pseq_image.h"
#include "libformat/util/vecmath.h"

static inline size_t row_stride(const pseq_image_t *img)
{
    return img->stride ? img->stride : (size_t)img->width * img->channels;
}

static inline int is_border(const pseq_image_t *img)
{
    return !img->view && img->mapping == PSEQ_MAP_LATLONG && (img->flags & PSEQ_IMAGE_SAMPLE_BORDER);
}

static int image_ok(const pseq_image_t *img)
{
    if (!img || img->width == 0 || img->height == 0 || img->channels == 0 ||
        img->channels > PSEQ_IMAGE_MAX_CHANNELS)
        return 0;
    if (img->stride && img->stride < (size_t)img->width * img->channels)
        return 0;
    if (img->view) {
        geom_radial_t rad;
        return geom_view_radial(img->view, &rad);
    }
    if (is_border(img) && (img->width < 2 || img->height < 2))
        return 0;
    return img->mapping >= PSEQ_MAP_LATLONG && img->mapping <= PSEQ_MAP_MIRROR_BALL;
}

/* ---- taps ---- */

/* Bring tap (x, y) onto the image as the sphere's topology demands; see
 * pseq_image_lookup. Taps lie at most one pixel beyond an edge. */
static inline void wrap_tap(const pseq_image_t *img, long *px, long *py)
{
    long x = *px, y = *py, w = img->width, h = img->height;
    if (!img->view && img->mapping == PSEQ_MAP_LATLONG) {
        if (is_border(img)) {
            /* columns 0 and W−1 are the same seam: period W−1; rows 0 and
             * H−1 sit on the poles, so no tap lies beyond them */
            if (x >= w)
                x -= w - 1;
            else if (x < 0)
                x += w - 1;
            y = y < 0 ? 0 : (y >= h ? h - 1 : y);
        } else {
            /* Beyond a pole the meridian continues half a turn round: the
             * tap above row 0 is row 0 at x + W/2 (even W; odd W clamps). */
            if ((y < 0 || y >= h) && !(w & 1)) {
                x += w / 2;
                y = y < 0 ? -y - 1 : 2 * h - 1 - y;
            }
            x %= w;
            if (x < 0)
                x += w;
            y = y < 0 ? 0 : (y >= h ? h - 1 : y);
        }
    } else if (!img->view && img->mapping == PSEQ_MAP_OCTAHEDRAL) {
        /* Clarberg's square folds at each edge's midpoint: across the edge
         * u = 0, (u, v) meets (−u, 1 − v); in pixels x → −x−1, y → H−1−y. */
        if (x < 0 || x >= w) {
            x = x < 0 ? -x - 1 : 2 * w - 1 - x;
            y = h - 1 - y;
        }
        if (y < 0 || y >= h) {
            y = y < 0 ? -y - 1 : 2 * h - 1 - y;
            x = w - 1 - x;
        }
    } else {
        x = x < 0 ? 0 : (x >= w ? w - 1 : x);
        y = y < 0 ? 0 : (y >= h ? h - 1 : y);
    }
    *px = x;
    *py = y;
}

/* Does pixel (x, y) hold data a lookup may use (pseq_image.h)? */
static inline int tap_usable(const pseq_image_t *img, uint32_t x, uint32_t y)
{
    if (img->mask && !img->mask[(size_t)y * img->width + x])
        return 0;
    if (img->valid && !img->valid(img->valid_ctx, x, y))
        return 0;
    if (img->view) {
        const pseq_sphere_view_t *v = img->view;
        double a = (x + 0.5 - v->center_px[0]) / v->radius_px;
        double b = (v->center_px[1] - y - 0.5) / v->radius_px;
        double rmax = 1.0 - v->rim_exclude;
        return a * a + b * b <= rmax * rmax;
    }
    if (img->mapping == PSEQ_MAP_ANGULAR || img->mapping == PSEQ_MAP_MIRROR_BALL) {
        /* the pixel overlaps the unit disc: its nearest point is inside */
        double a0 = 2.0 * x / img->width - 1, a1 = 2.0 * (x + 1) / img->width - 1;
        double b0 = 1 - 2.0 * (y + 1) / img->height, b1 = 1 - 2.0 * y / img->height;
        double a = a0 > 0 ? a0 : (a1 < 0 ? a1 : 0);
        double b = b0 > 0 ? b0 : (b1 < 0 ? b1 : 0);
        return a * a + b * b < 1.0;
    }
    return 1;
}

/* Bilinear at continuous pixel coordinates (pixel centres at integers). */
static int bilinear(const pseq_image_t *img, double fx, double fy, float *out)
{
    const uint32_t C = img->channels;
    const size_t stride = row_stride(img);
    /* floor by conversion: libm's floor is a call without SSE4.1 */
    long x0 = (long)fx, y0 = (long)fy;
    x0 -= fx < (double)x0;
    y0 -= fy < (double)y0;
    double flx = (double)x0, fly = (double)y0;
    float tx = (float)(fx - flx), ty = (float)(fy - fly);
    float w[4] = { (1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty };
    const float *p[4];
    int plain = !img->view && img->mapping <= PSEQ_MAP_OCTAHEDRAL && !img->mask && !img->valid;
    if (plain && x0 >= 0 && y0 >= 0 && x0 + 1 < (long)img->width && y0 + 1 < (long)img->height) {
        /* the common case: four taps inside the image, all usable */
        const float *r0 = img->pixels + (size_t)y0 * stride + (size_t)x0 * C;
        const float *r1 = r0 + stride;
        for (uint32_t c = 0; c < C; c++)
            out[c] = w[0] * r0[c] + w[1] * r0[C + c] + w[2] * r1[c] + w[3] * r1[C + c];
        return 1;
    }
    float wsum = 0;
    for (int k = 0; k < 4; k++) {
        long x = x0 + (k & 1), y = y0 + (k >> 1);
        wrap_tap(img, &x, &y);
        p[k] = img->pixels + (size_t)y * stride + (size_t)x * C;
        if (plain || tap_usable(img, (uint32_t)x, (uint32_t)y))
            wsum += w[k];
        else
            w[k] = 0;
    }
    if (!(wsum > 0)) {
        for (uint32_t c = 0; c < C; c++)
            out[c] = 0;
        return 0;
    }
    float inv = 1.0f / wsum;
    for (uint32_t c = 0; c < C; c++)
        out[c] = (w[0] * p[0][c] + w[1] * p[1][c] + w[2] * p[2][c] + w[3] * p[3][c]) * inv;
    return 1;
}

/* ---- fast positions for the hot path: vecmath.h's polynomial atan2, so
 * lookups need no libm atan2/hypot. pseq_mapping_position stays exact. */
static inline void fast_position(uint32_t mapping, const double d[3], double *u, double *v)
{
    if (mapping == PSEQ_MAP_LATLONG)
        pseq_latlong_position_fast(d, u, v);
    else
        pseq_octahedral_position_fast(d, u, v);
}

/* Continuous pixel coordinates of (u, v). */
static inline void uv_to_pixel(const pseq_image_t *img, double u, double v, double *fx, double *fy)
{
    if (is_border(img)) {
        *fx = u * (img->width - 1);
        *fy = v * (img->height - 1);
    } else {
        *fx = u * img->width - 0.5;
        *fy = v * img->height - 0.5;
    }
}

int pseq_image_lookup_uv(const pseq_image_t *img, double u, double v, float *out)
{
    double fx, fy;
    if (!isfinite(u) || !isfinite(v)) {
        for (uint32_t c = 0; c < img->channels; c++)
            out[c] = 0;
        return 0;
    }
    u = u < 0 ? 0 : (u > 1 ? 1 : u);
    v = v < 0 ? 0 : (v > 1 ? 1 : v);
    uv_to_pixel(img, u, v, &fx, &fy);
    return bilinear(img, fx, fy, out);
}

int pseq_image_lookup(const pseq_image_t *img, const double dir[3], float *out)
{
    if (img->view) {
        double px, py;
        if (!pseq_sphere_view_position(img->view, dir, &px, &py)) {
            for (uint32_t c = 0; c < img->channels; c++)
                out[c] = 0;
            return 0;
        }
        return bilinear(img, px - 0.5, py - 0.5, out);
    }
    double u, v, fx, fy;
    double n2 = dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2];
    if (img->mapping <= PSEQ_MAP_OCTAHEDRAL && n2 > 0 && n2 <= DBL_MAX)
        fast_position(img->mapping, dir, &u, &v);
    else
        pseq_mapping_position(img->mapping, dir, &u, &v);
    uv_to_pixel(img, u, v, &fx, &fy);
    return bilinear(img, fx, fy, out);
}

/* ---- texel footprints for the resampler ---- */

/* Direction and dω per unit texel area at texel-local (s, t) in [0,1]² of
 * texel (x, y); 0 where the point lies outside the image's domain. */
static int texel_point(const pseq_image_t *img, uint32_t x, uint32_t y, double s, double t,
                       double dir[3], double *jac)
{
    const double W = img->width, H = img->height;
    if (img->view) {
        const pseq_sphere_view_t *v = img->view;
        if (!pseq_sphere_view_direction(v, x + s, y + t, dir))
            return 0;
        geom_radial_t rad;
        geom_view_radial(v, &rad);
        double a = (x + s - v->center_px[0]) / v->radius_px;
        double b = (v->center_px[1] - y - t) / v->radius_px;
        *jac = geom_radial_jacobian(&rad, hypot(a, b)) / (v->radius_px * v->radius_px);
        return 1;
    }
    if (is_border(img)) {
        /* texel (x, y) spans [x−½, x+½]/(W−1) in u (wrapping) and the same in
         * v, clipped to the poles */
        double u = (x - 0.5 + s) / (W - 1);
        double v0 = fmax(0.0, (y - 0.5) / (H - 1)), v1 = fmin(1.0, (y + 0.5) / (H - 1));
        double v = v0 + t * (v1 - v0);
        geom_latlong_direction(u, v, dir);
        *jac = 2 * PSEQ_PI * PSEQ_PI * sin(PSEQ_PI * v) * (v1 - v0) / (W - 1);
        return 1;
    }
    double u = (x + s) / W, v = (y + t) / H;
    if (!pseq_mapping_direction(img->mapping, u, v, dir))
        return 0;
    *jac = pseq_mapping_jacobian(img->mapping, u, v) / (W * H);
    return 1;
}

/* Solid angle of the source texel that sees `dir` (an estimate where it
 * is cheaper than exact: Jacobian × texel area for disc images and views);
 * 0 if the direction misses the source. */
static double source_texel_omega(const pseq_image_t *img, const double dir[3])
{
    const uint32_t W = img->width, H = img->height;
    if (img->view) {
        const pseq_sphere_view_t *v = img->view;
        double px, py;
        if (!pseq_sphere_view_position(v, dir, &px, &py))
            return 0;
        geom_radial_t rad;
        geom_view_radial(v, &rad);
        double a = (px - v->center_px[0]) / v->radius_px, b = (v->center_px[1] - py) / v->radius_px;
        return geom_radial_jacobian(&rad, hypot(a, b)) / (v->radius_px * v->radius_px);
    }
    double u, v;
    pseq_mapping_position(img->mapping, dir, &u, &v);
    if (is_border(img)) {
        double y = floor(v * (H - 1) + 0.5);
        double v0 = fmax(0.0, (y - 0.5) / (H - 1)), v1 = fmin(1.0, (y + 0.5) / (H - 1));
        return 2 * PSEQ_PI / (W - 1) * (cos(PSEQ_PI * v0) - cos(PSEQ_PI * v1));
    }
    if (img->mapping == PSEQ_MAP_LATLONG || img->mapping == PSEQ_MAP_OCTAHEDRAL) {
        uint32_t x = (uint32_t)fmin(W - 1, floor(u * W)), y = (uint32_t)fmin(H - 1, floor(v * H));
        return pseq_mapping_texel_solid_angle(img->mapping, W, H, x, y);
    }
    return pseq_mapping_jacobian(img->mapping, u, v) / ((double)W * H);
}

/* Could texel (x, y) hold any of the destination's domain? (Only disc
 * mappings and views have texels outside it.) */
static int texel_touches_domain(const pseq_image_t *img, uint32_t x, uint32_t y)
{
    if (img->view)
        return pseq_sphere_view_pixel_solid_angle(img->view, x, y) > 0;
    if (img->mapping == PSEQ_MAP_ANGULAR || img->mapping == PSEQ_MAP_MIRROR_BALL)
        return pseq_mapping_texel_solid_angle(img->mapping, img->width, img->height, x, y) > 0;
    return 1;
}

static inline void to_source(const double *q, const double in[3], double out[3])
{
    if (q)
        pseq_quat_rotate(q, in, out);
    else {
        out[0] = in[0];
        out[1] = in[1];
        out[2] = in[2];
    }
}

/* Samples per axis for texel (x, y): enough that the grid is `density`
 * times finer than the smallest source texel seen at the pilot points — the
 * centre and four points near the corners. Where the source's texel size
 * varies slowly over one destination texel (octahedral: not at all; sphere
 * views, whose inverse is the expensive part) the centre alone is used when
 * it can be. */
static uint32_t samples_for_texel(const pseq_image_t *src, const pseq_image_t *dst, uint32_t x,
                                  uint32_t y, const pseq_resample_options_t *o)
{
    static const double pilot[5][2] = { { 0.5, 0.5 }, { 0.1, 0.1 }, { 0.9, 0.1 }, { 0.1, 0.9 }, { 0.9, 0.9 } };
    const int centre_enough = src->view || src->mapping == PSEQ_MAP_OCTAHEDRAL;
    double ratio = 0;
    for (int k = 0; k < 5; k++) {
        double d[3], ds[3], jac;
        if (!texel_point(dst, x, y, pilot[k][0], pilot[k][1], d, &jac))
            continue;
        to_source(o->rotation, d, ds);
        double os = source_texel_omega(src, ds);
        if (os > 0 && jac > 0) { /* (os = 0: the source does not see this direction) */
            ratio = fmax(ratio, jac / os);
            if (centre_enough)
                break;
        }
    }
    double n = ceil(o->density * sqrt(ratio));
    if (!(n >= o->min_samples))
        n = o->min_samples;
    if (n > o->max_samples)
        n = o->max_samples;
    return (uint32_t)n;
}

pseq_result_t pseq_image_resample(const pseq_image_t *src, const pseq_image_t *dst,
                                  float *dst_pixels, float *coverage,
                                  const pseq_resample_options_t *options)
{
    pseq_resample_options_t o = PSEQ_RESAMPLE_OPTIONS_INIT;
    if (options) {
        if (options->size != sizeof o)
            return PSEQ_ERR_INVALID_ARGUMENT;
        o = *options;
    }
    if (!image_ok(src) || !src->pixels || !image_ok(dst) || !dst_pixels ||
        dst->channels != src->channels || o.min_samples < 1 || o.max_samples < o.min_samples ||
        !(o.density > 0) || (o.row_end && (o.row_end > dst->height || o.row_begin > o.row_end)))
        return PSEQ_ERR_INVALID_ARGUMENT;
    const uint32_t C = src->channels, W = dst->width;
    const uint32_t y_end = o.row_end ? o.row_end : dst->height;
    const size_t stride = row_stride(dst);
    for (uint32_t y = o.row_begin; y < y_end; y++)
        for (uint32_t x = 0; x < W; x++) {
            if ((dst->mask && !dst->mask[(size_t)y * W + x]) ||
                (dst->valid && !dst->valid(dst->valid_ctx, x, y)))
                continue;
            uint32_t n = samples_for_texel(src, dst, x, y, &o);
            double acc[PSEQ_IMAGE_MAX_CHANNELS] = { 0 };
            double w_domain = 0, w_valid = 0;
            float val[PSEQ_IMAGE_MAX_CHANNELS];
            for (;;) {
                for (uint32_t j = 0; j < n; j++)
                    for (uint32_t i = 0; i < n; i++) {
                        double d[3], ds[3], jac;
                        if (!texel_point(dst, x, y, (i + 0.5) / n, (j + 0.5) / n, d, &jac))
                            continue;
                        w_domain += jac;
                        to_source(o.rotation, d, ds);
                        if (!pseq_image_lookup(src, ds, val))
                            continue;
                        w_valid += jac;
                        for (uint32_t c = 0; c < C; c++)
                            acc[c] += jac * val[c];
                    }
                /* A sliver of a texel cut by a disc's rim can fall between
                 * all the grid points: refine until one lands or the cap. */
                if (w_domain > 0 || n >= o.max_samples || !texel_touches_domain(dst, x, y))
                    break;
                n = n * 4 < o.max_samples ? n * 4 : o.max_samples;
            }
            float *out = dst_pixels + (size_t)y * stride + (size_t)x * C;
            for (uint32_t c = 0; c < C; c++)
                out[c] = w_valid > 0 ? (float)(acc[c] / w_valid) : 0.0f;
            if (coverage)
                coverage[(size_t)y * W + x] = w_domain > 0 ? (float)(w_valid / w_domain) : 0.0f;
        }
    return PSEQ_OK;
}
