/* shapes.c — ray intersection, bounds and surface frames of the renderer's
 * primitives (primitives.h). Rays have unit directions; all arithmetic is in
 * double, and callers move ray origins off the surface they leave
 * (integrator.c), so intersections accept any t > 0. */
#include <math.h>

#include "primitives.h"
#include "libformat/util/vecmath.h"

static void sub3(const double a[3], const double b[3], double out[3])
{
    out[0] = a[0] - b[0];
    out[1] = a[1] - b[1];
    out[2] = a[2] - b[2];
}

static int sphere_hit(const prim_t *pr, const double o[3], const double d[3], double tmax, double *t)
{
    /* Ray Tracing Gems ch. 7: the discriminant from the closest approach
     * keeps precision for small spheres far away. */
    double oc[3];
    sub3(o, pr->p, oc);
    double b = pseq_dot3(oc, d);
    double q[3] = { oc[0] - b * d[0], oc[1] - b * d[1], oc[2] - b * d[2] };
    double disc = pr->r * pr->r - pseq_dot3(q, q);
    if (disc < 0)
        return 0;
    double c = pseq_dot3(oc, oc) - pr->r * pr->r;
    double qq = -b - copysign(sqrt(disc), b);
    double t0 = qq != 0 ? c / qq : 0, t1 = qq;
    if (t0 > t1) {
        double x = t0;
        t0 = t1;
        t1 = x;
    }
    if (t0 > 0 && t0 < tmax) {
        *t = t0;
        return 1;
    }
    if (t1 > 0 && t1 < tmax) {
        *t = t1;
        return 1;
    }
    return 0;
}

static int triangle_hit(const prim_t *pr, const double o[3], const double d[3], double tmax, hit_t *h)
{
    /* Möller–Trumbore */
    double pv[3], tv[3], qv[3];
    pseq_cross3(d, pr->v, pv);
    double det = pseq_dot3(pr->u, pv);
    if (det == 0 || !isfinite(det))
        return 0;
    double inv = 1 / det;
    sub3(o, pr->p, tv);
    double b1 = pseq_dot3(tv, pv) * inv;
    if (b1 < 0 || b1 > 1)
        return 0;
    pseq_cross3(tv, pr->u, qv);
    double b2 = pseq_dot3(d, qv) * inv;
    if (b2 < 0 || b1 + b2 > 1)
        return 0;
    double t = pseq_dot3(pr->v, qv) * inv;
    if (!(t > 0 && t < tmax))
        return 0;
    h->t = t;
    h->b1 = b1;
    h->b2 = b2;
    return 1;
}

static int parallelogram_hit(const prim_t *pr, const double o[3], const double d[3], double tmax, double *t)
{
    double n[3], po[3];
    pseq_cross3(pr->u, pr->v, n);
    double dn = pseq_dot3(d, n);
    if (dn == 0)
        return 0;
    sub3(pr->p, o, po);
    double tt = pseq_dot3(po, n) / dn;
    if (!(tt > 0 && tt < tmax))
        return 0;
    /* coordinates in the (u, v) basis through its dual vectors, so any
     * parallelogram works (a sheared box face too) */
    double x[3] = { o[0] + tt * d[0] - pr->p[0], o[1] + tt * d[1] - pr->p[1], o[2] + tt * d[2] - pr->p[2] };
    double vn[3], nu[3];
    pseq_cross3(pr->v, n, vn);
    pseq_cross3(n, pr->u, nu);
    double a = pseq_dot3(x, vn) / pseq_dot3(pr->u, vn);
    double b = pseq_dot3(x, nu) / pseq_dot3(pr->v, nu);
    if (!(fabs(a) <= 1 && fabs(b) <= 1))
        return 0;
    *t = tt;
    return 1;
}

static int tube_hit(const prim_t *pr, const double o[3], const double d[3], double tmax, double *t)
{
    const double *a = pr->u;
    double oc[3];
    sub3(o, pr->p, oc);
    double da = pseq_dot3(d, a), oa = pseq_dot3(oc, a);
    double dp[3] = { d[0] - da * a[0], d[1] - da * a[1], d[2] - da * a[2] };
    double op[3] = { oc[0] - oa * a[0], oc[1] - oa * a[1], oc[2] - oa * a[2] };
    double A = pseq_dot3(dp, dp), B = pseq_dot3(op, dp), C = pseq_dot3(op, op) - pr->r * pr->r;
    if (!(A > 0))
        return 0;
    double disc = B * B - A * C;
    if (disc < 0)
        return 0;
    double q = -B - copysign(sqrt(disc), B);
    double r0 = q / A, r1 = q != 0 ? C / q : r0;
    double roots[2] = { fmin(r0, r1), fmax(r0, r1) };
    for (int i = 0; i < 2; i++) {
        double tt = roots[i];
        if (!(tt > 0 && tt < tmax))
            continue;
        double z = oa + tt * da;
        if (z >= 0 && z <= pr->h) {
            *t = tt;
            return 1;
        }
    }
    return 0;
}

