/* pseq_lighting_grid.h — the world-space lighting volume as libpseq-export
 * writes it (pseq_export_vdb with `lighting_grid`): per active voxel its
 * irradiance and order-2 SH coefficients (pseq_sh.h). The renderer bakes it
 * (render/pseq_lighting.h: environment1D integrated over the sphere); this
 * library only writes it, so it never depends on the renderer. */
#ifndef PSEQ_LIGHTING_GRID_H
#define PSEQ_LIGHTING_GRID_H

#include <stddef.h>
#include <stdint.h>

#include "pseq_sh.h"

typedef struct pseq_lighting {
    double origin[3];     /* world centre of voxel (0, 0, 0) */
    double voxel_m, radius_m;
    uint32_t dims[3];     /* voxels along world x, y, z */
    uint64_t count;       /* active voxels */
    int32_t *ijk;         /* [count][3]: their indices */
    float *irradiance;    /* [count][3]: mean irradiance over surface orientations,
                             (1/4)∫L dω = π·(mean radiance); the irradiance on any surface
                             when the light is the same from every direction */
    float *sh;            /* [count][9][3]: L_lm per channel */
    uint32_t directions;  /* directions of the coarse rule */
    /* With radiance_from_volume: each voxel's estimated error of its
     * `color` (|Δ| over its largest channel; lighting_quadrature.h), the
     * largest and the mean; otherwise error_estimated is 0. */
    int error_estimated;
    double error_max, error_mean;
    double refined_mean;      /* texel blocks integrated texel by texel, per voxel */
    uint64_t above_tolerance; /* voxels whose estimate exceeds the tolerance with every block
                                 refined */
    double tolerance;         /* the tolerance used */
} pseq_lighting_t;

/* Free what a bake allocated and zero *l. */
void pseq_lighting_free(pseq_lighting_t *l);

#endif /* PSEQ_LIGHTING_GRID_H */
