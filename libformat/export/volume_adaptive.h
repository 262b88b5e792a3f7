/* volume_adaptive.h — reducing a probe volume to the slices it needs: a
 * slice is dropped when interpolating between the slices kept around it
 * (as environment1D does along z) reproduces it within a tolerance. Used by
 * pseq convert --adaptive. Not installed. */
#ifndef PSEQ_VOLUME_ADAPTIVE_H
#define PSEQ_VOLUME_ADAPTIVE_H

#include "volume_slices.h"

/* From the source slices kept[0..n) (increasing), choose a subset out[0..*m)
 * that keeps the first and the last and, greedily from the front, the
 * fewest in between such that every slice j between two consecutive chosen
 * ones a < j < b satisfies
 *     ‖I_j − ((1 − t) I_a + t I_b)‖ ≤ tolerance · ‖I_j‖,  t = (z_j − z_a)/(z_b − z_a),
 * in the norm weighted by each texel's solid angle. Then every lookup
 * between slices errs by at most the tolerance times the larger norm of
 * the two slices around it (the error is linear between slices).
 * *worst receives the largest relative error of a dropped slice. `out`
 * holds n entries. */
pseq_result_t adaptive_select(slice_cache_t *source, const uint32_t *kept, uint32_t n, double tolerance,
                              uint32_t *out, uint32_t *m, double *worst);

#endif /* PSEQ_VOLUME_ADAPTIVE_H */
