/* path.c — principal axis, positions along it, slice order (see path.h). */
#include "path.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/util/vecmath.h"

/* Eigenvector of the largest eigenvalue of a symmetric 3×3 matrix, by cyclic
 * Jacobi rotations (exact to rounding for 3×3, no convergence worries). */
static void principal_eigenvector(const double c[9], double v_out[3], double *lambda_max)
{
    double a[9], v[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    memcpy(a, c, sizeof a);
    for (int sweep = 0; sweep < 50; sweep++) {
        double off = a[1] * a[1] + a[2] * a[2] + a[5] * a[5];
        if (off < 1e-30 * (a[0] * a[0] + a[4] * a[4] + a[8] * a[8]) || off == 0)
            break;
        for (int p = 0; p < 2; p++)
            for (int q = p + 1; q < 3; q++) {
                double apq = a[3 * p + q];
                if (apq == 0)
                    continue;
                double theta = (a[3 * q + q] - a[3 * p + p]) / (2 * apq);
                double t = (theta >= 0 ? 1 : -1) / (fabs(theta) + sqrt(theta * theta + 1));
                double cs = 1 / sqrt(t * t + 1), sn = t * cs;
                for (int k = 0; k < 3; k++) { /* A ← Jᵀ A J */
                    double akp = a[3 * k + p], akq = a[3 * k + q];
                    a[3 * k + p] = cs * akp - sn * akq;
                    a[3 * k + q] = sn * akp + cs * akq;
                }
                for (int k = 0; k < 3; k++) {
                    double apk = a[3 * p + k], aqk = a[3 * q + k];
                    a[3 * p + k] = cs * apk - sn * aqk;
                    a[3 * q + k] = sn * apk + cs * aqk;
                }
                for (int k = 0; k < 3; k++) {
                    double vkp = v[3 * k + p], vkq = v[3 * k + q];
                    v[3 * k + p] = cs * vkp - sn * vkq;
                    v[3 * k + q] = sn * vkp + cs * vkq;
                }
            }
    }
    int best = 0;
    for (int k = 1; k < 3; k++)
        if (a[4 * k] > a[4 * best])
            best = k;
    for (int k = 0; k < 3; k++)
        v_out[k] = v[3 * k + best];
    *lambda_max = a[4 * best];
}

double pseq_axis_z(const pseq_axis_t *axis, const double position[3])
{
    double d[3] = { position[0] - axis->origin[0], position[1] - axis->origin[1], position[2] - axis->origin[2] };
    return pseq_dot3(d, axis->direction);
}

pseq_result_t pseq_path_fit_axis(const pseq_path_point_t *pts, size_t n, pseq_axis_t *axis)
{
    if (!pts || n == 0 || !axis)
        return PSEQ_ERR_INVALID_ARGUMENT;
    memset(axis, 0, sizeof *axis);
    double c[3] = { 0, 0, 0 }, t_mean = 0;
    for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++)
            c[k] += pts[i].position[k];
        t_mean += pts[i].time_us;
    }
    for (int k = 0; k < 3; k++)
        c[k] /= (double)n;
    t_mean /= (double)n;
    double cov[9] = { 0 };
    for (size_t i = 0; i < n; i++) {
        double d[3] = { pts[i].position[0] - c[0], pts[i].position[1] - c[1], pts[i].position[2] - c[2] };
        for (int r = 0; r < 3; r++)
            for (int s = 0; s < 3; s++)
                cov[3 * r + s] += d[r] * d[s];
    }
    double dir[3], lambda;
    principal_eigenvector(cov, dir, &lambda);
    double scale = cov[0] + cov[4] + cov[8];
    if (!(scale > 1e-18 * (double)n)) {
        axis->degenerate = 1;
        dir[0] = 1;
        dir[1] = dir[2] = 0;
    }
    pseq_normalize3(dir);
    /* Orient the axis so that z grows with time on average. */
    double corr = 0;
    for (size_t i = 0; i < n; i++) {
        double d[3] = { pts[i].position[0] - c[0], pts[i].position[1] - c[1], pts[i].position[2] - c[2] };
        corr += pseq_dot3(d, dir) * (pts[i].time_us - t_mean);
    }
    if (corr < 0)
        for (int k = 0; k < 3; k++)
            dir[k] = -dir[k];
    double zmin = INFINITY, zmax = -INFINITY, sq = 0, worst = 0;
    for (size_t i = 0; i < n; i++) {
        double d[3] = { pts[i].position[0] - c[0], pts[i].position[1] - c[1], pts[i].position[2] - c[2] };
        double z = pseq_dot3(d, dir);
        double perp2 = pseq_dot3(d, d) - z * z;
        if (perp2 < 0)
            perp2 = 0;
        sq += perp2;
        if (perp2 > worst)
            worst = perp2;
        zmin = fmin(zmin, z);
        zmax = fmax(zmax, z);
    }
    for (int k = 0; k < 3; k++) {
        axis->origin[k] = c[k] + zmin * dir[k];
        axis->direction[k] = dir[k];
    }
    axis->extent_m = zmax - zmin;
    axis->rms_deviation_m = sqrt(sq / (double)n);
    axis->max_deviation_m = sqrt(worst);
    return PSEQ_OK;
}

