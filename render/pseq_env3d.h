/* pseq_env3d.h — light from a probe set: environment3D(P, d), the
 * light-field reading of the paper's method (section 7) for probes at any
 * positions and orientations (several passes, a grid, a handheld path).
 *
 * For a ray (P, d) each captured probe i saw direction d along the line
 * through its virtual viewpoint V_i = c_i + σ_i(d)·a_i (c_i its sphere
 * centre, a_i its camera direction, σ_i the single-viewpoint offset of
 * spec/mirror-sphere.md §3). The ray's line crosses the capture plane (the
 * plane of the V_i) at X, as in two-plane light-field rendering (Levoy and
 * Hanrahan 1996); the nearest probe to X in each quadrant about it is
 * blended bilinearly: along the record's principal axis on each side of X,
 * then across it (between two passes). Each is read along d, or, when the
 * line or that probe's parallel ray passes near a compact source, towards
 * the line's closest approach to the source (focusing on the source as
 * unstructured lumigraph rendering does on its proxy, Buehler et al. 2001).
 * A set whose probes lie on one line falls back to environment1D's
 * reprojected mode. Derivation: spec/environment3d.md.
 *
 * Ownership and threads: a pseq_env3d_t owns its reader and mapping and
 * borrows nothing; an opened lookup is immutable, every lookup thread-safe
 * and allocation-free.
 */
#ifndef PSEQ_ENV3D_H
#define PSEQ_ENV3D_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"
#include "pseq_env.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PSEQ_ENV3D_MAX_K 16
#define PSEQ_ENV3D_MAX_SOURCES 8

/* A compact near source the lookup focuses on (scene frame, metres). */
typedef struct pseq_env3d_source {
    double position[3];
    double radius_m;
} pseq_env3d_source_t;

typedef struct pseq_env3d_config {
    size_t size;                /* sizeof(pseq_env3d_config_t) */
    uint32_t k;                 /* 1: the probe nearest the crossing alone; 2..PSEQ_ENV3D_MAX_K: the
                                   bilinear blend of up to four (default 2) */
    double angular_weight_m;    /* unused since the bilinear blend (the unstructured-lumigraph
                                   weights had it); still checked finite and >= 0 */
    double focus_m;             /* > 0: probes read the direction towards P + focus·d; 0: parallel rays */
    double line_tolerance_m;    /* a set within this of its axis is one path (fall back to 1D);
                                   0: a quarter of the mean spacing along the axis, at least 1 mm;
                                   < 0: never fall back */
    pseq_placement_t placement;
    float intensity;            /* radiance multiplier */
    /* A proxy of compact near sources (the "triangulating ... compact
     * sources"): a ray whose line passes within `focus_capture` radii of
     * one, in front of P, is focused at its closest approach to that
     * source's centre instead of at focus_m (spec/environment3d.md §4).
     * Scene frame; copied at open. */
    const pseq_env3d_source_t *sources;
    size_t source_count;        /* ≤ PSEQ_ENV3D_MAX_SOURCES */
    double focus_capture;       /* default 2 */
    int find_sources;           /* with no sources given: triangulate the set's compact sources at open
                                   (pseq_env1d_find_sources over the probes' own positions; default 1) */
} pseq_env3d_config_t;
#define PSEQ_ENV3D_CONFIG { sizeof(pseq_env3d_config_t), 2, 0.05, 0, 0, PSEQ_PLACEMENT_IDENTITY, 1.0f, NULL, 0, 2.0, 1 }

typedef struct pseq_env3d pseq_env3d_t;

/* Open the `which`-th probe-set record (kind 13) of the container at `path`
 * and build its spatial index. PSEQ_ERR_NOT_FOUND without one,
 * PSEQ_ERR_UNSUPPORTED as pseq_env_volume_open, PSEQ_ERR_INVALID_ARGUMENT
 * for a bad configuration. On failure *e is still set (unless memory ran
 * out) so pseq_env3d_message names the problem; close it in every case. */
pseq_result_t pseq_env3d_open(pseq_env3d_t **e, const char *path, uint32_t which, uint32_t flags,
                              const pseq_env3d_config_t *config);
void pseq_env3d_close(pseq_env3d_t **e);
/* The message behind the last error ("" if none). Borrowed. */
const char *pseq_env3d_message(const pseq_env3d_t *e);
/* The set as a volume view (entries, sphere view, pixels). Borrowed. */
const pseq_env_volume_t *pseq_env3d_volume(const pseq_env3d_t *e);
/* 1 when the set lies on one line and lookups are environment1D's
 * reprojected mode (the fallback), else 0. */
int pseq_env3d_is_single_path(const pseq_env3d_t *e);
/* The sources the lookup focuses on (given or found), scene frame; *count
 * of them. Borrowed. */
const pseq_env3d_source_t *pseq_env3d_sources(const pseq_env3d_t *e, size_t *count);

/* environment3D(P, d): radiance arriving at scene point P from scene
 * direction d (non-zero, need not be unit). Thread-safe, allocation-free. */
void pseq_environment3d(const pseq_env3d_t *e, const double P[3], const double d[3], float rgb[3]);
/* n lookups in one call (P, d: n×3 doubles; rgb: n×3 floats), each exactly
 * pseq_environment3d's result: one entry point for callers that cross a
 * language boundary once per batch (the Python package). */
void pseq_environment3d_batch(const pseq_env3d_t *e, size_t n, const double *P, const double *d, float *rgb);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_ENV3D_H */
