/* fig5.c — the relative quantization error curves of Fig. 5 (paper §3.3). */
#include "fig5.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "plot.h"

#define GRID_POINTS 1200

static double exposure(const pseq_sensor_config_t *c, uint32_t j)
{
    return c->readouts[j].time_s * c->readouts[j].gain;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

size_t fig5_curve(const pseq_sensor_config_t *c, double lo, double hi, double **xo, double **yo)
{
    size_t cap = GRID_POINTS + 3 * c->readout_count + 2, n = 0;
    double *x = malloc(cap * sizeof *x), *y = malloc(cap * sizeof *y);
    if (!x || !y) {
        free(x);
        free(y);
        return 0;
    }
    for (size_t i = 0; i < GRID_POINTS; i++)
        x[n++] = lo * pow(hi / lo, (double)i / (GRID_POINTS - 1));
    /* Between breakpoints the error 0.5/(s·T·g) is a straight line in
     * log–log axes; sample each switch from both sides. */
    double room = c->saturation_dn - c->black_level_dn;
    for (uint32_t j = 0; j < c->readout_count; j++) {
        double b = room / exposure(c, j);
        if (b > lo && b < hi) {
            x[n++] = b * (1 - 1e-9);
            x[n++] = b * (1 + 1e-9);
        }
    }
    double one = 0.5 / exposure(c, c->readout_count - 1); /* where the error reaches 100% */
    if (one > lo && one < hi)
        x[n++] = one;
    qsort(x, n, sizeof *x, by_value);
    for (size_t i = 0; i < n; i++) {
        double e;
        y[i] = pseq_sensor_quantization_error(c, x[i], &e) >= 0 ? e : NAN;
    }
    *xo = x;
    *yo = y;
    return n;
}

void fig5_range(const pseq_sensor_config_t *a, const pseq_sensor_config_t *b, double *lo, double *hi)
{
    double la = 0.2 / exposure(a, a->readout_count - 1), lb = 0.2 / exposure(b, b->readout_count - 1);
    double ha = 2 * a->saturation_dn / exposure(a, 0), hb = 2 * b->saturation_dn / exposure(b, 0);
    /* Whole decades, so the axis starts and ends on a labelled tick. */
    *lo = pow(10.0, floor(log10(fmin(la, lb))));
    *hi = pow(10.0, ceil(log10(fmax(ha, hb))));
}

pseq_result_t fig5_plot(const pseq_sensor_config_t *a, const pseq_sensor_config_t *b, const char *png_path,
                        const char *svg_path, char message[512])
{
    double lo, hi;
    fig5_range(a, b, &lo, &hi);
    double *xa = NULL, *ya = NULL, *xb = NULL, *yb = NULL;
    size_t na = fig5_curve(a, lo, hi, &xa, &ya), nb = fig5_curve(b, lo, hi, &xb, &yb);
    if (!na || !nb) {
        free(xa);
        free(ya);
        free(xb);
        free(yb);
        snprintf(message, 512, "%s: out of memory", png_path ? png_path : svg_path);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    pseq_sensor_range_t ra, rb;
    pseq_sensor_range(a, &ra);
    pseq_sensor_range(b, &rb);
    char la[160], lb[160], note[200];
    snprintf(la, sizeof la, "%s: %u readouts, %.3g µs to %.3g ms, %.1f bits", a->name, a->readout_count,
             a->readouts[0].time_s * 1e6, a->readouts[a->readout_count - 1].time_s * 1e3, ra.bits);
    snprintf(lb, sizeof lb, "%s: %u readouts, %.3g µs to %.3g s, %.1f bits", b->name, b->readout_count,
             b->readouts[0].time_s * 1e6, b->readouts[b->readout_count - 1].time_s, rb.bits);
    snprintf(note, sizeof note, "half a DN over the value of the readout kept (the highest unsaturated), %u-bit A/D",
             a->bits);
    plot_series_t series[2] = {
        { la, xa, ya, na, { 0, 0, 0 }, 1.8, 0 },
        { lb, xb, yb, nb, { 0.55, 0.55, 0.55 }, 1.8, 0 },
    };
    plot_t p = { 0 };
    p.title = "Relative quantization error against irradiance (Unger et al. 2007, Fig. 5)";
    p.note = note;
    p.x = (plot_axis_t){ "irradiance E  [DN per second of exposure at gain 1]", lo, hi, 1, 0 };
    p.y = (plot_axis_t){ "relative quantization error", 1e-3, 1, 1, 1 };
    p.series = series;
    p.series_count = 2;
    pseq_result_t rc = plot_write(&p, png_path, svg_path, message);
    free(xa);
    free(ya);
    free(xb);
    free(yb);
    return rc;
}
