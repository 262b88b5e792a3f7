/* pseq_mapping.h — what the mappings named in probe and volume records mean:
 * image position ↔ unit direction, texel solid angle, and the mirror-ball
 * views of calibration. Truth: spec/conventions.md (formulas) and
 * spec/mirror-sphere.md (reflection and single-viewpoint geometry).
 *
 * Image positions are continuous: (u, v) in [0,1]², u to the right, v down,
 * over pixel EDGES, so pixel (x, y) of a W×H image has its centre at
 * ((x+0.5)/W, (y+0.5)/H) — the convention of OpenImageIO's texture lookups
 * without "oiio:sampleborder". OpenEXR's LatLongMap puts pixel centres on the
 * borders instead (u = x/(W−1)); see pseq_latlong_openexr_uv below.
 * Directions are unit vectors in the probe's frame (rig, or world for
 * volumes): right-handed, +y up; the rig's camera looks along −z, so the
 * centre of angular, mirror-ball and octahedral images looks along +z
 * (back towards the camera) and their right/up edges towards +x/+y.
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
 * mapping, exact also for pixels cut by the rim of a disc mapping
 * (spec/conventions.md §5); 0 for pixels wholly outside the domain or the
 * image. The sum over an image is 4π to rounding. */
PSEQ_EXPORT double pseq_mapping_texel_solid_angle(uint32_t mapping, uint32_t width, uint32_t height,
                                                  uint32_t x, uint32_t y);

/* Jacobian dω/(du dv) of the mapping at (u, v), steradians per unit square of
 * (u, v); 0 outside the domain. Latlong 2π²·sin(πv), octahedral 4π, angular
 * 4π·sin(πr)/r, mirror ball 16 (r = disc radius, spec/conventions.md §4). */
PSEQ_EXPORT double pseq_mapping_jacobian(uint32_t mapping, double u, double v);

/* OpenEXR's own latlong pixel convention (ImfEnvmap.cpp LatLongMap, also
 * OpenImageIO's "oiio:sampleborder", which OIIO sets for every EXR file
 * with an envmap attribute): the centre of pixel (px, py) of a W×H image
 * (pixel indices, not +0.5) lies at u = px/(W−1), v = py/(H−1), so the first
 * and last columns both sit on the ±π seam and the first and last rows on the
 * poles. This gives the (u, v) of our convention for such a pixel position
 * (W or H of 1 gives 0.5). The inverse is px = u·(W−1), py = v·(H−1). */
PSEQ_EXPORT void pseq_latlong_openexr_uv(uint32_t width, uint32_t height, double px, double py,
                                         double *u, double *v);

/* Mirror-ball camera images (calibration's sphere view, orthographic or
 * perspective; spec/mirror-sphere.md). The camera looks along the rig's −z
 * at the sphere centre, which images at center_px; its outline (for
 * perspective views the limb circle) has radius radius_px. Perspective views
 * are pinholes at distance_m (> radius_m) on the rig's +z axis whose
 * principal point is center_px. Pixel coordinates: x right, y down, pixel
 * centres at +0.5; image right is rig +x, image up rig +y. The usable disc
 * is normalised radius ρ ≤ 1 − rim_exclude.
 * Returns 1 and the reflected direction (the direction the pixel sees) in
 * the rig frame for an image point inside the usable disc, else 0. A view
 * with radius_px ≤ 0, radius_m ≤ 0 or (perspective) distance_m ≤ radius_m
 * gives 0 everywhere. */
PSEQ_EXPORT int pseq_sphere_view_direction(const pseq_sphere_view_t *view, double px, double py,
                                           double dir[3]);
/* The image point that sees direction `dir` (rig frame, non-zero). Returns 1
 * when it lies inside the usable disc; 0 when the direction is hidden (the
 * blind cone behind the sphere: exactly −z for orthographic views, within
 * asin(R/d) of −z for perspective ones) or its image point lies in the
 * excluded rim. *px, *py are set whenever the direction is not hidden. */
PSEQ_EXPORT int pseq_sphere_view_position(const pseq_sphere_view_t *view, const double dir[3],
                                          double *px, double *py);

/* Solid angle (steradians) seen through pixel (x, y) of the camera image:
 * the part of the pixel square inside the usable disc, exactly integrated
 * (spec/conventions.md §5). The sum over the image is the solid angle of the
 * usable disc, 2π·(1 − cos θ_max). */
PSEQ_EXPORT double pseq_sphere_view_pixel_solid_angle(const pseq_sphere_view_t *view, uint32_t x,
                                                      uint32_t y);

/* Reflection angle θ (from +z) seen at normalised image radius rho in [0, 1]
 * (rim exclusion ignored); -1 for rho outside [0, 1] or an unusable view. */
PSEQ_EXPORT double pseq_sphere_view_theta(const pseq_sphere_view_t *view, double rho);

/* Single-viewpoint offset (spec/mirror-sphere.md §3): the reflected ray that
 * leaves the sphere in direction `dir` (rig frame) crosses the optical axis
 * (the rig's z axis) at z = *axis_z_m metres from the sphere centre (towards
 * the camera is +z): R/(2·cos(θ/2)) for orthographic views, R·d/(2·d·cos β − R)
 * for perspective ones (β the normal's angle at the reflection point).
 * Returns 0 when the ray is not seen by the camera (hidden, as above); the
 * rim exclusion does not apply. */
PSEQ_EXPORT int pseq_sphere_view_axis_crossing(const pseq_sphere_view_t *view, const double dir[3],
                                               double *axis_z_m);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_MAPPING_H */
