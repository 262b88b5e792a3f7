/* dist2d.h — a piecewise-constant 2-D distribution over an nu×nv grid of
 * cells, sampled by a marginal over rows and a conditional within the row
 * (pbrt's Distribution2D). The CDFs are floats, and a cell's probability is
 * defined as the difference of its CDF entries, so what sampling picks and
 * what dist2d_prob reports agree exactly. Private to render/. */
#ifndef PSEQ_RENDER_DIST2D_H
#define PSEQ_RENDER_DIST2D_H

#include <stdint.h>

typedef struct dist2d {
    uint32_t nu, nv;
    const float *marginal;    /* [nv]: CDF over rows, last entry 1 */
    const float *conditional; /* [nv][nu]: CDF within each row, last entry 1 */
} dist2d_t;

/* Fill the caller's `conditional` (nv·nu floats) and `marginal` (nv floats)
 * from non-negative `weight[nv][nu]`. Returns the total weight; when it is 0
 * (or not finite) the distribution is uniform. Rows of zero weight are never
 * picked. */
double dist2d_build(uint32_t nu, uint32_t nv, const double *weight, float *conditional, float *marginal);

/* Pick a cell from u0, u1 in [0,1): its column *i, row *j, and the position
 * of (u0, u1) within the picked intervals, *fu, *fv in [0,1), reusable as
 * uniform numbers. Returns the cell's probability (> 0). */
double dist2d_sample(const dist2d_t *d, double u0, double u1, uint32_t *i, uint32_t *j, double *fu, double *fv);

/* The probability with which dist2d_sample picks cell (i, j). */
double dist2d_prob(const dist2d_t *d, uint32_t i, uint32_t j);

#endif /* PSEQ_RENDER_DIST2D_H */
