/* test-optics.c — the simulator's mirror-sphere reflection
 * (capture/sphere_optics.c) against a brute-force reference: march along
 * each camera ray until it is inside the sphere, bisect to the surface,
 * reflect about the radius there. Also against libformat's closed-form
 * sphere views, and the inverse (direction → sphere point). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include <cmocka.h>

#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "capture/sphere_optics.h"

/* The camera ray of pixel (px, py): the camera model alone (an
 * orthographic view along −z, or a pinhole at (0, 0, d) whose image of the
 * limb has radius radius_px). */
static void camera_ray(const pseq_sphere_view_t *v, double px, double py, double o[3], double d[3])
{
    double a = (px - v->center_px[0]) / v->radius_px, b = (v->center_px[1] - py) / v->radius_px;
    double r = v->radius_m;
    if (v->viewing == PSEQ_VIEW_ORTHOGRAPHIC) {
        o[0] = a * r;
        o[1] = b * r;
        o[2] = 10 * r;
        d[0] = d[1] = 0;
        d[2] = -1;
        return;
    }
    double dist = v->distance_m, limb = asin(r / dist);
    o[0] = o[1] = 0;
    o[2] = dist;
    d[0] = a * tan(limb);
    d[1] = b * tan(limb);
    d[2] = -1;
    pseq_normalize3(d);
}

/* Brute force: 1 returns the hit point and reflected direction. */
static int brute_force(const pseq_sphere_view_t *v, double px, double py, double hit[3], double out[3])
{
    double o[3], d[3];
    camera_ray(v, px, py, o, d);
    const double r = v->radius_m, step = r / 100; /* below the thinnest chord tested (0.089 R) */
    double t = 0, far = 40 * r + (v->viewing == PSEQ_VIEW_PERSPECTIVE ? v->distance_m : 0);
    for (; t < far; t += step) {
        double p[3] = { o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2] };
        if (pseq_dot3(p, p) <= r * r)
            break;
    }
    if (t >= far)
        return 0;
    double lo = t - step, hi = t;
    for (int i = 0; i < 80; i++) {
        double mid = 0.5 * (lo + hi), p[3] = { o[0] + mid * d[0], o[1] + mid * d[1], o[2] + mid * d[2] };
        if (pseq_dot3(p, p) <= r * r)
            hi = mid;
        else
            lo = mid;
    }
    double n[3];
    for (int k = 0; k < 3; k++) {
        hit[k] = o[k] + hi * d[k];
        n[k] = hit[k];
    }
    pseq_normalize3(n);
    double dn = pseq_dot3(d, n);
    for (int k = 0; k < 3; k++)
        out[k] = d[k] - 2 * dn * n[k];
    return 1;
}

static void check_view(const pseq_sphere_view_t *v)
{
    int compared = 0, missed = 0;
    for (double py = 0.25; py < 2 * v->center_px[1]; py += 3.7)
        for (double px = 0.5; px < 2 * v->center_px[0]; px += 3.3) {
            sphere_ray_t ray;
            assert_int_equal(sphere_optics_ray(v, px, py, &ray), 1);
            double rho = hypot(px - v->center_px[0], py - v->center_px[1]) / v->radius_px;
            if (rho > 0.999 && rho < 1.001)
                continue; /* grazing: the march may step over the sliver */
            double hit[3], dir[3];
            int bf = brute_force(v, px, py, hit, dir);
            assert_int_equal(bf, ray.on_sphere);
            if (!bf) {
                missed++;
                continue;
            }
            for (int k = 0; k < 3; k++) {
                assert_true(fabs(hit[k] - ray.origin[k]) < 1e-9 * v->radius_m);
                assert_true(fabs(dir[k] - ray.direction[k]) < 1e-9);
            }
            /* libformat's closed form gives the same direction. */
            double lib[3];
            pseq_sphere_view_t all = *v;
            all.rim_exclude = 0;
            if (pseq_sphere_view_direction(&all, px, py, lib))
                for (int k = 0; k < 3; k++)
                    assert_true(fabs(lib[k] - dir[k]) < 1e-9);
            /* And back: the point that reflects this direction. */
            double p[3];
            if (rho < 0.995) {
                assert_int_equal(sphere_optics_point(v, dir, p), 1);
                for (int k = 0; k < 3; k++)
                    assert_true(fabs(p[k] - hit[k]) < 1e-7 * v->radius_m);
            }
            compared++;
        }
    assert_true(compared > 1000);
    assert_true(missed > 100); /* the corners see past the sphere */
}

static void orthographic(void **state)
{
    (void)state;
    pseq_sphere_view_t v = { { 128.6, 127.3 }, 117.7, 0.025, PSEQ_VIEW_ORTHOGRAPHIC, 0, 0.02 };
    check_view(&v);
    /* The centre looks straight back (+z); the straight-behind direction has no point. */
    sphere_ray_t ray;
    sphere_optics_ray(&v, v.center_px[0], v.center_px[1], &ray);
    assert_true(fabs(ray.direction[2] - 1) < 1e-12);
    double p[3], back[3] = { 0, 0, -1 };
    assert_int_equal(sphere_optics_point(&v, back, p), 0);
}

static void perspective(void **state)
{
    (void)state;
    pseq_sphere_view_t v = { { 100.25, 99.5 }, 90.0, 0.025, PSEQ_VIEW_PERSPECTIVE, 0.15, 0.0 };
    check_view(&v);
    /* A pixel past the limb sees along its camera ray, from the camera. */
    sphere_ray_t ray;
    sphere_optics_ray(&v, 1, 1, &ray);
    assert_int_equal(ray.on_sphere, 0);
    assert_true(fabs(ray.origin[2] - 0.15) < 1e-15);
    /* The blind cone behind the sphere. */
    double p[3], back[3] = { 0.01, 0, -1 };
    assert_int_equal(sphere_optics_point(&v, back, p), 0);
}

static void unusable(void **state)
{
    (void)state;
    sphere_ray_t ray;
    pseq_sphere_view_t v = { { 10, 10 }, 0, 0.025, PSEQ_VIEW_ORTHOGRAPHIC, 0, 0 };
    assert_int_equal(sphere_optics_ray(&v, 5, 5, &ray), 0);
    pseq_sphere_view_t w = { { 10, 10 }, 8, 0.025, PSEQ_VIEW_PERSPECTIVE, 0.02, 0 }; /* camera inside */
    assert_int_equal(sphere_optics_ray(&w, 5, 5, &ray), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(orthographic),
        cmocka_unit_test(perspective),
        cmocka_unit_test(unusable),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
