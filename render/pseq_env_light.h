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
    int use_stored;         /* map the tables and sources from a light-tables record of the volume's
                               file made for this volume and these options, if there is one, instead
                               of building them (default 1; never with known_sources) */
} pseq_env_light_options_t;
#define PSEQ_ENV_LIGHT_OPTIONS { .size = sizeof(pseq_env_light_options_t), .max_tables = 128, .table_rows = 0, \
                                 .subsamples = 2, .global_weight = -1.0, .find_sources = 1, .threads = 1, \
                                 .use_stored = 1, .radiance = NULL, .radiance_ctx = NULL }

/* Where a light's tables came from (pseq_env_light_origin). */
enum {
    PSEQ_ENV_LIGHT_BUILT = 0,   /* built: the file holds no light-tables record */
    PSEQ_ENV_LIGHT_STORED = 1,  /* mapped from a light-tables record of the volume's file */
    PSEQ_ENV_LIGHT_REBUILT = 2  /* built: the file's light-tables records are stale (another volume,
                                   other options or another builder version) or damaged */
};

/* Find up to `max` compact near sources in the volume of lookup e and
 * place them in scene space by triangulation across the probes
 * (spec/environment1d.md §7.2). Sources at infinity are not reported. */
pseq_result_t pseq_env1d_find_sources(const pseq_env1d_t *e, pseq_point_source_t *out, size_t max, size_t *found);

/* PSEQ_ERR_INVALID_ARGUMENT for bad options, PSEQ_ERR_OUT_OF_MEMORY. With
 * use_stored it reads the volume's file (the lookup's volume reader): do not
 * create lights of one volume from several threads at once. A light from a
 * record samples bit for bit as the light the record was written from. */
pseq_result_t pseq_env_light_create(pseq_env_light_t **l, const pseq_env1d_t *e,
                                    const pseq_env_light_options_t *options);
void pseq_env_light_free(pseq_env_light_t **l);
/* PSEQ_ENV_LIGHT_BUILT, _STORED or _REBUILT. */
int pseq_env_light_origin(const pseq_env_light_t *l);
/* The key of its light-tables record: equal for lights of equal set-up. */
uint64_t pseq_env_light_key(const pseq_env_light_t *l);
/* Append l's tables and sources as a light-tables record (spec/format.md
 * §6.11) keyed by its volume and options, for later lights to map.
 * PSEQ_ERR_INVALID_ARGUMENT for a light given known_sources or another lookup. */
pseq_result_t pseq_env_light_write(const pseq_env_light_t *l, pseq_writer_t *w);
/* The light, borrowed from l. */
const pseq_light_t *pseq_env_light_get(const pseq_env_light_t *l);
/* Bytes of its tables. */
size_t pseq_env_light_bytes(const pseq_env_light_t *l);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_ENV_LIGHT_H */
