/* z_resample.c — weights for resampling a volume along its axis (z_resample.h). */
#include "z_resample.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/util/vecmath.h"

struct builder {
    z_plan_t *plan;
    size_t used, cap;
};

static pseq_result_t add(struct builder *b, uint32_t slice, double weight)
{
    if (fabs(weight) < 1e-12) /* a neighbour reached only by rounding */
        return PSEQ_OK;
    z_plan_t *p = b->plan;
    /* Consecutive contributions to one slice merge (segments share ends). */
    if (b->used > p->first[p->count] && p->weights[b->used - 1].slice == slice) {
        p->weights[b->used - 1].weight += weight;
        return PSEQ_OK;
    }
    if (b->used == b->cap) {
        size_t n = b->cap ? 2 * b->cap : 256;
        z_weight_t *g = realloc(p->weights, n * sizeof *g);
        if (!g)
            return PSEQ_ERR_OUT_OF_MEMORY;
        p->weights = g;
        b->cap = n;
    }
    p->weights[b->used++] = (z_weight_t){ slice, weight };
    return PSEQ_OK;
}

/* Entry at axis position c: position lerped, orientation slerped between
 * the bracketing slices, frame of the nearer one. */
static void entry_at(const pseq_volume_entry_t *e, uint32_t j, double c, pseq_volume_entry_t *out)
{
    const pseq_volume_entry_t *a = &e[j], *b = &e[j + 1];
    double t = (c - a->z) / (b->z - a->z);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    out->z = c;
    out->frame = t < 0.5 ? a->frame : b->frame;
    for (int k = 0; k < 3; k++)
        out->position[k] = a->position[k] + t * (b->position[k] - a->position[k]);
    pseq_quat_slerp(a->orientation, b->orientation, t, out->orientation);
}

/* Mean of the linear profile over [c-h, c+h] (h > 0), as weights. */
static pseq_result_t add_box(struct builder *b, const pseq_volume_entry_t *e, uint32_t *from, uint32_t hi, double c,
                             double h)
{
    double a0 = c - h, b0 = c + h;
    pseq_result_t rc = PSEQ_OK;
    /* Boxes move forward with c: segments ending before this one's start
     * are done with for good. */
    while (*from + 1 < hi && e[*from + 1].z <= a0)
        ++*from;
    for (uint32_t j = *from; j < hi && e[j].z < b0 && !rc; j++) {
        double za = e[j].z, zb = e[j + 1].z;
        double a = a0 > za ? a0 : za, bb = b0 < zb ? b0 : zb;
        if (!(bb - a > 1e-9 * h)) /* touching at an end, to rounding */
            continue;
        double d = zb - za;
        double upper = ((bb - za) * (bb - za) - (a - za) * (a - za)) / (2 * d); /* ∫ t dz */
        double lower = (bb - a) - upper;                                      /* ∫ (1 − t) dz */
        rc = add(b, j, lower / (2 * h));
        if (!rc)
            rc = add(b, j + 1, upper / (2 * h));
    }
    return rc;
}

/* Value at c itself: the two bracketing slices, linearly. */
static pseq_result_t add_point(struct builder *b, const pseq_volume_entry_t *e, uint32_t j, double c)
{
    double t = (c - e[j].z) / (e[j + 1].z - e[j].z);
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    pseq_result_t rc = add(b, j, 1 - t);
    return rc ? rc : add(b, j + 1, t);
}

pseq_result_t z_plan_make(const pseq_volume_entry_t *e, uint32_t lo, uint32_t hi, double spacing, uint32_t max_count,
                          z_plan_t *plan)
{
    memset(plan, 0, sizeof *plan);
    if (hi < lo || !(spacing >= 0))
        return PSEQ_ERR_INVALID_ARGUMENT;
    double span = e[hi].z - e[lo].z;
    uint64_t count = hi - lo + 1;
    if (spacing > 0)
        count = (uint64_t)floor(span / spacing * (1 + 1e-12) + 1e-9) + 1;
    if (count > max_count)
        return PSEQ_ERR_LIMIT;
    plan->entries = calloc(count, sizeof *plan->entries);
    plan->first = calloc(count + 1, sizeof *plan->first);
    if (!plan->entries || !plan->first) {
        z_plan_free(plan);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    struct builder b = { plan, 0, 0 };
    pseq_result_t rc = PSEQ_OK;
    uint32_t j = lo;    /* segment [j, j+1] holding c, kept moving forward */
    uint32_t from = lo; /* first segment a box may touch */
    for (uint32_t k = 0; k < count && !rc; k++) {
        plan->first[k] = b.used;
        plan->count = k;
        if (spacing == 0 || lo == hi) {
            plan->entries[k] = e[lo + k];
            rc = add(&b, lo + k, 1.0);
        } else {
            double c = e[lo].z + k * spacing;
            if (c > e[hi].z)
                c = e[hi].z; /* rounding at the far end */
            while (j + 1 < hi && e[j + 1].z < c)
                j++;
            entry_at(e, j, c, &plan->entries[k]);
            double h = spacing / 2;
            if (c - e[lo].z < h)
                h = c - e[lo].z;
            if (e[hi].z - c < h)
                h = e[hi].z - c;
            rc = h > 1e-12 * (span > 0 ? span : 1) ? add_box(&b, e, &from, hi, c, h) : add_point(&b, e, j, c);
        }
    }
    plan->count = (uint32_t)count;
    plan->first[count] = b.used;
    if (rc)
        z_plan_free(plan);
    return rc;
}

pseq_result_t z_plan_subset(const pseq_volume_entry_t *e, const uint32_t *kept, uint32_t n, z_plan_t *plan)
{
    memset(plan, 0, sizeof *plan);
    plan->entries = malloc((n ? n : 1) * sizeof *plan->entries);
    plan->first = malloc((n + 1) * sizeof *plan->first);
    plan->weights = malloc((n ? n : 1) * sizeof *plan->weights);
    if (!plan->entries || !plan->first || !plan->weights) {
        z_plan_free(plan);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    for (uint32_t k = 0; k < n; k++) {
        plan->entries[k] = e[kept[k]];
        plan->first[k] = k;
        plan->weights[k] = (z_weight_t){ kept[k], 1.0 };
    }
    plan->first[n] = n;
    plan->count = n;
    return PSEQ_OK;
}

void z_plan_free(z_plan_t *plan)
{
    free(plan->entries);
    free(plan->first);
    free(plan->weights);
    memset(plan, 0, sizeof *plan);
}

double z_spacing_deviation(const pseq_volume_entry_t *e, uint32_t lo, uint32_t hi, double *mean)
{
    double m = hi > lo ? (e[hi].z - e[lo].z) / (hi - lo) : 0;
    if (mean)
        *mean = m;
    double worst = 0;
    for (uint32_t j = lo; j < hi; j++) {
        double d = fabs((e[j + 1].z - e[j].z) - m) / m;
        worst = d > worst ? d : worst;
    }
    return worst;
}