static int disc_hit(const prim_t *pr, const double o[3], const double d[3], double tmax, double *t)
{
    double dn = pseq_dot3(d, pr->u);
    if (dn == 0)
        return 0;
    double po[3];
    sub3(pr->p, o, po);
    double tt = pseq_dot3(po, pr->u) / dn;
    if (!(tt > 0 && tt < tmax))
        return 0;
    double x[3] = { o[0] + tt * d[0] - pr->p[0], o[1] + tt * d[1] - pr->p[1], o[2] + tt * d[2] - pr->p[2] };
    if (pseq_dot3(x, x) > pr->r * pr->r)
        return 0;
    *t = tt;
    return 1;
}

int prim_intersect(const prim_t *pr, const double o[3], const double d[3], double tmax, hit_t *h)
{
    double t;
    int ok;
    switch (pr->type) {
    case PRIM_SPHERE:
        ok = sphere_hit(pr, o, d, tmax, &t);
        break;
    case PRIM_TRIANGLE:
        return triangle_hit(pr, o, d, tmax, h);
    case PRIM_PARALLELOGRAM:
        ok = parallelogram_hit(pr, o, d, tmax, &t);
        break;
    case PRIM_TUBE:
        ok = tube_hit(pr, o, d, tmax, &t);
        break;
    default:
        ok = disc_hit(pr, o, d, tmax, &t);
        break;
    }
    if (ok) {
        h->t = t;
        h->b1 = h->b2 = 0;
    }
    return ok;
}

/* Bounds of a disc of radius r about c with unit normal n. */
static void disc_bounds(const double c[3], const double n[3], double r, double lo[3], double hi[3])
{
    for (int i = 0; i < 3; i++) {
        double e = r * sqrt(fmax(0.0, 1 - n[i] * n[i]));
        lo[i] = fmin(lo[i], c[i] - e);
        hi[i] = fmax(hi[i], c[i] + e);
    }
}

void prim_bounds(const prim_t *pr, double lo[3], double hi[3])
{
    for (int i = 0; i < 3; i++) {
        lo[i] = INFINITY;
        hi[i] = -INFINITY;
    }
    switch (pr->type) {
    case PRIM_SPHERE:
        for (int i = 0; i < 3; i++) {
            lo[i] = pr->p[i] - pr->r;
            hi[i] = pr->p[i] + pr->r;
        }
        break;
    case PRIM_TRIANGLE:
        for (int i = 0; i < 3; i++) {
            double a = pr->p[i], b = a + pr->u[i], c = a + pr->v[i];
            lo[i] = fmin(a, fmin(b, c));
            hi[i] = fmax(a, fmax(b, c));
        }
        break;
    case PRIM_PARALLELOGRAM:
        for (int i = 0; i < 3; i++) {
            double e = fabs(pr->u[i]) + fabs(pr->v[i]);
            lo[i] = pr->p[i] - e;
            hi[i] = pr->p[i] + e;
        }
        break;
    case PRIM_TUBE: {
        double top[3] = { pr->p[0] + pr->h * pr->u[0], pr->p[1] + pr->h * pr->u[1], pr->p[2] + pr->h * pr->u[2] };
        disc_bounds(pr->p, pr->u, pr->r, lo, hi);
        disc_bounds(top, pr->u, pr->r, lo, hi);
        break;
    }
    default:
        disc_bounds(pr->p, pr->u, pr->r, lo, hi);
        break;
    }
    /* pad flat primitives so their boxes have volume */
    for (int i = 0; i < 3; i++) {
        double pad = 1e-9 * (1 + fabs(lo[i]) + fabs(hi[i]));
        lo[i] -= pad;
        hi[i] += pad;
    }
}

void prim_surface(const prim_t *pr, const hit_t *h, const double o[3], const double d[3], surface_t *s)
{
    s->material = pr->material;
    for (int i = 0; i < 3; i++)
        s->p[i] = o[i] + h->t * d[i];
    switch (pr->type) {
    case PRIM_SPHERE:
        sub3(s->p, pr->p, s->ng);
        pseq_normalize3(s->ng);
        for (int i = 0; i < 3; i++) /* back onto the surface, for precision */
            s->p[i] = pr->p[i] + pr->r * s->ng[i];
        break;
    case PRIM_TRIANGLE: {
        double b0 = 1 - h->b1 - h->b2;
        for (int i = 0; i < 3; i++)
            s->p[i] = pr->p[i] + h->b1 * pr->u[i] + h->b2 * pr->v[i];
        pseq_cross3(pr->u, pr->v, s->ng);
        pseq_normalize3(s->ng);
        if (pr->normals) {
            const float *n = pr->normals;
            for (int i = 0; i < 3; i++)
                s->ns[i] = b0 * n[i] + h->b1 * n[3 + i] + h->b2 * n[6 + i];
            if (pseq_normalize3(s->ns) > 0)
                return;
        }
        break;
    }
    case PRIM_PARALLELOGRAM:
        pseq_cross3(pr->u, pr->v, s->ng);
        pseq_normalize3(s->ng);
        break;
    case PRIM_TUBE: {
        double w[3];
        sub3(s->p, pr->p, w);
        double z = pseq_dot3(w, pr->u);
        for (int i = 0; i < 3; i++)
            s->ng[i] = w[i] - z * pr->u[i];
        pseq_normalize3(s->ng);
        break;
    }
    default:
        for (int i = 0; i < 3; i++)
            s->ng[i] = pr->u[i];
        break;
    }
    for (int i = 0; i < 3; i++)
        s->ns[i] = s->ng[i];
}
