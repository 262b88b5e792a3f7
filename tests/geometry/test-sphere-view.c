/* test-sphere-view.c — the camera's view of the mirror sphere
 * (libformat/sphere_view.c; spec/mirror-sphere.md) against brute-force ray
 * tracing: camera rays are intersected with the sphere as a general
 * quadric, reflected about the normal, and the reflected line is brought to
 * the optical axis by a numerical search. Checked for orthographic and
 * perspective views: pixel → direction, direction → pixel, the axis
 * crossing, and the paper's Eq. 4 as printed against the corrected form. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>

#include "geom_test.h"
#include "pseq_mapping.h"

static pseq_sphere_view_t make_view(uint32_t viewing, double d_over_r, double rim)
{
    pseq_sphere_view_t v = { { 256.0, 250.5 }, 240.0, 0.025, viewing, 0.025 * d_over_r, rim };
    return v;
}

/* The camera ray through pixel (px, py), from first principles: an
 * orthographic camera sends parallel rays along −z, the image of the sphere's
 * outline (radius R) at radius_px; a pinhole at (0, 0, d) whose focal length
 * puts the outline — the tangent cone of half-angle asin(R/d) — at radius_px. */
static void camera_ray(const pseq_sphere_view_t *v, double px, double py, double o[3], double dir[3])
{
    double a = (px - v->center_px[0]) / v->radius_px, b = (v->center_px[1] - py) / v->radius_px;
    const double R = v->radius_m;
    if (v->viewing == PSEQ_VIEW_ORTHOGRAPHIC) {
        o[0] = a * R, o[1] = b * R, o[2] = 10 * R;
        dir[0] = 0, dir[1] = 0, dir[2] = -1;
    } else {
        const double d = v->distance_m;
        double f = v->radius_px / (R / sqrt(d * d - R * R)); /* pixels per unit tangent */
        o[0] = 0, o[1] = 0, o[2] = d;
        dir[0] = a * v->radius_px / f, dir[1] = b * v->radius_px / f, dir[2] = -1;
        pseq_normalize3(dir);
    }
}

/* Trace: first hit on the sphere |p| = R, then mirror reflection. Returns 0
 * on a miss. */
static int trace(const pseq_sphere_view_t *v, double px, double py, double hit[3], double refl[3])
{
    double o[3], d[3];
    camera_ray(v, px, py, o, d);
    const double R = v->radius_m;
    /* disc = R² − (distance of the ray's line from the centre)², formed
     * from the perpendicular offset so that far cameras keep precision */
    double b = pseq_dot3(o, d), perp[3] = { o[0] - b * d[0], o[1] - b * d[1], o[2] - b * d[2] };
    double disc = R * R - pseq_dot3(perp, perp);
    if (disc < 0)
        return 0;
    double t = -b - sqrt(disc);
    for (int k = 0; k < 3; k++)
        hit[k] = o[k] + t * d[k];
    double n[3] = { hit[0] / R, hit[1] / R, hit[2] / R };
    double dn = pseq_dot3(d, n);
    for (int k = 0; k < 3; k++)
        refl[k] = d[k] - 2 * dn * n[k];
    return 1;
}

/* Where the line hit + t·refl meets the z axis: bisection for the t at
 * which the distance to the axis stops falling (the root of its derivative,
 * (hit_xy + t·refl_xy)·refl_xy), then that point's z and distance. */
static double brute_axis_crossing(const double hit[3], const double refl[3], double *miss)
{
    double lo = -1e3, hi = 1e3;
    for (int it = 0; it < 200; it++) {
        double t = 0.5 * (lo + hi);
        double slope = (hit[0] + t * refl[0]) * refl[0] + (hit[1] + t * refl[1]) * refl[1];
        if (slope < 0)
            lo = t;
        else
            hi = t;
    }
    double t = 0.5 * (lo + hi);
    *miss = hypot(hit[0] + t * refl[0], hit[1] + t * refl[1]);
    return hit[2] + t * refl[2];
}

