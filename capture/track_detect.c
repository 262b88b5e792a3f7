/* track_detect.c — bright compact regions of a sphere image as landmarks
 * (spec/tracking.md §2). */
#include "track_detect.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pseq_mapping.h"
#include "sphere_optics.h"
#include "libformat/util/vecmath.h"

void pseq_detect_options_default(pseq_detect_options_t *o)
{
    o->threshold = 30;
    o->max_extent_deg = 12;
    o->min_pixels = 1;
}

static int by_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

static int by_flux(const void *a, const void *b)
{
    double x = ((const pseq_blob_t *)a)->flux, y = ((const pseq_blob_t *)b)->flux;
    return (x < y) - (x > y);
}

pseq_result_t pseq_detect_blobs(const float *L, uint32_t width, uint32_t height, const pseq_sphere_view_t *view,
                                const pseq_detect_options_t *o, pseq_blob_t *out, size_t capacity, size_t *count)
{
    *count = 0;
    if (!L || !view || !o || !width || !height)
        return PSEQ_ERR_INVALID_ARGUMENT;
    size_t n = (size_t)width * height;
    /* 0 outside the usable disc, 1 inside, 2 bright, 3 visited */
    uint8_t *state = calloc(n, 1);
    float *values = malloc(n * sizeof *values);
    uint32_t *stack = malloc(n * sizeof *stack);
    if (!state || !values || !stack) {
        free(state), free(values), free(stack);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    size_t m = 0;
    for (uint32_t y = 0; y < height; y++)
        for (uint32_t x = 0; x < width; x++) {
            double d[3];
            if (pseq_sphere_view_direction(view, x + 0.5, y + 0.5, d) && isfinite(L[(size_t)y * width + x])) {
                state[(size_t)y * width + x] = 1;
                values[m++] = L[(size_t)y * width + x];
            }
        }
    if (m == 0) {
        free(state), free(values), free(stack);
        return PSEQ_OK;
    }
    /* The median of the disc: robust to the lights themselves, which cover
     * a small part of it (§2.1). */
    qsort(values, m, sizeof *values, by_float);
    double median = values[m / 2], level = o->threshold * (median > 0 ? median : 1e-30);
    free(values);
    for (size_t i = 0; i < n; i++)
        if (state[i] == 1 && L[i] > level)
            state[i] = 2;
    pseq_blob_t *all = NULL;
    size_t held = 0, cap = 0;
    double max_omega = M_PI * pow(o->max_extent_deg * M_PI / 180, 2);
    for (size_t seed = 0; seed < n; seed++) {
        if (state[seed] != 2)
            continue;
        /* Flood fill over 8-connected bright pixels (§2.2). */
        size_t top = 0;
        stack[top++] = (uint32_t)seed;
        state[seed] = 3;
        double w_sum = 0, dir[3] = { 0, 0, 0 }, org[3] = { 0, 0, 0 }, omega = 0, row = 0;
        uint32_t pixels = 0;
        int at_rim = 0;
        while (top) {
            uint32_t i = stack[--top];
            uint32_t x = i % width, y = i / width;
            sphere_ray_t ray;
            double a = pseq_sphere_view_pixel_solid_angle(view, x, y);
            if (sphere_optics_ray(view, x + 0.5, y + 0.5, &ray) && ray.on_sphere && a > 0) {
                double w = L[i] * a;
                for (int k = 0; k < 3; k++)
                    dir[k] += w * ray.direction[k], org[k] += w * ray.origin[k];
                w_sum += w;
                row += w * (y + 0.5);
                omega += a;
                pixels++;
            }
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    long xx = (long)x + dx, yy = (long)y + dy;
                    if (xx < 0 || yy < 0 || xx >= (long)width || yy >= (long)height) {
                        at_rim = 1;
                        continue;
                    }
                    size_t j = (size_t)yy * width + (size_t)xx;
                    if (state[j] == 0)
                        at_rim = 1;
                    else if (state[j] == 2) {
                        state[j] = 3;
                        stack[top++] = (uint32_t)j;
                    }
                }
        }
        if (at_rim || pixels < o->min_pixels || omega > max_omega || !(w_sum > 0))
            continue;
        if (held == cap) {
            size_t c2 = cap ? 2 * cap : 16;
            pseq_blob_t *grown = realloc(all, c2 * sizeof *all);
            if (!grown) {
                free(all), free(state), free(stack);
                return PSEQ_ERR_OUT_OF_MEMORY;
            }
            all = grown, cap = c2;
        }
        pseq_blob_t *b = &all[held++];
        for (int k = 0; k < 3; k++)
            b->direction[k] = dir[k], b->origin[k] = org[k] / w_sum;
        pseq_normalize3(b->direction);
        b->flux = w_sum;
        b->pixels = pixels;
        b->row = row / w_sum;
        b->extent_rad = sqrt(omega / M_PI);
        /* §2.3: a compact source's centroid is good to a fraction of a pixel;
         * an extended one's moves as its outline crosses pixels and the
         * threshold, in proportion to its size. */
        double pixel_rad = sqrt(omega / pixels);
        b->sigma_rad = 0.3 * pixel_rad + 0.05 * b->extent_rad;
    }
    free(state), free(stack);
    if (held)
        qsort(all, held, sizeof *all, by_flux);
    *count = held < capacity ? held : capacity;
    if (*count)
        memcpy(out, all, *count * sizeof *out);
    free(all);
    return PSEQ_OK;
}
