/* scene.c — tracing the simulator's scene: the radiance L(P, d) arriving at
 * P from d (spec/sim-scene.md §4). Everything here reads an immutable scene
 * and allocates nothing, so any number of threads may call it. */
#include <math.h>
#include <string.h>

#include "libformat/util/vecmath.h"
#include "scene_internal.h"

#define PRIMARY_TMIN 1e-9 /* spec/sim-scene.md §4 */
#define SHADOW_TMIN 1e-6  /* keeps shadow rays off the surface they start on */
#define SURFACE_LIFT 1e-7 /* shadow ray origins move this far along the normal */

enum { HIT_NONE = -1, HIT_EMITTER = PSEQ_SCENE_HIT_EMITTER, HIT_SURFACE = PSEQ_SCENE_HIT_SURFACE, HIT_BLACK = 3 };

typedef struct hit {
    int kind;
    double t;
    double normal[3];    /* facing the ray's origin (surfaces only) */
    const float *albedo; /* surfaces */
    const float *radiance; /* emitters */
    int object;
} hit_t;

static void set_hit(hit_t *h, int kind, double t, const double n[3], double sign, const float *albedo, int object)
{
    h->kind = kind;
    h->t = t;
    if (n) {
        h->normal[0] = sign * n[0];
        h->normal[1] = sign * n[1];
        h->normal[2] = sign * n[2];
    }
    h->albedo = albedo;
    h->radiance = NULL;
    h->object = object;
}

/* ---- rectangles, boxes, spheres: nearest t in (tmin, tmax) ---- */

static int rect_intersect(const scene_object_t *ob, const double o[3], const double d[3], double tmin, double tmax,
                          hit_t *h, int index)
{
    const double *n = ob->g.rect.normal;
    double den = pseq_dot3(n, d);
    if (fabs(den) < 1e-15)
        return 0;
    double oc[3] = { ob->g.rect.center[0] - o[0], ob->g.rect.center[1] - o[1], ob->g.rect.center[2] - o[2] };
    double t = pseq_dot3(n, oc) / den;
    if (!(t > tmin && t < tmax))
        return 0;
    double q[3] = { o[0] + t * d[0] - ob->g.rect.center[0], o[1] + t * d[1] - ob->g.rect.center[1],
                    o[2] + t * d[2] - ob->g.rect.center[2] };
    if (fabs(pseq_dot3(q, ob->g.rect.u)) > ob->g.rect.uu || fabs(pseq_dot3(q, ob->g.rect.v)) > ob->g.rect.vv)
        return 0;
    if (h)
        set_hit(h, HIT_SURFACE, t, n, den < 0 ? 1.0 : -1.0, ob->albedo, index);
    return 1;
}

/* Slab test of an axis-aligned box [lo, hi] in the ray's own coordinates.
 * Returns 0 on a miss; else the entry and exit parameters and their axes. */
static int slab(const double lo[3], const double hi[3], const double o[3], const double d[3], double *t0,
                double *t1, int *axis0, int *axis1)
{
    double a = -INFINITY, b = INFINITY;
    int ka = -1, kb = -1;
    for (int k = 0; k < 3; k++) {
        if (d[k] == 0) {
            if (o[k] < lo[k] || o[k] > hi[k])
                return 0;
            continue;
        }
        double inv = 1.0 / d[k];
        double ta = (lo[k] - o[k]) * inv, tb = (hi[k] - o[k]) * inv;
        double near = ta < tb ? ta : tb, far = ta < tb ? tb : ta;
        if (near > a) {
            a = near;
            ka = k;
        }
        if (far < b) {
            b = far;
            kb = k;
        }
    }
    if (a > b)
        return 0;
    *t0 = a;
    *t1 = b;
    *axis0 = ka;
    *axis1 = kb;
    return 1;
}

static int box_intersect(const scene_object_t *ob, const double o[3], const double d[3], double tmin, double tmax,
                         hit_t *h, int index)
{
    double t0, t1;
    int k0, k1;
    if (!slab(ob->g.box.lo, ob->g.box.hi, o, d, &t0, &t1, &k0, &k1))
        return 0;
    double t;
    int k;
    if (t0 > tmin) {
        t = t0;
        k = k0;
    } else { /* from inside: the far face */
        t = t1;
        k = k1;
    }
    if (!(t > tmin && t < tmax) || k < 0)
        return 0;
    if (h) {
        double n[3] = { 0, 0, 0 };
        n[k] = d[k] > 0 ? -1.0 : 1.0; /* faces the origin */
        set_hit(h, HIT_SURFACE, t, n, 1.0, ob->albedo, index);
    }
    return 1;
}

