/* path.h — the capture path as a 1D axis (the paper's section 4.2 and the
 * volume I(φ, θ, z) of section 5): the principal axis fitted through the
 * probes' positions, each probe's position z along it, and the order of the
 * volume's slices, with backtracking and standing still resolved.
 *
 * Near-duplicates: probes are sorted by z; a run of probes whose z lie within
 * `merge_m` of the run's first one becomes one slice. With
 * PSEQ_DUPLICATES_AVERAGE its radiance is the quality-weighted mean of the
 * run's probes (standing still averages noise away); with
 * PSEQ_DUPLICATES_BEST only the probe of highest tracking quality (the
 * earliest among equals) is kept. Backtracking needs nothing more: passes over
 * the same stretch interleave by z, and spacing may be non-uniform.
 */
#ifndef PSEQ_PATH_H
#define PSEQ_PATH_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One probe's place on the path. */
typedef struct pseq_path_point {
    int64_t frame;
    double time_us;
    double position[3];
    double orientation[4];
    double quality;
} pseq_path_point_t;

typedef struct pseq_axis {
    double origin[3];    /* world point of z = 0: the smallest z of the probes */
    double direction[3]; /* unit; z grows with time on average */
    double extent_m;     /* largest z minus smallest */
    double rms_deviation_m; /* RMS distance of the positions from the axis line */
    double max_deviation_m;
    int degenerate;      /* every position the same: direction is +x by convention */
} pseq_axis_t;

/* Fit the principal axis (the eigenvector of the largest eigenvalue of the
 * positions' covariance, each point weighted equally). */
pseq_result_t pseq_path_fit_axis(const pseq_path_point_t *points, size_t count, pseq_axis_t *axis);

/* z of a world position on `axis`. */
double pseq_axis_z(const pseq_axis_t *axis, const double position[3]);

/* True when the 1D assumption is poor: the RMS deviation from the axis
 * exceeds `fraction` of the extent (and 1 mm). */
int pseq_axis_is_poor(const pseq_axis_t *axis, double fraction);

enum { PSEQ_DUPLICATES_AVERAGE = 0, PSEQ_DUPLICATES_BEST = 1 };

/* One slice of the volume: a run of probes (indices into `order`). */
typedef struct pseq_slice {
    size_t first, count;  /* members are order[first .. first+count-1] */
    double z;             /* quality-weighted mean z of the members that are used */
    size_t representative; /* index into points: the member of highest quality */
    double position[3];   /* weighted mean world position of the used members */
} pseq_slice_t;

typedef struct pseq_path_plan {
    size_t point_count;
    size_t *order;         /* [point_count] point indices sorted by z (then time) */
    double *z;             /* [point_count] z of each point (by point index) */
    size_t slice_count;
    pseq_slice_t *slices;  /* [slice_count], z strictly increasing */
    double merge_m;        /* the merge distance used */
} pseq_path_plan_t;

/* Order the points along `axis` and group near-duplicates. `merge_m` <= 0
 * takes the default: a quarter of the mean spacing, extent / (count − 1).
 * Returns PSEQ_ERR_OUT_OF_MEMORY or PSEQ_OK. Free with pseq_path_plan_free. */
pseq_result_t pseq_path_plan(const pseq_path_point_t *points, size_t count, const pseq_axis_t *axis,
                             double merge_m, int duplicates, pseq_path_plan_t *plan);
/* A probe set's plan (spec/format.md §6.12): the points ordered by z as
 * above, each its own slice (nothing merged: two passes may meet the same
 * z), slice z non-decreasing. */
pseq_result_t pseq_path_plan_each(const pseq_path_point_t *points, size_t count, const pseq_axis_t *axis,
                                  pseq_path_plan_t *plan);
void pseq_path_plan_free(pseq_path_plan_t *plan);

/* Weight of point `i` within its slice: 1/(used members' quality sum)·quality
 * for AVERAGE (equal weights when every quality is 0), 1 for the
 * representative and 0 for the others under BEST. */
double pseq_path_weight(const pseq_path_plan_t *plan, const pseq_path_point_t *points, int duplicates,
                        const pseq_slice_t *slice, size_t point);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_PATH_H */
