/* import_fixture.h — synthetic probe images for the importer tests: a smooth
 * analytic environment L(d) point-sampled in any mapping or sphere view.
 * Kept apart from image_io.h (both pseq_image.h and image_io.h name a
 * pseq_raster_t). */
#ifndef IMPORT_FIXTURE_H
#define IMPORT_FIXTURE_H

#include <stdint.h>

#include "pseq_records.h"

/* Radiance of channel c (0..2) arriving from unit direction d. */
double fixture_radiance(const double d[3], int c);

/* W×H RGB floats of the environment in `mapping` (view NULL) or as seen in
 * `view`; 0 outside the domain. Caller frees. */
float *fixture_image(uint32_t mapping, const pseq_sphere_view_t *view, uint32_t w, uint32_t h);

#endif
