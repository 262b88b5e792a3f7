/* env_lightfield.c — environment3D(P, d) over a probe set (record kind 13):
 * the k captured viewpoints nearest the ray's line, found through a ball
 * tree over the probes' positions built at open, blended with
 * unstructured-lumigraph weights; one-line sets fall back to environment1D.
 * Every step is derived in spec/environment3d.md; section numbers below
 * refer to it. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "env_internal.h"
#include "pseq_env3d.h"
#include "pseq_env_light.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"

#define LEAF_SIZE 4
#define STACK_DEPTH 64

typedef struct ball {
    double centre[3];
    double radius;      /* every member's sphere centre lies within it */
    uint32_t first, count; /* members perm[first .. first + count − 1] */
    int32_t child[2];   /* −1 for a leaf */
} ball_t;

struct pseq_env3d {
    pseq_env_volume_t *vol;
    pseq_env1d_t *line;    /* placement transforms, and the lookup of a one-line set */
    pseq_env3d_config_t config;
    int single;
    uint32_t *perm;
    ball_t *balls;
    uint32_t ball_count;
    double cone_rad;       /* largest angle of a camera direction from their mean (§3 bound) */
    pseq_env3d_source_t sources[PSEQ_ENV3D_MAX_SOURCES]; /* volume frame */
    pseq_env3d_source_t scene_sources[PSEQ_ENV3D_MAX_SOURCES];
    size_t source_count;
    char message[512];
};