static void check_view(const pseq_sphere_view_t *v, const char *what)
{
    double worst_dir = 0, worst_px = 0, worst_z = 0;
    int n = 0;
    uint64_t seed = 77;
    for (int k = 0; k < 4000; k++) {
        /* random image points inside the usable disc, denser near the rim */
        double rho = (1 - v->rim_exclude) * sqrt(sqrt(gt_uniform(&seed)));
        double psi = 2 * PSEQ_PI * gt_uniform(&seed);
        if (k == 0)
            rho = 0;
        double px = v->center_px[0] + rho * v->radius_px * cos(psi);
        double py = v->center_px[1] - rho * v->radius_px * sin(psi);
        double hit[3], refl[3], dir[3];
        assert_int_equal(trace(v, px, py, hit, refl), 1);
        assert_int_equal(pseq_sphere_view_direction(v, px, py, dir), 1);
        worst_dir = fmax(worst_dir, gt_angle(dir, refl));
        double qx, qy;
        assert_int_equal(pseq_sphere_view_position(v, refl, &qx, &qy), 1);
        worst_px = fmax(worst_px, hypot(qx - px, qy - py));
        double z, miss;
        assert_int_equal(pseq_sphere_view_axis_crossing(v, refl, &z), 1);
        if (rho > 1e-3) { /* at the very centre the reflected ray is the axis */
            double zb = brute_axis_crossing(hit, refl, &miss);
            assert_true(miss < 1e-9 * v->radius_m); /* the line really meets the axis */
            worst_z = fmax(worst_z, fabs(z - zb) / v->radius_m);
        }
        n++;
    }
    print_message("%-28s %d points: direction %.2g rad, pixel %.2g px, axis crossing %.2g R\n", what,
                  n, worst_dir, worst_px, worst_z);
    assert_true(worst_dir < 1e-11);
    assert_true(worst_px < 1e-7);
    assert_true(worst_z < 1e-8);
}

static void test_orthographic(void **state)
{
    (void)state;
    pseq_sphere_view_t v = make_view(PSEQ_VIEW_ORTHOGRAPHIC, 0, 0.01);
    check_view(&v, "orthographic");
    /* θ = 2·asin(ρ) and the closed form R/(2·cos(θ/2)) */
    for (double rho = 0; rho < 0.99; rho += 0.07) {
        double th = pseq_sphere_view_theta(&v, rho), z;
        assert_true(fabs(th - 2 * asin(rho)) < 1e-14);
        double dir[3] = { sin(th), 0, cos(th) };
        assert_int_equal(pseq_sphere_view_axis_crossing(&v, dir, &z), 1);
        assert_true(fabs(z - v.radius_m / (2 * cos(th / 2))) < 1e-15);
    }
    double back[3] = { 0, 0, -1 }, px, py, z;
    assert_int_equal(pseq_sphere_view_position(&v, back, &px, &py), 0);
    assert_int_equal(pseq_sphere_view_axis_crossing(&v, back, &z), 0);
}

