/* dir_tables.c — tabulated direction distributions of a light at positions
 * along an axis, interpolated in z (spec/environment1d.md §7).
 *
 * Cells are a latitude–longitude grid about a pole: row r spans polar angles
 * [π·r/nv, π·(r+1)/nv], column i azimuths [2π·i/nu, 2π·(i+1)/nu], so rows
 * near the pole are as finely sampled in angle as the equator. Within a cell
 * directions are drawn uniformly in solid angle (cos θ uniform), so the
 * density of a cell is its probability over its solid angle. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dist2d.h"
#include "libformat/util/parallel.h"
#include "pseq_light.h"
#include "pseq_records.h"
#include "libformat/util/vecmath.h"

struct pseq_dir_tables {
    pseq_dir_tables_options_t opt;
    double ex[3], ey[3], ez[3]; /* cell frame: ez the pole */
    double *cos_edge;           /* [nv+1] cos of each row's polar edges, decreasing */
    double *omega;              /* [nv] solid angle of one cell of each row */
    double *edge_cs;            /* [nu+1][2] cos, sin of each column's first azimuth (2π·i/nu) */
    float *conditional;         /* [count+1][nv][nu]; table `count` is the path-wide mean */
    float *marginal;            /* [count+1][nv] */
    double *total;              /* [count+1] sampling weight of each table */
    double *power;              /* [count] ∫ Y dω at each position (the cells' means) */
    int borrowed;               /* the four arrays above point into a stored record (read only) */
    double mean_power;          /* their mean */
    double spacing_inverse;     /* 1 / distance between table positions */
    pseq_radiance_fn radiance;
    const void *ctx;
    int failed;
};

static dist2d_t table(const pseq_dir_tables_t *t, uint32_t j)
{
    size_t cells = (size_t)t->opt.nu * t->opt.nv;
    dist2d_t d = { t->opt.nu, t->opt.nv, t->marginal + (size_t)j * t->opt.nv, t->conditional + j * cells };
    return d;
}

static double position(const pseq_dir_tables_t *t, uint32_t j)
{
    if (t->opt.count < 2)
        return t->opt.z_first;
    return t->opt.z_first + (t->opt.z_last - t->opt.z_first) * j / (t->opt.count - 1);
}

static void cell_direction(const pseq_dir_tables_t *t, double cos_theta, double phi, double d[3])
{
    double s = sqrt(fmax(0.0, 1 - cos_theta * cos_theta));
    double c = cos(phi) * s, n = sin(phi) * s;
    for (int k = 0; k < 3; k++)
        d[k] = c * t->ex[k] + n * t->ey[k] + cos_theta * t->ez[k];
}

/* Luminance y[i] of the light at Ps[i] from dirs[i] (0 where negative or
 * not finite), through the batch lookup when the light has one. */
static void luminances(const pseq_dir_tables_t *t, size_t n, const double *Ps, const double *dirs, float *rgb,
                       double *y)
{
    if (t->opt.radiance_batch)
        t->opt.radiance_batch(t->ctx, n, Ps, dirs, rgb);
    else
        for (size_t i = 0; i < n; i++)
            t->radiance(t->ctx, Ps + 3 * i, dirs + 3 * i, rgb + 3 * i);
    for (size_t i = 0; i < n; i++) {
        double l = 0.2126 * rgb[3 * i] + 0.7152 * rgb[3 * i + 1] + 0.0722 * rgb[3 * i + 2];
        y[i] = l > 0 && isfinite(l) ? l : 0;
    }
}

/* A cell's weight is its solid angle times ½(mean + peak) of its luminance:
 * the mean over subsamples² stratified taps, the peak over those and its
 * four corners (spec/environment1d.md §7.1). The mean alone misses a source
 * smaller than a cell whose bilinear fringe reaches into cells none of
 * whose taps fall on it: such a cell would get a density far below its
 * integrand, and the light's estimate a variance without bound (f/p). With
 * the peak the density is never far below L within a cell, at the cost of a
 * few samples more on bright edges. Corners are shared between cells, so
 * they are tabulated once per table; lookups go a row at a time. */
