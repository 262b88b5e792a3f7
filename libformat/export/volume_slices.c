/* volume_slices.c — weighted composition of volume slices (volume_slices.h). */
#include "volume_slices.h"

#include <stdlib.h>
#include <string.h>

#include "pseq_codec.h"
#include "pseq_pixel.h"

void slice_cache_init(slice_cache_t *c, const pseq_volume_t *v)
{
    memset(c, 0, sizeof *c);
    c->volume = v;
}

void slice_cache_init_coded(slice_cache_t *c, const pseq_volume_coded_t *v)
{
    memset(c, 0, sizeof *c);
    c->volume = &v->volume;
    c->coded = v;
}

/* Slice j of a coded source: its block decoded (kept for the next slices). */
static pseq_result_t coded_slice(slice_cache_t *c, uint32_t j, const float **out)
{
    const pseq_volume_coded_t *v = c->coded;
    size_t slice = (size_t)v->volume.width * v->volume.height * v->volume.channels;
    uint32_t b = c->block_held ? c->block_index : 0;
    if (!c->block_held || j < v->blocks[b].first_slice || j >= v->blocks[b].first_slice + v->blocks[b].slice_count) {
        uint32_t lo = 0, hi = v->block_count; /* the block with first_slice <= j < next's */
        while (hi - lo > 1) {
            uint32_t mid = (lo + hi) / 2;
            if (v->blocks[mid].first_slice <= j)
                lo = mid;
            else
                hi = mid;
        }
        const pseq_volume_block_t *bl = &v->blocks[lo];
        float *grown = realloc(c->block, (size_t)bl->slice_count * slice * sizeof(float));
        if (!grown)
            return PSEQ_ERR_OUT_OF_MEMORY;
        c->block = grown;
        c->block_held = 0;
        pseq_result_t rc = pseq_wavelet_decode(v->data + bl->offset, (size_t)bl->size, v->volume.width,
                                               v->volume.height, v->volume.channels, bl->slice_count, c->block);
        if (rc)
            return rc;
        c->block_index = lo;
        c->block_held = 1;
        b = lo;
    }
    *out = c->block + (size_t)(j - v->blocks[b].first_slice) * slice;
    return PSEQ_OK;
}

void slice_cache_free(slice_cache_t *c)
{
    free(c->block);
    for (int k = 0; k < SLICE_CACHE; k++)
        free(c->values[k]);
    memset(c, 0, sizeof *c);
}

pseq_result_t slice_cache_get(slice_cache_t *c, uint32_t j, const float **out)
{
    const pseq_volume_t *v = c->volume;
    if (j >= v->count)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (c->coded)
        return coded_slice(c, j, out);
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
