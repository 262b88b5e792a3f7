/* depth_proxy.c — the depth proxy of a probe volume from parallax along its
 * path: a plane sweep over inverse depth (spec/depth-proxy.md §2), and the
 * query ray of the `depth` mode (§3). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "depth_proxy.h"
#include "env_internal.h"
#include "env_position.h"
#include "pseq_mapping.h"
#include "libformat/util/parallel.h"
#include "libformat/util/vecmath.h"

#define PROXY_SLICES 16    /* proxy slices along the path (§2.1) */
#define PROXY_DOWN 4       /* volume texels per proxy cell side */
#define PROXY_SUB 3        /* sample directions per cell side */
#define PROXY_LAMBDAS 41   /* candidate inverse depths 0 .. PROXY_LAMBDA_MAX */
#define PROXY_LAMBDA_MAX 5.0  /* 1/m: nearest surface 20 cm from the path */
#define PROXY_BASELINE 0.15   /* longest baseline as a fraction of the path's length */
#define PROXY_TRUNCATE 0.5    /* the most one term of the cost counts (log luminance) */
#define PROXY_UNIQUE 0.7      /* the minimum's cost at most this of any other local minimum's */
#define PROXY_NEIGHBOURS 6    /* at ±1/4, ±1/2, ±1 of it (multi-baseline, §2.2) */

typedef struct build {
    const pseq_env_volume_t *v;
    env_depth_proxy_t *p;
    uint32_t *ref;       /* [count] reference slice of each proxy slice */
    uint32_t (*nb)[PROXY_NEIGHBOURS]; /* [count] its neighbours */
    double eps;          /* luminance floor of the log cost */
} build_t;

/* The axis point from which slice k saw direction u: its virtual viewpoint
 * (environment1d.md §3), taken on the axis. */
void env_depth_viewpoint(const pseq_env_volume_t *v, uint32_t k, const double u[3], double V[3])
{
    double a = v->z[k] + env_offset_from_cos(v, pseq_dot3(u, v->camera[k])) * v->camera_axial[k];
    for (int i = 0; i < 3; i++)
        V[i] = v->rec.axis_origin[i] + a * v->rec.axis_direction[i];
}

/* §2.2: for each cell of a row, the cost of each candidate λ is the summed
 * difference of log luminance between the reference slice's view of the
 * cell's sample directions and the neighbours' views of the points at
 * depth 1/λ along them; the cell takes the minimum if it stands out. */
