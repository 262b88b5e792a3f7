/* pseq_light.h — the light a render sees: a radiance function L(P, d) (the
 * radiance arriving at point P from direction d) and the strategies that
 * sample directions for it, which the integrator combines with BSDF
 * sampling by multiple importance sampling (spec/scene.md §7).
 *
 * Strategies:
 *  - direction tables: tabulated 2-D distributions of L at positions along
 *    an axis, interpolated in z (for probe volumes: one per probe position,
 *    built from the viewpoint-corrected environment1D itself);
 *  - rectangle emitters: uniform area sampling of small bright rectangles
 *    whose radiance the radiance function returns (a projector's lamp).
 * The light's sampling density is the mixture of its strategies, and its
 * pdf is evaluated for any direction, as MIS needs.
 *
 * Threads: everything here is immutable once built; sampling and pdf are
 * thread-safe and allocate nothing.
 */
#ifndef PSEQ_LIGHT_H
#define PSEQ_LIGHT_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"
#include "pseq_records.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Radiance arriving at P from unit direction d (thread-safe). */
typedef void (*pseq_radiance_fn)(const void *ctx, const double P[3], const double d[3], float rgb[3]);

/* ---- direction tables along an axis ---- */
typedef struct pseq_dir_tables pseq_dir_tables_t;

typedef struct pseq_dir_tables_options {
    size_t size;              /* sizeof(pseq_dir_tables_options_t) */
    double origin[3];         /* axis point of z = 0 (scene metres) */
    double axis[3];           /* unit axis direction */
    double z_first, z_last;   /* table positions spread evenly over [z_first, z_last] */
    uint32_t count;           /* number of tables (≥ 1; one table ignores the axis) */
    uint32_t nu, nv;          /* cells in azimuth and polar angle (≥ 2, ≥ 1) */
    uint32_t subsamples;      /* radiance samples per cell side (≥ 1) */
    double pole[3];           /* unit polar axis of the cells (e.g. the scene's up) */
    double global_weight;     /* [0,1): share of a path-wide mean table in the mixture, so
                                 light the local tables miss is still found */
    int threads;              /* ≥ 1 */
    /* NULL, or the radiance of n points at once (rgb[3i..] for P[3i..], d[3i..]),
     * equal to the radiance function's: the tables are then built a row at a time */
    void (*radiance_batch)(const void *ctx, size_t n, const double *P, const double *d, float *rgb);
} pseq_dir_tables_options_t;
#define PSEQ_DIR_TABLES_OPTIONS { sizeof(pseq_dir_tables_options_t), { 0, 0, 0 }, { 0, 0, 1 }, 0, 0, 1, \
                                  64, 32, 2, { 0, 1, 0 }, 0.0, 1, NULL }

/* Tabulate L at the table positions (the axis points origin + z·axis):
 * each cell's weight is its solid angle times its mean luminance over
 * subsamples² stratified directions. PSEQ_ERR_INVALID_ARGUMENT for bad
 * options, PSEQ_ERR_OUT_OF_MEMORY. Free with pseq_dir_tables_free. */
pseq_result_t pseq_dir_tables_build(pseq_dir_tables_t **t, const pseq_dir_tables_options_t *options,
                                    pseq_radiance_fn radiance, const void *ctx);
void pseq_dir_tables_free(pseq_dir_tables_t **t);
/* Tables over a stored light-tables record's arrays (spec/format.md §6.11),
 * borrowed: keep the record's payload alive while they live. They sample
 * and report densities bit for bit as the tables the record was described
 * from. PSEQ_ERR_CORRUPT for dimensions or geometry no builder makes. */
pseq_result_t pseq_dir_tables_from_record(pseq_dir_tables_t **t, const pseq_light_tables_t *record,
                                          pseq_radiance_fn radiance, const void *ctx);
/* Fill the table fields of a light-tables record (geometry, dimensions and
 * the arrays, borrowed from t) to store t. */
void pseq_dir_tables_describe(const pseq_dir_tables_t *t, pseq_light_tables_t *record);
/* Mean over the positions of ∫ Y dω (luminance times solid angle). */
double pseq_dir_tables_power(const pseq_dir_tables_t *t);
/* Bytes the tables hold. */
size_t pseq_dir_tables_bytes(const pseq_dir_tables_t *t);

/* Sample a unit direction for point P from u[0..2] in [0,1); *pdf is its
 * solid-angle density (> 0), or pdf NULL when the caller needs none (its
 * evaluation is about as costly as the sample). */
void pseq_dir_tables_sample(const pseq_dir_tables_t *t, const double P[3], const double u[3], double d[3],
                            double *pdf);
/* The solid-angle density with which pseq_dir_tables_sample returns unit d at P. */
double pseq_dir_tables_pdf(const pseq_dir_tables_t *t, const double P[3], const double d[3]);
/* A hint, no effect on any result: start fetching into cache the marginals
 * that sampling at P reads first, so that work done in between hides the
 * memory's latency. Nothing for one table (it stays in cache). */
void pseq_dir_tables_prefetch(const pseq_dir_tables_t *t, const double P[3]);

