/* env1d.c — environment1D(P, d) in its three modes (paper 5.1, 5.3, 5.4).
 * Every step is derived in spec/environment1d.md; section numbers below
 * refer to it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "depth_proxy.h"
#include "env_internal.h"
#include "env_position.h"
#include "pseq_env_light.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"

struct pseq_env1d {
    const pseq_env_volume_t *v;
    pseq_env1d_config_t config;
    int identity;        /* placement is the identity: skip the transforms */
    double rot[9];       /* R, volume → scene (row-major) */
    double inv_scale;
    uint32_t single;     /* the slice of single mode */
    env_depth_proxy_t *proxy; /* depth mode: estimated at create (depth_proxy.c) */
};

static const char *const mode_names[] = { "single", "nearest", "reprojected", "depth" };

const char *pseq_env_mode_name(int mode)
{
    return mode >= 0 && mode <= PSEQ_ENV_DEPTH ? mode_names[mode] : NULL;
}

pseq_result_t pseq_env_mode_from_name(const char *name, int *mode)
{
    for (int i = 0; i <= PSEQ_ENV_DEPTH; i++)
        if (name && strcmp(name, mode_names[i]) == 0) {
            *mode = i;
            return PSEQ_OK;
        }
    return PSEQ_ERR_UNSUPPORTED;
}

/* Scene → volume frame: x_v = Rᵀ(x − T)/s, d_v = Rᵀ d. */
static inline void to_volume_point(const pseq_env1d_t *e, const double p[3], double out[3])
{
    const double *t = e->config.placement.translate, *m = e->rot;
    double a = p[0] - t[0], b = p[1] - t[1], c = p[2] - t[2];
    out[0] = (m[0] * a + m[3] * b + m[6] * c) * e->inv_scale;
    out[1] = (m[1] * a + m[4] * b + m[7] * c) * e->inv_scale;
    out[2] = (m[2] * a + m[5] * b + m[8] * c) * e->inv_scale;
}

static inline void to_volume_direction(const pseq_env1d_t *e, const double d[3], double out[3])
{
    const double *m = e->rot;
    out[0] = m[0] * d[0] + m[3] * d[1] + m[6] * d[2];
    out[1] = m[1] * d[0] + m[4] * d[1] + m[7] * d[2];
    out[2] = m[2] * d[0] + m[5] * d[1] + m[8] * d[2];
}

static inline void to_scene_point(const pseq_env1d_t *e, const double p[3], double out[3])
{
    const double *t = e->config.placement.translate, *m = e->rot;
    double s = e->config.placement.scale;
    for (int i = 0; i < 3; i++)
        out[i] = t[i] + s * (m[3 * i] * p[0] + m[3 * i + 1] * p[1] + m[3 * i + 2] * p[2]);
}

static double axial(const pseq_env_volume_t *v, const double p[3])
{
    double w[3] = { p[0] - v->rec.axis_origin[0], p[1] - v->rec.axis_origin[1], p[2] - v->rec.axis_origin[2] };
    return pseq_dot3(w, v->rec.axis_direction);
}