static void test_perspective(void **state)
{
    (void)state;
    const double ratios[] = { 1.5, 3, 10, 100 };
    for (size_t k = 0; k < sizeof ratios / sizeof ratios[0]; k++) {
        pseq_sphere_view_t v = make_view(PSEQ_VIEW_PERSPECTIVE, ratios[k], 0.01);
        char what[64];
        snprintf(what, sizeof what, "perspective d/R = %g", ratios[k]);
        check_view(&v, what);
        const double R = v.radius_m, d = v.distance_m;
        /* the limb: the outline at radius_px really is the silhouette */
        double hit[3], refl[3];
        assert_int_equal(trace(&v, v.center_px[0] + v.radius_px * (1 - 1e-9), v.center_px[1], hit, refl), 1);
        assert_int_equal(trace(&v, v.center_px[0] + v.radius_px * (1 + 1e-6), v.center_px[1], hit, refl), 0);
        /* blind cone: within asin(R/d) of −z nothing is seen */
        double gl = asin(R / d), px, py, z;
        double hidden[3] = { sin(0.99 * gl), 0, -cos(0.99 * gl) };
        double seen[3] = { sin(1.01 * gl), 0, -cos(1.01 * gl) };
        assert_int_equal(pseq_sphere_view_axis_crossing(&v, hidden, &z), 0);
        assert_int_equal(pseq_sphere_view_position(&v, hidden, &px, &py), 0);
        assert_int_equal(pseq_sphere_view_axis_crossing(&v, seen, &z), 1);
        /* near the limb: crossing → d (the grazing ray passes the camera) */
        assert_true(fabs(z - d) < 0.05 * d);
        /* its image point lies in the excluded rim: 0, but the point is set */
        px = -1;
        assert_int_equal(pseq_sphere_view_position(&v, seen, &px, &py), 0);
        assert_true(px > v.center_px[0] + (1 - v.rim_exclude) * v.radius_px);
        /* image centre: R·d/(2d − R) */
        double fwd[3] = { 1e-9, 0, 1 };
        assert_int_equal(pseq_sphere_view_axis_crossing(&v, fwd, &z), 1);
        assert_true(fabs(z - R * d / (2 * d - R)) < 1e-12);
    }
    /* a far perspective camera tends to the orthographic view */
    pseq_sphere_view_t far = make_view(PSEQ_VIEW_PERSPECTIVE, 1e6, 0);
    pseq_sphere_view_t ortho = make_view(PSEQ_VIEW_ORTHOGRAPHIC, 0, 0);
    for (double rho = 0.05; rho < 1; rho += 0.1)
        assert_true(fabs(pseq_sphere_view_theta(&far, rho) - pseq_sphere_view_theta(&ortho, rho)) < 1e-5);
    /* unusable views */
    pseq_sphere_view_t bad = make_view(PSEQ_VIEW_PERSPECTIVE, 0.5, 0);
    double dir[3];
    assert_int_equal(pseq_sphere_view_direction(&bad, 256, 250, dir), 0);
    bad = make_view(7, 3, 0);
    assert_int_equal(pseq_sphere_view_direction(&bad, 256, 250, dir), 0);
}

/* Eq. 4 of the paper, printed: θ/2 = arcsin(r/R), z = z0 − r·cos(θ/2) −
 * r·tan(θ − π/2), z growing away from the camera. Reading A (DESIGN.md,
 * spec/mirror-sphere.md §4): the r of the second line is the sphere radius,
 * as the first term — the reflection point's depth R·cos(θ/2) — requires;
 * then the last term lacks a factor sin(θ/2). Reading B takes r literally as
 * the image radius in both terms. The viewpoint offset towards the camera is
 * z0 − z. */
static double eq4_printed_reading_a(double R, double th) { return R * cos(th / 2) + R * tan(th - PSEQ_PI / 2); }
static double eq4_printed_reading_b(double R, double th)
{
    double r = R * sin(th / 2);
    return r * cos(th / 2) + r * tan(th - PSEQ_PI / 2);
}
static double eq4_corrected(double R, double th)
{
    return R * cos(th / 2) + R * sin(th / 2) * tan(th - PSEQ_PI / 2);
}

