/* volume_slices.c — weighted composition of volume slices (volume_slices.h). */
#include "volume_slices.h"

#include <stdlib.h>
#include <string.h>

#include "pseq_pixel.h"

void slice_cache_init(slice_cache_t *c, const pseq_volume_t *v)
{
    memset(c, 0, sizeof *c);
    c->volume = v;
}

void slice_cache_free(slice_cache_t *c)
{
    for (int k = 0; k < SLICE_CACHE; k++)
        free(c->values[k]);
    memset(c, 0, sizeof *c);
}

pseq_result_t slice_cache_get(slice_cache_t *c, uint32_t j, const float **out)
{
    const pseq_volume_t *v = c->volume;
    if (j >= v->count)
        return PSEQ_ERR_INVALID_ARGUMENT;
    for (int k = 0; k < SLICE_CACHE; k++)
        if (c->used[k] && c->index[k] == j) {
            *out = c->values[k];
            return PSEQ_OK;
        }
    unsigned k = c->next++ % SLICE_CACHE;
    size_t pixels = (size_t)v->width * v->height;
    if (!c->values[k] && !(c->values[k] = malloc(pixels * v->channels * sizeof(float))))
        return PSEQ_ERR_OUT_OF_MEMORY;
    c->used[k] = 0;
    const uint8_t *src = (const uint8_t *)v->pixels + (size_t)j * pseq_volume_slice_bytes(v);
    pseq_result_t rc = pseq_pixels_decode(v->pixel_type, v->channels, src, pixels, c->values[k]);
    if (rc)
        return rc;
    c->index[k] = j;
    c->used[k] = 1;
    *out = c->values[k];
    return PSEQ_OK;
}

pseq_result_t slice_compose(slice_cache_t *c, const z_plan_t *plan, uint32_t k, float *out)
{
    const pseq_volume_t *v = c->volume;
    size_t n = (size_t)v->width * v->height * v->channels;
    memset(out, 0, n * sizeof(float));
    for (size_t q = plan->first[k]; q < plan->first[k + 1]; q++) {
        const float *s;
        pseq_result_t rc = slice_cache_get(c, plan->weights[q].slice, &s);
        if (rc)
            return rc;
        float w = (float)plan->weights[q].weight;
        for (size_t t = 0; t < n; t++)
            out[t] += w * s[t];
    }
    return PSEQ_OK;
}
