/* export_lookup.h — the radiance of the world lighting volume: the
 * renderer's reprojected environment1D lookup (render/pseq_env.h, the
 * paper's Eq. 5 with the single-viewpoint offset) over the file's probe
 * volume, as a pseq_radiance_fn for libpseq-export. */
#ifndef PSEQ_EXPORT_LOOKUP_H
#define PSEQ_EXPORT_LOOKUP_H

#include <stddef.h>

#include "pseq.h"

typedef struct export_lookup export_lookup_t;

/* Open the lookup over the first volume of the file `r` reads. On failure
 * `message` (512 bytes) names the file and the problem. */
pseq_result_t export_lookup_open(export_lookup_t **l, pseq_reader_t *r, char message[512]);
void export_lookup_close(export_lookup_t **l);

/* pseq_radiance_fn: environment1D(p, dirs[i]) for n directions. */
pseq_result_t export_lookup_radiance(void *lookup, const double p[3], const double *dirs, size_t n, float *rgb);

#endif /* PSEQ_EXPORT_LOOKUP_H */
