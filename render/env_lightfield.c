/* env_lightfield.c — environment3D(P, d) over a probe set (record kind 13):
 * the ray's line crosses the capture plane (the probes' principal plane) at
 * X; the nearest probe to X in each quadrant about it, found through a k-d
 * tree built at open, is blended bilinearly (along the passes on each side
 * of X, then across them), each probe read along d or, near a triangulated
 * compact source, towards the line's closest approach to it. One-line sets
 * fall back to environment1D. Every step is derived in
 * spec/environment3d.md; section numbers below refer to it. */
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

#define LEAF_SIZE 16
#define STACK_DEPTH 64

typedef struct node {
    double lo[2], hi[2]; /* the box of its members' (s, t) */
    uint32_t first, count; /* members perm[first .. first + count − 1] */
    int32_t child[2];   /* −1 for a leaf */
} node_t;

struct pseq_env3d {
    pseq_env_volume_t *vol;
    pseq_env1d_t *line;    /* placement transforms, and the lookup of a one-line set */
    pseq_env3d_config_t config;
    int single;
    uint32_t *perm;
    node_t *nodes;
    uint32_t node_count;
    double centroid[3];    /* §2: the capture plane: through the centroid of the sphere centres, */
    double axis_s[3];      /* spanned by the record's principal axis (s) */
    double axis_t[3];      /* and the widest direction across it (t), */
    double normal[3];      /* normal s × t */
    double (*st)[3];       /* [count] each centre's (s, t, 0) in that plane: what the tree indexes */
    double lo[2], hi[2];   /* the box of the (s, t) */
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
    return e->st[i];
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

/* §2: a k-d tree over the (s, t): each node the box of its members, split
 * at the median of the box's longer side. */
static int32_t build(pseq_env3d_t *e, uint32_t first, uint32_t count)
{
    int32_t id = (int32_t)e->node_count++;
    node_t *b = &e->nodes[id];
    double lo[2] = { INFINITY, INFINITY }, hi[2] = { -INFINITY, -INFINITY };
    for (uint32_t k = first; k < first + count; k++)
        for (int i = 0; i < 2; i++) {
            lo[i] = fmin(lo[i], position(e, e->perm[k])[i]);
            hi[i] = fmax(hi[i], position(e, e->perm[k])[i]);
        }
    memcpy(b->lo, lo, sizeof lo);
    memcpy(b->hi, hi, sizeof hi);
    b->first = first;
    b->count = count;
    b->child[0] = b->child[1] = -1;
    if (count <= LEAF_SIZE)
        return id;
    struct by_axis c = { e, hi[1] - lo[1] > hi[0] - lo[0] };
    qsort_r(e->perm + first, count, sizeof *e->perm, compare_axis, &c);
    uint32_t half = count / 2;
    int32_t left = build(e, first, half), right = build(e, first + half, count - half);
    e->nodes[id].child[0] = left; /* e->nodes does not move: allocated for 2n */
    e->nodes[id].child[1] = right;
    return id;
}

/* §6: is the set one path? Every position within the tolerance of the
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

/* §2: the plane the lookups cross. s is the record's principal axis; t the
 * principal direction of the centres' spread across it, in closed form from
 * their 2×2 covariance in any basis (p, q) perpendicular to s:
 * angle ½·atan2(2·C_pq, C_pp − C_qq). */
static pseq_result_t capture_plane(pseq_env3d_t *e)
{
    const pseq_volume_t *r = &e->vol->rec;
    uint32_t n = r->count;
    memset(e->centroid, 0, sizeof e->centroid);
    for (uint32_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++)
            e->centroid[k] += r->entries[i].position[k] / n;
    memcpy(e->axis_s, r->axis_direction, sizeof e->axis_s);
    pseq_normalize3(e->axis_s);
    /* p: the world axis least along s, made perpendicular to it; q = s × p */
    int m = 0;
    for (int k = 1; k < 3; k++)
        if (fabs(e->axis_s[k]) < fabs(e->axis_s[m]))
            m = k;
    double p[3] = { 0, 0, 0 }, q[3];
    p[m] = 1;
    double ps = pseq_dot3(p, e->axis_s);
    for (int k = 0; k < 3; k++)
        p[k] -= ps * e->axis_s[k];
    pseq_normalize3(p);
    pseq_cross3(e->axis_s, p, q);
    double cpp = 0, cqq = 0, cpq = 0;
    for (uint32_t i = 0; i < n; i++) {
        const double *c = r->entries[i].position;
        double w[3] = { c[0] - e->centroid[0], c[1] - e->centroid[1], c[2] - e->centroid[2] };
        double a = pseq_dot3(w, p), b = pseq_dot3(w, q);
        cpp += a * a, cqq += b * b, cpq += a * b;
    }
    double angle = 0.5 * atan2(2 * cpq, cpp - cqq);
    for (int k = 0; k < 3; k++)
        e->axis_t[k] = cos(angle) * p[k] + sin(angle) * q[k];
    pseq_normalize3(e->axis_t);
    pseq_cross3(e->axis_s, e->axis_t, e->normal);
    pseq_normalize3(e->normal);
    e->st = malloc(sizeof *e->st * n);
    if (!e->st)
        return PSEQ_ERR_OUT_OF_MEMORY;
    for (uint32_t i = 0; i < n; i++) {
        const double *c = r->entries[i].position;
        double w[3] = { c[0] - e->centroid[0], c[1] - e->centroid[1], c[2] - e->centroid[2] };
        e->st[i][0] = pseq_dot3(w, e->axis_s);
        e->st[i][1] = pseq_dot3(w, e->axis_t);
        e->st[i][2] = 0;
    }
    e->lo[0] = e->lo[1] = INFINITY, e->hi[0] = e->hi[1] = -INFINITY;
    for (uint32_t i = 0; i < n; i++)
        for (int k = 0; k < 2; k++)
            e->lo[k] = fmin(e->lo[k], e->st[i][k]), e->hi[k] = fmax(e->hi[k], e->st[i][k]);
    return PSEQ_OK;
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
        /* §4.1: triangulated from the probes' own viewpoints; the angular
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
    if ((rc = capture_plane(e)))
        return fail(e, rc, "out of memory");
    e->perm = malloc(sizeof *e->perm * n);
    e->nodes = malloc(sizeof *e->nodes * 2 * (size_t)n);
    if (!e->perm || !e->nodes)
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
    free(e->nodes);
    free(e->st);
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

/* Squared distance of point X from the line P + u·d (d unit). */
static inline double line_distance2(const double P[3], const double d[3], const double X[3])
{
    double w[3] = { X[0] - P[0], X[1] - P[1], X[2] - P[2] };
    double a = pseq_dot3(w, d), r = pseq_dot3(w, w) - a * a;
    return r > 0 ? r : 0;
}

/* §3: the nearest probe to the crossing point X in each quadrant about it,
 * in the capture plane's (s, t) coordinates: quadrant q = [s_i > s_X] +
 * 2·[t_i > t_X]. A node is searched only while the part of its box in some
 * quadrant is nearer than that quadrant's best; the nearer child first. */
static void quadrant_nearest(const pseq_env3d_t *e, double xs, double xt, uint32_t probe[4], double best[4])
{
    for (int q = 0; q < 4; q++)
        best[q] = INFINITY, probe[q] = UINT32_MAX;
    int32_t stack[STACK_DEPTH];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const node_t *n = &e->nodes[stack[--top]];
        /* squared distances from X to the box's parts below and above it in
         * s and in t (INFINITY: the box has no such part) */
        double s0 = xs - n->hi[0], s1 = n->lo[0] - xs, t0 = xt - n->hi[1], t1 = n->lo[1] - xt;
        s0 = n->lo[0] > xs ? INFINITY : s0 > 0 ? s0 * s0 : 0;
        s1 = !(n->hi[0] > xs) ? INFINITY : s1 > 0 ? s1 * s1 : 0;
        t0 = n->lo[1] > xt ? INFINITY : t0 > 0 ? t0 * t0 : 0;
        t1 = !(n->hi[1] > xt) ? INFINITY : t1 > 0 ? t1 * t1 : 0;
        if (!(s0 + t0 < best[0] || s1 + t0 < best[1] || s0 + t1 < best[2] || s1 + t1 < best[3]))
            continue;
        if (n->child[0] < 0) {
            for (uint32_t k = n->first; k < n->first + n->count; k++) {
                uint32_t i = e->perm[k];
                double a = e->st[i][0] - xs, b = e->st[i][1] - xt, d2 = a * a + b * b;
                int q = (a > 0) + 2 * (b > 0);
                if (d2 < best[q])
                    best[q] = d2, probe[q] = i;
            }
            continue;
        }
        if (top + 2 > STACK_DEPTH) /* cannot happen for a median-split tree of < 2^60 probes */
            continue;
        const node_t *l = &e->nodes[n->child[0]], *r = &e->nodes[n->child[1]];
        /* the child whose box X is nearer is pushed last, so searched first */
        double dl = fmax(fmax(l->lo[0] - xs, xs - l->hi[0]), 0) + fmax(fmax(l->lo[1] - xt, xt - l->hi[1]), 0);
        double dr = fmax(fmax(r->lo[0] - xs, xs - r->hi[0]), 0) + fmax(fmax(r->lo[1] - xt, xt - r->hi[1]), 0);
        int left_first = dl <= dr;
        stack[top++] = left_first ? n->child[1] : n->child[0];
        stack[top++] = left_first ? n->child[0] : n->child[1];
    }
}

/* §5: one side of X (quadrants lo and hi along s): linear along s between
 * its two probes, or the one there is. Returns 0 when the side is empty;
 * else the probes, the weight tau of the second, and the side's t at X. */
static int side_sample(const pseq_env3d_t *e, const uint32_t probe[4], int lo, int hi, double xs, uint32_t *a,
                       uint32_t *b, double *tau, double *t_side)
{
    uint32_t pa = probe[lo], pb = probe[hi];
    if (pa == UINT32_MAX && pb == UINT32_MAX)
        return 0;
    if (pa == UINT32_MAX || pb == UINT32_MAX) {
        *a = *b = pa == UINT32_MAX ? pb : pa;
        *tau = 0;
        *t_side = e->st[*a][1];
        return 1;
    }
    double sa = e->st[pa][0], sb = e->st[pb][0], f = sb > sa ? (xs - sa) / (sb - sa) : 0;
    f = f < 0 ? 0 : f > 1 ? 1 : f;
    *a = pa, *b = pb, *tau = f;
    *t_side = e->st[pa][1] + f * (e->st[pb][1] - e->st[pa][1]);
    return 1;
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
    /* §3: the viewpoints are the sphere centres moved by σ along the camera
     * (exactly the same σ·a for all when the cameras share a direction):
     * the ray's line, moved back by σ·a, meets the plane of the centres at X */
    double sigma = env_offset_from_cos(v, pseq_dot3(dv, v->camera_mean)), qv[3];
    for (int k = 0; k < 3; k++)
        qv[k] = pv[k] - sigma * v->camera_mean[k];
    double w0[3] = { e->centroid[0] - qv[0], e->centroid[1] - qv[1], e->centroid[2] - qv[2] };
    double dn = pseq_dot3(dv, e->normal);
    /* a ray in the plane: its point nearest the centroid (§3) */
    double u = fabs(dn) > 1e-9 ? pseq_dot3(w0, e->normal) / dn : pseq_dot3(w0, dv);
    double X[3] = { qv[0] + u * dv[0] - e->centroid[0], qv[1] + u * dv[1] - e->centroid[1],
                    qv[2] + u * dv[2] - e->centroid[2] };
    double xs = pseq_dot3(X, e->axis_s), xt = pseq_dot3(X, e->axis_t);
    /* §3: a crossing outside the captured area reads its edge, as
     * environment1D clamps to the path's ends (and keeps the search local) */
    xs = xs < e->lo[0] ? e->lo[0] : xs > e->hi[0] ? e->hi[0] : xs;
    xt = xt < e->lo[1] ? e->lo[1] : xt > e->hi[1] ? e->hi[1] : xt;
    uint32_t probe[4], pick[4];
    int side[4];
    double best[4], pw[4];
    quadrant_nearest(e, xs, xt, probe, best);
    uint32_t used = 0;
    if (e->config.k < 2) { /* k = 1: the nearest probe alone */
        int q = 0;
        for (int j = 1; j < 4; j++)
            if (best[j] < best[q])
                q = j;
        if (probe[q] != UINT32_MAX) /* none only for a NaN ray: black */
            pick[0] = probe[q], pw[0] = 1, side[0] = 0, used = 1;
    } else { /* §5: bilinear, along s on each side of X, then across t */
        uint32_t a0, b0, a1, b1;
        double tau0, tau1, t0, t1;
        int lo = side_sample(e, probe, 0, 1, xs, &a0, &b0, &tau0, &t0);
        int hi = side_sample(e, probe, 2, 3, xs, &a1, &b1, &tau1, &t1);
        double up = !lo ? 1 : !hi ? 0 : (xt - t0) / (t1 - t0);
        up = up < 0 ? 0 : up > 1 ? 1 : up;
        uint32_t cand[4] = { a0, b0, a1, b1 };
        double cw[4] = { (1 - up) * (1 - tau0), (1 - up) * tau0, up * (1 - tau1), up * tau1 };
        for (int j = lo ? 0 : 2; j < (hi ? 4 : 2); j++)
            if (cw[j] > 0) /* only the probes that count are read */
                side[used] = j >> 1, pick[used] = cand[j], pw[used++] = cw[j];
    }
    /* the parallel footprint is known now: start every probe's texels on
     * their way from memory while the focus is worked out (the lookup is
     * bound by these loads, one slice per probe) */
    texel_footprint_t parallel, f;
    {
        double tu, tv;
        pseq_mapping_position(v->rec.mapping, dv, &tu, &tv);
        texel_footprint(v->rec.mapping, v->rec.width, v->rec.height, tu, tv, &parallel);
        size_t texel = v->slice_bytes / v->slice_texels;
        for (uint32_t j = 0; j < used; j++) {
            const unsigned char *b = v->pixels + (size_t)pick[j] * v->slice_bytes;
            __builtin_prefetch(b + parallel.index[0] * texel);
            __builtin_prefetch(b + parallel.index[3] * texel);
        }
    }
    /* each blended probe's viewpoint V = c + σ(d)·a, and the farthest one's
     * distance from the line */
    double V[4][3], reach2 = 0;
    for (uint32_t j = 0; j < used; j++) {
        const double *a = v->camera[pick[j]], *c = v->rec.entries[pick[j]].position;
        double sj = v->uniform_camera ? sigma : env_offset_from_cos(v, pseq_dot3(dv, a));
        for (int k = 0; k < 3; k++)
            V[j][k] = c[k] + sj * a[k];
        reach2 = fmax(reach2, line_distance2(pv, dv, V[j]));
    }
    /* §4: the focus, at the closest approach to a source the line passes
     * near (within focus_capture radii) in front of P, else the configured
     * one (0: parallel rays). A viewpoint whose own parallel ray would pass
     * near a source the line misses is focused too, on the line's closest
     * approach to it: read parallel it would see the source where the ray
     * does not (a ghost of it across the passes). */
    double focus = e->config.focus_m, nearest = INFINITY, pfocus[4] = { -1, -1, -1, -1 };
    double reach = sqrt(reach2);
    for (size_t k = 0; k < e->source_count; k++) {
        const pseq_env3d_source_t *src = &e->sources[k];
        double w[3] = { src->position[0] - pv[0], src->position[1] - pv[1], src->position[2] - pv[2] };
        double a = pseq_dot3(w, dv), r2 = pseq_dot3(w, w) - a * a;
        double cap = e->config.focus_capture * src->radius_m;
        if (!(a > 0))
            continue;
        if (r2 <= cap * cap && a < nearest)
            nearest = focus = a;
        if (r2 > (cap + reach) * (cap + reach)) /* no viewpoint's parallel ray comes nearer */
            continue;
        for (uint32_t j = 0; j < used; j++)
            if (line_distance2(V[j], dv, src->position) <= cap * cap && (pfocus[j] < 0 || a < pfocus[j]))
                pfocus[j] = a;
    }
    float s = e->config.intensity, acc[3] = { 0, 0, 0 };
    for (uint32_t j = 0; j < used; j++) {
        double fj = nearest < INFINITY ? focus : pfocus[j] > 0 ? pfocus[j] : focus;
        double tu, tv;
        float c[3];
        if (fj > 0) {
            /* read the direction from this probe's own viewpoint towards
             * the focus point Q = P + f·d */
            double dir[3];
            for (int k = 0; k < 3; k++)
                dir[k] = pv[k] + fj * dv[k] - V[j][k];
            if (!(pseq_normalize3(dir) > 0))
                memcpy(dir, dv, sizeof dir);
            pseq_mapping_position(v->rec.mapping, dir, &tu, &tv);
            texel_footprint(v->rec.mapping, v->rec.width, v->rec.height, tu, tv, &f);
            env_fetch2(v, pick[j], pick[j], 0.0f, &f, (float)pw[j] * s, c);
        } else {
            double fn = j + 1 < used && side[j + 1] == side[j]
                            ? (nearest < INFINITY ? focus : pfocus[j + 1] > 0 ? pfocus[j + 1] : focus)
                            : 1;
            if (!(fn > 0)) { /* the side's two probes read alike: one blend of both */
                double sum = pw[j] + pw[j + 1];
                env_fetch2(v, pick[j], pick[j + 1], (float)(pw[j + 1] / sum), &parallel, (float)sum * s, c);
                j++;
            } else {
                env_fetch2(v, pick[j], pick[j], 0.0f, &parallel, (float)pw[j] * s, c);
            }
        }
        acc[0] += c[0], acc[1] += c[1], acc[2] += c[2];
    }
    rgb[0] = acc[0], rgb[1] = acc[1], rgb[2] = acc[2];
}

void pseq_environment3d_batch(const pseq_env3d_t *e, size_t n, const double *P, const double *d, float *rgb)
{
    for (size_t i = 0; i < n; i++)
        pseq_environment3d(e, P + 3 * i, d + 3 * i, rgb + 3 * i);
}