static int sphere_intersect(const scene_object_t *ob, const double o[3], const double d[3], double tmin,
                            double tmax, hit_t *h, int index)
{
    const double *c = ob->g.sphere.center;
    double oc[3] = { o[0] - c[0], o[1] - c[1], o[2] - c[2] };
    double bq = pseq_dot3(oc, d);
    double cq = pseq_dot3(oc, oc) - ob->g.sphere.radius * ob->g.sphere.radius;
    double disc = bq * bq - cq;
    if (disc < 0)
        return 0;
    double sq = sqrt(disc);
    /* Numerically stable roots (d is unit length). */
    double q = bq > 0 ? -(bq + sq) : -(bq - sq);
    double r0 = q, r1 = q != 0 ? cq / q : 0;
    double ta = fmin(r0, r1), tb = fmax(r0, r1);
    double t = ta > tmin ? ta : tb;
    if (!(t > tmin && t < tmax))
        return 0;
    if (h) {
        double n[3] = { oc[0] + t * d[0], oc[1] + t * d[1], oc[2] + t * d[2] };
        pseq_normalize3(n);
        set_hit(h, HIT_SURFACE, t, n, pseq_dot3(n, d) < 0 ? 1.0 : -1.0, ob->albedo, index);
    }
    return 1;
}

/* ---- the projector (spec/sim-scene.md §3.6) ---- */

static void to_local(const scene_projector_t *pr, const double v[3], double out[3])
{
    out[0] = pseq_dot3(v, pr->c);
    out[1] = pseq_dot3(v, pr->b);
    out[2] = pseq_dot3(v, pr->a);
}

static int grating_open(const scene_projector_t *pr, double alpha)
{
    double u = alpha / pr->period - pr->phase;
    return u - floor(u) < pr->open_fraction;
}

static int projector_intersect(const scene_object_t *ob, const double o[3], const double d[3], double tmin,
                               double tmax, hit_t *h, int index)
{
    const scene_projector_t *pr = &ob->g.projector;
    double rel[3] = { o[0] - pr->position[0], o[1] - pr->position[1], o[2] - pr->position[2] };
    double lo_[3], ld[3];
    to_local(pr, rel, lo_);
    to_local(pr, d, ld);
    const double lo[3] = { -pr->grating_half[0], -pr->grating_half[1], -pr->depth };
    const double hi[3] = { pr->grating_half[0], pr->grating_half[1], pr->distance };
    double t0, t1;
    int k0, k1;
    if (!slab(lo, hi, lo_, ld, &t0, &t1, &k0, &k1) || !(t1 > tmin))
        return 0;
    double start;
    if (t0 > tmin) { /* from outside: the face it enters by */
        if (!(t0 < tmax) || k0 < 0)
            return 0;
        int front = k0 == 2 && ld[2] < 0;
        if (!front || !grating_open(pr, lo_[0] + t0 * ld[0])) {
            if (h) {
                double n[3] = { 0, 0, 0 }, nl[3] = { 0, 0, 0 };
                nl[k0] = ld[k0] > 0 ? -1.0 : 1.0;
                for (int i = 0; i < 3; i++)
                    n[i] = nl[0] * pr->c[i] + nl[1] * pr->b[i] + nl[2] * pr->a[i];
                set_hit(h, HIT_SURFACE, t0, n, 1.0, front ? pr->grating_albedo : pr->housing_albedo, index);
            }
            return 1;
        }
        start = t0; /* through a slit, into the housing */
    } else {
        start = tmin; /* the origin is inside the housing */
    }
    /* Inside: the emitter plane γ = 0, then the walls. */
    if (ld[2] != 0) {
        double te = -lo_[2] / ld[2];
        if (te > start && te < t1) {
            double ea = lo_[0] + te * ld[0], eb = lo_[1] + te * ld[1];
            if (fabs(ea) <= pr->emitter_half[0] && fabs(eb) <= pr->emitter_half[1]) {
                if (!(te < tmax))
                    return 0;
                if (h) {
                    set_hit(h, ld[2] < 0 ? HIT_EMITTER : HIT_BLACK, te, NULL, 1.0, NULL, index);
                    h->radiance = pr->radiance;
                }
                return 1;
            }
        }
    }
    if (k1 == 2 && ld[2] > 0 && grating_open(pr, lo_[0] + t1 * ld[0]))
        return 0; /* leaves through a slit: nothing of the projector on the way */
    if (!(t1 < tmax))
        return 0;
    if (h)
        set_hit(h, HIT_BLACK, t1, NULL, 1.0, NULL, index);
    return 1;
}

