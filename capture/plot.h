/* plot.h — line plots drawn with cairo (axes, logarithmic or linear
 * scales, tick labels, axis labels, a legend), written as PNG and SVG.
 * Used for the paper's Fig. 5 (pseq plan). */
#ifndef PSEQ_PLOT_H
#define PSEQ_PLOT_H

#include <cairo.h>
#include <stddef.h>

#include "pseq.h"

typedef struct plot_series {
    const char *label;    /* legend text */
    const double *x, *y;  /* n points; non-finite y breaks the line */
    size_t n;
    double rgb[3];
    double line_width;    /* points */
    int dashed;
} plot_series_t;

typedef struct plot_axis {
    const char *label;
    double min, max;      /* > 0 for logarithmic axes */
    int log;              /* decades with minor ticks at 2..9 */
    int percent;          /* tick labels as percentages of the value */
} plot_axis_t;

typedef struct plot {
    const char *title;
    const char *note;     /* a line under the title, may be NULL */
    plot_axis_t x, y;
    const plot_series_t *series;
    size_t series_count;
    double width_pt, height_pt; /* 0: 720 × 450 */
} plot_t;

/* Draw `p` into `png_path` and/or `svg_path` (either may be NULL). Each file
 * appears only when complete (written as NAME.tmp-PID, then renamed). On
 * failure `message` (512) names the file. */
pseq_result_t plot_write(const plot_t *p, const char *png_path, const char *svg_path, char message[512]);

/* Write the image surface `s` as a PNG at `path`, which appears only when
 * complete (pseq_output.h); the message names the path and the reason. */
pseq_result_t plot_png_write(cairo_surface_t *s, const char *path, char message[512]);

#endif /* PSEQ_PLOT_H */
