/* sphere_view.c — the camera's view of the mirror sphere (calibration's
 * pseq_sphere_view_t): pixel ↔ reflected direction and the single-viewpoint
 * axis crossing. Derivations: spec/mirror-sphere.md.
 *
 * Both viewing models are radially symmetric about the optical axis (the
 * rig's z axis), so everything reduces to θ(ρ), the reflection angle from +z
 * seen at normalised image radius ρ, and its inverse:
 *   orthographic (§1):  θ = 2·asin ρ
 *   perspective  (§2):  γ = atan(ρ·tan γ_L), sin i = (d/R)·sin γ, θ = 2i − γ,
 * with γ the camera ray's angle off the axis, γ_L = asin(R/d) the limb's and
 * i the angle of incidence. The inverse solves θ = 2i − asin((R/d)·sin i)
 * for i by safeguarded Newton: dθ/di lies in [2 − R/d, 2], so it is
 * monotone and well conditioned right up to the limb. */
#include <math.h>

#include "mapping_geometry.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"

int geom_view_radial(const pseq_sphere_view_t *v, geom_radial_t *rad)
{
    if (!v || !(v->radius_px > 0) || !(v->radius_m > 0) || !isfinite(v->center_px[0]) ||
        !isfinite(v->center_px[1]) || !(v->rim_exclude >= 0 && v->rim_exclude < 1))
        return 0;
    rad->rho_max = 1.0 - v->rim_exclude;
    rad->tan_limb = 0;
    rad->d_over_r = 0;
    if (v->viewing == PSEQ_VIEW_ORTHOGRAPHIC) {
        rad->kind = GEOM_RADIAL_ORTHO;
        return 1;
    }
    if (v->viewing != PSEQ_VIEW_PERSPECTIVE || !(v->distance_m > v->radius_m) ||
        !isfinite(v->distance_m))
        return 0;
    rad->kind = GEOM_RADIAL_PERSPECTIVE;
    rad->d_over_r = v->distance_m / v->radius_m;
    rad->tan_limb = 1.0 / sqrt(rad->d_over_r * rad->d_over_r - 1.0);
    return 1;
}

double geom_radial_theta(const geom_radial_t *rad, double rho)
{
    switch (rad->kind) {
    case GEOM_RADIAL_ANGULAR:
        return PSEQ_PI * rho;
    case GEOM_RADIAL_ORTHO:
        return 2.0 * asin(fmin(1.0, rho));
    default: {
        double g = atan(rho * rad->tan_limb);
        double si = rad->d_over_r * sin(g);
        return 2.0 * asin(fmin(1.0, si)) - g;
    }
    }
}

double geom_radial_jacobian(const geom_radial_t *rad, double rho)
{
    switch (rad->kind) {
    case GEOM_RADIAL_ANGULAR: /* θ = πρ */
        return rho < 1e-9 ? PSEQ_PI * PSEQ_PI : PSEQ_PI * sin(PSEQ_PI * rho) / rho;
    case GEOM_RADIAL_ORTHO: /* θ = 2·asin ρ: sin θ·θ' = 4ρ */
        return 4.0;
    default: {
        /* θ = 2i − γ, γ = atan(ρT), sin i = k·sin γ:
         * θ' = (2·k·cos γ/cos i − 1)·T/(1 + ρ²T²) */
        const double T = rad->tan_limb, k = rad->d_over_r;
        double g = atan(rho * T), si = fmin(1.0, k * sin(g));
        double ci = fmax(1e-12, sqrt(1 - si * si));
        double dth = (2 * k * cos(g) / ci - 1) * T / (1 + rho * rho * T * T);
        if (rho < 1e-9)
            return dth * dth; /* sin θ/ρ → θ'(0) */
        return sin(2 * asin(si) - g) * dth / rho;
    }
    }
}

/* The angle of incidence i in [0, π/2] of the perspective ray that leaves in
 * direction θ, and that ray's angle γ off the axis; 0 if θ is hidden. */