static int object_intersect(const scene_object_t *ob, const double o[3], const double d[3], double tmin,
                            double tmax, hit_t *h, int index)
{
    switch (ob->type) {
    case SCENE_RECT: return rect_intersect(ob, o, d, tmin, tmax, h, index);
    case SCENE_BOX: return box_intersect(ob, o, d, tmin, tmax, h, index);
    case SCENE_SPHERE: return sphere_intersect(ob, o, d, tmin, tmax, h, index);
    case SCENE_PROJECTOR: return projector_intersect(ob, o, d, tmin, tmax, h, index);
    }
    return 0;
}

static int nearest(const pseq_scene_t *s, const double o[3], const double d[3], double tmin, hit_t *best)
{
    best->kind = HIT_NONE;
    best->t = INFINITY;
    for (size_t i = 0; i < s->count; i++) {
        hit_t h;
        if (object_intersect(&s->objects[i], o, d, tmin, best->t, &h, (int)i))
            *best = h;
    }
    return best->kind != HIT_NONE;
}

/* Does anything but object `skip` meet the segment o + t·d, t in (tmin, tmax)? */
static int blocked(const pseq_scene_t *s, const double o[3], const double d[3], double tmax, size_t skip)
{
    for (size_t i = 0; i < s->count; i++)
        if (i != skip && object_intersect(&s->objects[i], o, d, SHADOW_TMIN, tmax, NULL, (int)i))
            return 1;
    return 0;
}

/* Open measure of the grating pattern in [0, g] up to a constant:
 * period·G(g/period − phase), G(u) = ⌊u⌋·f + min(frac u, f). */
static double open_measure(const scene_projector_t *pr, double g)
{
    double u = g / pr->period - pr->phase;
    double fl = floor(u);
    return pr->period * (fl * pr->open_fraction + fmin(u - fl, pr->open_fraction));
}

/* E_proj(x, n) of spec/sim-scene.md §4, without `blocked`. Returns the
 * visible emitter area times the geometric factor; *k receives 1 − D/γ. */
static double projector_geometry(const scene_projector_t *pr, const double x[3], const double n[3], double w[3],
                                 double *k_out)
{
    double rel[3] = { x[0] - pr->position[0], x[1] - pr->position[1], x[2] - pr->position[2] };
    double l[3];
    to_local(pr, rel, l);
    if (!(l[2] > pr->distance))
        return 0;
    double s = pr->distance / l[2], k = 1.0 - s;
    /* Along the bars: the grating frame's shadow on the emitter. */
    double blo = fmax(-pr->emitter_half[1], (-pr->grating_half[1] - s * l[1]) / k);
    double bhi = fmin(pr->emitter_half[1], (pr->grating_half[1] - s * l[1]) / k);
    if (!(bhi > blo))
        return 0;
    /* Across them: the emitter's image on the grating, clipped to the frame,
     * measured through the slits, mapped back (scale 1/k). */
    double g0 = fmax(-pr->grating_half[0], s * l[0] - k * pr->emitter_half[0]);
    double g1 = fmin(pr->grating_half[0], s * l[0] + k * pr->emitter_half[0]);
    if (!(g1 > g0))
        return 0;
    double area = (open_measure(pr, g1) - open_measure(pr, g0)) / k * (bhi - blo);
    if (!(area > 0))
        return 0;
    w[0] = -rel[0];
    w[1] = -rel[1];
    w[2] = -rel[2];
    double r2 = pseq_dot3(w, w);
    double r = sqrt(r2);
    double cos_x = pseq_dot3(n, w) / r;
    double cos_e = -pseq_dot3(pr->a, w) / r;
    if (!(cos_x > 0 && cos_e > 0))
        return 0;
    *k_out = k;
    return area * cos_x * cos_e / r2;
}

