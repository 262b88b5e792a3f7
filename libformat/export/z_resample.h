/* z_resample.h — resampling a probe volume along its axis: which source
 * slices, with which weights, make each output slice. Each output slice at
 * c is the mean of the piecewise-linear profile between source slices over
 * [c − h, c + h], h = spacing/2 clipped symmetrically at the ends (so a
 * profile linear in z is reproduced exactly, and downsampling averages
 * rather than aliases). Used by pseq convert and the VDB export of
 * libpseq-export. Not installed. */
#ifndef PSEQ_Z_RESAMPLE_H
#define PSEQ_Z_RESAMPLE_H

#include <stddef.h>
#include <stdint.h>

#include "pseq_records.h"

typedef struct z_weight {
    uint32_t slice;  /* source slice */
    double weight;   /* the weights of one output sum to 1 */
} z_weight_t;

typedef struct z_plan {
    uint32_t count;               /* output slices */
    pseq_volume_entry_t *entries; /* [count]: z, nearest source frame, position (lerp), orientation (slerp) */
    size_t *first;                /* [count + 1]: output k uses weights[first[k] .. first[k+1]) */
    z_weight_t *weights;
} z_plan_t;

/* Plan outputs from source slices lo..hi (inclusive, z strictly
 * increasing): every slice as it is when spacing_m is 0, else slices
 * z_lo + k·spacing_m up to z_hi. PSEQ_ERR_LIMIT past max_count outputs,
 * PSEQ_ERR_OUT_OF_MEMORY. Free with z_plan_free. */
pseq_result_t z_plan_make(const pseq_volume_entry_t *entries, uint32_t lo, uint32_t hi, double spacing_m,
                          uint32_t max_count, z_plan_t *plan);
/* Plan outputs that are the source slices kept[0..n) as they are. */
pseq_result_t z_plan_subset(const pseq_volume_entry_t *entries, const uint32_t *kept, uint32_t n, z_plan_t *plan);
void z_plan_free(z_plan_t *plan);

/* The largest relative deviation of the spacing of slices lo..hi from
 * their mean spacing (0 for uniform slices, or fewer than three). */
double z_spacing_deviation(const pseq_volume_entry_t *entries, uint32_t lo, uint32_t hi, double *mean_spacing_m);

#endif /* PSEQ_Z_RESAMPLE_H */
