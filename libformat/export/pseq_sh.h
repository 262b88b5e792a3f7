/* pseq_sh.h — real spherical harmonics of order 2 (nine coefficients per
 * channel) for the lighting volumes of libpseq-export: the basis, the
 * projection of radiance given on a quadrature of the sphere, and the
 * irradiance it implies.
 *
 * Basis: Ramamoorthi and Hanrahan, "An efficient representation for
 * irradiance environment maps" (SIGGRAPH 2001), Eq. 3, without the
 * Condon–Shortley phase, in world coordinates (x, y, z of unit d):
 *   0 (0, 0)  0.282095                 5 (2,−1) 1.092548·y·z
 *   1 (1,−1)  0.488603·y               6 (2, 0) 0.315392·(3z² − 1)
 *   2 (1, 0)  0.488603·z               7 (2, 1) 1.092548·x·z
 *   3 (1, 1)  0.488603·x               8 (2, 2) 0.546274·(x² − y²)
 *   4 (2,−2)  1.092548·x·y
 * Coefficients L_lm = ∫ L(ω) Y_lm(ω) dω; irradiance (their Eq. 7) is
 * E(n) = Σ Â_l L_lm Y_lm(n) with Â_0 = π, Â_1 = 2π/3, Â_2 = π/4. */
#ifndef PSEQ_SH_H
#define PSEQ_SH_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"

#define PSEQ_SH_COUNT 9

/* The nine basis functions at unit direction d. */
void pseq_sh_basis(const double d[3], double y[PSEQ_SH_COUNT]);
/* Degree l (0, 1, 2) and order m of coefficient i. */
void pseq_sh_degree_order(int i, int *l, int *m);
/* Â_l of coefficient i: π, 2π/3 or π/4 (the clamped-cosine lobe). */
double pseq_sh_cosine_factor(int i);

/* Irradiance at a surface with unit normal n, from RGB coefficients
 * coeffs[i][c]: out[c]. */
void pseq_sh_irradiance(const float coeffs[PSEQ_SH_COUNT][3], const double n[3], double out[3]);

/* A quadrature of the sphere: directions and weights summing to 4π. */
typedef struct pseq_sphere_quadrature {
    size_t count;
    double *directions; /* [count][3], unit */
    double *weights;    /* [count], steradians */
} pseq_sphere_quadrature_t;

/* A product rule with width × height directions: Gauss–Legendre in the
 * vertical component y (height nodes) times the midpoint rule in longitude
 * (width equal steps), weights summing to 4π. It integrates polynomials in
 * x, y, z of degree < min(2·height, width) exactly — products of order-2
 * harmonics (degree 4) from 3 × 5 up. Caller frees with
 * pseq_sphere_quadrature_free. */
pseq_result_t pseq_sphere_quadrature_latlong(uint32_t width, uint32_t height, pseq_sphere_quadrature_t *q);
void pseq_sphere_quadrature_free(pseq_sphere_quadrature_t *q);

#endif /* PSEQ_SH_H */
