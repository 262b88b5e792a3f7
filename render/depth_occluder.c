/* depth_occluder.c — the occluder layer in front of a compact source
 * (spec/depth-proxy.md §2.4, §3 step 2): a lamp seen through bars is two layers,
 * its radiance at the lamp and its visibility at the bars. A 1-D capture
 * sees the visibility only along the path; bars make it constant on planes
 * through the lamp that contain them, so the direction of the bars carries
 * it off the path. That direction is fitted here from the probes
 * themselves: the light the proxy's surfaces show against the visibility
 * the path saw, carried to each surface point along the candidate planes. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "depth_proxy.h"
#include "env_internal.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"

#define BARS_STEPS 180     /* candidate bar directions over half a turn (1°) */
#define BARS_MIN_RANGE 0.7 /* ln: the lamp's visibility along the path must vary by 2× */
#define BARS_MIN_SAMPLES 200
#define BARS_MIN_CORR 0.3  /* Pearson correlation the best direction must reach (§2.4) */
#define BARS_MIN_SLANT 0.1 /* |n·e|: planes nearly along the path meet it nowhere useful */
#define BARS_AWAY 0.35     /* rad: surface samples this far from the source's direction */

/* The axial position where the plane through F and X containing b meets
 * the axis (origin o, direction e), NAN if it runs (nearly) along it. */
static double plane_axial(const double o[3], const double e[3], const double b[3], const double X[3],
                          const double F[3])
{
    double w[3] = { X[0] - F[0], X[1] - F[1], X[2] - F[2] }, n[3];
    pseq_cross3(b, w, n);
    if (!(pseq_normalize3(n) > 0))
        return NAN;
    double den = pseq_dot3(n, e);
    if (fabs(den) < BARS_MIN_SLANT)
        return NAN;
    double f[3] = { F[0] - o[0], F[1] - o[1], F[2] - o[2] };
    return pseq_dot3(n, f) / den;
}

/* ln visibility (luminance) along the path, linear between slices */
static double vis_at(const pseq_env_volume_t *v, const double *vis, double z)
{
    uint32_t n = v->rec.count, k = env_nearest(v, z);
    if (k > 0 && v->z[k] > z)
        k--;
    if (k + 1 >= n)
        return vis[n - 1];
    double t = (z - v->z[k]) / (v->z[k + 1] - v->z[k]);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    return vis[k] + t * (vis[k + 1] - vis[k]);
}

typedef struct fit {
    const pseq_env_volume_t *v;
    const double *vis, (*F)[3], *Y;
    size_t m;
    double e1[3], e2[3];
    const double *X;
} fit_t;

/* Pearson correlation between the light at the surface points and the
 * path's visibility carried to them along the planes of b(θ); −2 where too
 * few planes meet the path */
static double correlation(const fit_t *f, double theta)
{
    const pseq_env_volume_t *v = f->v;
    const double *o = v->rec.axis_origin, *e = v->rec.axis_direction;
    uint32_t n = v->rec.count;
    double b[3];
    for (int c = 0; c < 3; c++)
        b[c] = cos(theta) * f->e1[c] + sin(theta) * f->e2[c];
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
    size_t cnt = 0;
    for (size_t q = 0; q < f->m; q++) {
        double z = plane_axial(o, e, b, f->X, f->F[q]);
        if (!(z >= v->z[0] && z <= v->z[n - 1]))
            continue;
        double a = vis_at(v, f->vis, z), y = f->Y[q];
        sx += a, sy += y, sxx += a * a, syy += y * y, sxy += a * y;
        cnt++;
    }
    if (cnt < BARS_MIN_SAMPLES)
        return -2;
    double vx = sxx - sx * sx / cnt, vy = syy - sy * sy / cnt, cov = sxy - sx * sy / cnt;
    return vx > 0 && vy > 0 ? cov / sqrt(vx * vy) : -2;
}