static int perspective_incidence(const geom_radial_t *rad, double theta, double *i_out,
                                 double *g_out)
{
    const double q = 1.0 / rad->d_over_r; /* R/d */
    double theta_max = PSEQ_PI - asin(q);
    if (!(theta >= 0) || theta > theta_max)
        return 0;
    double lo = 0, hi = 0.5 * PSEQ_PI;
    /* Start from the first-order solution i ≈ (θ + asin(q·sin(θ/2)))/2 (the
     * exact one for q → 0): Newton then needs two or three steps. */
    double i = 0.5 * (theta + asin(q * sin(0.5 * theta)));
    if (i > hi || theta == theta_max)
        i = hi; /* the limb itself: bisection would only creep towards it */
    for (int it = 0; it < 60 && theta < theta_max; it++) {
        double si = sin(i), ci = cos(i);
        double f = 2 * i - asin(fmin(1.0, q * si)) - theta;
        if (f == 0)
            break;
        if (f > 0)
            hi = i;
        else
            lo = i;
        double df = 2 - q * ci / sqrt(fmax(1e-300, 1 - q * q * si * si));
        double next = i - f / df;
        if (!(next >= lo && next <= hi))
            next = 0.5 * (lo + hi); /* Newton left the bracket: bisect */
        double step = fabs(next - i);
        i = next;
        if (step <= 4e-16)
            break;
    }
    *i_out = i;
    *g_out = asin(q * sin(i));
    return 1;
}

/* Normalised image radius ρ that sees angle θ; 0 if hidden. */
static int radial_rho(const geom_radial_t *rad, double theta, double *rho, double *beta)
{
    if (rad->kind == GEOM_RADIAL_ORTHO) {
        if (!(theta >= 0 && theta < PSEQ_PI))
            return 0;
        *rho = sin(0.5 * theta);
        *beta = 0.5 * theta; /* the normal bisects the reversed view ray (+z) and θ */
        return 1;
    }
    double i, g;
    if (!perspective_incidence(rad, theta, &i, &g))
        return 0;
    *rho = tan(g) / rad->tan_limb;
    *beta = i - g; /* the normal's angle from +z (triangle C, O, P) */
    return 1;
}

double pseq_sphere_view_theta(const pseq_sphere_view_t *view, double rho)
{
    geom_radial_t rad;
    if (!geom_view_radial(view, &rad) || !(rho >= 0 && rho <= 1))
        return -1;
    return geom_radial_theta(&rad, rho);
}

int pseq_sphere_view_direction(const pseq_sphere_view_t *view, double px, double py, double dir[3])
{
    geom_radial_t rad;
    if (!geom_view_radial(view, &rad))
        return 0;
    /* image right = rig +x, image up (−y in pixels) = rig +y */
    double a = (px - view->center_px[0]) / view->radius_px;
    double b = (view->center_px[1] - py) / view->radius_px;
    double rho = hypot(a, b);
    if (!(rho <= rad.rho_max))
        return 0;
    if (rho == 0) {
        dir[0] = 0;
        dir[1] = 0;
        dir[2] = 1;
        return 1;
    }
    double th = geom_radial_theta(&rad, rho);
    double s = sin(th) / rho;
    /* A convex mirror sends the ray outwards: same azimuth as the image point. */
    dir[0] = a * s;
    dir[1] = b * s;
    dir[2] = cos(th);
    return 1;
}

int pseq_sphere_view_position(const pseq_sphere_view_t *view, const double dir[3], double *px,
                              double *py)
{
    geom_radial_t rad;
    if (!geom_view_radial(view, &rad))
        return 0;
    double s = hypot(dir[0], dir[1]);
    if (s == 0 && !(dir[2] > 0))
        return 0; /* straight back (or zero): hidden behind the sphere */
    double th = atan2(s, dir[2]), rho, beta;
    if (!radial_rho(&rad, th, &rho, &beta))
        return 0;
    double a = s > 0 ? rho * dir[0] / s : 0, b = s > 0 ? rho * dir[1] / s : 0;
    *px = view->center_px[0] + a * view->radius_px;
    *py = view->center_px[1] - b * view->radius_px;
    return rho <= rad.rho_max;
}

int pseq_sphere_view_axis_crossing(const pseq_sphere_view_t *view, const double dir[3],
                                   double *axis_z_m)
{
    geom_radial_t rad;
    if (!geom_view_radial(view, &rad))
        return 0;
    double s = hypot(dir[0], dir[1]);
    if (s == 0 && !(dir[2] > 0))
        return 0;
    double th = atan2(s, dir[2]), rho, beta;
    if (!radial_rho(&rad, th, &rho, &beta))
        return 0;
    const double R = view->radius_m;
    if (rad.kind == GEOM_RADIAL_ORTHO) {
        *axis_z_m = R / (2 * cos(0.5 * th)); /* mirror-sphere.md §3.1 */
    } else {
        const double d = view->distance_m;
        *axis_z_m = R * d / (2 * d * cos(beta) - R); /* mirror-sphere.md §3.2 */
    }
    return 1;
}
