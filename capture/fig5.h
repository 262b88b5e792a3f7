/* fig5.h — the paper's Fig. 5: relative quantization error against
 * irradiance for a configured exposure set and a comparison set, drawn with
 * cairo (plot.h). */
#ifndef PSEQ_FIG5_H
#define PSEQ_FIG5_H

#include <stddef.h>

#include "sensor_model.h"

/* The curve of `c` at signals in [lo, hi] (DN/s at gain 1): the exact
 * breakpoints where the selected readout changes plus a logarithmic grid,
 * sorted. *x and *y are malloc'd (free both); y is NaN where every readout
 * saturates. Returns the point count, 0 when out of memory. */
size_t fig5_curve(const pseq_sensor_config_t *c, double lo, double hi, double **x, double **y);

/* The signal range that shows both sets whole: from where the longer
 * longest exposure reads 0.2 DN to twice where the shorter shortest one
 * saturates. */
void fig5_range(const pseq_sensor_config_t *a, const pseq_sensor_config_t *b, double *lo, double *hi);

/* Draw Fig. 5 for `a` (black) against `b` (grey) into png and svg (either
 * may be NULL). */
pseq_result_t fig5_plot(const pseq_sensor_config_t *a, const pseq_sensor_config_t *b, const char *png_path,
                        const char *svg_path, char message[512]);

#endif /* PSEQ_FIG5_H */
