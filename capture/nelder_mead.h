/* nelder_mead.h — derivative-free minimisation of a few parameters (the
 * Nelder–Mead simplex, with the standard coefficients 1, 2, ½, ½), for the
 * calibration estimators whose objectives are piecewise smooth (bilinear
 * image lookups). */
#ifndef PSEQ_NELDER_MEAD_H
#define PSEQ_NELDER_MEAD_H

#define PSEQ_NM_MAX_DIM 8

typedef double (*pseq_objective_fn)(void *user, const double *x);

/* Minimise f from x (dim ≤ PSEQ_NM_MAX_DIM) with initial steps `step`,
 * until the simplex is smaller than `tolerance` in every coordinate or
 * `max_evaluations` are spent. x receives the best point; returns f there. */
double pseq_nelder_mead(pseq_objective_fn f, void *user, int dim, double *x, const double *step, double tolerance,
                        int max_evaluations);

#endif /* PSEQ_NELDER_MEAD_H */
