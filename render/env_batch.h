/* env_batch.h — what env_batch.c (the batch's pipeline and fetches) and
 * env_batch_avx2.c (its bracketing in AVX2 lanes) share. Private to render/. */
#ifndef PSEQ_RENDER_ENV_BATCH_H
#define PSEQ_RENDER_ENV_BATCH_H

#include <stddef.h>
#include <stdint.h>

#include "env_internal.h"
#include "texel.h"

/* One lookup between its bracketing and its fetch: the footprint in the
 * mapping and the slices (k0, k1, weight t of k1), as pseq_environment1d
 * computes them before env_fetch2. */
typedef struct env_lane {
    texel_footprint_t f;
    uint32_t k0, k1;
    float t;
} env_lane_t;

/* The lookups env_bracket4_avx2 takes in lanes: latlong and octahedral
 * volumes (the other mappings are bracketed one at a time). */
int env_bracket4_avx2_applies(const pseq_env_volume_t *v);

/* Brackets lookups i = 0..3 of (P + 3i, d + 3i) into out[i], bit for bit as
 * the scalar bracketing; returns 0 (out untouched) where a direction is zero
 * or not finite, which the scalar path handles. Only on a CPU with AVX2. */
int env_bracket4_avx2(const pseq_env1d_t *e, const double *P, const double *d, env_lane_t out[4]);

/* env_position (latlong or octahedral) of the unit directions d + 3i,
 * i = 0..3, in the lanes env_bracket4_avx2 uses (tests hold it to the
 * scalar bits). */
void env_position4_avx2(uint32_t mapping, const double *d, double u[4], double v[4]);

#endif /* PSEQ_RENDER_ENV_BATCH_H */