int pseq_axis_is_poor(const pseq_axis_t *axis, double fraction)
{
    return axis->rms_deviation_m > 1e-3 && axis->rms_deviation_m > fraction * axis->extent_m;
}

struct sort_ctx {
    const double *z;
    const pseq_path_point_t *points;
};

/* By z, then by time, so equal positions keep capture order. */
static int by_z(const void *a, const void *b, void *user)
{
    const struct sort_ctx *c = user;
    size_t i = *(const size_t *)a, j = *(const size_t *)b;
    if (c->z[i] != c->z[j])
        return c->z[i] < c->z[j] ? -1 : 1;
    double ti = c->points[i].time_us, tj = c->points[j].time_us;
    return (ti > tj) - (ti < tj);
}

static double quality_weight(const pseq_path_point_t *p)
{
    return p->quality > 0 ? p->quality : 0;
}

double pseq_path_weight(const pseq_path_plan_t *plan, const pseq_path_point_t *points, int duplicates,
                        const pseq_slice_t *slice, size_t point)
{
    if (duplicates == PSEQ_DUPLICATES_BEST)
        return point == slice->representative ? 1.0 : 0.0;
    double sum = 0;
    for (size_t k = 0; k < slice->count; k++)
        sum += quality_weight(&points[plan->order[slice->first + k]]);
    if (!(sum > 0))
        return 1.0 / (double)slice->count;
    return quality_weight(&points[point]) / sum;
}

/* The plan; merge 0 keeps every probe as its own slice (a probe set). */
static pseq_result_t plan_build(const pseq_path_point_t *pts, size_t n, const pseq_axis_t *axis, double merge_m,
                                int duplicates, int merge, pseq_path_plan_t *plan)
{
    memset(plan, 0, sizeof *plan);
    if (!pts || n == 0 || !axis)
        return PSEQ_ERR_INVALID_ARGUMENT;
    plan->point_count = n;
    plan->order = malloc(n * sizeof *plan->order);
    plan->z = malloc(n * sizeof *plan->z);
    plan->slices = malloc(n * sizeof *plan->slices);
    if (!plan->order || !plan->z || !plan->slices) {
        pseq_path_plan_free(plan);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < n; i++) {
        plan->order[i] = i;
        plan->z[i] = pseq_axis_z(axis, pts[i].position);
    }
    struct sort_ctx ctx = { plan->z, pts };
    qsort_r(plan->order, n, sizeof *plan->order, by_z, &ctx);
    if (!merge)
        merge_m = -1; /* below any z difference: runs of one */
    else if (!(merge_m > 0))
        merge_m = n > 1 ? 0.25 * axis->extent_m / (double)(n - 1) : 0;
    plan->merge_m = merge ? merge_m : 0;

    for (size_t i = 0; i < n;) {
        double z0 = plan->z[plan->order[i]];
        size_t j = i + 1;
        /* A slice: probes within merge_m of its first; z must also differ
         * from the previous slice's in double precision. */
        while (merge && j < n && (plan->z[plan->order[j]] - z0 <= merge_m || plan->z[plan->order[j]] == z0))
            j++;
        pseq_slice_t *s = &plan->slices[plan->slice_count++];
        s->first = i;
        s->count = j - i;
        s->representative = plan->order[i];
        for (size_t k = i; k < j; k++)
            if (quality_weight(&pts[plan->order[k]]) > quality_weight(&pts[s->representative]))
                s->representative = plan->order[k];
        double z = 0, pos[3] = { 0, 0, 0 };
        for (size_t k = i; k < j; k++) {
            size_t p = plan->order[k];
            double w = pseq_path_weight(plan, pts, duplicates, s, p);
            z += w * plan->z[p];
            for (int c = 0; c < 3; c++)
                pos[c] += w * pts[p].position[c];
        }
        s->z = z;
        memcpy(s->position, pos, sizeof pos);
        i = j;
    }
    /* Weighted means stay inside each run and runs are disjoint in z, so z
     * increases; guard against rounding making two means equal. (A probe
     * set's z need only be non-decreasing: passes cross, spec/format.md §6.12.) */
    for (size_t k = 1; merge && k < plan->slice_count; k++)
        if (!(plan->slices[k].z > plan->slices[k - 1].z))
            plan->slices[k].z = nextafter(plan->slices[k - 1].z, INFINITY);
    return PSEQ_OK;
}

pseq_result_t pseq_path_plan(const pseq_path_point_t *pts, size_t n, const pseq_axis_t *axis, double merge_m,
                             int duplicates, pseq_path_plan_t *plan)
{
    return plan_build(pts, n, axis, merge_m, duplicates, 1, plan);
}

pseq_result_t pseq_path_plan_each(const pseq_path_point_t *pts, size_t n, const pseq_axis_t *axis,
                                  pseq_path_plan_t *plan)
{
    return plan_build(pts, n, axis, 0, PSEQ_DUPLICATES_AVERAGE, 0, plan);
}

void pseq_path_plan_free(pseq_path_plan_t *plan)
{
    if (!plan)
        return;
    free(plan->order);
    free(plan->z);
    free(plan->slices);
    memset(plan, 0, sizeof *plan);
}
