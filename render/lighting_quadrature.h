/* lighting_quadrature.h — the integral over the sphere of directions behind
 * each voxel of a lighting volume (pseq_lighting.h), private to
 * libpseq-export.
 *
 * A compact bright source (a lamp) covers a few texels of a probe, less than
 * the spacing of any affordable rule of fixed directions, which then sees it
 * or misses it by luck (on the demo, `color` along the axis jumped by 2×
 * between neighbouring voxels with the 64×32 latlong rule). But the
 * radiance of environment1D at any point, in any direction, is a convex
 * combination of the volume's texels around that direction (bilinear
 * within a slice, linear between two slices), in the volume's own direction
 * grid. So:
 *  - the texels are grouped in square blocks, about the requested number
 *    over the sphere, each with one sample at its centre;
 *  - before any voxel, each block's importance is known: its brightest
 *    texel over every slice (and the border its bilinear taps reach) times
 *    its solid angle. Blocks that may hold more than REFINE_SHARE of the
 *    mean light — wherever a lamp shows along the path — are integrated
 *    texel by texel in every voxel, 2 × 2 samples per texel weighted to its
 *    exact solid angle (the slice a direction reads changes across a texel
 *    off the axis, so one sample per texel is not enough there);
 *  - each voxel's error is estimated from embedded rules of half the
 *    samples (every other block; the diagonal quarters of each texel), and
 *    while it exceeds the tolerance more blocks, in order of importance,
 *    are refined.
 * The estimate is what the command reports. Radiance that is not an
 * interpolation of a volume's texels gets the latlong product rule of
 * pseq_sh.h alone, without an estimate. */
#ifndef PSEQ_LIGHTING_QUADRATURE_H
#define PSEQ_LIGHTING_QUADRATURE_H

#include "pseq_lighting.h"

/* The blocks in order of importance and their texels' samples; immutable
 * once built, shared by the threads. */
typedef struct lighting_rules lighting_rules_t;

/* Rules over the texels of volume v with blocks of about width × height
 * over the sphere, or (v NULL) the width × height latlong rule alone.
 * PSEQ_ERR_INVALID_ARGUMENT, PSEQ_ERR_UNSUPPORTED (pixels that cannot be
 * decoded), PSEQ_ERR_OUT_OF_MEMORY. Free with lighting_rules_free. */
pseq_result_t lighting_rules_create(const pseq_volume_t *v, uint32_t width, uint32_t height, lighting_rules_t **rules);
void lighting_rules_free(lighting_rules_t **rules);
/* Directions of the coarse rule (blocks, or the latlong rule). */
uint32_t lighting_rules_directions(const lighting_rules_t *rules);
/* 1 when the rules estimate their error (texel blocks). */
int lighting_rules_estimated(const lighting_rules_t *rules);

/* One thread's buffers for lighting_integrate. */
typedef struct lighting_scratch lighting_scratch_t;
pseq_result_t lighting_scratch_create(const lighting_rules_t *rules, lighting_scratch_t **scratch);
void lighting_scratch_free(lighting_scratch_t **scratch);

/* What one voxel's integral came to. */
typedef struct lighting_integral {
    double total[3];             /* ∫ L dω per channel */
    double sh[PSEQ_SH_COUNT][3]; /* ∫ L Y_i dω */
    double error;                /* estimated |Δ total| / max_c total[c] (0 without an estimate) */
    uint32_t refined;            /* blocks integrated texel by texel */
} lighting_integral_t;

/* Integrate the radiance `fn` at world point p, refining blocks until the
 * estimated error is at most `tolerance` (relative) or every block is
 * refined. Returns fn's error, if any. */
pseq_result_t lighting_integrate(const lighting_rules_t *rules, lighting_scratch_t *scratch, const double p[3],
                                 pseq_radiance_batch_fn fn, void *user, double tolerance, lighting_integral_t *out);

#endif /* PSEQ_LIGHTING_QUADRATURE_H */