static void test_eq4(void **state)
{
    (void)state;
    pseq_sphere_view_t v = make_view(PSEQ_VIEW_ORTHOGRAPHIC, 0, 0);
    const double R = v.radius_m;
    double worst_corr = 0, worst_a = 0, worst_b = 0;
    int close_a = 0, close_b = 0, samples = 0;
    for (double rho = 0.05; rho < 0.985; rho += 0.05) {
        double px = v.center_px[0] + rho * v.radius_px * cos(0.3), py = v.center_px[1] - rho * v.radius_px * sin(0.3);
        double hit[3], refl[3], miss;
        assert_int_equal(trace(&v, px, py, hit, refl), 1);
        double truth = brute_axis_crossing(hit, refl, &miss);
        double th = acos(refl[2]);
        double corr = eq4_corrected(R, th), pa = eq4_printed_reading_a(R, th), pb = eq4_printed_reading_b(R, th);
        worst_corr = fmax(worst_corr, fabs(corr - truth) / R);
        worst_a = fmax(worst_a, fabs(pa - truth) / R);
        worst_b = fmax(worst_b, fabs(pb - truth) / R);
        close_a += fabs(pa - truth) < 0.01 * R;
        close_b += fabs(pb - truth) < 0.01 * R;
        samples++;
        if (fabs(rho - 0.5) < 1e-9) { /* θ = 60°: truth R/√3 */
            assert_true(fabs(pa - truth) > 0.2 * R);
            assert_true(fabs(pb - truth) > 0.2 * R);
        }
        /* and the corrected form is the closed form R/(2·cos(θ/2)) */
        assert_true(fabs(corr - R / (2 * cos(th / 2))) < 1e-12 * R);
        if (fabs(rho - 0.5) < 1e-9)
            print_message("rho 0.5 (θ = 60°): ray tracing %.6f R, corrected %.6f R, printed (r = R) %.6f R, "
                          "printed (r = image radius) %.6f R\n",
                          truth / R, corr / R, pa / R, pb / R);
    }
    print_message("Eq. 4 over ρ in [0.05, 0.95]: corrected within %.2g R; printed off by up to %.3g R "
                  "(r = R) and %.3g R (r = image radius), within 0.01 R at %d and %d of %d radii\n",
                  worst_corr, worst_a, worst_b, close_a, close_b, samples);
    assert_true(worst_corr < 1e-9);
    /* the printed forms agree only where their curves happen to cross the truth */
    assert_true(worst_a > 1.0 && close_a <= 2);
    assert_true(worst_b > 0.5 && close_b <= 2);
}

/* Pixel solid angles of a sphere view: against spherical triangles through
 * pixel corners, and their sum over the image against the usable cone. */
static void test_view_solid_angle(void **state)
{
    (void)state;
    const uint32_t viewings[2] = { PSEQ_VIEW_ORTHOGRAPHIC, PSEQ_VIEW_PERSPECTIVE };
    for (int k = 0; k < 2; k++) {
        pseq_sphere_view_t v = { { 32.3, 31.7 }, 30.0, 0.03, viewings[k], 0.09, 0.04 };
        double sum = 0;
        for (uint32_t y = 0; y < 64; y++)
            for (uint32_t x = 0; x < 64; x++)
                sum += pseq_sphere_view_pixel_solid_angle(&v, x, y);
        double th = pseq_sphere_view_theta(&v, 1 - v.rim_exclude);
        double want = 2 * PSEQ_PI * (1 - cos(th));
        if (fabs(sum - want) > 1e-9)
            fail_msg("view %u: sum %.12g, want %.12g", viewings[k], sum, want);
        /* an interior pixel by 64×64 spherical triangles */
        uint32_t x = 44, y = 20;
        double tri = 0;
        const int n = 64;
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                double c[4][3];
                static const int cx[4] = { 0, 1, 1, 0 }, cy[4] = { 0, 0, 1, 1 };
                for (int q = 0; q < 4; q++)
                    assert_int_equal(pseq_sphere_view_direction(&v, x + (i + cx[q]) / (double)n,
                                                                y + (j + cy[q]) / (double)n, c[q]), 1);
                tri += gt_triangle_area(c[0], c[1], c[2]) + gt_triangle_area(c[0], c[2], c[3]);
            }
        double exact = pseq_sphere_view_pixel_solid_angle(&v, x, y);
        assert_true(fabs(exact - tri) / tri < 1e-4);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_orthographic),
        cmocka_unit_test(test_perspective),
        cmocka_unit_test(test_eq4),
        cmocka_unit_test(test_view_solid_angle),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
