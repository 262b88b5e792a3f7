/* texel.h — bilinear footprints and texel fetches over the slices of a probe
 * volume, shared by environment() and environment1D() so both filter alike.
 * Private to render/. Addressing at the borders follows each mapping's
 * topology, as libformat's pseq_image_lookup does for float images
 * (spec/conventions.md §6, spec/environment1d.md §5): latlong wraps in u,
 * and a tap beyond a pole is the edge row half a turn round; the octahedral
 * map folds across each edge onto its mirror image (the point (1+ε, b) of
 * the square is the direction of (1−ε, −b)). Volumes may hold half or
 * shared-exponent pixels, which pseq_image_lookup (float only) does not
 * read, and environment1D blends two slices with one footprint. */
#ifndef PSEQ_RENDER_TEXEL_H
#define PSEQ_RENDER_TEXEL_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "pseq_records.h"

/* Four texels and their bilinear weights (indices in pixels, not bytes). */
typedef struct texel_footprint {
    size_t index[4];
    float weight[4];
} texel_footprint_t;

/* Octahedral fold of an integer texel position onto the square. */
static inline void texel_fold_octahedral(int64_t *x, int64_t *y, int64_t w, int64_t h)
{
    if (*x < 0) {
        *x = -1 - *x;
        *y = h - 1 - *y;
    } else if (*x >= w) {
        *x = 2 * w - 1 - *x;
        *y = h - 1 - *y;
    }
    if (*y < 0) {
        *y = -1 - *y;
        *x = w - 1 - *x;
    } else if (*y >= h) {
        *y = 2 * h - 1 - *y;
        *x = w - 1 - *x;
    }
    /* images of one texel fold twice at most; clamp what a 1-wide image leaves */
    if (*x < 0)
        *x = 0;
    if (*x >= w)
        *x = w - 1;
    if (*y < 0)
        *y = 0;
    if (*y >= h)
        *y = h - 1;
}

/* The bilinear footprint of continuous position (u, v) (pixel centres at
 * ((x+0.5)/W, (y+0.5)/H), spec/conventions.md) in a W×H image of `mapping`. */
static inline void texel_footprint(uint32_t mapping, uint32_t width, uint32_t height, double u, double v,
                                   texel_footprint_t *f)
{
    double x = u * width - 0.5, y = v * height - 0.5;
    double xf = floor(x), yf = floor(y);
    float fx = (float)(x - xf), fy = (float)(y - yf);
    int64_t w = width, h = height;
    int64_t x0 = (int64_t)xf, y0 = (int64_t)yf, x1 = x0 + 1, y1 = y0 + 1;
    int64_t xs[4] = { x0, x1, x0, x1 }, ys[4] = { y0, y0, y1, y1 };
    for (int i = 0; i < 4; i++) {
        if (mapping == PSEQ_MAP_OCTAHEDRAL) {
            texel_fold_octahedral(&xs[i], &ys[i], w, h);
        } else { /* latlong: a tap beyond a pole is the edge row half a turn round */
            if (ys[i] < 0 || ys[i] >= h) {
                ys[i] = ys[i] < 0 ? -1 - ys[i] : 2 * h - 1 - ys[i];
                ys[i] = ys[i] < 0 ? 0 : ys[i] >= h ? h - 1 : ys[i];
                if (!(w & 1))
                    xs[i] += w / 2;
            }
            xs[i] %= w;
            if (xs[i] < 0)
                xs[i] += w;
        }
        f->index[i] = (size_t)ys[i] * width + (size_t)xs[i];
    }
    f->weight[0] = (1 - fx) * (1 - fy);
    f->weight[1] = fx * (1 - fy);
    f->weight[2] = (1 - fx) * fy;
    f->weight[3] = fx * fy;
}

#endif /* PSEQ_RENDER_TEXEL_H */
