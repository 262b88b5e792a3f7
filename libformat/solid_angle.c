/* solid_angle.c — exact solid angles of texels (spec/conventions.md §5).
 *
 * Latlong and octahedral texels have closed forms. For the radially
 * symmetric disc images (angular map, mirror ball, camera sphere views) the
 * solid angle of a region A of the image plane is, with ψ the azimuth and
 * F(ρ) = 1 − cos θ(ρ),
 *     Ω(A) = ∬_A sin θ dθ dψ = ∮_∂A F(ρ) dψ            (Green's theorem),
 * since d(F dψ) = F'(ρ) dρ ∧ dψ = sin θ dθ ∧ dψ. F dψ is smooth at the
 * origin (F = O(ρ²)), so the theorem holds for regions containing it. Along
 * a straight edge p(t) = p0 + t·Δ, dψ = (p0 × Δ)/|p|² dt, and F(ρ)/ρ² is a
 * smooth function of |p|², a polynomial in t: Gauss–Legendre quadrature
 * converges geometrically. Where the pixel crosses the usable circle
 * ρ = ρ_max the boundary follows the circle, contributing F(ρ_max)·Δψ
 * exactly. */
#include <math.h>

#include "mapping_geometry.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"

/* 8-point Gauss–Legendre on [−1, 1] (Abramowitz & Stegun 25.4.30). */
static const double GL_X[4] = { 0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                                0.9602898564975363 };
static const double GL_W[4] = { 0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                                0.1012285362903763 };

/* 1 − cos θ written as 2·sin²(θ/2), which keeps precision near the centre. */
static double radial_F(const geom_radial_t *rad, double rho)
{
    double h = 0.5 * geom_radial_theta(rad, rho);
    double s = sin(h);
    return 2 * s * s;
}

/* G(ρ²) = F(ρ)/ρ², bounded and smooth; its limit at 0 is θ'(0)²/2. */
static double radial_G(const geom_radial_t *rad, double rr)
{
    switch (rad->kind) {
    case GEOM_RADIAL_ORTHO:
        return 2.0; /* θ = 2·asin ρ: F = 2ρ² */
    case GEOM_RADIAL_ANGULAR: {
        double rho = sqrt(rr);
        if (rho < 1e-8)
            return 0.5 * PSEQ_PI * PSEQ_PI;
        double s = sin(0.5 * PSEQ_PI * rho);
        return 2 * s * s / rr;
    }
    default: {
        if (rr < 1e-24) /* θ is linear there: G is constant to O(ρ²) */
            rr = 1e-24;
        return radial_F(rad, sqrt(rr)) / rr;
    }
    }
}

/* ∫ F dψ along p0 + t·Δ for t in [t0, t1]. */
static double edge_integral(const geom_radial_t *rad, const double p0[2], const double dl[2],
                            double t0, double t1)
{
    double cross = p0[0] * dl[1] - p0[1] * dl[0];
    if (cross == 0 || t1 <= t0)
        return 0; /* a segment on a line through the centre sweeps no azimuth */
    /* Pieces no longer than 0.125 disc radii keep 8 nodes accurate to
     * ~1e-15 even across a whole 1×1 image. */
    double len = (t1 - t0) * hypot(dl[0], dl[1]);
    int pieces = (int)ceil(len / 0.125);
    if (pieces < 1)
        pieces = 1;
    double h = (t1 - t0) / pieces, sum = 0;
    for (int k = 0; k < pieces; k++) {
        double mid = t0 + (k + 0.5) * h;
        for (int j = 0; j < 4; j++)
            for (int sgn = -1; sgn <= 1; sgn += 2) {
                double t = mid + sgn * 0.5 * h * GL_X[j];
                double x = p0[0] + t * dl[0], y = p0[1] + t * dl[1];
                sum += GL_W[j] * radial_G(rad, x * x + y * y);
            }
    }
    return sum * 0.5 * h * cross;
}