pseq_result_t pseq_env1d_create(pseq_env1d_t **out, const pseq_env_volume_t *v, const pseq_env1d_config_t *cfg,
                                char message[256])
{
#define BAD(...) (snprintf(message, 256, __VA_ARGS__), PSEQ_ERR_INVALID_ARGUMENT)
    *out = NULL;
    if (!v || !cfg || cfg->size < sizeof *cfg)
        return BAD("no volume or configuration");
    if (!pseq_env_mode_name(cfg->mode))
        return BAD("unknown mode %d", cfg->mode);
    const double *q = cfg->placement.rotate;
    double qn = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    if (!(fabs(qn - 1) < 1e-6))
        return BAD("placement rotation is not a unit quaternion");
    if (!(cfg->placement.scale > 0) || !isfinite(cfg->placement.scale))
        return BAD("placement scale must be > 0");
    for (int i = 0; i < 3; i++)
        if (!isfinite(cfg->placement.translate[i]))
            return BAD("placement translation is not finite");
    if (!(cfg->intensity >= 0) || !isfinite(cfg->intensity))
        return BAD("intensity must be >= 0");
    if (cfg->mode == PSEQ_ENV_SINGLE && !cfg->probe_by_point && cfg->probe >= v->rec.count)
        return BAD("probe %u out of range: the volume has %u probes (0..%u)", cfg->probe, v->rec.count,
                   v->rec.count - 1);
    pseq_env1d_t *e = calloc(1, sizeof *e);
    if (!e) {
        snprintf(message, 256, "out of memory");
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    e->v = v;
    e->config = *cfg;
    e->config.size = sizeof e->config;
    double qq[4] = { q[0], q[1], q[2], q[3] };
    pseq_quat_normalize(qq);
    pseq_quat_to_matrix(qq, e->rot);
    e->inv_scale = 1 / cfg->placement.scale;
    e->identity = qq[0] == 1 && cfg->placement.scale == 1 && cfg->placement.translate[0] == 0 &&
                  cfg->placement.translate[1] == 0 && cfg->placement.translate[2] == 0;
    e->single = cfg->probe;
    if (cfg->mode == PSEQ_ENV_SINGLE && cfg->probe_by_point) {
        double pv[3];
        to_volume_point(e, cfg->point, pv);
        e->single = env_nearest(v, axial(v, pv));
    }
    if (cfg->mode == PSEQ_ENV_DEPTH) {
        pseq_result_t rc = env_depth_proxy_build(v, 0, &e->proxy);
        if (rc) {
            snprintf(message, 256, "cannot estimate the depth proxy: %s", pseq_strerror(rc));
            free(e);
            return rc;
        }
        /* compact sources: the sweep cannot place a lamp seen through slats
         * (depth-proxy.md §2.3); their triangulation can */
        pseq_point_source_t src[PSEQ_LIGHT_MAX_SOURCES];
        size_t found = 0;
        if (pseq_env1d_find_sources(e, src, PSEQ_LIGHT_MAX_SOURCES, &found) == PSEQ_OK)
            for (size_t i = 0; i < found; i++) {
                double X[3];
                to_volume_point(e, src[i].position, X);
                env_depth_proxy_add_source(e->proxy, v, X, src[i].radius_rad);
            }
    }
    *out = e;
    return PSEQ_OK;
#undef BAD
}

void pseq_env1d_destroy(pseq_env1d_t **e)
{
    if (e && *e) {
        env_depth_proxy_free(&(*e)->proxy);
        free(*e);
        *e = NULL;
    }
}

const pseq_env1d_config_t *pseq_env1d_config(const pseq_env1d_t *e)
{
    return &e->config;
}

const pseq_env_volume_t *pseq_env1d_volume(const pseq_env1d_t *e)
{
    return e->v;
}

double pseq_ray_axis_projection(const double origin[3], const double axis[3], const double P[3], const double d[3])
{
    /* Eq. 5 with the axis as z: q(u) = P + u·d, minimise |q(u)_⊥|². With
     * w = P − O, the perpendicular parts w⊥ = w − (w·e)e, d⊥ = d − (d·e)e give
     * u* = −(w⊥·d⊥)/|d⊥|² and z_proj = w·e + u*·(d·e) (§4). */
    double w[3] = { P[0] - origin[0], P[1] - origin[1], P[2] - origin[2] };
    double wz = pseq_dot3(w, axis), dz = pseq_dot3(d, axis);
    double wp[3] = { w[0] - wz * axis[0], w[1] - wz * axis[1], w[2] - wz * axis[2] };
    double dp[3] = { d[0] - dz * axis[0], d[1] - dz * axis[1], d[2] - dz * axis[2] };
    double dd = pseq_dot3(dp, dp);
    if (!(dd > 1e-18))
        return wz; /* parallel to the axis */
    return wz - pseq_dot3(wp, dp) / dd * dz;
}

/* §4–§5: the slices (k0, k1, weight t of k1) whose virtual viewpoints for
 * direction d bracket z_proj. With one camera direction a for every probe the
 * viewpoint of slice k is at z_k + σ(d)·(a·e), so the slice position sought is
 * z_proj − σ·(a·e). Otherwise f(k) = z_k + σ_k(d)·(a_k·e) is searched
 * locally from that first guess. */
static void reprojected_bracket(const pseq_env_volume_t *v, double zproj, const double d[3], uint32_t *k0,
                                uint32_t *k1, float *t)
{
    double sigma = env_offset_from_cos(v, pseq_dot3(d, v->camera_mean));
    env_bracket(v, zproj - sigma * v->camera_mean_axial, k0, k1, t);
    if (v->uniform_camera || v->rec.count < 2)
        return;
    uint32_t n = v->rec.count, lo = *k0 < n - 1 ? *k0 : n - 2;
    double f0 = 0, f1 = 0;
    for (int step = 0; step < 64; step++) {
        f0 = v->z[lo] + env_offset_from_cos(v, pseq_dot3(d, v->camera[lo])) * v->camera_axial[lo];
        f1 = v->z[lo + 1] + env_offset_from_cos(v, pseq_dot3(d, v->camera[lo + 1])) * v->camera_axial[lo + 1];
        if (zproj < f0 && lo > 0)
            lo--;
        else if (zproj > f1 && lo + 2 < n)
            lo++;
        else
            break;
    }
    if (zproj <= f0 && lo == 0) {
        *k0 = *k1 = 0;
        *t = 0;
    } else if (zproj >= f1 && lo + 2 == n) {
        *k0 = *k1 = n - 1;
        *t = 0;
    } else {
        double tt = f1 > f0 ? (zproj - f0) / (f1 - f0) : 0.5;
        *k0 = lo;
        *k1 = lo + 1;
        *t = (float)(tt < 0 ? 0 : tt > 1 ? 1 : tt);
    }
}

void pseq_environment1d(const pseq_env1d_t *e, const double P[3], const double d[3], float rgb[3])
{
    const pseq_env_volume_t *v = e->v;
    double pv[3], dv[3];
    if (e->identity) {
        memcpy(pv, P, sizeof pv);
        memcpy(dv, d, sizeof dv);
    } else {
        to_volume_point(e, P, pv);
        to_volume_direction(e, d, dv);
    }
    pseq_normalize3(dv);
    if (e->config.mode == PSEQ_ENV_DEPTH) { /* the ray (A, u) of the data that sees Q (depth-proxy.md §3) */
        double A[3], uu[3];
        env_depth_ray(e->proxy, v->rec.axis_origin, v->rec.axis_direction, pv, dv, A, uu);
        memcpy(pv, A, sizeof pv);
        memcpy(dv, uu, sizeof dv);
    }
    double u, w;
    texel_footprint_t f;
    env_position(v->rec.mapping, dv, &u, &w);
    texel_footprint(v->rec.mapping, v->rec.width, v->rec.height, u, w, &f);
    float s = e->config.intensity;
    uint32_t k0, k1;
    float t = 0;
    switch (e->config.mode) {
    case PSEQ_ENV_SINGLE:
        k0 = k1 = e->single;
        break;
    case PSEQ_ENV_NEAREST: /* the probe nearest P's projection on the axis */
        k0 = k1 = env_nearest(v, axial(v, pv));
        break;
    default: /* trilinear: bilinear in each slice, linear in z (5.4) */
        reprojected_bracket(v, pseq_ray_axis_projection(v->rec.axis_origin, v->rec.axis_direction, pv, dv), dv,
                            &k0, &k1, &t);
        break;
    }
    env_fetch2(v, k0, k1, t, &f, s, rgb);
}

double pseq_env1d_proxy_distance(const pseq_env1d_t *e, const double P[3], const double d[3])
{
    if (e->config.mode != PSEQ_ENV_DEPTH)
        return INFINITY;
    double pv[3], dv[3], A[3], u[3];
    to_volume_point(e, P, pv);
    to_volume_direction(e, d, dv);
    if (!(pseq_normalize3(dv) > 0))
        return INFINITY;
    double t = env_depth_ray(e->proxy, e->v->rec.axis_origin, e->v->rec.axis_direction, pv, dv, A, u);
    return t * e->config.placement.scale; /* along the unit direction, volume → scene */
}

uint32_t pseq_env1d_probe_at(const pseq_env1d_t *e, const double P[3])
{
    if (e->config.mode == PSEQ_ENV_SINGLE)
        return e->single;
    double pv[3];
    to_volume_point(e, P, pv);
    return env_nearest(e->v, axial(e->v, pv));
}

void pseq_env1d_axis(const pseq_env1d_t *e, double origin[3], double direction[3], double *z_first,
                     double *z_last)
{
    const pseq_volume_t *r = &e->v->rec;
    to_scene_point(e, r->axis_origin, origin);
    const double *m = e->rot;
    for (int i = 0; i < 3; i++)
        direction[i] = m[3 * i] * r->axis_direction[0] + m[3 * i + 1] * r->axis_direction[1] +
                       m[3 * i + 2] * r->axis_direction[2];
    pseq_normalize3(direction);
    double s = e->config.placement.scale;
    if (z_first)
        *z_first = s * e->v->z[0];
    if (z_last)
        *z_last = s * e->v->z[r->count - 1];
}

/* The axis point of a slice's virtual viewpoint for the ray towards X: its
 * position plus the offset of that ray (iterated once, as σ depends on the
 * direction it gives). Volume frame. */
static double slice_viewpoint(const pseq_env_volume_t *v, double z_slice, const double X[3])
{
    double vp = z_slice;
    for (int it = 0; it < 2; it++) {
        double A[3], u[3];
        for (int i = 0; i < 3; i++)
            A[i] = v->rec.axis_origin[i] + vp * v->rec.axis_direction[i];
        for (int i = 0; i < 3; i++)
            u[i] = X[i] - A[i];
        if (!(pseq_normalize3(u) > 0))
            break;
        vp = z_slice + env_offset_from_cos(v, pseq_dot3(u, v->camera_mean)) * v->camera_mean_axial;
    }
    return vp;
}

/* g(a) = z_proj(P, dir(X − A(a))) − a: zero where the ray from P parallel to
 * the line A(a)→X passes closest to the axis at A(a) itself. */
static double fixed_point_gap(const pseq_env_volume_t *v, const double P[3], const double X[3], double a)
{
    double u[3];
    for (int i = 0; i < 3; i++)
        u[i] = X[i] - (v->rec.axis_origin[i] + a * v->rec.axis_direction[i]);
    if (!(pseq_normalize3(u) > 0))
        return 0;
    return pseq_ray_axis_projection(v->rec.axis_origin, v->rec.axis_direction, P, u) - a;
}

int env1d_depth_ray(const pseq_env1d_t *e, const double pv[3], const double dv[3], double A[3], double u[3])
{
    if (e->config.mode != PSEQ_ENV_DEPTH)
        return 0;
    env_depth_ray(e->proxy, e->v->rec.axis_origin, e->v->rec.axis_direction, pv, dv, A, u);
    return 1;
}

void pseq_env1d_apparent_viewpoint(const pseq_env1d_t *e, const double P[3], const double X[3], double V[3])
{
    const pseq_env_volume_t *v = e->v;
    double pv[3], xv[3];
    to_volume_point(e, P, pv);
    to_volume_point(e, X, xv);
    if (e->config.mode == PSEQ_ENV_DEPTH) {
        /* where the proxy holds the source (depth-proxy.md §2.3) the depth
         * lookup shows it from P where it is: V = P. Otherwise as reprojected. */
        double d0[3] = { xv[0] - pv[0], xv[1] - pv[1], xv[2] - pv[2] }, A[3], u[3];
        if (pseq_normalize3(d0) > 0) {
            env_depth_ray(e->proxy, v->rec.axis_origin, v->rec.axis_direction, pv, d0, A, u);
            double w[3] = { xv[0] - A[0], xv[1] - A[1], xv[2] - A[2] };
            if (pseq_normalize3(w) > 0 && pseq_dot3(w, u) > cos(1e-3)) {
                memcpy(V, P, 3 * sizeof *V);
                return;
            }
        }
    }
    uint32_t n = v->rec.count;
    double a;
    if (e->config.mode == PSEQ_ENV_SINGLE) {
        a = slice_viewpoint(v, v->z[e->single], xv);
    } else if (e->config.mode == PSEQ_ENV_NEAREST) {
        a = slice_viewpoint(v, v->z[env_nearest(v, axial(v, pv))], xv);
    } else {
        /* Newton on g from P's own axial position, with a secant slope */
        double span = v->z[n - 1] - v->z[0] + 1e-3, h = 1e-4 * span;
        a = axial(v, pv);
        double g = fixed_point_gap(v, pv, xv, a);
        for (int it = 0; it < 12 && fabs(g) > 1e-7 * span; it++) {
            double slope = (fixed_point_gap(v, pv, xv, a + h) - g) / h;
            double step = slope != 0 ? -g / slope : -g;
            if (!isfinite(step))
                break;
            if (fabs(step) > 0.25 * span) /* damp jumps far along the axis */
                step = copysign(0.25 * span, step);
            a += step;
            g = fixed_point_gap(v, pv, xv, a);
        }
        /* the slice that viewpoint needs, clamped as the lookup clamps */
        double u[3];
        for (int i = 0; i < 3; i++)
            u[i] = xv[i] - (v->rec.axis_origin[i] + a * v->rec.axis_direction[i]);
        pseq_normalize3(u);
        double zs = a - env_offset_from_cos(v, pseq_dot3(u, v->camera_mean)) * v->camera_mean_axial;
        if (zs < v->z[0])
            a = slice_viewpoint(v, v->z[0], xv);
        else if (zs > v->z[n - 1])
            a = slice_viewpoint(v, v->z[n - 1], xv);
    }
    double av[3];
    for (int i = 0; i < 3; i++)
        av[i] = v->rec.axis_origin[i] + a * v->rec.axis_direction[i];
    to_scene_point(e, av, V);
}

void env1d_to_volume(const pseq_env1d_t *e, const double P[3], const double d[3], double pv[3], double dv[3])
{
    if (P)
        to_volume_point(e, P, pv);
    if (d) {
        to_volume_direction(e, d, dv);
        pseq_normalize3(dv);
    }
}

void env1d_frame(const pseq_env1d_t *e, const double **rot, const double **translate, double *inv_scale)
{
    *rot = e->rot;
    *translate = e->config.placement.translate;
    *inv_scale = e->inv_scale;
}

void env1d_direction_to_scene(const pseq_env1d_t *e, const double dv[3], double ds[3])
{
    const double *m = e->rot;
    for (int i = 0; i < 3; i++)
        ds[i] = m[3 * i] * dv[0] + m[3 * i + 1] * dv[1] + m[3 * i + 2] * dv[2];
}

void env1d_slices(const pseq_env1d_t *e, const double pv[3], const double dv[3], uint32_t *k0, uint32_t *k1, float *t)
{
    const pseq_env_volume_t *v = e->v;
    *t = 0;
    switch (e->config.mode) {
    case PSEQ_ENV_SINGLE:
        *k0 = *k1 = e->single;
        break;
    case PSEQ_ENV_NEAREST:
        *k0 = *k1 = env_nearest(v, axial(v, pv));
        break;
    default:
        reprojected_bracket(v, pseq_ray_axis_projection(v->rec.axis_origin, v->rec.axis_direction, pv, dv), dv, k0,
                            k1, t);
        break;
    }
}
