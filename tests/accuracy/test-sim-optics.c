/* test-sim-optics.c — the simulator's mirror-sphere optics
 * (capture/sphere_optics.c, which `pseq capture simulate` traces) against
 * the independent brute-force fixture (mirror_truth.h): for orthographic and
 * perspective cameras, centred and off-centre, inscribed and not, the ray
 * of every sample point (on the sphere or past it) and the image either
 * gives of the same scene (environment and near field), sample for sample,
 * and the inverse (direction → the sphere point that shows it). So the
 * simulator and the assembler are no longer checked only against each other
 * (the assembler is graded against the same fixture in import-assemble.sh). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include <cmocka.h>

#include "mirror_truth.h"
#include "capture/sphere_optics.h"

typedef struct rig_case {
    const char *name;
    truth_camera_t cam;
} rig_case_t;

static const rig_case_t cases[] = {
    { "orthographic inscribed", { 0, 0.025, 0.35, 64, 64, 64, 128, 128, 3 } },
    { "perspective inscribed (issue 11)", { 1, 0.025, 0.35, 64, 64, 64, 128, 128, 3 } },
    { "orthographic off-centre", { 0, 0.05, 0.4, 90.3, 55.7, 47.2, 160, 120, 3 } },
    { "perspective off-centre, close", { 1, 0.03, 0.12, 70.6, 62.2, 51.7, 160, 120, 3 } },
};

static pseq_sphere_view_t view_of(const truth_camera_t *c)
{
    pseq_sphere_view_t v = { { c->cx, c->cy }, c->r, c->R,
                             c->perspective ? PSEQ_VIEW_PERSPECTIVE : PSEQ_VIEW_ORTHOGRAPHIC, c->D, 0 };
    return v;
}

static double angle(const double a[3], const double b[3])
{
    double c[3] = { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
    return atan2(sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

/* Rays, sample by sample; returns the largest direction error (radians). */
static double compare_rays(const truth_camera_t *c, unsigned *reflections, unsigned *mismatched_hits)
{
    pseq_sphere_view_t v = view_of(c);
    double worst = 0;
    *reflections = *mismatched_hits = 0;
    for (uint32_t y = 0; y < c->height; y++)
        for (uint32_t x = 0; x < c->width; x++)
            for (int s = 0; s < 4; s++) {
                double px = x + 0.25 + 0.5 * (s & 1), py = y + 0.25 + 0.5 * (s >> 1), o[3], d[3];
                int hit = truth_camera_ray(c, px, py, o, d);
                sphere_ray_t r;
                assert_int_equal(sphere_optics_ray(&v, px, py, &r), 1);
                if (hit != r.on_sphere) {
                    /* Only grazing samples may disagree (rounding at the limb). */
                    double rho = hypot(px - c->cx, py - c->cy) / c->r;
                    if (fabs(rho - 1) > 1e-9)
                        fail_msg("%s: (%g, %g): fixture %s the sphere, sphere_optics %s", "ray", px, py,
                                 hit ? "hits" : "misses", r.on_sphere ? "hits" : "misses");
                    ++*mismatched_hits;
                    continue;
                }
                if (hit) {
                    ++*reflections;
                    double dist = hypot(hypot(o[0] - r.origin[0], o[1] - r.origin[1]), o[2] - r.origin[2]);
                    if (dist > 1e-12)
                        fail_msg("(%g, %g): reflection point differs by %g m", px, py, dist);
                    /* The inverse: the point that shows this direction. */
                    double back[3];
                    if (sphere_optics_point(&v, d, back)) {
                        double e = hypot(hypot(back[0] - o[0], back[1] - o[1]), back[2] - o[2]);
                        if (e > 1e-9 * c->R && hypot(px - c->cx, py - c->cy) < 0.999 * c->r)
                            fail_msg("(%g, %g): sphere_optics_point is %g m from the reflection point", px, py, e);
                    }
                }
                double e = angle(d, r.direction);
                worst = e > worst ? e : worst;
            }
    return worst;
}

/* The same scene imaged by both: the fixture's renderer, and sphere_optics'
 * rays traced by the fixture's scene at the same sample points. */
static double compare_images(const truth_camera_t *c)
{
    pseq_sphere_view_t v = view_of(c);
    truth_env_t env = { 0 };
    truth_near_t near;
    truth_near_default(&near);
    const double pos[3] = { 0, 0, -0.05 }, q[4] = { cos(0.3), 0, 0, sin(0.3) }; /* rolled 34° */
    size_t n = (size_t)c->width * c->height * 3;
    float *want = malloc(n * sizeof *want), *got = malloc(n * sizeof *got);
    assert_non_null(want);
    assert_non_null(got);
    truth_render(c, &env, &near, pos, q, want);
    int ss = c->supersample;
    for (uint32_t y = 0; y < c->height; y++)
        for (uint32_t x = 0; x < c->width; x++) {
            double sum[3] = { 0, 0, 0 };
            for (int j = 0; j < ss; j++)
                for (int i = 0; i < ss; i++) {
                    sphere_ray_t r;
                    sphere_optics_ray(&v, x + (i + 0.5) / ss, y + (j + 0.5) / ss, &r);
                    double ow[3], dw[3], rgb[3];
                    truth_rotate(q, r.origin, ow);
                    truth_rotate(q, r.direction, dw);
                    for (int k = 0; k < 3; k++)
                        ow[k] += pos[k];
                    truth_trace(&env, &near, ow, dw, rgb);
                    for (int k = 0; k < 3; k++)
                        sum[k] += rgb[k];
                }
            for (int k = 0; k < 3; k++)
                got[((size_t)y * c->width + x) * 3 + k] = (float)(sum[k] / (ss * ss));
        }
    double num = 0, den = 0;
    for (size_t i = 0; i < n; i++) {
        num += (got[i] - want[i]) * (double)(got[i] - want[i]);
        den += want[i] * (double)want[i];
    }
    free(want);
    free(got);
    return sqrt(num / den);
}

static void test_cases(void **state)
{
    (void)state;
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        unsigned reflections, grazing;
        double worst = compare_rays(&cases[k].cam, &reflections, &grazing);
        double rmse = compare_images(&cases[k].cam);
        printf("%s: %u reflections, %u grazing samples; largest direction difference %.3g rad; image relative "
               "RMSE %.3g\n", cases[k].name, reflections, grazing, worst, rmse);
        assert_true(reflections > 1000);
        assert_true(worst < 1e-9);
        /* Grazing samples that one calls a hit and the other a miss see
         * different things; there are a handful at most. */
        assert_true(rmse < 1e-3);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = { cmocka_unit_test(test_cases) };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