/* The mean luminance slice k shows within angle rho of w (unit): 5 × 5
 * directions across the cone. */
static double cone_mean(const pseq_env_volume_t *v, uint32_t k, const double w[3], double rho)
{
    double a[3] = { fabs(w[0]) < 0.9 ? 1 : 0, fabs(w[0]) < 0.9 ? 0 : 1, 0 }, e1[3], e2[3], sum = 0;
    pseq_cross3(w, a, e1);
    pseq_normalize3(e1);
    pseq_cross3(w, e1, e2);
    for (int y = -2; y <= 2; y++)
        for (int x = -2; x <= 2; x++) {
            double u[3];
            for (int c = 0; c < 3; c++)
                u[c] = w[c] + rho * 0.5 * (x * e1[c] + y * e2[c]);
            pseq_normalize3(u);
            float rgb[3];
            pseq_env_volume_environment(v, k, u, rgb);
            sum += pseq_luminance(rgb);
        }
    return sum / 25;
}

void env_depth_fit_bars(env_depth_proxy_t *p, const pseq_env_volume_t *v, uint32_t i)
{
    const double *X = p->source[i], *o = v->rec.axis_origin, *e = v->rec.axis_direction;
    uint32_t n = v->rec.count;
    p->has_bars[i] = 0;
    p->occluded[i] = 0;
    if (n < 8)
        return;
    double *vis = malloc(n * sizeof *vis), *cone = malloc(n * sizeof *cone);
    size_t cells = (size_t)p->count * p->width * p->height;
    double (*F)[3] = malloc(cells * sizeof *F), *Y = malloc(cells * sizeof *Y);
    if (!vis || !cone || !F || !Y)
        goto done;
    /* the lamp as each slice sees it: its reading towards X, ln */
    double lo = INFINITY, hi = -INFINITY;
    for (uint32_t k = 0; k < n; k++) {
        /* from its virtual viewpoint for that direction (iterated once, as
         * the viewpoint depends on the direction) */
        double w[3], V[3];
        for (int c = 0; c < 3; c++)
            w[c] = X[c] - (o[c] + v->z[k] * e[c]);
        for (int it = 0; it < 2; it++) {
            pseq_normalize3(w);
            env_depth_viewpoint(v, k, w, V);
            for (int c = 0; c < 3; c++)
                w[c] = X[c] - V[c];
        }
        double dist = pseq_normalize3(w);
        float rgb[3];
        pseq_env_volume_environment(v, k, w, rgb);
        vis[k] = log(p->eps + pseq_luminance(rgb));
        lo = fmin(lo, vis[k]);
        hi = fmax(hi, vis[k]);
        cone[k] = log(p->eps + cone_mean(v, k, w, 2 * X[3] / dist + 2 * PSEQ_PI / v->rec.width));
    }
    /* step 6: occluded when the light of the source's whole cone (its image
     * and blur: not its centre's reading, which also varies with a
     * sub-texel image's phase) varies along the path by 2×, between its
     * 10th and 90th percentiles (a stray slice is not an occluder) */
    double cone_lo = env_percentile(cone, n, 0.1);
    p->occluded[i] = env_percentile(cone, n, 0.9) - cone_lo >= BARS_MIN_RANGE;
    if (hi - lo < BARS_MIN_RANGE) /* no occluder the path saw */
        goto done;
    /* surface points of the proxy and the light they show, away from the
     * source's own image (whose cells hold the source's depth) */
    size_t m = 0;
    for (uint32_t j = 0; j < p->count; j++) {
        uint32_t k = env_nearest(v, p->z[j]);
        double A[3], x[3];
        for (int c = 0; c < 3; c++) {
            A[c] = o[c] + p->z[j] * e[c];
            x[c] = X[c] - A[c];
        }
        pseq_normalize3(x);
        for (uint32_t y = 0; y < p->height; y++)
            for (uint32_t xx = 0; xx < p->width; xx++) {
                float l = p->inverse[((size_t)j * p->height + y) * p->width + xx];
                double u[3];
                if (!(l > 0.05f) ||
                    !pseq_mapping_direction(p->mapping, (xx + 0.5) / p->width, (y + 0.5) / p->height, u))
                    continue;
                pseq_normalize3(u);
                if (pseq_dot3(u, x) > cos(BARS_AWAY))
                    continue;
                float rgb[3];
                pseq_env_volume_environment(v, k, u, rgb);
                for (int c = 0; c < 3; c++)
                    F[m][c] = A[c] + u[c] / l;
                Y[m++] = log(p->eps + pseq_luminance(rgb));
            }
    }
    /* candidate bar directions b(θ) across the line of sight from the
     * middle of the path: the one whose planes carry the path's visibility
     * best onto the surfaces (Pearson correlation) */
    double zm = 0.5 * (v->z[0] + v->z[n - 1]), w0[3], e1[3], e2[3];
    for (int c = 0; c < 3; c++)
        w0[c] = X[c] - (o[c] + zm * e[c]);
    pseq_normalize3(w0);
    /* e₁ across both the path and the line of sight (a source on the
     * axis's line has no bars the path could tell apart: no fit) */
    pseq_cross3(e, w0, e1);
    if (!(pseq_normalize3(e1) > 1e-3))
        goto done;
    pseq_cross3(w0, e1, e2);
    fit_t fit = { v, vis, F, Y, m, { e1[0], e1[1], e1[2] }, { e2[0], e2[1], e2[2] }, X };
    double best = -2, best_theta = 0, coarse[BARS_STEPS];
    int at = 0;
    for (int s = 0; s < BARS_STEPS; s++) { /* 1° */
        double theta = PSEQ_PI * s / BARS_STEPS, r = coarse[s] = correlation(&fit, theta);
        if (r > best)
            best = r, best_theta = theta, at = s;
    }
    /* it must stand out: twice any correlation more than 15° away (a
     * pattern the path saw that bars do not explain fits no direction) */
    double other = 0;
    for (int s = 0; s < BARS_STEPS; s++) {
        int gap = abs(s - at);
        if (gap > BARS_STEPS / 2)
            gap = BARS_STEPS - gap;
        if (gap * 180 / BARS_STEPS > 15)
            other = fmax(other, coarse[s]);
    }
    /* then the peak's centroid over ±5° at 0.25° (above 70% of its
     * height): the correlation is noisy at fine steps, its peak is not */
    enum { FINE = 20 };
    double centre = best_theta, step = PSEQ_PI / BARS_STEPS / 4, r[2 * FINE + 1], top = best;
    for (int s = -FINE; s <= FINE; s++)
        top = fmax(top, r[s + FINE] = correlation(&fit, centre + step * s));
    double sw = 0, st = 0;
    for (int s = -FINE; s <= FINE; s++)
        if (r[s + FINE] > 0.7 * top)
            sw += r[s + FINE] - 0.7 * top, st += (r[s + FINE] - 0.7 * top) * s;
    best = top;
    if (sw > 0)
        best_theta = centre + step * st / sw;
    if (best >= BARS_MIN_CORR && best > 2 * other) {
        for (int c = 0; c < 3; c++)
            p->bars[i][c] = cos(best_theta) * e1[c] + sin(best_theta) * e2[c];
        p->has_bars[i] = 1;
    }
    p->bars_fit[i] = best;
done:
    free(vis);
    free(cone);
    free(F);
    free(Y);
}

double env_depth_bars_axial(const env_depth_proxy_t *p, uint32_t i, const double origin[3], const double axis[3],
                            const double P[3])
{
    if (!p->has_bars[i])
        return NAN;
    double z = plane_axial(origin, axis, p->bars[i], p->source[i], P);
    return z >= p->z[0] && z <= p->z[p->count - 1] ? z : NAN;
}
