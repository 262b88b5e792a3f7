/* check.h — comparing an assembled container with a synthetic capture's
 * analytic truth (tests/assemble/synth.h). */
#ifndef CHECK_H
#define CHECK_H

#include <stddef.h>

#include "pseq_records.h"
#include "synth.h"

typedef struct accuracy {
    size_t texels;       /* compared (seen by every channel, away from the blind spot) */
    double median_rel;   /* median relative error over texels and channels */
    double p95_rel;
    double max_rel;
    double mean_rel;
} accuracy_t;

/* Decode slice k of a mapped volume into floats (caller frees). */
float *check_slice(const pseq_volume_t *v, uint32_t k);

/* Relative errors of an RGB map (world directions) against the truth,
 * skipping directions within `margin_rad` of the unseen cone behind the
 * sphere of any channel for the rig orientation `q`. */
void check_accuracy(const synth_options_t *o, uint32_t mapping, uint32_t width, uint32_t height, const float *rgb,
                    const double q[4], double margin_rad, accuracy_t *acc);

/* Intensity-weighted centroid direction of channel c within `radius_rad` of
 * `around` (world), for the spot tests. */
void check_centroid(const synth_options_t *o, uint32_t mapping, uint32_t width, uint32_t height, const float *rgb,
                    int c, const double around[3], double radius_rad, double out[3]);

#endif /* CHECK_H */
