/* volume_slices.h — composing output slices of a probe volume from its
 * source slices with the weights of a z plan (z_resample.h), decoding each
 * source slice once while it stays among the last few used. Shared by
 * pseq convert and the VDB export. Not installed. */
#ifndef PSEQ_VOLUME_SLICES_H
#define PSEQ_VOLUME_SLICES_H

#include "pseq_records.h"
#include "z_resample.h"

#define SLICE_CACHE 4

typedef struct slice_cache {
    const pseq_volume_t *volume;       /* geometry and, for plain volumes, the pixels */
    const pseq_volume_coded_t *coded;  /* or the coded source: one decoded block is kept */
    float *block;                      /* decoded slices of block `block_index` */
    uint32_t block_index;
    int block_held;
    uint32_t index[SLICE_CACHE];
    float *values[SLICE_CACHE];
    int used[SLICE_CACHE];
    unsigned next;
} slice_cache_t;

/* Start a cache over `v` (nothing is allocated yet). */
void slice_cache_init(slice_cache_t *c, const pseq_volume_t *v);
/* The same over a volume-coded record (wavelet blocks, pseq_codec.h). */
void slice_cache_init_coded(slice_cache_t *c, const pseq_volume_coded_t *v);
void slice_cache_free(slice_cache_t *c);

/* Source slice j as floats [height][width][channels], borrowed from the cache. */
pseq_result_t slice_cache_get(slice_cache_t *c, uint32_t j, const float **values);

/* Output slice k of `plan`: the weighted sum of its source slices, as
 * floats in the source geometry (`out`: width·height·channels floats). */
pseq_result_t slice_compose(slice_cache_t *c, const z_plan_t *plan, uint32_t k, float *out);

#endif /* PSEQ_VOLUME_SLICES_H */
