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

static double rect_area(const pseq_rect_emitter_t *e)
{
    double c[3];
    pseq_cross3(e->half_u, e->half_v, c);
    return 4 * pseq_length3(c);
}

/* Choice weights: area × luminance, so brighter, larger emitters get more samples. */
static double emitter_power(const pseq_rect_emitter_t *e)
{
    double p = rect_area(e) * pseq_luminance(e->radiance);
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

/* The three shares (cones, emitters, tables), summing to 1 when anything
 * samples; the cones' share is the point's (lp) when one is given, else the
 * largest they may take. */
static void shares(const pseq_light_t *l, const pseq_light_point_t *lp, double *cones, double *emitters,
                   double *tables)
{
    int has_cones = sum_sources(l) > 0, has_emitters = l->emitter_count && sum_emitters(l) > 0;
    int has_tables = l->tables != NULL;
    double rest = 1;
    *cones = *emitters = *tables = 0;
    if (has_cones) {
        *cones = !(has_emitters || has_tables) ? 1 : lp ? lp->cone_share : l->source_share;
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
    shares(l, NULL, &c, &e, &t);
    return c + e + t > 0;
}

/* The cones' share at a point. Where direction tables exist the cones only
 * supply what the tables miss. The ideal light density is Y/Φ (Φ the
 * light's power); at the centre of source i's cone the tables give p_t, and
 * the source as the light shows it from P carries about
 * f_i = Y(axis)·Ω_i/Φ of the power (Ω_i = πR²/3, the tent's effective
 * solid angle; never more than its triangulated power). Where p_t falls
 * short of Y/Φ the cones make up the deficit D_i = f_i·(1 − p_t·Φ/Y),
 * taken from what the tables leave, 1 − Σ(f_i − D_i): share D/(1 − M),
 * capped at l->source_share and split by the deficits. So a source the
 * tables resolve (one probe at infinity, a lamp as large as a cell) costs
 * nothing, one they miss (parallax off the axis, a lamp smaller than a
 * cell) gets its power's share, and one this point's light does not show
 * (a source seen by other probes only) gets none. Without tables:
 * l->source_share split by triangulated power. */
static void cone_shares(const pseq_light_t *l, pseq_light_point_t *lp)
{
    size_t n = source_count(l);
    double total = sum_sources(l);
    lp->cone_share = total > 0 ? l->source_share : 0;
    for (size_t i = 0; i < n; i++)
        lp->cone_weight[i] = total > 0 ? source_power(&l->sources[i]) / total : 0;
    double light_power = l->tables ? pseq_dir_tables_power(l->tables) : 0;
    if (!(total > 0) || !(light_power > 0))
        return;
    double deficit = 0, covered = 0;
    for (size_t i = 0; i < n; i++) {
        const pseq_point_source_t *s = &l->sources[i];
        float rgb[3];
        l->radiance(l->ctx, lp->P, lp->cone_axis[i], rgb);
        double y = pseq_luminance(rgb), R = s->radius_rad;
        double f = fmin(source_power(s), y * PSEQ_PI * R * R / 3) / light_power, d = 0;
        if (f > 0 && isfinite(f)) {
            double q = pseq_dir_tables_pdf(l->tables, lp->P, lp->cone_axis[i]) * light_power / y;
            d = q < 1 ? f * (1 - q) : 0;
            covered += f - d;
        }
        lp->cone_weight[i] = d;
        deficit += d;
    }
    double share = deficit > 0 ? deficit / fmax(1 - covered, 0.05) : 0;
    lp->cone_share = share < l->source_share ? share : l->source_share;
    for (size_t i = 0; i < n; i++)
        lp->cone_weight[i] = deficit > 0 ? lp->cone_weight[i] / deficit : 0;
}

void pseq_light_prepare(const pseq_light_t *l, const double P[3], pseq_light_point_t *lp)
{
    /* the cones' work below hides the fetch of the tables sampling reads */
    if (l->tables)
        pseq_dir_tables_prefetch(l->tables, P);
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
    }
    cone_shares(l, lp);
    /* the exact sampler's state only for the sources this point samples */
    const pseq_source_sampler_t *ss = l->source_sampler;
    for (size_t i = 0; i < source_count(l); i++)
        lp->exact[i] = ss && lp->cone_share > 0 && lp->cone_weight[i] > 0 &&
                       ss->prepare(ss->ctx, P, lp->cone_axis[i], lp->state[i]);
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
    double p = 0;
    for (size_t i = 0; i < source_count(l); i++) {
        double w = lp->cone_weight[i];
        if (!(w > 0))
            continue;
        if (lp->exact[i])
            p += w * l->source_sampler->pdf(l->source_sampler->ctx, lp->state[i], d);
        else if (pseq_dot3(d, lp->cone_axis[i]) >= lp->cone_cos[i])
            p += w * tent_pdf(l->sources[i].radius_rad, pseq_dot3(d, lp->cone_axis[i]));
    }
    return p;
}

/* The mixture's density for d from the shares; tables_pdf ≥ 0 is the
 * tables' own density when the caller knows it (it drew d from them),
 * < 0 to evaluate it. */
static double mixture_pdf(const pseq_light_t *l, const pseq_light_point_t *lp, double sc, double se, double st,
                          const double d[3], double tables_pdf)
{
    double p = 0;
    if (sc > 0)
        p += sc * cones_pdf(l, lp, d);
    if (se > 0)
        p += se * emitters_pdf(l, lp->P, d);
    if (st > 0)
        p += st * (tables_pdf >= 0 ? tables_pdf : pseq_dir_tables_pdf(l->tables, lp->P, d));
    return p;
}

double pseq_light_pdf_at(const pseq_light_t *l, const pseq_light_point_t *lp, const double d[3])
{
    double sc, se, st;
    shares(l, lp, &sc, &se, &st);
    return mixture_pdf(l, lp, sc, se, st, d, -1);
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

int pseq_light_sample_at(const pseq_light_t *l, const pseq_light_point_t *lp, const double u[3], double d[3],
                         double *pdf)
{
    double sc, se, st;
    shares(l, lp, &sc, &se, &st);
    const double *P = lp->P;
    double tables_pdf = -1; /* unknown unless the tables drew d */
    if (sc + se + st <= 0)
        return 0;
    if (u[2] < sc) {
        /* the source by its weight at this point, and what is left of u[2] within it */
        double x = u[2] / sc, below = 0, w = 0;
        size_t i = 0, n = source_count(l), last = 0;
        for (; i < n; i++) {
            w = lp->cone_weight[i];
            if (w > 0)
                last = i;
            if (w > 0 && x < below + w)
                break;
            below += w;
        }
        if (i == n) /* rounding at the top end */
            i = last, w = lp->cone_weight[i], below = 1 - w;
        double rest = w > 0 ? (x - below) / w : 0.5;
        if (lp->exact[i]) {
            double v3[3] = { u[0], u[1], rest < 0 ? 0 : rest >= 1 ? 0x1.fffffffffffffp-1 : rest };
            l->source_sampler->sample(l->source_sampler->ctx, lp->state[i], v3, d);
            *pdf = mixture_pdf(l, lp, sc, se, st, d, -1);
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
        double v[3] = { u[0], u[1], (u[2] - sc - se) / st };
        if (v[2] >= 1)
            v[2] = 0x1.fffffffffffffp-1;
        /* the tables' density of the cell drawn, which the mixture below adds
         * to the other strategies' (they must be evaluated for d anyway) */
        pseq_dir_tables_sample(l->tables, P, v, d, &tables_pdf);
    }
    *pdf = mixture_pdf(l, lp, sc, se, st, d, tables_pdf);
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
