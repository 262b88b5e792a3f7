/* volume_adaptive.c — the slices a volume needs (volume_adaptive.h). */
#include "volume_adaptive.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pseq_mapping.h"

#define LONGEST_RUN 512 /* slices one interpolation may span: bounds the work, O(run²) */

struct work {
    slice_cache_t *src;
    const uint32_t *kept;
    double *weight; /* [pixels]: texel solid angle */
    float *a, *b;   /* copies of the two ends */
    size_t pixels, values;
    uint32_t channels;
};

static pseq_result_t copy_slice(struct work *w, uint32_t j, float *dst)
{
    const float *s;
    pseq_result_t rc = slice_cache_get(w->src, j, &s);
    if (!rc)
        memcpy(dst, s, w->values * sizeof(float));
    return rc;
}

/* Largest relative error of the slices strictly between kept[ia] and kept[ib]. */
static pseq_result_t span_error(struct work *w, uint32_t ia, uint32_t ib, double tolerance, double *worst)
{
    const pseq_volume_entry_t *e = w->src->volume->entries;
    double za = e[w->kept[ia]].z, zb = e[w->kept[ib]].z;
    *worst = 0;
    for (uint32_t q = ia + 1; q < ib; q++) {
        const float *s;
        pseq_result_t rc = slice_cache_get(w->src, w->kept[q], &s);
        if (rc)
            return rc;
        double t = (e[w->kept[q]].z - za) / (zb - za), num = 0, den = 0;
        for (size_t p = 0; p < w->pixels; p++) {
            double pn = 0, pd = 0;
            for (uint32_t c = 0; c < w->channels; c++) {
                size_t i = p * w->channels + c;
                /* Non-finite texels (a simulator's or sensor's glitches) count as 0,
                 * as the codec stores them; NaN must not compare as "small enough". */
                double x = isfinite(s[i]) ? s[i] : 0, a = isfinite(w->a[i]) ? w->a[i] : 0,
                       b = isfinite(w->b[i]) ? w->b[i] : 0;
                double d = x - ((1 - t) * a + t * b);
                pn += d * d;
                pd += x * x;
            }
            num += w->weight[p] * pn;
            den += w->weight[p] * pd;
        }
        double err = den > 0 ? sqrt(num / den) : (num > 0 ? INFINITY : 0);
        *worst = err > *worst ? err : *worst;
        if (!(*worst <= tolerance))
            return PSEQ_OK; /* no need to look further */
    }
    return PSEQ_OK;
}

pseq_result_t adaptive_select(slice_cache_t *source, const uint32_t *kept, uint32_t n, double tolerance,
                              uint32_t *out, uint32_t *m, double *worst_out)
{
    const pseq_volume_t *v = source->volume;
    struct work w = { .src = source, .kept = kept, .pixels = (size_t)v->width * v->height, .channels = v->channels };
    w.values = w.pixels * v->channels;
    w.weight = malloc(w.pixels * sizeof(double));
    w.a = malloc(w.values * sizeof(float));
    w.b = malloc(w.values * sizeof(float));
    pseq_result_t rc = w.weight && w.a && w.b ? PSEQ_OK : PSEQ_ERR_OUT_OF_MEMORY;
    for (uint32_t y = 0; !rc && y < v->height; y++)
        for (uint32_t x = 0; x < v->width; x++)
            w.weight[(size_t)y * v->width + x] = pseq_mapping_texel_solid_angle(v->mapping, v->width, v->height, x, y);
    *m = 0;
    *worst_out = 0;
    uint32_t a = 0;
    if (!rc && n > 0)
        out[(*m)++] = kept[0];
    while (!rc && a + 1 < n) {
        if ((rc = copy_slice(&w, kept[a], w.a)))
            break;
        /* Extend the span from a while every slice inside stays within the tolerance. */
        uint32_t best = a + 1;
        double best_err = 0;
        for (uint32_t b = a + 2; b < n && b - a <= LONGEST_RUN; b++) {
            double err;
            if ((rc = copy_slice(&w, kept[b], w.b)) || (rc = span_error(&w, a, b, tolerance, &err)))
                break;
            if (!(err <= tolerance))
                break;
            best = b;
            best_err = err;
        }
        if (rc)
            break;
        out[(*m)++] = kept[best];
        *worst_out = best_err > *worst_out ? best_err : *worst_out;
        a = best;
    }
    free(w.weight);
    free(w.a);
    free(w.b);
    return rc;
}
