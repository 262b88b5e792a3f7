/* nelder_mead.c — see nelder_mead.h (Nelder & Mead, Computer Journal 1965;
 * the variant of Lagarias et al., SIAM J. Optim. 1998). */
#include "nelder_mead.h"

#include <math.h>
#include <string.h>

double pseq_nelder_mead(pseq_objective_fn f, void *user, int n, double *x, const double *step, double tolerance,
                        int max_evaluations)
{
    double p[PSEQ_NM_MAX_DIM + 1][PSEQ_NM_MAX_DIM], v[PSEQ_NM_MAX_DIM + 1];
    int evals = 0;
    for (int i = 0; i <= n; i++) {
        memcpy(p[i], x, (size_t)n * sizeof *x);
        if (i > 0)
            p[i][i - 1] += step[i - 1];
        v[i] = f(user, p[i]);
        evals++;
    }
    while (evals < max_evaluations) {
        /* Order: best first. */
        for (int i = 1; i <= n; i++)
            for (int j = i; j > 0 && v[j] < v[j - 1]; j--) {
                double t = v[j];
                v[j] = v[j - 1];
                v[j - 1] = t;
                double tmp[PSEQ_NM_MAX_DIM];
                memcpy(tmp, p[j], sizeof tmp);
                memcpy(p[j], p[j - 1], sizeof tmp);
                memcpy(p[j - 1], tmp, sizeof tmp);
            }
        double size = 0;
        for (int i = 1; i <= n; i++)
            for (int k = 0; k < n; k++)
                size = fmax(size, fabs(p[i][k] - p[0][k]));
        if (size < tolerance)
            break;
        double c[PSEQ_NM_MAX_DIM] = { 0 }, r[PSEQ_NM_MAX_DIM], e[PSEQ_NM_MAX_DIM], k[PSEQ_NM_MAX_DIM];
        for (int i = 0; i < n; i++)
            for (int d = 0; d < n; d++)
                c[d] += p[i][d] / n;
        for (int d = 0; d < n; d++)
            r[d] = c[d] + (c[d] - p[n][d]);
        double fr = f(user, r);
        evals++;
        if (fr < v[0]) {
            for (int d = 0; d < n; d++)
                e[d] = c[d] + 2 * (c[d] - p[n][d]);
            double fe = f(user, e);
            evals++;
            if (fe < fr) {
                memcpy(p[n], e, (size_t)n * sizeof *e);
                v[n] = fe;
            } else {
                memcpy(p[n], r, (size_t)n * sizeof *r);
                v[n] = fr;
            }
            continue;
        }
        if (fr < v[n - 1]) {
            memcpy(p[n], r, (size_t)n * sizeof *r);
            v[n] = fr;
            continue;
        }
        /* Contract, outside or inside. */
        int outside = fr < v[n];
        for (int d = 0; d < n; d++)
            k[d] = outside ? c[d] + 0.5 * (r[d] - c[d]) : c[d] + 0.5 * (p[n][d] - c[d]);
        double fk = f(user, k);
        evals++;
        if (fk < (outside ? fr : v[n])) {
            memcpy(p[n], k, (size_t)n * sizeof *k);
            v[n] = fk;
            continue;
        }
        /* Shrink towards the best. */
        for (int i = 1; i <= n; i++) {
            for (int d = 0; d < n; d++)
                p[i][d] = p[0][d] + 0.5 * (p[i][d] - p[0][d]);
            v[i] = f(user, p[i]);
            evals++;
        }
    }
    int best = 0;
    for (int i = 1; i <= n; i++)
        if (v[i] < v[best])
            best = i;
    memcpy(x, p[best], (size_t)n * sizeof *x);
    return v[best];
}
