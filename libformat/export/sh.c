/* sh.c — order-2 real spherical harmonics and sphere quadrature (pseq_sh.h). */
#include "pseq_sh.h"

#include <math.h>
#include <stdlib.h>

#include "libformat/util/vecmath.h"

/* √(1/4π), √(3/4π), √(15/4π), √(5/16π), √(15/16π) */
#define C0 0.28209479177387814
#define C1 0.48860251190291992
#define C2 1.09254843059207907
#define C3 0.31539156525252001
#define C4 0.54627421529603954

void pseq_sh_basis(const double d[3], double y[PSEQ_SH_COUNT])
{
    double x = d[0], yy = d[1], z = d[2];
    y[0] = C0;
    y[1] = C1 * yy;
    y[2] = C1 * z;
    y[3] = C1 * x;
    y[4] = C2 * x * yy;
    y[5] = C2 * yy * z;
    y[6] = C3 * (3 * z * z - 1);
    y[7] = C2 * x * z;
    y[8] = C4 * (x * x - yy * yy);
}

void pseq_sh_degree_order(int i, int *l, int *m)
{
    *l = i == 0 ? 0 : i < 4 ? 1 : 2;
    *m = i - (*l * *l + *l);
}

double pseq_sh_cosine_factor(int i)
{
    return i == 0 ? PSEQ_PI : i < 4 ? 2 * PSEQ_PI / 3 : PSEQ_PI / 4;
}

void pseq_sh_irradiance(const float coeffs[PSEQ_SH_COUNT][3], const double n[3], double out[3])
{
    double y[PSEQ_SH_COUNT];
    pseq_sh_basis(n, y);
    out[0] = out[1] = out[2] = 0;
    for (int i = 0; i < PSEQ_SH_COUNT; i++) {
        double f = pseq_sh_cosine_factor(i) * y[i];
        for (int c = 0; c < 3; c++)
            out[c] += f * coeffs[i][c];
    }
}

/* Gauss–Legendre nodes and weights on [−1, 1] (Newton's method on P_n,
 * Numerical Recipes' gauleg). */
static void gauss_legendre(uint32_t n, double *x, double *w)
{
    for (uint32_t i = 0; i < (n + 1) / 2; i++) {
        double z = cos(PSEQ_PI * (i + 0.75) / (n + 0.5)), z1, pp;
        do {
            double p1 = 1, p2 = 0;
            for (uint32_t j = 1; j <= n; j++) {
                double p3 = p2;
                p2 = p1;
                p1 = ((2.0 * j - 1) * z * p2 - (j - 1.0) * p3) / j;
            }
            pp = n * (z * p1 - p2) / (z * z - 1);
            z1 = z;
            z = z1 - p1 / pp;
        } while (fabs(z - z1) > 1e-15);
        x[i] = z;
        x[n - 1 - i] = -z;
        w[i] = w[n - 1 - i] = 2 / ((1 - z * z) * pp * pp);
    }
}

pseq_result_t pseq_sphere_quadrature_latlong(uint32_t width, uint32_t height, pseq_sphere_quadrature_t *q)
{
    q->count = 0;
    q->directions = NULL;
    q->weights = NULL;
    if (width == 0 || height == 0)
        return PSEQ_ERR_INVALID_ARGUMENT;
    size_t n = (size_t)width * height;
    q->directions = malloc(n * 3 * sizeof(double));
    q->weights = malloc(n * sizeof(double));
    double *gy = malloc(height * sizeof(double)), *gw = malloc(height * sizeof(double));
    if (!q->directions || !q->weights || !gy || !gw) {
        free(gy);
        free(gw);
        pseq_sphere_quadrature_free(q);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    gauss_legendre(height, gy, gw);
    double dphi = 2 * PSEQ_PI / width;
    size_t k = 0;
    for (uint32_t y = 0; y < height; y++) {
        double up = gy[y], across = sqrt(1 - up * up);
        for (uint32_t x = 0; x < width; x++, k++) {
            double lon = PSEQ_PI - dphi * (x + 0.5);
            double *d = q->directions + 3 * k;
            d[0] = sin(lon) * across;
            d[1] = up;
            d[2] = cos(lon) * across;
            q->weights[k] = gw[y] * dphi;
        }
    }
    free(gy);
    free(gw);
    q->count = n;
    return PSEQ_OK;
}

void pseq_sphere_quadrature_free(pseq_sphere_quadrature_t *q)
{
    free(q->directions);
    free(q->weights);
    q->directions = NULL;
    q->weights = NULL;
    q->count = 0;
}
