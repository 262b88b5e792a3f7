/* render_output.c — see render_output.h. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "libformat/imageio/image_io.h"
#include "render_output.h"

void tonemap_rgb(const float in[3], double exposure, int tonemap, float out[3])
{
    double k = pow(2.0, exposure), x[3];
    for (int i = 0; i < 3; i++)
        x[i] = isfinite(in[i]) && in[i] > 0 ? in[i] * k : 0;
    switch (tonemap) {
    case TONEMAP_REINHARD: { /* on luminance, keeping the hue (Reinhard et al. 2002, Eq. 3) */
        double y = 0.2126 * x[0] + 0.7152 * x[1] + 0.0722 * x[2];
        double s = y > 0 ? 1 / (1 + y) : 0;
        for (int i = 0; i < 3; i++)
            out[i] = (float)fmin(1.0, x[i] * s);
        break;
    }
    case TONEMAP_FILMIC: /* Narkowicz's fit of the ACES filmic curve (2015) */
        for (int i = 0; i < 3; i++) {
            double v = x[i] * 0.6;
            out[i] = (float)fmin(1.0, (v * (2.51 * v + 0.03)) / (v * (2.43 * v + 0.59) + 0.14));
        }
        break;
    default:
        for (int i = 0; i < 3; i++)
            out[i] = (float)fmin(1.0, x[i]);
        break;
    }
}

pseq_result_t write_render(const char *exr_path, const char *png_path, const float *rgba, uint32_t w, uint32_t h,
                           double exposure, int tonemap, const pseq_raster_attribute_t *attributes, size_t count,
                           char message[512])
{
    size_t n = (size_t)w * h;
    pseq_raster_t img = { w, h, 4, (float *)rgba };
    /* OpenImageIO stamps an EXR's capDate with the time of writing, unless
     * given one: under SOURCE_DATE_EPOCH (reproducible-builds.org) the date
     * is that, so two renders of a scene — on one machine, or as bands on a
     * farm and joined — are the same bytes. */
    pseq_raster_attribute_t stamped[16];
    const char *epoch = getenv("SOURCE_DATE_EPOCH");
    char *end = NULL;
    time_t when = epoch ? (time_t)strtoll(epoch, &end, 10) : 0;
    struct tm utc;
    if (epoch && *epoch && !*end && count < sizeof stamped / sizeof stamped[0] && gmtime_r(&when, &utc)) {
        if (count)
            memcpy(stamped, attributes, count * sizeof *attributes);
        stamped[count].name = "DateTime";
        strftime(stamped[count].value, sizeof stamped[count].value, "%Y:%m:%d %H:%M:%S", &utc);
        attributes = stamped;
        count++;
    }
    pseq_result_t rc = pseq_raster_write_attributes(exr_path, &img, PSEQ_RASTER_FLOAT, attributes, count, message);
    if (rc || !png_path)
        return rc;
    float *rgb = malloc(n * 3 * sizeof *rgb);
    if (!rgb) {
        snprintf(message, 512, "%s: out of memory", png_path);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < n; i++)
        tonemap_rgb(rgba + 4 * i, exposure, tonemap, rgb + 3 * i);
    pseq_raster_t png = { w, h, 3, rgb };
    rc = pseq_raster_write(png_path, &png, PSEQ_RASTER_UINT8, message);
    free(rgb);
    return rc;
}

void heat_rgb(double value, double scale, float out[3])
{
    double t = scale > 0 ? value / scale : 0;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    /* dark blue → cyan → yellow → red */
    static const float stops[4][3] = { { 0.02f, 0.02f, 0.25f }, { 0.0f, 0.7f, 0.9f }, { 1.0f, 0.9f, 0.1f },
                                       { 0.9f, 0.05f, 0.02f } };
    double x = t * 3;
    int i = (int)x;
    if (i > 2)
        i = 2;
    double f = x - i;
    for (int c = 0; c < 3; c++)
        out[c] = (float)(stops[i][c] + f * (stops[i + 1][c] - stops[i][c]));
}

double relative_rmse(const float *a, const float *b, size_t pixels)
{
    double se = 0, ss = 0;
    for (size_t i = 0; i < pixels; i++)
        for (int c = 0; c < 3; c++) {
            double d = (double)a[4 * i + c] - b[4 * i + c];
            se += d * d;
            ss += (double)b[4 * i + c] * b[4 * i + c];
        }
    return ss > 0 ? sqrt(se / ss) : (se > 0 ? INFINITY : 0);
}

void sibling_path(const char *exr_path, const char *suffix, const char *ext, char *out, size_t size)
{
    const char *slash = strrchr(exr_path, '/'), *dot = strrchr(exr_path, '.');
    size_t stem = dot && (!slash || dot > slash) ? (size_t)(dot - exr_path) : strlen(exr_path);
    snprintf(out, size, "%.*s%s%s", (int)stem, exr_path, suffix, ext);
}
