/* import_fixture.c — see import_fixture.h. */
#include "import_fixture.h"

#include <math.h>
#include <stdlib.h>

#include "pseq_mapping.h"

double fixture_radiance(const double d[3], int c)
{
    /* A sky gradient, a coloured tilt and a soft sun: smooth, so resampling
     * errors stay small, and different in each channel and hemisphere. */
    static const double sun[3] = { 0.48, 0.6, 0.64 };
    double s = d[0] * sun[0] + d[1] * sun[1] + d[2] * sun[2];
    return 1.0 + 0.4 * d[1] + 0.25 * (c + 1) * d[0] * d[0] + 0.2 * c * d[2] + 3.0 * exp(3.0 * (s - 1.0));
}

float *fixture_image(uint32_t mapping, const pseq_sphere_view_t *view, uint32_t w, uint32_t h)
{
    float *px = calloc((size_t)w * h * 3, sizeof *px);
    if (!px)
        return NULL;
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            double d[3];
            int ok = view ? pseq_sphere_view_direction(view, x + 0.5, y + 0.5, d)
                          : pseq_mapping_direction(mapping, (x + 0.5) / w, (y + 0.5) / h, d);
            for (int c = 0; c < 3 && ok; c++)
                px[((size_t)y * w + x) * 3 + c] = (float)fixture_radiance(d, c);
        }
    return px;
}
