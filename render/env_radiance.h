/* env_radiance.h — the radiance of the world lighting volume: the
 * renderer's reprojected environment1D lookup (render/pseq_env.h, the
 * paper's Eq. 5 with the single-viewpoint offset) over the file's probe
 * volume, as the pseq_radiance_batch_fn of the lighting bake (pseq_lighting.h). */
#ifndef PSEQ_ENV_RADIANCE_H
#define PSEQ_ENV_RADIANCE_H

#include <stddef.h>

#include "pseq.h"
#include "pseq_lighting.h"

typedef struct env_radiance env_radiance_t;

/* Open the lookup over the first volume of the file `r` reads. On failure
 * `message` (512 bytes) names the file and the problem. */
pseq_result_t env_radiance_open(env_radiance_t **l, pseq_reader_t *r, char message[512]);
void env_radiance_close(env_radiance_t **l);

/* pseq_radiance_batch_fn: environment1D(p, dirs[i]) for n directions. */
pseq_result_t env_radiance_fn(void *lookup, const double p[3], const double *dirs, size_t n, float *rgb);

/* The lighting volume of the first probe volume of the file `r` reads:
 * pseq_lighting_compute with env_radiance_fn. On failure `message` (512
 * bytes) names the file and the problem (for PSEQ_ERR_LIMIT: the
 * preflight's own line). Free *out with pseq_lighting_free. */
pseq_result_t pseq_lighting_bake(pseq_reader_t *r, const pseq_lighting_options_t *options, pseq_lighting_t *out,
                                 char message[512]);

#endif /* PSEQ_ENV_RADIANCE_H */
