/* light.c — a light's sampling strategies as one mixture density
 * (pseq_light.h; spec/scene.md §7). One-sample MIS over the strategies is
 * the mixture itself: pick a strategy with its share, sample it, and report
 * the mixture's density, which the integrator then weighs against the BSDF's
 * by the power heuristic. */
#include <math.h>

#include "pseq_light.h"
#include "pseq_math.h"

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

static double emitters_power(const pseq_light_t *l)
{
    double sum = 0;
    for (size_t i = 0; i < l->emitter_count; i++)
        sum += emitter_power(&l->emitters[i]);
    return sum;
}

static double emitter_share(const pseq_light_t *l)
{
    if (!l->emitter_count || !(emitters_power(l) > 0))
        return 0;
    if (!l->tables)
        return 1;
    return l->emitter_share;
}

int pseq_light_can_sample(const pseq_light_t *l)
{
    return l && (l->tables || emitter_share(l) > 0);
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
    double total = emitters_power(l), p = 0;
    for (size_t i = 0; i < l->emitter_count; i++) {
        double w = emitter_power(&l->emitters[i]) / total;
        if (w > 0)
            p += w * rect_pdf(&l->emitters[i], P, d);
    }
    return p;
}

double pseq_light_pdf(const pseq_light_t *l, const double P[3], const double d[3])
{
    double share = emitter_share(l), p = 0;
    if (share > 0)
        p += share * emitters_pdf(l, P, d);
    if (l->tables && share < 1)
        p += (1 - share) * pseq_dir_tables_pdf(l->tables, P, d);
    return p;
}

int pseq_light_sample(const pseq_light_t *l, const double P[3], const double u[3], double d[3], double *pdf)
{
    double share = emitter_share(l);
    if (!l->tables && share <= 0)
        return 0;
    if (u[2] < share) {
        /* pick an emitter by power, reusing u[2] rescaled */
        double total = emitters_power(l), x = u[2] / share * total, acc = 0;
        const pseq_rect_emitter_t *e = NULL;
        for (size_t i = 0; i < l->emitter_count && !e; i++) {
            acc += emitter_power(&l->emitters[i]);
            if (x < acc)
                e = &l->emitters[i];
        }
        for (size_t i = l->emitter_count; !e && i-- > 0;) /* rounding at the top end */
            if (emitter_power(&l->emitters[i]) > 0)
                e = &l->emitters[i];
        double a = 2 * u[0] - 1, b = 2 * u[1] - 1, s[3];
        for (int k = 0; k < 3; k++)
            s[k] = e->center[k] + a * e->half_u[k] + b * e->half_v[k] - P[k];
        if (!(pseq_normalize3(s) > 0) || !(pseq_dot3(s, e->normal) < 0))
            return 0; /* P is behind the emitter: no light this way */
        d[0] = s[0], d[1] = s[1], d[2] = s[2];
    } else {
        double v[3] = { u[0], u[1], share > 0 ? (u[2] - share) / (1 - share) : u[2] }, p;
        pseq_dir_tables_sample(l->tables, P, v, d, &p);
    }
    *pdf = pseq_light_pdf(l, P, d);
    return *pdf > 0;
}
