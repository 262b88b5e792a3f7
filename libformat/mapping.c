/* mapping.c — the meaning of the mappings of probe and volume records:
 * image position (u, v) ↔ unit direction, and the Jacobian dω/(du dv).
 * Formulas and their sources: spec/conventions.md §4. Texel solid angles
 * live in solid_angle.c, the camera's sphere views in sphere_view.c. */
#include <math.h>
#include <string.h>

#include "mapping_geometry.h"
#include "internal.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"

const char *pseq_mapping_name(uint32_t m)
{
    switch (m) {
    case PSEQ_MAP_LATLONG: return "latlong";
    case PSEQ_MAP_OCTAHEDRAL: return "octahedral";
    case PSEQ_MAP_ANGULAR: return "angular";
    case PSEQ_MAP_MIRROR_BALL: return "mirror-ball";
    case PSEQ_MAP_SPHERE_VIEW: return "sphere-view"; /* a probe's own, never a choice of output */
    }
    return NULL;
}

pseq_result_t pseq_mapping_from_name(const char *name, uint32_t *m)
{
    for (uint32_t k = PSEQ_MAP_LATLONG; k <= PSEQ_MAP_MIRROR_BALL; k++)
        if (name && strcmp(name, pseq_mapping_name(k)) == 0) {
            *m = k;
            return PSEQ_OK;
        }
    return PSEQ_ERR_UNSUPPORTED;
}

/* ---- latlong: OpenEXR LatLongMap orientation (spec/conventions.md §4.1).
 * longitude λ = π·(1 − 2u) (+π at the left edge, 0 at the centre column,
 * decreasing to the right), latitude φ = π·(½ − v) (+π/2 at the top);
 * D = (sin λ·cos φ, sin φ, cos λ·cos φ). Defined (and smooth) for any u, v:
 * callers that wrap or supersample past the edges rely on that. */
void geom_latlong_direction(double u, double v, double dir[3])
{
    double lon = PSEQ_PI * (1.0 - 2.0 * u);
    double lat = PSEQ_PI * (0.5 - v);
    double cl = cos(lat);
    dir[0] = sin(lon) * cl;
    dir[1] = sin(lat);
    dir[2] = cos(lon) * cl;
}

static void latlong_position(const double d[3], double *u, double *v)
{
    double h = hypot(d[0], d[2]);
    /* OpenEXR: longitude = atan2(x, z), 0 on the pole itself. */
    double lon = h > 0 ? atan2(d[0], d[2]) : 0.0;
    double lat = atan2(d[1], h);
    *u = 0.5 - lon / (2 * PSEQ_PI);
    *v = 0.5 - lat / PSEQ_PI;
}

/* ---- equal-area octahedral: Clarberg 2008, as pbrt-v4's
 * EqualAreaSquareToSphere / EqualAreaSphereToSquare with pbrt's p = (u, 1−v),
 * so image up is +y. Centre +z, the four corners −z, the edge midpoints'
 * diamond |a|+|b| = 1 the equator (spec/conventions.md §4.2). */
void geom_octahedral_direction_ab(double a, double b, double dir[3])
{
    double ap = fabs(a), bp = fabs(b);
    double sd = 1.0 - (ap + bp); /* signed distance from the diagonal */
    double r = 1.0 - fabs(sd);
    double phi = (r == 0 ? 1.0 : (bp - ap) / r + 1.0) * (PSEQ_PI / 4);
    double z = copysign(1.0 - r * r, sd);
    double s = r * sqrt(fmax(0.0, 2.0 - r * r));
    dir[0] = copysign(cos(phi), a) * s;
    dir[1] = copysign(sin(phi), b) * s;
    dir[2] = z;
}

static void octahedral_position(const double d[3], double *u, double *v)
{
    double x = fabs(d[0]), y = fabs(d[1]), z = fabs(d[2]);
    /* r = sqrt(1 − |z|), with 1 − |z| = (x² + y²)/(1 + |z|) to keep precision
     * near the centre. */
    double r = sqrt((x * x + y * y) / (1.0 + z));
    double big = fmax(x, y), small = fmin(x, y);
    double phi = big == 0 ? 0.0 : atan2(small, big) * (2 / PSEQ_PI); /* in [0, ½] */
    if (x < y)
        phi = 1.0 - phi;
    double bb = phi * r;
    double aa = r - bb;
    if (d[2] < 0) { /* fold the lower hemisphere out to the corners */
        double t = aa;
        aa = 1.0 - bb;
        bb = 1.0 - t;
    }
    double a = copysign(aa, d[0]);
    double b = copysign(bb, d[1]);
    *u = 0.5 * (a + 1.0);
    *v = 0.5 * (1.0 - b);
}

/* ---- angular map: Debevec's light probe gallery (spec/conventions.md §4.3).
 * (a, b) = (2u−1, 1−2v), r = |(a, b)| ≤ 1, θ = π·r from +z. */
static int angular_direction(double a, double b, double dir[3])
{
    double r = hypot(a, b);
    if (r > 1.0)
        return 0;
    if (r == 0) {
        dir[0] = 0;
        dir[1] = 0;
        dir[2] = 1;
        return 1;
    }
    double th = PSEQ_PI * r;
    double s = sin(th) / r;
    dir[0] = a * s;
    dir[1] = b * s;
    dir[2] = cos(th);
    return 1;
}