static void build_one(pseq_dir_tables_t *t, size_t j)
{
    uint32_t nu = t->opt.nu, nv = t->opt.nv, s = t->opt.subsamples;
    size_t row = (size_t)nu * s * s > nu + 1 ? (size_t)nu * s * s : nu + 1; /* lookups per row at most */
    double *w = malloc(sizeof *w * nu * nv), *corner = malloc(sizeof *corner * (nu + 1) * (nv + 1));
    double *Ps = malloc(sizeof *Ps * 3 * row), *dirs = malloc(sizeof *dirs * 3 * row), *y = malloc(sizeof *y * row);
    float *rgb = malloc(sizeof *rgb * 3 * row);
    if (!w || !corner || !Ps || !dirs || !y || !rgb) {
        t->failed = 1;
        goto done;
    }
    double z = position(t, (uint32_t)j);
    for (size_t i = 0; i < row; i++)
        for (int k = 0; k < 3; k++)
            Ps[3 * i + k] = t->opt.origin[k] + z * t->opt.axis[k];
    for (uint32_t r = 0; r <= nv; r++) {
        for (uint32_t i = 0; i <= nu; i++)
            cell_direction(t, t->cos_edge[r], 2 * PSEQ_PI * i / nu, dirs + 3 * i);
        luminances(t, nu + 1, Ps, dirs, rgb, corner + (size_t)r * (nu + 1));
    }
    double power = 0;
    for (uint32_t r = 0; r < nv; r++) {
        /* taps in the order cell i, row b, column a */
        for (uint32_t i = 0; i < nu; i++)
            for (uint32_t b = 0; b < s; b++) {
                double theta = PSEQ_PI * (r + (b + 0.5) / s) / nv;
                for (uint32_t a = 0; a < s; a++) {
                    double phi = 2 * PSEQ_PI * (i + (a + 0.5) / s) / nu;
                    cell_direction(t, cos(theta), phi, dirs + 3 * (((size_t)i * s + b) * s + a));
                }
            }
        luminances(t, (size_t)nu * s * s, Ps, dirs, rgb, y);
        for (uint32_t i = 0; i < nu; i++) {
            const double *c0 = corner + (size_t)r * (nu + 1) + i, *c1 = c0 + nu + 1;
            double acc = 0, wsum = 0, peak = fmax(fmax(c0[0], c0[1]), fmax(c1[0], c1[1]));
            for (uint32_t b = 0; b < s; b++) {
                double st = sin(PSEQ_PI * (r + (b + 0.5) / s) / nv);
                for (uint32_t a = 0; a < s; a++) {
                    double yy = y[((size_t)i * s + b) * s + a];
                    acc += yy * st;
                    wsum += st;
                    peak = fmax(peak, yy);
                }
            }
            double mean = wsum > 0 ? acc / wsum : 0;
            w[(size_t)r * nu + i] = 0.5 * (mean + peak) * t->omega[r];
            power += mean * t->omega[r];
        }
    }
    dist2d_t d = table(t, (uint32_t)j);
    t->total[j] = dist2d_build(nu, nv, w, (float *)d.conditional, (float *)d.marginal);
    t->power[j] = power;
done:
    free(w);
    free(corner);
    free(Ps);
    free(dirs);
    free(y);
    free(rgb);
}

static void build_range(void *ctx, size_t begin, size_t end, int thread)
{
    (void)thread;
    for (size_t j = begin; j < end; j++)
        build_one(ctx, j);
}

/* The path-wide mean, from the stored tables in order (deterministic). */
static int build_global(pseq_dir_tables_t *t)
{
    uint32_t nu = t->opt.nu, nv = t->opt.nv, n = t->opt.count;
    double *w = calloc((size_t)nu * nv, sizeof *w);
    if (!w)
        return 0;
    for (uint32_t j = 0; j < n; j++) {
        dist2d_t d = table(t, j);
        for (uint32_t r = 0; r < nv; r++)
            for (uint32_t i = 0; i < nu; i++)
                w[(size_t)r * nu + i] += t->total[j] / n * dist2d_prob(&d, i, r);
    }
    dist2d_t g = table(t, n);
    t->total[n] = dist2d_build(nu, nv, w, (float *)g.conditional, (float *)g.marginal);
    free(w);
    return 1;
}

static int frame_from_pole(const double pole[3], double ex[3], double ey[3], double ez[3])
{
    memcpy(ez, pole, 3 * sizeof *ez);
    if (!(pseq_normalize3(ez) > 0))
        return 0;
    double helper[3] = { 1, 0, 0 };
    if (fabs(ez[0]) > 0.9)
        helper[0] = 0, helper[1] = 1;
    pseq_cross3(ez, helper, ex);
    pseq_normalize3(ex);
    pseq_cross3(ez, ex, ey);
    return 1;
}