/* ---- rectangle emitters ---- */
typedef struct pseq_rect_emitter {
    double center[3];
    double half_u[3], half_v[3]; /* perpendicular half edges: corners center ± half_u ± half_v */
    double normal[3];            /* unit; light leaves on this side only */
    float radiance[3];           /* for choosing among emitters (power ∝ area × luminance) */
} pseq_rect_emitter_t;

/* ---- small sources with parallax ---- */
/* A compact bright source at a point in space, as a radiance field shows it:
 * from a shading point P it appears within radius_rad of the direction
 * X − V(P), where V(P) is the light's apparent viewpoint (P itself for a
 * true light field; for environment1D, pseq_env1d_apparent_viewpoint). It is
 * sampled uniformly within that cone. */
typedef struct pseq_point_source {
    double position[3];
    double radius_rad; /* (0, π/2) */
    double power;      /* ∫ Y dω it adds, for shares */
} pseq_point_source_t;
#define PSEQ_LIGHT_MAX_SOURCES 8

/* V(P) for a source at X (thread-safe). */
typedef void (*pseq_viewpoint_fn)(const void *ctx, const double P[3], const double X[3], double V[3]);

/* A light may sample its sources more exactly than a cone (a probe volume
 * samples the source's image in its own texels, env_blob.c): `prepare` fills
 * a source's state for a point from the cone axis and returns 1, or 0 to use
 * the cone; `sample` draws a direction from u[0..2]; `pdf` is its density.
 * All thread-safe. */
#define PSEQ_LIGHT_SOURCE_STATE 512
typedef struct pseq_source_sampler {
    int (*prepare)(const void *ctx, const double P[3], const double axis[3], void *state);
    void (*sample)(const void *ctx, const void *state, const double u[3], double d[3]);
    double (*pdf)(const void *ctx, const void *state, const double d[3]);
    const void *ctx;
} pseq_source_sampler_t;

/* ---- a light ---- */
typedef struct pseq_light {
    pseq_radiance_fn radiance;
    const void *ctx;
    const pseq_dir_tables_t *tables;     /* NULL: no table strategy */
    const pseq_rect_emitter_t *emitters; /* [emitter_count] */
    size_t emitter_count;
    double emitter_share;                /* probability of the emitter strategy when tables exist too */
    const pseq_point_source_t *sources;  /* [source_count ≤ PSEQ_LIGHT_MAX_SOURCES] */
    size_t source_count;
    double source_share;                 /* with tables: the most the cones take at a point, which
                                            gives them what the tables miss of the sources' power
                                            there (light.c); without: their probability, split by
                                            power */
    pseq_viewpoint_fn viewpoint;         /* NULL: V(P) = P */
    const void *viewpoint_ctx;
    const pseq_source_sampler_t *source_sampler; /* NULL: cones only */
    /* NULL, or the radiance of n points at once with the same ctx
     * (rgb[3i..] for P[3i..], d[3i..]), bit for bit the radiance function's:
     * the renderer then looks up a tile's light in batches. Whoever replaces
     * radiance replaces (or clears) this too. */
    void (*radiance_batch)(const void *ctx, size_t n, const double *P, const double *d, float *rgb);
} pseq_light_t;

/* What sampling needs at one shading point, computed once for it. */
typedef struct pseq_light_point {
    double P[3];
    double cone_axis[PSEQ_LIGHT_MAX_SOURCES][3];
    double cone_cos[PSEQ_LIGHT_MAX_SOURCES];
    int exact[PSEQ_LIGHT_MAX_SOURCES]; /* the source sampler took this source */
    double cone_share;                          /* probability of the cones at this point */
    double cone_weight[PSEQ_LIGHT_MAX_SOURCES]; /* each source's part of it, summing to 1 */
    _Alignas(16) unsigned char state[PSEQ_LIGHT_MAX_SOURCES][PSEQ_LIGHT_SOURCE_STATE];
} pseq_light_point_t;
void pseq_light_prepare(const pseq_light_t *l, const double P[3], pseq_light_point_t *lp);

/* Sample a direction towards the light at a prepared point. Returns 1 with
 * unit *d and the light's mixture density *pdf > 0, or 0 when the chosen
 * strategy yields no direction (an emitter faces away; the sample then
 * contributes nothing, which the density accounts for). 0 as well for a
 * light without strategies. */
int pseq_light_sample_at(const pseq_light_t *l, const pseq_light_point_t *lp, const double u[3], double d[3],
                         double *pdf);
/* The mixture density of pseq_light_sample_at for unit d (0 if it never
 * returns d). */
double pseq_light_pdf_at(const pseq_light_t *l, const pseq_light_point_t *lp, const double d[3]);
/* The same without a prepared point. */
int pseq_light_sample(const pseq_light_t *l, const double P[3], const double u[3], double d[3], double *pdf);
double pseq_light_pdf(const pseq_light_t *l, const double P[3], const double d[3]);
/* 1 when the light has a sampling strategy. */
int pseq_light_can_sample(const pseq_light_t *l);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_LIGHT_H */
