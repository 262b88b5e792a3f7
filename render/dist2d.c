/* dist2d.c — piecewise-constant 2-D distributions (see dist2d.h). */
#include <math.h>
#include <stddef.h>

#include "dist2d.h"

/* CDF of n weights into cdf[n], last entry exactly 1; returns the sum.
 * Zero or non-finite sums give a uniform CDF. */
static double build_cdf(uint32_t n, const double *w, size_t stride, float *cdf)
{
    double sum = 0;
    for (uint32_t i = 0; i < n; i++)
        sum += w[i * stride] > 0 ? w[i * stride] : 0;
    if (!(sum > 0) || !isfinite(sum)) {
        for (uint32_t i = 0; i < n; i++)
            cdf[i] = (float)((double)(i + 1) / n);
        cdf[n - 1] = 1;
        return 0;
    }
    double acc = 0;
    for (uint32_t i = 0; i < n; i++) {
        acc += w[i * stride] > 0 ? w[i * stride] : 0;
        cdf[i] = (float)(acc / sum);
    }
    cdf[n - 1] = 1;
    return sum;
}

double dist2d_build(uint32_t nu, uint32_t nv, const double *weight, float *conditional, float *marginal)
{
    double rows[nv > 0 ? nv : 1];
    for (uint32_t j = 0; j < nv; j++)
        rows[j] = build_cdf(nu, weight + (size_t)j * nu, 1, conditional + (size_t)j * nu);
    return build_cdf(nv, rows, 1, marginal);
}

/* First index whose CDF entry exceeds u (the last if none, against rounding). */
static uint32_t find(const float *cdf, uint32_t n, double u)
{
    uint32_t lo = 0, hi = n - 1;
    while (lo < hi) {
        uint32_t m = lo + (hi - lo) / 2;
        if ((double)cdf[m] > u)
            hi = m;
        else
            lo = m + 1;
    }
    return lo;
}

static double interval(const float *cdf, uint32_t i)
{
    return (double)cdf[i] - (i ? (double)cdf[i - 1] : 0.0);
}

/* Pick from one CDF; skip intervals of zero width that rounding may land in. */
static uint32_t pick(const float *cdf, uint32_t n, double u, double *p, double *f)
{
    uint32_t i = find(cdf, n, u);
    while (interval(cdf, i) <= 0 && i + 1 < n)
        i++;
    while (interval(cdf, i) <= 0 && i > 0)
        i--;
    *p = interval(cdf, i);
    double lo = i ? cdf[i - 1] : 0.0;
    double x = *p > 0 ? (u - lo) / *p : 0.5;
    *f = x < 0 ? 0 : x >= 1 ? 0x1.fffffffffffffp-1 : x;
    return i;
}

/* Ask for every cache line of cdf[0..n) at once. A binary search's loads
 * depend on each other, so lines missing from cache arrive one after
 * another; fetched together they arrive in about the time of one. This
 * matters where many tables share the cache (a probe volume's, one per
 * position: spec/environment1d.md §7), not for one table that stays in it. */
static void prefetch_cdf(const float *cdf, uint32_t n)
{
    const char *p = (const char *)cdf, *end = (const char *)(cdf + n);
    for (; p < end; p += 64)
        __builtin_prefetch(p);
    __builtin_prefetch(end - 1);
}

double dist2d_sample(const dist2d_t *d, double u0, double u1, uint32_t *i, uint32_t *j, double *fu, double *fv)
{
    double pv, pu;
    prefetch_cdf(d->marginal, d->nv);
    *j = pick(d->marginal, d->nv, u1, &pv, fv);
    const float *row = d->conditional + (size_t)*j * d->nu;
    prefetch_cdf(row, d->nu);
    *i = pick(row, d->nu, u0, &pu, fu);
    return pv * pu;
}

double dist2d_prob(const dist2d_t *d, uint32_t i, uint32_t j)
{
    if (i >= d->nu || j >= d->nv)
        return 0;
    return interval(d->marginal, j) * interval(d->conditional + (size_t)j * d->nu, i);
}
