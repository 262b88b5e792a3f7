/* sphere_optics.c — exact mirror-sphere reflection per camera pixel
 * (see sphere_optics.h; geometry: spec/mirror-sphere.md). */
#include "sphere_optics.h"

#include <math.h>

#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"

static int usable(const pseq_sphere_view_t *v)
{
    if (!(v->radius_m > 0 && v->radius_px > 0 && isfinite(v->center_px[0]) && isfinite(v->center_px[1])))
        return 0;
    if (v->viewing == PSEQ_VIEW_ORTHOGRAPHIC)
        return 1;
    return v->viewing == PSEQ_VIEW_PERSPECTIVE && v->distance_m > v->radius_m && isfinite(v->distance_m);
}

/* Law of reflection at unit normal n: d − 2(d·n)n. */
static void reflect(const double d[3], const double n[3], double out[3])
{
    double k = 2 * pseq_dot3(d, n);
    for (int i = 0; i < 3; i++)
        out[i] = d[i] - k * n[i];
    pseq_normalize3(out);
}

int sphere_optics_ray(const pseq_sphere_view_t *v, double px, double py, sphere_ray_t *ray)
{
    if (!usable(v))
        return 0;
    const double r = v->radius_m;
    /* Image offsets in units of the outline's radius; image up is +y. */
    double a = (px - v->center_px[0]) / v->radius_px, b = (v->center_px[1] - py) / v->radius_px;
    if (v->viewing == PSEQ_VIEW_ORTHOGRAPHIC) {
        static const double down[3] = { 0, 0, -1 };
        double rr = a * a + b * b;
        ray->on_sphere = rr <= 1;
        if (!ray->on_sphere) {
            ray->origin[0] = a * r;
            ray->origin[1] = b * r;
            ray->origin[2] = 0;
            ray->direction[0] = 0;
            ray->direction[1] = 0;
            ray->direction[2] = -1;
            return 1;
        }
        double n[3] = { a, b, sqrt(1 - rr) };
        for (int i = 0; i < 3; i++)
            ray->origin[i] = r * n[i];
        reflect(down, n, ray->direction);
        return 1;
    }
    /* Perspective: a pinhole at C = (0, 0, d) whose image of the sphere's
     * limb (half-angle asin(R/d)) has radius radius_px. */
    const double d = v->distance_m;
    double tan_limb = r / sqrt(d * d - r * r);
    double u[3] = { a * tan_limb, b * tan_limb, -1 };
    pseq_normalize3(u);
    const double c[3] = { 0, 0, d };
    double cu = pseq_dot3(c, u), disc = cu * cu - (d * d - r * r);
    ray->on_sphere = disc >= 0;
    if (!ray->on_sphere) {
        for (int i = 0; i < 3; i++) {
            ray->origin[i] = c[i];
            ray->direction[i] = u[i];
        }
        return 1;
    }
    double t = -cu - sqrt(disc);
    double n[3];
    for (int i = 0; i < 3; i++) {
        ray->origin[i] = c[i] + t * u[i];
        n[i] = ray->origin[i] / r;
    }
    pseq_normalize3(n);
    reflect(u, n, ray->direction);
    return 1;
}

int sphere_optics_point(const pseq_sphere_view_t *v, const double dir[3], double point[3])
{
    if (!usable(v))
        return 0;
    double w[3] = { dir[0], dir[1], dir[2] };
    if (!(pseq_normalize3(w) > 0))
        return 0;
    if (v->viewing == PSEQ_VIEW_ORTHOGRAPHIC) {
        /* The normal bisects the outgoing direction and the way back to the camera (+z). */
        double n[3] = { w[0], w[1], w[2] + 1 };
        if (!(pseq_normalize3(n) > 1e-12))
            return 0;
        for (int i = 0; i < 3; i++)
            point[i] = v->radius_m * n[i];
        return 1;
    }
    /* Perspective: the image point that sees `dir` (libformat's solution of
     * the reflection equation), then the exact ray through it. */
    pseq_sphere_view_t all = *v;
    all.rim_exclude = 0;
    double px, py;
    sphere_ray_t ray;
    if (!pseq_sphere_view_position(&all, w, &px, &py) || !sphere_optics_ray(v, px, py, &ray) || !ray.on_sphere)
        return 0;
    for (int i = 0; i < 3; i++)
        point[i] = ray.origin[i];
    return 1;
}