static void build_rows(void *user, size_t begin, size_t end, int thread)
{
    (void)thread;
    build_t *b = user;
    const pseq_env_volume_t *v = b->v;
    env_depth_proxy_t *p = b->p;
    enum { NS = PROXY_SUB * PROXY_SUB };
    for (size_t row = begin; row < end; row++) {
        uint32_t j = (uint32_t)(row / p->height), y = (uint32_t)(row % p->height);
        uint32_t k = b->ref[j];
        for (uint32_t x = 0; x < p->width; x++) {
            double u[NS][3], V[NS][3], ref[NS];
            int ns = 0;
            for (int sy = 0; sy < PROXY_SUB; sy++)
                for (int sx = 0; sx < PROXY_SUB; sx++) {
                    double uu = (x + (sx + 0.5) / PROXY_SUB) / p->width, vv = (y + (sy + 0.5) / PROXY_SUB) / p->height;
                    if (!pseq_mapping_direction(p->mapping, uu, vv, u[ns]))
                        continue;
                    pseq_normalize3(u[ns]);
                    float c[3];
                    pseq_env_volume_environment(v, k, u[ns], c);
                    ref[ns] = log(b->eps + pseq_luminance(c));
                    env_depth_viewpoint(v, k, u[ns], V[ns]);
                    ns++;
                }
            double cost[PROXY_LAMBDAS];
            for (int i = 0; i < PROXY_LAMBDAS; i++) {
                double lambda = PROXY_LAMBDA_MAX * i / (PROXY_LAMBDAS - 1), sum = 0;
                for (int s = 0; s < ns; s++)
                    for (int n = 0; n < PROXY_NEIGHBOURS; n++) {
                        double X[3], w[3];
                        uint32_t kn = b->nb[j][n];
                        if (i == 0) { /* at infinity every probe sees u itself */
                            memcpy(w, u[s], sizeof w);
                        } else {
                            for (int c = 0; c < 3; c++)
                                X[c] = V[s][c] + u[s][c] / lambda;
                            double Vn[3];
                            env_depth_viewpoint(v, kn, u[s], Vn);
                            for (int c = 0; c < 3; c++)
                                w[c] = X[c] - Vn[c];
                        }
                        float c[3];
                        pseq_env_volume_environment(v, kn, w, c);
                        /* truncated (a lamp seen through a slit in one view and
                         * not the next is one mismatch, not thirteen) */
                        double diff = fabs(log(b->eps + pseq_luminance(c)) - ref[s]);
                        sum += diff < PROXY_TRUNCATE ? diff : PROXY_TRUNCATE;
                    }
                cost[i] = sum;
            }
            int best = 0;
            for (int i = 1; i < PROXY_LAMBDAS; i++)
                if (cost[i] < cost[best])
                    best = i;
            double lambda = -1, terms = (double)PROXY_NEIGHBOURS * (ns > 0 ? ns : 1);
            /* a minimum away from infinity by more than 1% in luminance per
             * term and 20% of the cost at infinity; textureless cells (flat
             * cost) stay far, where the lookup is plain reprojection */
            /* the best local minimum elsewhere (beyond two steps): a pattern
             * that matches itself at another depth too (slats near the
             * probes' resolution, a lamp seen through them) is ambiguous */
            double second = INFINITY;
            for (int i = 0; i < PROXY_LAMBDAS; i++)
                if (abs(i - best) > 2 && (i == 0 || cost[i] <= cost[i - 1]) &&
                    (i == PROXY_LAMBDAS - 1 || cost[i] <= cost[i + 1]) && cost[i] < second)
                    second = cost[i];
            if (best > 0 && (cost[0] - cost[best]) / terms > 0.01 && cost[best] < 0.8 * cost[0] &&
                cost[best] < PROXY_UNIQUE * second) {
                double off = 0;
                if (best < PROXY_LAMBDAS - 1) { /* parabola through the minimum and its neighbours */
                    double a = cost[best - 1], c0 = cost[best], c1 = cost[best + 1], den = a - 2 * c0 + c1;
                    if (den > 0)
                        off = 0.5 * (a - c1) / den;
                }
                lambda = PROXY_LAMBDA_MAX * (best + off) / (PROXY_LAMBDAS - 1);
            } else if (best == 0 && cost[0] < PROXY_UNIQUE * second) {
                lambda = 0; /* far: the views agree where they look alike */
            }
            p->inverse[((size_t)j * p->height + y) * p->width + x] = (float)lambda;
        }
    }
}

/* The slice nearest axial position z, clamped into the volume. */
static uint32_t slice_near(const pseq_env_volume_t *v, double z)
{
    return env_nearest(v, z);
}

