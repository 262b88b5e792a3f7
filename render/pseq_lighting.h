/* pseq_lighting.h — a world-space lighting volume around the capture path,
 * for Houdini and Blender, baked here and written by libpseq-export
 * (pseq_lighting_grid.h holds the grid both share): per voxel the irradiance and
 * the order-2 spherical-harmonic coefficients of the incident radiance
 * (pseq_sh.h), integrated over the sphere of directions with a radiance
 * lookup the caller supplies — pseq export vdb passes the renderer's
 * reprojected environment1D lookup (Eq. 5 of the paper). When the radiance
 * interpolates the volume's own texels, as environment1D does, the integral
 * is taken over blocks of those texels, refined texel by texel where a lamp
 * may show and until each voxel's estimated error is within a tolerance
 * (lighting_quadrature.h says how).
 *
 * The grid is axis-aligned in the world frame with cubic voxels; voxel
 * (i, j, k) has its centre at origin + voxel_m·(i, j, k). Voxels whose
 * centre lies within radius_m of the path (the polyline through the volume
 * entries' positions) are computed; the others stay inactive. */
#ifndef PSEQ_LIGHTING_H
#define PSEQ_LIGHTING_H

#include <stddef.h>
#include <stdint.h>

#include "libformat/export/pseq_lighting_grid.h"
#include "pseq.h"
#include "pseq_records.h"

/* Radiance arriving at world point p from each of n unit directions dirs
 * (pointing from p towards where the light comes from): rgb[n][3]. Must be
 * safe to call from several threads at once. */
typedef pseq_result_t (*pseq_radiance_batch_fn)(void *user, const double p[3], const double *dirs, size_t n, float *rgb);

typedef struct pseq_lighting_options {
    size_t size;                    /* sizeof(pseq_lighting_options_t) */
    double voxel_m;                 /* voxel edge; 0: a 32nd of the path's length */
    double radius_m;                /* how far around the path; 0: 8 voxels */
    uint32_t directions_w, directions_h; /* the coarse rule: texel blocks of about this many over
                                       the sphere, or the latlong rule; 0: 64×32 */
    uint32_t threads;               /* 0: one per usable core (pseq_cpu_count) */
    uint64_t max_voxels;            /* refuse grids with more active voxels; 0: 2^24 */
    void (*progress)(void *user, uint64_t done, uint64_t total);
    void *progress_user;
    int radiance_from_volume;       /* 1: fn interpolates the volume's texels (bilinear within a
                                       slice, linear between slices, as environment1D does), so
                                       integrate on its texel blocks; 0: the latlong rule only */
    double tolerance;               /* refine while a voxel's estimated relative error of `color`
                                       is larger; 0: 0.005 */
    pseq_preflight_fn preflight;    /* asked with the estimate before anything is allocated; may be NULL */
    void *preflight_user;
} pseq_lighting_options_t;
#define PSEQ_LIGHTING_OPTIONS { sizeof(pseq_lighting_options_t), 0, 0, 0, 0, 0, 0, NULL, NULL, 0, 0, NULL, NULL }


/* Compute the lighting volume around the path of `v` (its entries'
 * positions), asking options->preflight (when set) with the estimate of
 * its memory first. `message` (512 bytes) says what failed. Free with
 * pseq_lighting_free. */
pseq_result_t pseq_lighting_compute(const pseq_volume_t *v, const pseq_lighting_options_t *options, pseq_radiance_batch_fn fn,
                                    void *user, pseq_lighting_t *out, char message[512]);

#endif /* PSEQ_LIGHTING_H */
