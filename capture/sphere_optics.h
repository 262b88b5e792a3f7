/* sphere_optics.h — what one camera pixel sees of the mirror sphere: the
 * exact reflected ray (origin on the sphere, direction) for orthographic
 * and perspective viewing, by ray–sphere intersection and the law of
 * reflection. The simulator traces these rays into the scene; the
 * geometry of pseq_sphere_view_* (libformat) gives the same directions
 * (tests/capture/test-optics.c checks both against brute force).
 *
 * Camera frame: the sphere centre at the origin, the camera on +z looking
 * along −z (spec/conventions.md); image right is +x, image up +y; pixel
 * coordinates x right, y down, pixel centres at +0.5. Lengths in metres.
 */
#ifndef PSEQ_SPHERE_OPTICS_H
#define PSEQ_SPHERE_OPTICS_H

#include "pseq_records.h"

typedef struct sphere_ray {
    double origin[3];    /* on the sphere, or (missed) on the camera ray */
    double direction[3]; /* unit */
    int on_sphere;       /* 1: a reflection; 0: the camera ray passes the sphere */
} sphere_ray_t;

/* The ray seen at image point (px, py) by the camera of `view` (its
 * radius_m, radius_px, center_px, viewing, distance_m; rim_exclude is not
 * applied). Pixels beyond the outline see past the sphere: their ray starts
 * in the plane z = 0 (orthographic) or at the camera (perspective). Returns
 * 0 only for an unusable view. */
int sphere_optics_ray(const pseq_sphere_view_t *view, double px, double py, sphere_ray_t *ray);

/* The point of the sphere that reflects towards the camera along `dir`
 * (camera frame, non-zero): returns 1 and the point, or 0 when no point
 * does (directly behind the sphere: −z for orthographic views, the blind
 * cone within asin(R/d) of −z for perspective ones). */
int sphere_optics_point(const pseq_sphere_view_t *view, const double dir[3], double point[3]);

#endif /* PSEQ_SPHERE_OPTICS_H */
