/* depth_proxy.h — a per-direction depth proxy of a probe volume, estimated
 * from parallax along the path (spec/depth-proxy.md §2), and the ray it
 * gives the `depth` mode of environment1D (§3). Private to render/. */
#ifndef PSEQ_RENDER_DEPTH_PROXY_H
#define PSEQ_RENDER_DEPTH_PROXY_H

#include <stdint.h>

#include "pseq.h"
#include "pseq_env.h"

/* A cell whose depth the probes do not support (a source's image behind an
 * occluder no bars explain, spec/depth-proxy.md §2.4 step 6): the lookup
 * is reprojected's there. */
#define ENV_DEPTH_UNSUPPORTED (-2.0f)

/* Inverse depths λ = 1/r (1/metres; 0: far; −1: unknown; −2: unsupported) on a coarse map in
 * the volume's own mapping at `count` positions along the axis. */
typedef struct env_depth_proxy {
    uint32_t count;  /* proxy slices */
    uint32_t width, height;
    uint32_t mapping;
    double *z;       /* [count] axial positions of the proxy slices (metres) */
    float *inverse;  /* [count][height][width] λ */
    uint32_t sources; /* compact sources (§2.3): centre and radius, metres */
    double source[8][4];
    /* §2.4: the occluder layer in front of each source, where one was
     * found: the direction of its bars (unit, across the source's line of
     * sight); the lamp's visibility is constant on the planes through the
     * source that contain it */
    int has_bars[8];
    double bars[8][3];
    double bars_fit[8]; /* the fit's correlation (−2: none tried) */
    /* the path saw the source's light vary (an occluder, §2.4 step 1); with
     * no bars fitted, P's visibility of it is unknown: the source's cells are
     * unsupported and its rays are reprojected's (§2.4 step 6) */
    int occluded[8];
    double eps;       /* luminance floor of the log costs (§2.2) */
} env_depth_proxy_t;

/* Estimate the proxy of volume v by a plane sweep over inverse depth
 * (§2), with `threads` threads (0: all processors). */
pseq_result_t env_depth_proxy_build(const pseq_env_volume_t *v, int threads, env_depth_proxy_t **out);
void env_depth_proxy_free(env_depth_proxy_t **p);

/* §2.3: a compact source triangulated at X (volume frame) with angular
 * radius `radius` sets the cells its image covers, in every proxy slice,
 * to its own inverse distance. */
void env_depth_proxy_add_source(env_depth_proxy_t *p, const pseq_env_volume_t *v, const double X[3], double radius);

/* §1: the axis point from which slice k saw direction u (unit): its
 * virtual viewpoint (environment1d.md §3), taken on the axis. */
void env_depth_viewpoint(const pseq_env_volume_t *v, uint32_t k, const double u[3], double V[3]);

/* §2.4: fit the bar direction of an occluder in front of source i (called
 * by env_depth_proxy_add_source for the source it adds) from the probes: its visibility along the path against
 * the light the proxy's surfaces show. Sets has_bars[i] when it fits. */
void env_depth_fit_bars(env_depth_proxy_t *p, const pseq_env_volume_t *v, uint32_t i);

/* §3 step 2: the axis position whose view of source i shares its visibility
 * with P (on the plane through P and the source containing the bars), or
 * NAN when source i has no bars or the plane misses the path. */
double env_depth_bars_axial(const env_depth_proxy_t *p, uint32_t i, const double origin[3], const double axis[3],
                            const double P[3]);

/* λ at axial position z for direction u (unit, volume frame): bilinear in
 * direction, linear in z between proxy slices, clamped at the ends. */
double env_depth_proxy_inverse(const env_depth_proxy_t *p, double z, const double u[3]);

/* §3: the ray of the volume's data that stands for the query ray (P, d)
 * (volume frame, d unit): the axis point A = A(z_proj) and the direction
 * from A to the point Q where P + t·d meets the proxy surface. Returns the
 * distance t from P to Q (INFINITY where the proxy is far: then A is A(z_proj)
 * and the direction d itself). For a ray at a source with bars (§2.4), A is
 * the axis point on P's shadow plane instead (§3 step 2). */
double env_depth_ray(const env_depth_proxy_t *p, const double origin[3], const double axis[3],
                     const double P[3], const double d[3], double A[3], double u[3]);

#endif /* PSEQ_RENDER_DEPTH_PROXY_H */
