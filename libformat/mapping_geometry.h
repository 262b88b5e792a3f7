/* mapping_geometry.h — what mapping.c, solid_angle.c, sphere_view.c and image.c
 * share and nothing outside libpseq sees. Never installed.
 * Truth for every formula: spec/conventions.md and spec/mirror-sphere.md. */
#ifndef PSEQ_GEOMETRY_H
#define PSEQ_GEOMETRY_H

#include "pseq_records.h"

/* Latlong direction for any (u, v), also outside [0,1]² (mapping.c). */
void geom_latlong_direction(double u, double v, double dir[3]);
/* Octahedral direction for (a, b) = (2u−1, 1−2v) in [−1,1]² (mapping.c). */
void geom_octahedral_direction_ab(double a, double b, double dir[3]);

/* A radially symmetric image of the sphere of directions: the disc of
 * angular maps, mirror balls and camera sphere views. θ(ρ) is the angle from
 * +z seen at normalised radius ρ; F(ρ) = 1 − cos θ(ρ) is the solid angle per
 * radian of azimuth inside radius ρ (spec/conventions.md §5). */
enum { GEOM_RADIAL_ANGULAR, GEOM_RADIAL_ORTHO, GEOM_RADIAL_PERSPECTIVE };
typedef struct geom_radial {
    int kind;
    double rho_max;  /* usable radius (1 − rim_exclude for views, 1 for maps) */
    double tan_limb; /* perspective: tan of the limb's angle from the axis, R/sqrt(d²−R²) */
    double d_over_r; /* perspective: d/R (> 1) */
} geom_radial_t;

/* θ(ρ) for ρ in [0, 1]. */
double geom_radial_theta(const geom_radial_t *rad, double rho);
/* dω/dA at radius ρ (A in units of the disc radius squared):
 * sin θ(ρ)·θ'(ρ)/ρ (sphere_view.c). */
double geom_radial_jacobian(const geom_radial_t *rad, double rho);
/* Exact solid angle of the rectangle [a0,a1]×[b0,b1] (a right, b up, in
 * units of the disc radius) clipped to the disc ρ ≤ rho_max, by Green's
 * theorem on the 1-form F(ρ) dψ (solid_angle.c). */
double geom_radial_rect_solid_angle(const geom_radial_t *rad, double a0, double a1, double b0,
                                    double b1);

/* The radial model of a sphere view; 0 if the view is unusable (sphere_view.c). */
int geom_view_radial(const pseq_sphere_view_t *view, geom_radial_t *rad);

#endif /* PSEQ_GEOMETRY_H */