double geom_radial_rect_solid_angle(const geom_radial_t *rad, double a0, double a1, double b0,
                                    double b1)
{
    const double R = rad->rho_max;
    if (!(a1 > a0 && b1 > b0) || !(R > 0))
        return 0;
    /* The pixel's corners, counter-clockwise with b up. */
    const double c[4][2] = { { a0, b0 }, { a1, b0 }, { a1, b1 }, { a0, b1 } };
    struct piece {
        double t0, t1;
        int enters, leaves;     /* starts / ends on the circle */
        double x_in[2], x_out[2]; /* its end points */
    } pc[4];
    int n = 0;
    double total = 0;
    for (int e = 0; e < 4; e++) {
        const double *p0 = c[e], *p1 = c[(e + 1) & 3];
        double dl[2] = { p1[0] - p0[0], p1[1] - p0[1] };
        /* |p0 + tΔ|² = R²: t²|Δ|² + 2t(p0·Δ) + |p0|² − R² = 0 */
        double A = dl[0] * dl[0] + dl[1] * dl[1];
        double B = p0[0] * dl[0] + p0[1] * dl[1];
        double C = p0[0] * p0[0] + p0[1] * p0[1] - R * R;
        double disc = B * B - A * C;
        if (disc <= 0)
            continue; /* the edge's line misses the disc (or touches it) */
        double sq = sqrt(disc);
        /* Stable roots: avoid cancellation in −B ± sq. */
        double q = B >= 0 ? -(B + sq) : -(B - sq);
        double r1 = q / A, r2 = q != 0 ? C / q : -r1;
        double tin = fmin(r1, r2), tout = fmax(r1, r2);
        /* An end within rounding of the circle counts as on it: a corner on
         * the circle whose other edge only touches the disc must still
         * start or end an arc. */
        struct piece p;
        p.t0 = fmax(0.0, tin);
        p.t1 = fmin(1.0, tout);
        p.enters = tin > -1e-12;
        p.leaves = tout < 1 + 1e-12;
        if (!(p.t1 > p.t0))
            continue;
        p.x_in[0] = p0[0] + p.t0 * dl[0];
        p.x_in[1] = p0[1] + p.t0 * dl[1];
        p.x_out[0] = p0[0] + p.t1 * dl[0];
        p.x_out[1] = p0[1] + p.t1 * dl[1];
        total += edge_integral(rad, p0, dl, p.t0, p.t1);
        pc[n++] = p;
    }
    double f_rim = radial_F(rad, R);
    if (n == 0) {
        /* No edge inside the disc: the pixel misses it, or holds all of it. */
        return (a0 <= 0 && 0 <= a1 && b0 <= 0 && 0 <= b1) ? 2 * PSEQ_PI * f_rim : 0;
    }
    /* Arcs along the circle, counter-clockwise from each exit to the next entry. */
    for (int k = 0; k < n; k++) {
        if (!pc[k].leaves)
            continue;
        int j = (k + 1) % n;
        while (!pc[j].enters && j != k)
            j = (j + 1) % n;
        if (!pc[j].enters)
            continue; /* cannot happen for a convex clip; rounding guard */
        const double *e = pc[k].x_out, *s = pc[j].x_in;
        if (hypot(s[0] - e[0], s[1] - e[1]) < 1e-12)
            continue; /* a corner on the circle: no arc */
        double dpsi = atan2(s[1], s[0]) - atan2(e[1], e[0]);
        while (dpsi < 0)
            dpsi += 2 * PSEQ_PI;
        while (dpsi >= 2 * PSEQ_PI)
            dpsi -= 2 * PSEQ_PI;
        total += f_rim * dpsi;
    }
    return total > 0 ? total : 0;
}

double pseq_mapping_texel_solid_angle(uint32_t mapping, uint32_t width, uint32_t height, uint32_t x,
                                      uint32_t y)
{
    if (width == 0 || height == 0 || x >= width || y >= height)
        return 0;
    double w = width, h = height;
    switch (mapping) {
    case PSEQ_MAP_LATLONG: {
        /* (2π/W)·(cos πv0 − cos πv1), as a product of sines for tiny texels. */
        double v0 = y / h, v1 = (y + 1) / h;
        return (2 * PSEQ_PI / w) * 2 * sin(0.5 * PSEQ_PI * (v0 + v1)) *
               sin(0.5 * PSEQ_PI * (v1 - v0));
    }
    case PSEQ_MAP_OCTAHEDRAL:
        return 4 * PSEQ_PI / (w * h);
    case PSEQ_MAP_ANGULAR:
    case PSEQ_MAP_MIRROR_BALL: {
        geom_radial_t rad = { mapping == PSEQ_MAP_ANGULAR ? GEOM_RADIAL_ANGULAR : GEOM_RADIAL_ORTHO,
                              1.0, 0, 0 };
        return geom_radial_rect_solid_angle(&rad, 2 * x / w - 1, 2 * (x + 1) / w - 1,
                                            1 - 2 * (y + 1) / h, 1 - 2 * y / h);
    }
    }
    return 0;
}

double pseq_sphere_view_pixel_solid_angle(const pseq_sphere_view_t *view, uint32_t x, uint32_t y)
{
    geom_radial_t rad;
    if (!geom_view_radial(view, &rad))
        return 0;
    double s = 1.0 / view->radius_px, cx = view->center_px[0], cy = view->center_px[1];
    return geom_radial_rect_solid_angle(&rad, (x - cx) * s, (x + 1 - cx) * s, (cy - y - 1) * s,
                                        (cy - y) * s);
}
