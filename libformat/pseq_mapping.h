/* pseq_mapping.h — what the mappings named in probe and volume records mean:
 * image position ↔ unit direction, texel solid angle, and the mirror-ball
 * views of calibration. Truth: spec/conventions.md.
 *
 * Image positions are continuous: (u, v) in [0,1]², u to the right, v down,
 * so pixel (x, y) of a W×H image has its centre at ((x+0.5)/W, (y+0.5)/H).
 * Directions are unit vectors in the probe's frame (rig, or world for
 * volumes): right-handed, +y up; the rig's camera looks along −z.
 * All functions are pure, thread-safe and allocate nothing.
 */
#ifndef PSEQ_MAPPING_H
#define PSEQ_MAPPING_H

#include "pseq_records.h"

#ifdef __cplusplus
extern "C" {
#endif

/* "latlong", "octahedral", "angular", "mirror-ball"; NULL if unknown. */
PSEQ_EXPORT const char *pseq_mapping_name(uint32_t mapping);
/* Parse a name as above; PSEQ_ERR_UNSUPPORTED if unknown. */
PSEQ_EXPORT pseq_result_t pseq_mapping_from_name(const char *name, uint32_t *mapping);

/* Direction seen at image position (u, v). Returns 1 and sets dir, or 0 when
 * (u, v) lies outside the mapping's domain (outside the disc of angular and
 * mirror-ball images). */
PSEQ_EXPORT int pseq_mapping_direction(uint32_t mapping, double u, double v, double dir[3]);

/* Image position of a direction (need not be unit length, must be non-zero).
 * Every direction has one; u, v in [0,1]. */
PSEQ_EXPORT void pseq_mapping_position(uint32_t mapping, const double dir[3], double *u, double *v);

/* Solid angle (steradians) covered by pixel (x, y) of a W×H image in this
 * mapping; 0 for pixels wholly outside the domain. The sum over an image is 4π
 * (within the discretisation of disc edges). */
PSEQ_EXPORT double pseq_mapping_texel_solid_angle(uint32_t mapping, uint32_t width, uint32_t height,
                                                  uint32_t x, uint32_t y);

/* Mirror-ball camera images (calibration's sphere view, orthographic or
 * perspective). Pixel coordinates: x right, y down, pixel centres at +0.5.
 * Returns 1 and the reflected direction in the rig frame for an image point
 * on the sphere (inside the rim exclusion), else 0. */
PSEQ_EXPORT int pseq_sphere_view_direction(const pseq_sphere_view_t *view, double px, double py,
                                           double dir[3]);
/* The image point that sees direction `dir` (rig frame); returns 0 when the
 * direction is hidden (behind the sphere for perspective views). */
PSEQ_EXPORT int pseq_sphere_view_position(const pseq_sphere_view_t *view, const double dir[3],
                                          double *px, double *py);

/* Single-viewpoint offset (spec/mirror-sphere.md): the reflected ray that
 * leaves the sphere in direction `dir` (rig frame) crosses the optical axis
 * (the rig's z axis) at z = *axis_z_m metres from the sphere centre (towards
 * the camera is +z). Returns 0 when the ray is not seen by the camera. */
PSEQ_EXPORT int pseq_sphere_view_axis_crossing(const pseq_sphere_view_t *view, const double dir[3],
                                               double *axis_z_m);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_MAPPING_H */