pseq_result_t env_depth_proxy_build(const pseq_env_volume_t *v, int threads, env_depth_proxy_t **out)
{
    *out = NULL;
    const pseq_volume_t *r = &v->rec;
    env_depth_proxy_t *p = calloc(1, sizeof *p);
    if (!p)
        return PSEQ_ERR_OUT_OF_MEMORY;
    p->count = r->count < PROXY_SLICES ? r->count : PROXY_SLICES;
    p->width = r->width / PROXY_DOWN > 8 ? r->width / PROXY_DOWN : 8;
    p->height = r->height / PROXY_DOWN > 4 ? r->height / PROXY_DOWN : 4;
    p->mapping = r->mapping;
    build_t b = { v, p, NULL, NULL, 0 };
    p->z = calloc(p->count, sizeof *p->z);
    p->inverse = calloc((size_t)p->count * p->width * p->height, sizeof *p->inverse);
    b.ref = calloc(p->count, sizeof *b.ref);
    b.nb = calloc(p->count, sizeof *b.nb);
    if (!p->z || !p->inverse || !b.ref || !b.nb) {
        free(b.ref);
        free(b.nb);
        env_depth_proxy_free(&p);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    double z0 = v->z[0], z1 = v->z[r->count - 1], base = PROXY_BASELINE * (z1 - z0);
    for (uint32_t j = 0; j < p->count; j++) {
        uint32_t k = p->count > 1 ? (uint32_t)llround((double)j * (r->count - 1) / (p->count - 1)) : 0;
        b.ref[j] = k;
        p->z[j] = v->z[k];
        /* neighbours at three baselines either side (several baselines
         * keep a periodic pattern, such as slats, from matching itself one
         * period off: Okutomi & Kanade 1993); near an end, mirrored inside */
        for (int m = 0; m < 3; m++) {
            double bm = base / (1 << (2 - m)), lo = v->z[k] - bm, hi = v->z[k] + bm;
            if (lo < z0)
                lo = v->z[k] + 2 * bm;
            if (hi > z1)
                hi = v->z[k] - 2 * bm;
            b.nb[j][2 * m] = slice_near(v, lo);
            b.nb[j][2 * m + 1] = slice_near(v, hi);
        }
    }
    /* the log cost's floor: 1% of the mean luminance of the middle slice */
    double mean = 0;
    uint32_t mid = r->count / 2, nmean = 0;
    for (size_t i = 0; i < v->slice_texels; i += 7, nmean++) {
        float c[3];
        env_texel(v, mid, i, c);
        mean += pseq_luminance(c);
    }
    b.eps = 0.01 * (nmean ? mean / nmean : 1) + 1e-12;
    p->eps = b.eps;
    pseq_parallel_for_dynamic(threads > 0 ? threads : pseq_cpu_count(), (size_t)p->count * p->height, 1,
                              build_rows, &b);
    free(b.ref);
    free(b.nb);
    *out = p;
    return PSEQ_OK;
}

static void set_source_cells(env_depth_proxy_t *p, const pseq_env_volume_t *v, const double X[3], double radius,
                             int unsupported);

void env_depth_proxy_add_source(env_depth_proxy_t *p, const pseq_env_volume_t *v, const double X[3], double radius)
{
    int added = 0; /* kept for §3 (full: the cells only) */
    if (p->sources < sizeof p->source / sizeof p->source[0]) {
        /* its radius in metres: the angular radius (which holds the image's
         * blur, one texel more) at its distance from the middle of the path */
        double A[3], w[3], zm = 0.5 * (v->z[0] + v->z[v->rec.count - 1]);
        for (int i = 0; i < 3; i++) {
            A[i] = v->rec.axis_origin[i] + zm * v->rec.axis_direction[i];
            w[i] = X[i] - A[i];
        }
        double *q = p->source[p->sources];
        memcpy(q, X, 3 * sizeof *q);
        q[3] = radius * sqrt(pseq_dot3(w, w));
        p->bars_fit[p->sources] = -2;
        p->has_bars[p->sources++] = 0;
        added = 1;
    }
    set_source_cells(p, v, X, radius, 0);
    if (added) {
        uint32_t i = p->sources - 1;
        env_depth_fit_bars(p, v, i);
        if (p->occluded[i] && !p->has_bars[i]) /* §2.4 step 6 */
            set_source_cells(p, v, X, radius, 1);
    }
}

/* §2.3: the cells about source X's image in every slice take its inverse
 * distance, or the unsupported mark (§2.4 step 6). */
static void set_source_cells(env_depth_proxy_t *p, const pseq_env_volume_t *v, const double X[3], double radius,
                             int unsupported)
{
    /* a cell's half diagonal, in radians, at the map's finest (the equator
     * of a latlong map, the centre of an octahedral one) */
    double cell = 2 * PSEQ_PI / p->width * (p->mapping == PSEQ_MAP_LATLONG ? 1.0 : 0.5) * 0.7071;
    for (uint32_t j = 0; j < p->count; j++) {
        double A[3], w[3];
        for (int i = 0; i < 3; i++)
            A[i] = v->rec.axis_origin[i] + p->z[j] * v->rec.axis_direction[i];
        for (int i = 0; i < 3; i++)
            w[i] = X[i] - A[i];
        double r = pseq_normalize3(w);
        if (!(r > 0))
            continue;
        float lambda = unsupported ? ENV_DEPTH_UNSUPPORTED : (float)(1 / r);
        double reach = cos(radius + cell);
        for (uint32_t y = 0; y < p->height; y++)
            for (uint32_t x = 0; x < p->width; x++) {
                double u[3];
                if (!pseq_mapping_direction(p->mapping, (x + 0.5) / p->width, (y + 0.5) / p->height, u))
                    continue;
                pseq_normalize3(u);
                if (pseq_dot3(u, w) >= reach)
                    p->inverse[((size_t)j * p->height + y) * p->width + x] = lambda;
            }
    }
}

void env_depth_proxy_free(env_depth_proxy_t **p)
{
    if (p && *p) {
        free((*p)->z);
        free((*p)->inverse);
        free(*p);
        *p = NULL;
    }
}

double env_depth_proxy_inverse(const env_depth_proxy_t *p, double z, const double u[3])
{
    uint32_t j0 = 0, j1 = 0;
    double t = 0;
    if (p->count > 1 && z > p->z[0]) {
        if (z >= p->z[p->count - 1]) {
            j0 = j1 = p->count - 1;
        } else {
            while (j0 + 2 < p->count && p->z[j0 + 1] <= z)
                j0++;
            j1 = j0 + 1;
            t = (z - p->z[j0]) / (p->z[j1] - p->z[j0]);
        }
    }
    double mu, mv;
    texel_footprint_t f;
    env_position(p->mapping, u, &mu, &mv); /* the lookup's own polynomial (env_position.h) */
    texel_footprint(p->mapping, p->width, p->height, mu, mv, &f);
    size_t cells = (size_t)p->width * p->height;
    const float *a = p->inverse + j0 * cells, *b = p->inverse + j1 * cells;
    /* unknown cells (< 0) are left out and the others' weights
     * renormalised: unknown is not far, and blending it in as λ = 0 would
     * put the surface at twice its distance halfway to it */
    double l = 0, known = 0;
    for (int i = 0; i < 4; i++) {
        float x = a[f.index[i]], y = b[f.index[i]];
        double wx = f.weight[i] * (1 - t), wy = f.weight[i] * t;
        /* a tap whose depth the probes do not support (a source's image
         * behind an occluder no bars explain, §2.4 step 6): the lookup is
         * reprojected's exactly */
        if ((x <= ENV_DEPTH_UNSUPPORTED && wx > 0) || (y <= ENV_DEPTH_UNSUPPORTED && wy > 0))
            return -1;
        if (x >= 0)
            l += wx * x, known += wx;
        if (y >= 0)
            l += wy * y, known += wy;
    }
    return known > 1e-6 ? l / known : 0;
}

/* The far root t ≥ 0 of |P + t·d − A| = r (d unit): where the ray leaves
 * the sphere of radius r about A; the point nearest A if it never reaches it. */
static double sphere_exit(const double w[3], const double d[3], double r)
{
    double b = pseq_dot3(w, d), c = pseq_dot3(w, w) - r * r, disc = b * b - c;
    double t = disc >= 0 ? -b + sqrt(disc) : -b;
    return t > 0 ? t : 0;
}

double env_depth_ray(const env_depth_proxy_t *p, const double origin[3], const double axis[3], const double P[3],
                     const double d[3], double A[3], double u[3])
{
    double zp = pseq_ray_axis_projection(origin, axis, P, d);
    for (int i = 0; i < 3; i++)
        A[i] = origin[i] + zp * axis[i];
    const double A0[3] = { A[0], A[1], A[2] };
    memcpy(u, d, 3 * sizeof *u);
    double w[3] = { P[0] - A[0], P[1] - A[1], P[2] - A[2] };
    double lambda = env_depth_proxy_inverse(p, zp, d), t = INFINITY;
    /* §3: Q on the ray with |Q − A|·λ(dir(Q − A)) = 1, by fixed-point
     * iteration from λ(d); two steps (the proxy is smooth at its cells'
     * scale, and the first already moves u most of the way) */
    for (int it = 0; it < 2 && lambda > 1e-6; it++) {
        t = sphere_exit(w, d, 1 / lambda);
        double q[3] = { w[0] + t * d[0], w[1] + t * d[1], w[2] + t * d[2] };
        if (!(pseq_normalize3(q) > 0))
            break;
        memcpy(u, q, sizeof q);
        if (it == 0) {
            lambda = env_depth_proxy_inverse(p, zp, u);
            /* no surface where the first step moved to (the proxy far or
             * unsupported there: a depth edge, a slat's against the sky
             * through its gap): the fixed point has nothing to settle on,
             * and the lookup is reprojected's (§3 step 2) */
            if (lambda <= 1e-6) {
                lambda = -1;
                break;
            }
        }
    }
    if (lambda < 0) {
        t = INFINITY;
        memcpy(u, d, 3 * sizeof *u);
    }
    /* §3: a compact source the ray passes (within its radius) before the
     * proxy's surface is what it meets: Q is the ray's point nearest it */
    for (uint32_t i = 0; i < p->sources; i++) {
        const double *X = p->source[i];
        if (p->occluded[i] && !p->has_bars[i]) /* §2.4 step 6: P's visibility of it unknown */
            continue;
        double x[3] = { X[0] - P[0], X[1] - P[1], X[2] - P[2] }, tc = pseq_dot3(x, d);
        /* the proxy holds the source's own depth about its image, so the
         * surface the fixed point found may lie just before the source */
        if (!(tc > 0 && tc - X[3] < t) || pseq_dot3(x, x) - tc * tc > X[3] * X[3])
            continue;
        /* §3 step 2: behind bars, the source as seen from the axis point that
         * shares P's visibility of it (the same shadow plane) */
        double zb = env_depth_bars_axial(p, i, origin, axis, P), Ai[3], q[3];
        for (int c = 0; c < 3; c++) {
            Ai[c] = isnan(zb) ? A0[c] : origin[c] + zb * axis[c];
            q[c] = P[c] + tc * d[c] - Ai[c];
        }
        if (pseq_normalize3(q) > 0) {
            t = tc;
            memcpy(u, q, sizeof q);
            memcpy(A, Ai, sizeof Ai);
        }
    }
    return t;
}