static void shade(const pseq_scene_t *s, const double x[3], const hit_t *h, float rgb[3])
{
    float e[3];
    scene_env_irradiance(&s->env, h->normal, e);
    double lifted[3] = { x[0] + SURFACE_LIFT * h->normal[0], x[1] + SURFACE_LIFT * h->normal[1],
                         x[2] + SURFACE_LIFT * h->normal[2] };
    for (size_t i = 0; i < s->count; i++) {
        if (s->objects[i].type != SCENE_PROJECTOR)
            continue;
        const scene_projector_t *pr = &s->objects[i].g.projector;
        double w[3], k;
        double geo = projector_geometry(pr, lifted, h->normal, w, &k);
        if (geo <= 0)
            continue;
        /* Shadows of other objects: the segment from x to where the line to
         * the emitter's centre crosses the grating plane. */
        double len = pseq_length3(w);
        double dir[3] = { w[0] / len, w[1] / len, w[2] / len };
        if (blocked(s, lifted, dir, k * len, i))
            continue;
        for (int c = 0; c < 3; c++)
            e[c] += (float)(pr->radiance[c] * geo);
    }
    for (int c = 0; c < 3; c++)
        rgb[c] = (float)(h->albedo[c] / PSEQ_PI) * e[c];
}

void pseq_scene_trace(const pseq_scene_t *s, const double p[3], const double dir[3], float rgb[3],
                      pseq_scene_hit_t *out)
{
    double d[3] = { dir[0], dir[1], dir[2] };
    double len = pseq_normalize3(d);
    hit_t h;
    if (!(len > 0) || !isfinite(len) || !nearest(s, p, d, PRIMARY_TMIN, &h)) {
        if (len > 0 && isfinite(len))
            scene_env_lookup(&s->env, d, rgb);
        else
            rgb[0] = rgb[1] = rgb[2] = 0;
        if (out) {
            out->what = PSEQ_SCENE_HIT_ENVIRONMENT;
            out->distance_m = INFINITY;
            out->object = -1;
        }
        return;
    }
    if (h.kind == HIT_EMITTER) {
        rgb[0] = h.radiance[0];
        rgb[1] = h.radiance[1];
        rgb[2] = h.radiance[2];
    } else if (h.kind == HIT_BLACK) {
        rgb[0] = rgb[1] = rgb[2] = 0;
    } else {
        double x[3] = { p[0] + h.t * d[0], p[1] + h.t * d[1], p[2] + h.t * d[2] };
        shade(s, x, &h, rgb);
    }
    if (out) {
        out->what = h.kind == HIT_EMITTER ? PSEQ_SCENE_HIT_EMITTER : PSEQ_SCENE_HIT_SURFACE;
        out->distance_m = h.t;
        out->object = h.object;
    }
}

void pseq_scene_radiance(const pseq_scene_t *s, const double p[3], const double d[3], float rgb[3])
{
    pseq_scene_trace(s, p, d, rgb, NULL);
}

void pseq_scene_environment(const pseq_scene_t *s, const double dir[3], float rgb[3])
{
    double d[3] = { dir[0], dir[1], dir[2] };
    if (!(pseq_normalize3(d) > 0)) {
        rgb[0] = rgb[1] = rgb[2] = 0;
        return;
    }
    scene_env_lookup(&s->env, d, rgb);
}

size_t pseq_scene_emitter_count(const pseq_scene_t *s)
{
    size_t n = 0;
    for (size_t i = 0; i < s->count; i++)
        n += s->objects[i].type == SCENE_PROJECTOR;
    return n;
}

pseq_result_t pseq_scene_get_emitter(const pseq_scene_t *s, size_t which, pseq_scene_emitter_t *e)
{
    for (size_t i = 0; s && e && i < s->count; i++) {
        if (s->objects[i].type != SCENE_PROJECTOR || which-- != 0)
            continue;
        const scene_projector_t *pr = &s->objects[i].g.projector;
        memset(e, 0, sizeof *e);
        for (int k = 0; k < 3; k++) {
            e->center[k] = pr->position[k];
            e->half_u[k] = pr->emitter_half[0] * pr->c[k];
            e->half_v[k] = pr->emitter_half[1] * pr->b[k];
            e->normal[k] = pr->a[k];
            e->radiance[k] = pr->radiance[k];
        }
        e->area_m2 = 4 * pr->emitter_half[0] * pr->emitter_half[1];
        return PSEQ_OK;
    }
    return PSEQ_ERR_INVALID_ARGUMENT;
}

void pseq_scene_path(const pseq_scene_t *s, double start[3], double end[3])
{
    memcpy(start, s->path_start, sizeof s->path_start);
    memcpy(end, s->path_end, sizeof s->path_end);
}

void pseq_scene_bounds(const pseq_scene_t *s, double lo[3], double hi[3])
{
    memcpy(lo, s->lo, sizeof s->lo);
    memcpy(hi, s->hi, sizeof s->hi);
}

const char *pseq_scene_name(const pseq_scene_t *s)
{
    return s->name;
}