static pseq_result_t fail(pseq_env3d_t *e, pseq_result_t code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static pseq_result_t fail(pseq_env3d_t *e, pseq_result_t code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(e->message, sizeof e->message, fmt, ap);
    va_end(ap);
    return code;
}

static const double *position(const pseq_env3d_t *e, uint32_t i)
{
    return e->vol->rec.entries[i].position;
}

struct by_axis {
    const pseq_env3d_t *e;
    int axis;
};

static int compare_axis(const void *a, const void *b, void *user)
{
    const struct by_axis *c = user;
    double x = position(c->e, *(const uint32_t *)a)[c->axis], y = position(c->e, *(const uint32_t *)b)[c->axis];
    return (x > y) - (x < y);
}

/* §2: split at the median of the longest side of the members' box. */
static int32_t build(pseq_env3d_t *e, uint32_t first, uint32_t count)
{
    int32_t id = (int32_t)e->ball_count++;
    ball_t *b = &e->balls[id];
    double lo[3] = { INFINITY, INFINITY, INFINITY }, hi[3] = { -INFINITY, -INFINITY, -INFINITY };
    for (uint32_t k = first; k < first + count; k++)
        for (int i = 0; i < 3; i++) {
            lo[i] = fmin(lo[i], position(e, e->perm[k])[i]);
            hi[i] = fmax(hi[i], position(e, e->perm[k])[i]);
        }
    double r2 = 0;
    for (int i = 0; i < 3; i++)
        b->centre[i] = 0.5 * (lo[i] + hi[i]);
    for (uint32_t k = first; k < first + count; k++) {
        const double *p = position(e, e->perm[k]);
        double w[3] = { p[0] - b->centre[0], p[1] - b->centre[1], p[2] - b->centre[2] };
        r2 = fmax(r2, pseq_dot3(w, w));
    }
    b->radius = sqrt(r2) * (1 + 1e-12);
    b->first = first;
    b->count = count;
    b->child[0] = b->child[1] = -1;
    if (count <= LEAF_SIZE)
        return id;
    int axis = 0;
    for (int i = 1; i < 3; i++)
        if (hi[i] - lo[i] > hi[axis] - lo[axis])
            axis = i;
    struct by_axis c = { e, axis };
    qsort_r(e->perm + first, count, sizeof *e->perm, compare_axis, &c);
    uint32_t half = count / 2;
    int32_t left = build(e, first, half), right = build(e, first + half, count - half);
    e->balls[id].child[0] = left; /* e->balls does not move: allocated for 2n */
    e->balls[id].child[1] = right;
    return id;
}

/* §4: is the set one path? Every position within the tolerance of the
 * record's axis and z strictly increasing, so environment1D applies. */
static int one_line(const pseq_env_volume_t *v, double tolerance)
{
    const pseq_volume_t *r = &v->rec;
    uint32_t n = r->count;
    if (tolerance < 0)
        return 0;
    if (tolerance == 0) {
        double spacing = n > 1 ? (v->z[n - 1] - v->z[0]) / (n - 1) : 0;
        tolerance = fmax(1e-3, 0.25 * spacing);
    }
    for (uint32_t k = 0; k < n; k++) {
        if (k > 0 && !(v->z[k] > v->z[k - 1]))
            return 0;
        const double *p = r->entries[k].position;
        double w[3] = { p[0] - r->axis_origin[0], p[1] - r->axis_origin[1], p[2] - r->axis_origin[2] };
        double z = pseq_dot3(w, r->axis_direction);
        if (pseq_dot3(w, w) - z * z > tolerance * tolerance)
            return 0;
    }
    return 1;
}

pseq_result_t pseq_env3d_open(pseq_env3d_t **out, const char *path, uint32_t which, uint32_t flags,
                              const pseq_env3d_config_t *cfg)
{
    if (!out)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_env3d_t *e = calloc(1, sizeof *e);
    *out = e;
    if (!e)
        return PSEQ_ERR_OUT_OF_MEMORY;
    if (!cfg || cfg->size < sizeof *cfg)
        return fail(e, PSEQ_ERR_INVALID_ARGUMENT, "no configuration");
    if (cfg->k < 1 || cfg->k > PSEQ_ENV3D_MAX_K)
        return fail(e, PSEQ_ERR_INVALID_ARGUMENT, "k %u: must be 1..%d", cfg->k, PSEQ_ENV3D_MAX_K);
    if (!(cfg->angular_weight_m >= 0) || !isfinite(cfg->angular_weight_m) || !(cfg->focus_m >= 0) ||
        !isfinite(cfg->focus_m) || !isfinite(cfg->line_tolerance_m))
        return fail(e, PSEQ_ERR_INVALID_ARGUMENT, "angular weight and focus must be finite and >= 0");
    if (cfg->source_count > PSEQ_ENV3D_MAX_SOURCES || (cfg->source_count && !cfg->sources) ||
        !(cfg->focus_capture >= 0) || !isfinite(cfg->focus_capture))
        return fail(e, PSEQ_ERR_INVALID_ARGUMENT, "at most %d sources, and a capture radius >= 0",
                    PSEQ_ENV3D_MAX_SOURCES);
    e->config = *cfg;
    e->config.size = sizeof e->config;
    e->config.sources = NULL;
    pseq_result_t rc = env_volume_open_kind(&e->vol, path, which, flags, PSEQ_KIND_PROBE_SET);
    if (rc)
        return fail(e, rc, "%s", pseq_env_volume_message(e->vol));
    pseq_env1d_config_t lc = PSEQ_ENV1D_CONFIG;
    lc.mode = PSEQ_ENV_REPROJECTED;
    lc.placement = cfg->placement;
    lc.intensity = cfg->intensity;
    char why[256];
    if ((rc = pseq_env1d_create(&e->line, e->vol, &lc, why)))
        return fail(e, rc, "%s", why);
    e->single = one_line(e->vol, cfg->line_tolerance_m);
    const pseq_env3d_source_t *given = cfg->sources;
    size_t given_count = cfg->source_count;
    if (!given_count && cfg->find_sources && !e->single) {
        /* §3.1: triangulated from the probes' own viewpoints; the angular
         * radius seen from the set becomes metres at the mean distance */
        pseq_point_source_t found[PSEQ_ENV3D_MAX_SOURCES];
        size_t nf = 0;
        if ((rc = pseq_env1d_find_sources(e->line, found, PSEQ_ENV3D_MAX_SOURCES, &nf)))
            return fail(e, rc, "%s: finding the probe set's sources: %s", path, pseq_strerror(rc));
        for (size_t k = 0; k < nf; k++) {
            double X[3], mean = 0;
            env1d_to_volume(e->line, found[k].position, NULL, X, NULL);
            for (uint32_t i = 0; i < e->vol->rec.count; i++) {
                const double *c = e->vol->rec.entries[i].position;
                double w[3] = { X[0] - c[0], X[1] - c[1], X[2] - c[2] };
                mean += sqrt(pseq_dot3(w, w)) / e->vol->rec.count;
            }
            memcpy(e->scene_sources[k].position, found[k].position, sizeof found[k].position);
            e->scene_sources[k].radius_m = found[k].radius_rad * mean * cfg->placement.scale;
        }
        given = e->scene_sources;
        given_count = nf;
    }
    for (size_t k = 0; k < given_count; k++) {
        e->scene_sources[k] = given[k];
        pseq_env3d_source_t *src = &e->sources[e->source_count++];
        env1d_to_volume(e->line, given[k].position, NULL, src->position, NULL);
        src->radius_m = given[k].radius_m / cfg->placement.scale;
    }
    const pseq_env_volume_t *v = e->vol;
    uint32_t n = v->rec.count;
    e->cone_rad = 0;
    for (uint32_t k = 0; k < n; k++) {
        double c = pseq_dot3(v->camera[k], v->camera_mean);
        e->cone_rad = fmax(e->cone_rad, acos(c > 1 ? 1 : c < -1 ? -1 : c));
    }
    e->perm = malloc(sizeof *e->perm * n);
    e->balls = malloc(sizeof *e->balls * 2 * (size_t)n);
    if (!e->perm || !e->balls)
        return fail(e, PSEQ_ERR_OUT_OF_MEMORY, "out of memory");
    for (uint32_t k = 0; k < n; k++)
        e->perm[k] = k;
    build(e, 0, n);
    return PSEQ_OK;
}

void pseq_env3d_close(pseq_env3d_t **pe)
{
    if (!pe || !*pe)
        return;
    pseq_env3d_t *e = *pe;
    pseq_env1d_destroy(&e->line);
    pseq_env_volume_close(&e->vol);
    free(e->perm);
    free(e->balls);
    free(e);
    *pe = NULL;
}

const char *pseq_env3d_message(const pseq_env3d_t *e)
{
    return e ? e->message : "out of memory";
}

const pseq_env_volume_t *pseq_env3d_volume(const pseq_env3d_t *e)
{
    return e->vol;
}

const pseq_env3d_source_t *pseq_env3d_sources(const pseq_env3d_t *e, size_t *count)
{
    *count = e->source_count;
    return e->scene_sources;
}

int pseq_env3d_is_single_path(const pseq_env3d_t *e)
{
    return e->single;
}

/* The k + 1 best so far, by penalty ascending (§5 needs the (k+1)-th as
 * the threshold). */
typedef struct best {
    uint32_t n, cap;
    double penalty[PSEQ_ENV3D_MAX_K + 1];
    uint32_t probe[PSEQ_ENV3D_MAX_K + 1];
    double dir[PSEQ_ENV3D_MAX_K + 1][3];
} best_t;

static inline double worst(const best_t *b)
{
    return b->n < b->cap ? INFINITY : b->penalty[b->n - 1];
}

static inline void offer(best_t *b, double penalty, uint32_t probe, const double dir[3])
{
    if (!(penalty < worst(b)))
        return;
    uint32_t i = b->n < b->cap ? b->n++ : b->n - 1;
    while (i > 0 && b->penalty[i - 1] > penalty) {
        b->penalty[i] = b->penalty[i - 1];
        b->probe[i] = b->probe[i - 1];
        memcpy(b->dir[i], b->dir[i - 1], sizeof b->dir[i]);
        i--;
    }
    b->penalty[i] = penalty;
    b->probe[i] = probe;
    memcpy(b->dir[i], dir, sizeof b->dir[i]);
}

/* Squared distance of point X from the line P + u·d (d unit). */
static inline double line_distance2(const double P[3], const double d[3], const double X[3])
{
    double w[3] = { X[0] - P[0], X[1] - P[1], X[2] - P[2] };
    double a = pseq_dot3(w, d), r = pseq_dot3(w, w) - a * a;
    return r > 0 ? r : 0;
}

/* §3: probe i's penalty for the ray (P, d), and the direction it is read in.
 * `shifted`: every camera has one direction, so every viewpoint is its sphere
 * centre plus the same σ·a, and P arrives shifted by −σ·a instead. */
static inline double penalty_of(const pseq_env3d_t *e, uint32_t i, const double P[3], const double d[3],
                                double focus, int shifted, double dir[3])
{
    const pseq_env_volume_t *v = e->vol;
    const double *a = v->camera[i], *c = v->rec.entries[i].position;
    double sigma = shifted ? 0 : env_offset_from_cos(v, pseq_dot3(d, a));
    double V[3] = { c[0] + sigma * a[0], c[1] + sigma * a[1], c[2] + sigma * a[2] };
    double rho2 = line_distance2(P, d, V);
    if (!(focus > 0)) { /* the penalty is ρ alone: ranked by ρ², rooted for the weights */
        memcpy(dir, d, 3 * sizeof *dir);
        return rho2;
    }
    double rho = sqrt(rho2);
    /* read the direction from V towards the focus point Q = P + f·d */
    for (int k = 0; k < 3; k++)
        dir[k] = P[k] + focus * d[k] - V[k];
    if (!(pseq_normalize3(dir) > 0))
        memcpy(dir, d, 3 * sizeof *dir);
    double cosang = pseq_dot3(dir, d);
    return rho + e->config.angular_weight_m * acos(cosang > 1 ? 1 : cosang < -1 ? -1 : cosang);
}

void pseq_environment3d(const pseq_env3d_t *e, const double P[3], const double d[3], float rgb[3])
{
    if (e->single) {
        pseq_environment1d(e->line, P, d, rgb);
        return;
    }
    const pseq_env_volume_t *v = e->vol;
    double pv[3], dv[3];
    env1d_to_volume(e->line, P, d, pv, dv);
    /* §3: no viewpoint lies further than σ_max from its sphere centre, σ
     * growing with the angle between d and the camera direction, which is
     * at most angle(d, mean) + cone. */
    double cm = pseq_dot3(dv, v->camera_mean), sigma_max, qv[3];
    int shifted = v->uniform_camera;
    if (shifted) { /* one camera direction: the search runs on P − σ·a, exactly */
        double sigma = env_offset_from_cos(v, cm);
        for (int k = 0; k < 3; k++)
            qv[k] = pv[k] - sigma * v->camera_mean[k];
        sigma_max = 0;
    } else {
        double theta = acos(cm > 1 ? 1 : cm < -1 ? -1 : cm) + e->cone_rad;
        sigma_max = env_offset_from_cos(v, cos(theta < PSEQ_PI ? theta : PSEQ_PI));
        memcpy(qv, pv, sizeof qv);
    }
    /* §3: the focus, at the closest approach to a source the line passes
     * near in front of P, else the configured one (0: parallel rays) */
    double focus = e->config.focus_m, nearest = INFINITY;
    for (size_t k = 0; k < e->source_count; k++) {
        const pseq_env3d_source_t *src = &e->sources[k];
        double w[3] = { src->position[0] - pv[0], src->position[1] - pv[1], src->position[2] - pv[2] };
        double u = pseq_dot3(w, dv), r2 = pseq_dot3(w, w) - u * u, cap = e->config.focus_capture * src->radius_m;
        if (u > 0 && r2 <= cap * cap && u < nearest)
            nearest = focus = u;
    }
    int squared = !(focus > 0); /* penalties held as ρ² (penalty_of) */
    best_t b;
    b.n = 0;
    b.cap = e->config.k + 1 < v->rec.count ? e->config.k + 1 : v->rec.count;
    int32_t stack[STACK_DEPTH];
    double stack_d2[STACK_DEPTH]; /* each node's squared distance from the line, found when pushed */
    int top = 0;
    stack[top] = 0;
    stack_d2[top++] = line_distance2(qv, dv, e->balls[0].centre);
    while (top > 0) {
        top--;
        const ball_t *n = &e->balls[stack[top]];
        double lower = sqrt(stack_d2[top]) - n->radius - sigma_max, w = worst(&b);
        if (lower > 0 && (squared ? lower * lower >= w : lower >= w))
            continue;
        if (n->child[0] < 0) {
            for (uint32_t k = n->first; k < n->first + n->count; k++) {
                double dir[3];
                uint32_t i = e->perm[k];
                offer(&b, penalty_of(e, i, qv, dv, focus, shifted, dir), i, dir);
            }
            continue;
        }
        /* the nearer child last, so it is searched first */
        const ball_t *l = &e->balls[n->child[0]], *r = &e->balls[n->child[1]];
        double dl = line_distance2(qv, dv, l->centre), dr = line_distance2(qv, dv, r->centre);
        int near_left = dl < dr;
        if (top + 2 > STACK_DEPTH) /* cannot happen for a median-split tree of < 2^60 probes */
            continue;
        stack[top] = near_left ? n->child[1] : n->child[0];
        stack_d2[top++] = near_left ? dr : dl;
        stack[top] = near_left ? n->child[0] : n->child[1];
        stack_d2[top++] = near_left ? dl : dr;
    }
    /* §5: unstructured-lumigraph weights, w_i = (1 − p_i/p_t)/p_i with p_t
     * the (k+1)-th penalty, normalised; a viewpoint on the line takes all. */
    if (squared)
        for (uint32_t j = 0; j < b.n; j++)
            b.penalty[j] = sqrt(b.penalty[j]);
    uint32_t used = b.n > e->config.k ? e->config.k : b.n;
    double threshold = b.n > used ? b.penalty[used] : b.penalty[b.n - 1] * 2 + 1e-6;
    double w[PSEQ_ENV3D_MAX_K], sum = 0;
    const double eps = 1e-9;
    for (uint32_t j = 0; j < used; j++) {
        w[j] = threshold > 0 ? (1 - b.penalty[j] / threshold) / (b.penalty[j] + eps) : 1;
        if (!(w[j] > 0))
            w[j] = 0;
        sum += w[j];
    }
    if (!(sum > 0)) { /* every penalty equal: the first alone */
        w[0] = sum = 1;
        used = 1;
    }
    float s = e->config.intensity / (float)sum, acc[3] = { 0, 0, 0 };
    texel_footprint_t f;
    double u, t;
    if (!(focus > 0)) {
        pseq_mapping_position(v->rec.mapping, dv, &u, &t);
        texel_footprint(v->rec.mapping, v->rec.width, v->rec.height, u, t, &f);
    }
    for (uint32_t j = 0; j < used; j++) {
        if (focus > 0) {
            pseq_mapping_position(v->rec.mapping, b.dir[j], &u, &t);
            texel_footprint(v->rec.mapping, v->rec.width, v->rec.height, u, t, &f);
        }
        float c[3];
        env_fetch2(v, b.probe[j], b.probe[j], 0.0f, &f, (float)w[j] * s, c);
        acc[0] += c[0], acc[1] += c[1], acc[2] += c[2];
    }
    rgb[0] = acc[0], rgb[1] = acc[1], rgb[2] = acc[2];
}

void pseq_environment3d_batch(const pseq_env3d_t *e, size_t n, const double *P, const double *d, float *rgb)
{
    for (size_t i = 0; i < n; i++)
        pseq_environment3d(e, P + 3 * i, d + 3 * i, rgb + 3 * i);
}
