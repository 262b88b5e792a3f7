/* light.c — a light's sampling strategies as one mixture density
 * (pseq_light.h; spec/scene.md §7). One-sample MIS over the strategies is
 * the mixture itself: pick a strategy with its share, sample it, and report
 * the mixture's density, which the integrator then weighs against the BSDF's
 * by the power heuristic. Shares: point-source cones `source_share` (split
 * by power), then emitters `emitter_share` of the rest (all of it without
 * tables), then the direction tables. */
#include <math.h>
#include <string.h>

#include "pseq_light.h"
#include "libformat/util/vecmath.h"

static double luminance(const float c[3])
{
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

static double rect_area(const pseq_rect_emitter_t *e)
{
    double c[3];
    pseq_cross3(e->half_u, e->half_v, c);
    return 4 * pseq_length3(c);
}

/* Choice weights: area × luminance, so brighter, larger emitters get more samples. */
static double emitter_power(const pseq_rect_emitter_t *e)
{
    double p = rect_area(e) * luminance(e->radiance);
    return p > 0 && isfinite(p) ? p : 0;
}

static double sum_emitters(const pseq_light_t *l)
{
    double sum = 0;
    for (size_t i = 0; i < l->emitter_count; i++)
        sum += emitter_power(&l->emitters[i]);
    return sum;
}

static size_t source_count(const pseq_light_t *l)
{
    return l->source_count < PSEQ_LIGHT_MAX_SOURCES ? l->source_count : PSEQ_LIGHT_MAX_SOURCES;
}

static double source_power(const pseq_point_source_t *s)
{
    return s->power > 0 && isfinite(s->power) && s->radius_rad > 0 ? s->power : 0;
}

static double sum_sources(const pseq_light_t *l)
{
    double sum = 0;
    for (size_t i = 0; i < source_count(l); i++)
        sum += source_power(&l->sources[i]);
    return sum;
}

/* The three shares (cones, emitters, tables), summing to 1 when anything samples. */
static void shares(const pseq_light_t *l, double *cones, double *emitters, double *tables)
{
    int has_cones = sum_sources(l) > 0, has_emitters = l->emitter_count && sum_emitters(l) > 0;
    int has_tables = l->tables != NULL;
    double rest = 1;
    *cones = *emitters = *tables = 0;
    if (has_cones) {
        *cones = has_emitters || has_tables ? l->source_share : 1;
        rest -= *cones;
    }
    if (has_emitters) {
        *emitters = has_tables ? rest * l->emitter_share : rest;
        rest -= *emitters;
    }
    if (has_tables)
        *tables = rest;
}

int pseq_light_can_sample(const pseq_light_t *l)
{
    double c, e, t;
    shares(l, &c, &e, &t);
    return c + e + t > 0;
}

void pseq_light_prepare(const pseq_light_t *l, const double P[3], pseq_light_point_t *lp)
{
    memcpy(lp->P, P, sizeof lp->P);
    for (size_t i = 0; i < source_count(l); i++) {
        const pseq_point_source_t *s = &l->sources[i];
        double V[3];
        if (l->viewpoint)
            l->viewpoint(l->viewpoint_ctx, P, s->position, V);
        else
            memcpy(V, P, sizeof V);
        double *a = lp->cone_axis[i];
        for (int k = 0; k < 3; k++)
            a[k] = s->position[k] - V[k];
        if (!(pseq_normalize3(a) > 0))
            a[0] = 0, a[1] = 1, a[2] = 0;
        lp->cone_cos[i] = cos(s->radius_rad);
        const pseq_source_sampler_t *ss = l->source_sampler;
        lp->exact[i] = ss && ss->prepare(ss->ctx, P, a, lp->state[i]);
    }
}

/* Density of uniform area sampling of emitter e, as solid angle at P, for
 * direction d: 0 unless the ray P + t·d meets its emitting face. */
static double rect_pdf(const pseq_rect_emitter_t *e, const double P[3], const double d[3])
{
    double dn = pseq_dot3(d, e->normal);
    if (!(dn < 0)) /* must travel against the normal, towards the emitting face */
        return 0;
    double cp[3] = { e->center[0] - P[0], e->center[1] - P[1], e->center[2] - P[2] };
    double t = pseq_dot3(cp, e->normal) / dn;
    if (!(t > 0))
        return 0;
    double x[3] = { P[0] + t * d[0] - e->center[0], P[1] + t * d[1] - e->center[1], P[2] + t * d[2] - e->center[2] };
    double a = pseq_dot3(x, e->half_u) / pseq_dot3(e->half_u, e->half_u);
    double b = pseq_dot3(x, e->half_v) / pseq_dot3(e->half_v, e->half_v);
    if (fabs(a) > 1 || fabs(b) > 1)
        return 0;
    return t * t / (-dn * rect_area(e));
}

static double emitters_pdf(const pseq_light_t *l, const double P[3], const double d[3])
{
    double total = sum_emitters(l), p = 0;
    for (size_t i = 0; i < l->emitter_count; i++) {
        double w = emitter_power(&l->emitters[i]) / total;
        if (w > 0)
            p += w * rect_pdf(&l->emitters[i], P, d);
    }
    return p;
}

/* Density of the source cones: a tent in angle about the axis, falling
 * linearly from the centre to zero at radius R, as the bilinear blob a
 * compact source leaves in the probes does. In the tangent plane (angle ρ,
 * the exponential map) it is 3/(πR²)·(1 − ρ/R); per solid angle that times
 * ρ/sin ρ. */
static double tent_pdf(double R, double cos_angle)
{
    double rho = acos(cos_angle > 1 ? 1 : cos_angle < -1 ? -1 : cos_angle);
    if (!(rho < R))
        return 0;
    double jac = rho > 1e-8 ? rho / sin(rho) : 1;
    return 3 / (PSEQ_PI * R * R) * (1 - rho / R) * jac;
}

static double cones_pdf(const pseq_light_t *l, const pseq_light_point_t *lp, const double d[3])
{
    double total = sum_sources(l), p = 0;
    for (size_t i = 0; i < source_count(l); i++) {
        double w = source_power(&l->sources[i]) / total;
        if (!(w > 0))
            continue;
        if (lp->exact[i])
            p += w * l->source_sampler->pdf(l->source_sampler->ctx, lp->state[i], d);
        else if (pseq_dot3(d, lp->cone_axis[i]) >= lp->cone_cos[i])
            p += w * tent_pdf(l->sources[i].radius_rad, pseq_dot3(d, lp->cone_axis[i]));
    }
    return p;
}

double pseq_light_pdf_at(const pseq_light_t *l, const pseq_light_point_t *lp, const double d[3])
{
    double sc, se, st, p = 0;
    shares(l, &sc, &se, &st);
    if (sc > 0)
        p += sc * cones_pdf(l, lp, d);
    if (se > 0)
        p += se * emitters_pdf(l, lp->P, d);
    if (st > 0)
        p += st * pseq_dir_tables_pdf(l->tables, lp->P, d);
    return p;
}

/* Pick index i with probability power_i / total, from x in [0, total). */
static size_t pick(size_t n, double (*power)(const void *item), const void *items, size_t stride, double x)
{
    double acc = 0;
    size_t last = n;
    for (size_t i = 0; i < n; i++) {
        double p = power((const char *)items + i * stride);
        if (p > 0)
            last = i;
        acc += p;
        if (x < acc && p > 0)
            return i;
    }
    return last; /* rounding at the top end */
}

static double emitter_power_v(const void *e)
{
    return emitter_power(e);
}

static double source_power_v(const void *s)
{
    return source_power(s);
}

int pseq_light_sample_at(const pseq_light_t *l, const pseq_light_point_t *lp, const double u[3], double d[3],
                         double *pdf)
{
    double sc, se, st;
    shares(l, &sc, &se, &st);
    const double *P = lp->P;
    if (sc + se + st <= 0)
        return 0;
    if (u[2] < sc) {
        double x = u[2] / sc * sum_sources(l);
        size_t i = pick(source_count(l), source_power_v, l->sources, sizeof *l->sources, x);
        if (lp->exact[i]) {
            /* reuse what is left of u[2] within the picked source's share */
            double below = 0;
            for (size_t k = 0; k < i; k++)
                below += source_power(&l->sources[k]);
            double w = source_power(&l->sources[i]), r = w > 0 ? (x - below) / w : 0.5;
            double v3[3] = { u[0], u[1], r < 0 ? 0 : r >= 1 ? 0x1.fffffffffffffp-1 : r };
            l->source_sampler->sample(l->source_sampler->ctx, lp->state[i], v3, d);
            *pdf = pseq_light_pdf_at(l, lp, d);
            return *pdf > 0;
        }
        /* a tent about the axis (tent_pdf): the inverse of the radial CDF
         * 3t² − 2t³ is t = ½ − sin(asin(1 − 2u)/3) */
        double frac = 0.5 - sin(asin(1 - 2 * u[0]) / 3), rho = frac * l->sources[i].radius_rad;
        double z = cos(rho), r = sin(rho), phi = 2 * PSEQ_PI * u[1];
        const double *a = lp->cone_axis[i];
        double t[3], b[3], helper[3] = { 1, 0, 0 };
        if (fabs(a[0]) > 0.9)
            helper[0] = 0, helper[1] = 1;
        pseq_cross3(a, helper, t);
        pseq_normalize3(t);
        pseq_cross3(a, t, b);
        for (int k = 0; k < 3; k++)
            d[k] = r * cos(phi) * t[k] + r * sin(phi) * b[k] + z * a[k];
        pseq_normalize3(d);
    } else if (u[2] < sc + se) {
        size_t i = pick(l->emitter_count, emitter_power_v, l->emitters, sizeof *l->emitters,
                        (u[2] - sc) / se * sum_emitters(l));
        const pseq_rect_emitter_t *e = &l->emitters[i];
        double a = 2 * u[0] - 1, b = 2 * u[1] - 1, s[3];
        for (int k = 0; k < 3; k++)
            s[k] = e->center[k] + a * e->half_u[k] + b * e->half_v[k] - P[k];
        if (!(pseq_normalize3(s) > 0) || !(pseq_dot3(s, e->normal) < 0))
            return 0; /* P is behind the emitter: no light this way */
        d[0] = s[0], d[1] = s[1], d[2] = s[2];
    } else {
        double v[3] = { u[0], u[1], (u[2] - sc - se) / st }, p;
        if (v[2] >= 1)
            v[2] = 0x1.fffffffffffffp-1;
        pseq_dir_tables_sample(l->tables, P, v, d, &p);
    }
    *pdf = pseq_light_pdf_at(l, lp, d);
    return *pdf > 0;
}

int pseq_light_sample(const pseq_light_t *l, const double P[3], const double u[3], double d[3], double *pdf)
{
    pseq_light_point_t lp;
    pseq_light_prepare(l, P, &lp);
    return pseq_light_sample_at(l, &lp, u, d, pdf);
}

double pseq_light_pdf(const pseq_light_t *l, const double P[3], const double d[3])
{
    pseq_light_point_t lp;
    pseq_light_prepare(l, P, &lp);
    return pseq_light_pdf_at(l, &lp, d);
}
