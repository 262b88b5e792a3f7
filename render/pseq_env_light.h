/* pseq_env_light.h — a probe-volume lookup (pseq_env.h) as a light the
 * renderer samples (pseq_light.h): environment1D for radiance, and direction
 * tables tabulated from environment1D itself at positions along the capture
 * axis, so that each table is the viewpoint-corrected light at its position
 * (spec/environment1d.md §7).
 *
 * Ownership: the light borrows the lookup (keep it alive); free with
 * pseq_env_light_free. Immutable and thread-safe once created.
 */
#ifndef PSEQ_ENV_LIGHT_H
#define PSEQ_ENV_LIGHT_H

#include "pseq_env.h"
#include "pseq_light.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct pseq_env_light pseq_env_light_t;

typedef struct pseq_env_light_options {
    size_t size;            /* sizeof(pseq_env_light_options_t) */
    uint32_t max_tables;    /* tables along the axis at most (default 128; single mode uses 1) */
    uint32_t table_rows;    /* polar rows of each table; 0: from the volume's resolution */
    uint32_t subsamples;    /* radiance samples per cell side (default 2) */
    double global_weight;   /* share of the path-wide table; < 0: the default for the mode */
    int find_sources;       /* aim samples at triangulated compact sources (default 1; the single
                               mode has no parallax and never does) */
    const pseq_point_source_t *known_sources; /* with find_sources: use these instead of searching */
    size_t known_source_count;
    int threads;            /* for building the tables, ≥ 1 */
    /* Radiance from another lookup over the same probes (environment3D of
     * a probe set, pseq_env3d.h) instead of environment1D: tables and the
     * light's radiance use it; the lookup e still places the tables and
     * aims at sources. NULL: environment1D. */
    void (*radiance)(const void *ctx, const double P[3], const double d[3], float rgb[3]);
    const void *radiance_ctx;
} pseq_env_light_options_t;
#define PSEQ_ENV_LIGHT_OPTIONS { .size = sizeof(pseq_env_light_options_t), .max_tables = 128, .table_rows = 0, \
                                 .subsamples = 2, .global_weight = -1.0, .find_sources = 1, .threads = 1, \
                                 .radiance = NULL, .radiance_ctx = NULL }

/* Find up to `max` compact near sources in the volume of lookup e and
 * place them in scene space by triangulation across the probes
 * (spec/environment1d.md §7.2). Sources at infinity are not reported. */
pseq_result_t pseq_env1d_find_sources(const pseq_env1d_t *e, pseq_point_source_t *out, size_t max, size_t *found);

/* PSEQ_ERR_INVALID_ARGUMENT for bad options, PSEQ_ERR_OUT_OF_MEMORY. */
pseq_result_t pseq_env_light_create(pseq_env_light_t **l, const pseq_env1d_t *e,
                                    const pseq_env_light_options_t *options);
void pseq_env_light_free(pseq_env_light_t **l);
/* The light, borrowed from l. */
const pseq_light_t *pseq_env_light_get(const pseq_env_light_t *l);
/* Bytes of its tables. */
size_t pseq_env_light_bytes(const pseq_env_light_t *l);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_ENV_LIGHT_H */