static int options_ok(const pseq_dir_tables_options_t *o)
{
    return o && o->size >= sizeof *o && o->count >= 1 && o->nu >= 2 && o->nv >= 1 && o->subsamples >= 1 &&
           o->nu <= 8192 && o->nv <= 4096 && o->subsamples <= 64 && o->global_weight >= 0 && o->global_weight < 1 &&
           isfinite(o->z_first) && isfinite(o->z_last) && (o->count < 2 || o->z_last > o->z_first);
}

/* Everything but the tables' contents: the options (axis made unit), the
 * cell frame and the per-row geometry. Shared by building and loading, so
 * both sample with bit-equal numbers. */
static pseq_result_t tables_new(pseq_dir_tables_t **out, const pseq_dir_tables_options_t *o, int normalize_axis,
                                pseq_radiance_fn radiance, const void *ctx)
{
    pseq_dir_tables_t *t = calloc(1, sizeof *t);
    if (!t)
        return PSEQ_ERR_OUT_OF_MEMORY;
    t->opt = *o;
    t->radiance = radiance;
    t->ctx = ctx;
    if (normalize_axis)
        pseq_normalize3(t->opt.axis);
    if (!frame_from_pole(o->pole, t->ex, t->ey, t->ez) || !(pseq_length3(t->opt.axis) > 0)) {
        free(t);
        return PSEQ_ERR_INVALID_ARGUMENT;
    }
    uint32_t nu = o->nu, nv = o->nv, n = o->count;
    t->cos_edge = malloc(sizeof *t->cos_edge * (nv + 1));
    t->omega = malloc(sizeof *t->omega * nv);
    t->edge_cs = malloc(sizeof *t->edge_cs * 2 * ((size_t)nu + 1));
    if (!t->cos_edge || !t->omega || !t->edge_cs) {
        pseq_dir_tables_free(&t);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    for (uint32_t r = 0; r <= nv; r++)
        t->cos_edge[r] = r == 0 ? 1.0 : r == nv ? -1.0 : cos(PSEQ_PI * r / nv);
    for (uint32_t r = 0; r < nv; r++)
        t->omega[r] = 2 * PSEQ_PI / nu * (t->cos_edge[r] - t->cos_edge[r + 1]);
    for (uint32_t i = 0; i <= nu; i++) {
        double phi = 2 * PSEQ_PI * (i % nu) / nu;
        t->edge_cs[2 * i] = cos(phi);
        t->edge_cs[2 * i + 1] = sin(phi);
    }
    t->spacing_inverse = n > 1 ? (n - 1) / (o->z_last - o->z_first) : 0;
    *out = t;
    return PSEQ_OK;
}

static void finish_power(pseq_dir_tables_t *t)
{
    t->mean_power = 0;
    for (uint32_t j = 0; j < t->opt.count; j++)
        t->mean_power += t->power[j] / t->opt.count;
}

pseq_result_t pseq_dir_tables_build(pseq_dir_tables_t **out, const pseq_dir_tables_options_t *o,
                                    pseq_radiance_fn radiance, const void *ctx)
{
    *out = NULL;
    if (!options_ok(o) || !radiance)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_dir_tables_t *t;
    pseq_result_t rc = tables_new(&t, o, 1, radiance, ctx);
    if (rc)
        return rc;
    uint32_t n = o->count;
    size_t cells = (size_t)o->nu * o->nv;
    t->conditional = malloc(sizeof *t->conditional * cells * (n + 1));
    t->marginal = malloc(sizeof *t->marginal * (size_t)o->nv * (n + 1));
    t->total = calloc(n + 1, sizeof *t->total);
    t->power = calloc(n, sizeof *t->power);
    if (!t->conditional || !t->marginal || !t->total || !t->power) {
        pseq_dir_tables_free(&t);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    pseq_parallel_for_dynamic(o->threads, n, 1, build_range, t);
    if (t->failed || !build_global(t)) {
        pseq_dir_tables_free(&t);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    finish_power(t);
    *out = t;
    return PSEQ_OK;
}

pseq_result_t pseq_dir_tables_from_record(pseq_dir_tables_t **out, const pseq_light_tables_t *rec,
                                          pseq_radiance_fn radiance, const void *ctx)
{
    *out = NULL;
    if (!rec || !radiance)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_dir_tables_options_t o = PSEQ_DIR_TABLES_OPTIONS;
    memcpy(o.origin, rec->origin, sizeof o.origin);
    memcpy(o.axis, rec->axis, sizeof o.axis);
    memcpy(o.pole, rec->pole, sizeof o.pole);
    o.z_first = rec->z_first;
    o.z_last = rec->z_last;
    o.count = rec->count;
    o.nu = rec->nu;
    o.nv = rec->nv;
    o.subsamples = rec->subsamples;
    o.global_weight = rec->global_weight;
    if (!options_ok(&o))
        return PSEQ_ERR_CORRUPT;
    pseq_dir_tables_t *t;
    /* the stored axis is the one the builder made unit: used as it is */
    pseq_result_t rc = tables_new(&t, &o, 0, radiance, ctx);
    if (rc)
        return rc == PSEQ_ERR_INVALID_ARGUMENT ? PSEQ_ERR_CORRUPT : rc;
    t->borrowed = 1;
    t->conditional = (float *)rec->conditional;
    t->marginal = (float *)rec->marginal;
    t->total = (double *)rec->total;
    t->power = (double *)rec->power;
    finish_power(t);
    *out = t;
    return PSEQ_OK;
}

void pseq_dir_tables_describe(const pseq_dir_tables_t *t, pseq_light_tables_t *rec)
{
    memcpy(rec->origin, t->opt.origin, sizeof rec->origin);
    memcpy(rec->axis, t->opt.axis, sizeof rec->axis);
    memcpy(rec->pole, t->opt.pole, sizeof rec->pole);
    rec->z_first = t->opt.z_first;
    rec->z_last = t->opt.z_last;
    rec->count = t->opt.count;
    rec->nu = t->opt.nu;
    rec->nv = t->opt.nv;
    rec->subsamples = t->opt.subsamples;
    rec->global_weight = t->opt.global_weight;
    rec->conditional = t->conditional;
    rec->marginal = t->marginal;
    rec->total = t->total;
    rec->power = t->power;
}

void pseq_dir_tables_free(pseq_dir_tables_t **pt)
{
    if (!pt || !*pt)
        return;
    pseq_dir_tables_t *t = *pt;
    free(t->cos_edge);
    free(t->omega);
    free(t->edge_cs);
    if (!t->borrowed) {
        free(t->conditional);
        free(t->marginal);
        free(t->total);
        free(t->power);
    }
    free(t);
    *pt = NULL;
}

size_t pseq_dir_tables_bytes(const pseq_dir_tables_t *t)
{
    size_t n = t->opt.count + 1;
    return n * ((size_t)t->opt.nu * t->opt.nv + t->opt.nv) * sizeof(float) + sizeof *t;
}

/* The two tables around P and the weight of the second (z interpolation). */
static void around(const pseq_dir_tables_t *t, const double P[3], uint32_t *j0, uint32_t *j1, double *tz)
{
    if (t->opt.count < 2) {
        *j0 = *j1 = 0;
        *tz = 0;
        return;
    }
    double w[3] = { P[0] - t->opt.origin[0], P[1] - t->opt.origin[1], P[2] - t->opt.origin[2] };
    double x = (pseq_dot3(w, t->opt.axis) - t->opt.z_first) * t->spacing_inverse;
    double last = t->opt.count - 1;
    if (!(x > 0)) /* also NaN */
        x = 0;
    if (x > last)
        x = last;
    uint32_t a = (uint32_t)x;
    if (a >= t->opt.count - 1)
        a = t->opt.count - 2;
    *j0 = a;
    *j1 = a + 1;
    *tz = x - a;
}

/* The density of cell (i, r) of the tables' mixture about P (j0, j1, tz from
 * around()), per steradian: §7 of spec/environment1d.md, the z-interpolated
 * pair plus the path-wide mean, each cell uniform in solid angle. */
static double cell_pdf(const pseq_dir_tables_t *t, uint32_t j0, uint32_t j1, double tz, uint32_t i, uint32_t r)
{
    double g = t->opt.global_weight;
    dist2d_t a = table(t, j0), b = table(t, j1), c = table(t, t->opt.count);
    double p = (1 - g) * ((1 - tz) * dist2d_prob(&a, i, r) + (tz > 0 ? tz * dist2d_prob(&b, i, r) : 0));
    if (g > 0)
        p += g * dist2d_prob(&c, i, r);
    return p / t->omega[r];
}

void pseq_dir_tables_sample(const pseq_dir_tables_t *t, const double P[3], const double u[3], double d[3],
                            double *pdf)
{
    uint32_t j0, j1;
    double tz;
    around(t, P, &j0, &j1, &tz);
    double g = t->opt.global_weight, w0 = (1 - g) * (1 - tz);
    uint32_t j = u[2] < w0 ? j0 : u[2] < 1 - g ? j1 : t->opt.count;
    dist2d_t dist = table(t, j);
    uint32_t i, r;
    double fu, fv;
    dist2d_sample(&dist, u[0], u[1], &i, &r, &fu, &fv);
    double phi = 2 * PSEQ_PI * (i + fu) / t->opt.nu;
    double ct = t->cos_edge[r] + fv * (t->cos_edge[r + 1] - t->cos_edge[r]);
    cell_direction(t, ct, phi, d);
    /* the density of the cell drawn: what pseq_dir_tables_pdf(d) returns
     * but where d rounds onto a neighbour's edge, and without finding the
     * cell again (> 0: the cell had probability in the table drawn from) */
    if (pdf)
        *pdf = cell_pdf(t, j0, j1, tz, i, r);
}

/* The cell of unit d: row r holds cos_edge[r] ≥ lz > cos_edge[r+1], column
 * i the azimuths [2π·i/nu, 2π·(i+1)/nu). A guess from pseq_atan2_fast
 * (|error| < 6e-9 rad, far below a cell) is corrected by one comparison
 * each side against the exact edges, so the cell is decided by the edges
 * themselves, not by the polynomial (and without libm's acos and atan2). */
static void cell_of(const pseq_dir_tables_t *t, const double d[3], uint32_t *ci, uint32_t *cr)
{
    double lx = pseq_dot3(d, t->ex), ly = pseq_dot3(d, t->ey), lz = pseq_dot3(d, t->ez);
    uint32_t nv = t->opt.nv, nu = t->opt.nu;
    double theta = pseq_atan2_fast(sqrt(lx * lx + ly * ly), lz); /* [0, π] */
    uint32_t r = (uint32_t)(theta * (nv / PSEQ_PI));
    if (r >= nv)
        r = nv - 1;
    if (r > 0 && lz > t->cos_edge[r])
        r--;
    else if (r + 1 < nv && lz <= t->cos_edge[r + 1])
        r++;
    double phi = pseq_atan2_fast(ly, lx);
    if (phi < 0)
        phi += 2 * PSEQ_PI;
    uint32_t i = (uint32_t)(phi * (nu / (2 * PSEQ_PI)));
    if (i >= nu)
        i = nu - 1;
    /* sin(φ − φ_edge)·|l|: negative before the edge; the pole (lx = ly = 0) stays put */
    const double *e0 = t->edge_cs + 2 * i, *e1 = e0 + 2;
    if (e0[0] * ly - e0[1] * lx < 0)
        i = i ? i - 1 : nu - 1;
    else if (e1[0] * ly - e1[1] * lx > 0)
        i = i + 1 < nu ? i + 1 : 0;
    *ci = i;
    *cr = r;
}

double pseq_dir_tables_pdf(const pseq_dir_tables_t *t, const double P[3], const double d[3])
{
    uint32_t i, r, j0, j1;
    double tz;
    cell_of(t, d, &i, &r);
    around(t, P, &j0, &j1, &tz);
    return cell_pdf(t, j0, j1, tz, i, r);
}

void pseq_dir_tables_prefetch(const pseq_dir_tables_t *t, const double P[3])
{
    if (t->opt.count < 2)
        return;
    uint32_t j0, j1;
    double tz;
    around(t, P, &j0, &j1, &tz);
    /* sampling starts with the marginal of j0 or j1 (the path-wide mean's is
     * read by every sample and stays in cache) */
    const char *m0 = (const char *)table(t, j0).marginal, *m1 = (const char *)table(t, j1).marginal;
    for (size_t b = 0; b < t->opt.nv * sizeof(float); b += 64)
        __builtin_prefetch(m0 + b), __builtin_prefetch(m1 + b);
}

double pseq_dir_tables_power(const pseq_dir_tables_t *t)
{
    return t->mean_power;
}