static void angular_position(const double d[3], double *u, double *v)
{
    double s = hypot(d[0], d[1]);
    double a = 0, b = 0;
    if (s > 0) {
        /* Debevec: r = acos(Dz)/(π·sqrt(Dx²+Dy²)), (a, b) = (Dx·r, Dy·r);
         * atan2 instead of acos keeps precision at both poles. */
        double r = atan2(s, d[2]) / (PSEQ_PI * s);
        a = d[0] * r;
        b = d[1] * r;
    } else if (d[2] < 0) {
        a = 1.0; /* straight back: the whole rim; take its rightmost point */
    }
    *u = 0.5 * (a + 1.0);
    *v = 0.5 * (1.0 - b);
}

/* ---- mirror ball: orthographic view of a mirror sphere inscribed in the
 * square (spec/conventions.md §4.4). ρ = |(a, b)| ≤ 1, θ = 2·asin ρ, so
 * sin θ = 2ρ·sqrt(1−ρ²) and cos θ = 1 − 2ρ². */
static int mirror_ball_direction(double a, double b, double dir[3])
{
    double rr = a * a + b * b;
    if (rr > 1.0)
        return 0;
    double k = 2.0 * sqrt(1.0 - rr);
    dir[0] = a * k;
    dir[1] = b * k;
    dir[2] = 1.0 - 2.0 * rr;
    return 1;
}

static void mirror_ball_position(const double d[3], double *u, double *v)
{
    double s = hypot(d[0], d[1]);
    double a = 0, b = 0;
    if (s > 0) {
        double rho = sin(0.5 * atan2(s, d[2])); /* ρ = sin(θ/2) */
        a = d[0] / s * rho;
        b = d[1] / s * rho;
    } else if (d[2] < 0) {
        a = 1.0;
    }
    *u = 0.5 * (a + 1.0);
    *v = 0.5 * (1.0 - b);
}

int pseq_mapping_direction(uint32_t mapping, double u, double v, double dir[3])
{
    if (!(u >= 0.0 && u <= 1.0 && v >= 0.0 && v <= 1.0))
        return 0;
    double a = 2.0 * u - 1.0, b = 1.0 - 2.0 * v;
    switch (mapping) {
    case PSEQ_MAP_LATLONG: geom_latlong_direction(u, v, dir); return 1;
    case PSEQ_MAP_OCTAHEDRAL: geom_octahedral_direction_ab(a, b, dir); return 1;
    case PSEQ_MAP_ANGULAR: return angular_direction(a, b, dir);
    case PSEQ_MAP_MIRROR_BALL: return mirror_ball_direction(a, b, dir);
    }
    return 0;
}

void pseq_mapping_position(uint32_t mapping, const double dir[3], double *u, double *v)
{
    double d[3] = { dir[0], dir[1], dir[2] };
    if (pseq_normalize3(d) == 0 || !isfinite(d[0] + d[1] + d[2])) {
        d[0] = 0; /* a zero or non-finite direction: the centre of the map's view */
        d[1] = 0;
        d[2] = 1;
    }
    switch (mapping) {
    case PSEQ_MAP_LATLONG: latlong_position(d, u, v); break;
    case PSEQ_MAP_OCTAHEDRAL: octahedral_position(d, u, v); break;
    case PSEQ_MAP_ANGULAR: angular_position(d, u, v); break;
    case PSEQ_MAP_MIRROR_BALL: mirror_ball_position(d, u, v); break;
    default: *u = *v = 0.5; return;
    }
    /* Rounding may land a hair outside [0,1]; the contract is the closed square. */
    *u = fmin(1.0, fmax(0.0, *u));
    *v = fmin(1.0, fmax(0.0, *v));
}

double pseq_mapping_jacobian(uint32_t mapping, double u, double v)
{
    if (!(u >= 0.0 && u <= 1.0 && v >= 0.0 && v <= 1.0))
        return 0;
    double a = 2.0 * u - 1.0, b = 1.0 - 2.0 * v;
    double r;
    switch (mapping) {
    case PSEQ_MAP_LATLONG: /* dω = cos φ dφ dλ, dφ = π dv, dλ = 2π du */
        return 2 * PSEQ_PI * PSEQ_PI * sin(PSEQ_PI * v);
    case PSEQ_MAP_OCTAHEDRAL: /* equal area: 4π over the unit square */
        return 4 * PSEQ_PI;
    case PSEQ_MAP_ANGULAR: /* dω = sin θ dθ dψ = π·sin(πr)/r dA, dA = 4 du dv */
        r = hypot(a, b);
        if (r > 1.0)
            return 0;
        return r < 1e-9 ? 4 * PSEQ_PI * PSEQ_PI : 4 * PSEQ_PI * sin(PSEQ_PI * r) / r;
    case PSEQ_MAP_MIRROR_BALL: /* dω = 4 dA: the orthographic mirror ball is equal-area */
        return a * a + b * b > 1.0 ? 0 : 16.0;
    }
    return 0;
}

void pseq_latlong_openexr_uv(uint32_t width, uint32_t height, double px, double py, double *u,
                             double *v)
{
    /* ImfEnvmap.cpp: longitude = −2π·(px/(W−1) − ½), latitude = −π·(py/(H−1) − ½). */
    *u = width > 1 ? px / (double)(width - 1) : 0.5;
    *v = height > 1 ? py / (double)(height - 1) : 0.5;
}
