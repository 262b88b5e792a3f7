/* test-sim-freeform.c — the simulator's free-form paths (capture/sim_motion.h,
 * spec/simulator.md §3.1) against their closed forms: parallel passes sit
 * j·spacing across the path and each covers it start to end; serpentine
 * passes come back facing the other way; the handheld wobble has the RMS
 * asked for and nothing else moves the pose. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "capture/sim_motion.h"

enum { FRAMES = 40, PASSES = 4 };
static const double FRAME_S = 0.04, SPACING = 0.1, LENGTH = 0.6;

static void setup(sim_motion_t *m, uint32_t passes, int serpentine, double wobble_m, double wobble_deg)
{
    const double start[3] = { 0, 1, -0.3 }, end[3] = { 0, 1, 0.3 };
    sim_motion_init(m, start, end, 0, (FRAMES - 1) * FRAME_S, 0, 0);
    sim_motion_freeform(m, FRAMES, passes, SPACING, serpentine, wobble_m, wobble_deg, 5);
}

/* Rig +z of orientation q in the world. */
static void rig_z(const double q[4], double z[3])
{
    double w = q[0], x = q[1], y = q[2], zz = q[3];
    z[0] = 2 * (x * zz + w * y);
    z[1] = 2 * (y * zz - w * x);
    z[2] = 1 - 2 * (x * x + y * y);
}

static void test_passes(void **state)
{
    (void)state;
    for (int serp = 0; serp <= 1; serp++) {
        sim_motion_t m;
        setup(&m, PASSES, serp, 0, 0);
        for (int f = 0; f < FRAMES; f++) {
            int pass = f / (FRAMES / PASSES), k = f % (FRAMES / PASSES);
            double s = (double)k / (FRAMES / PASSES - 1); /* share of the pass covered */
            int back = serp && (pass & 1);
            double p[3], q[4], along;
            sim_motion_pose(&m, f * FRAME_S, p, q, &along);
            /* the path runs along +z at x = 0, y = 1; rig +x (the lateral) is world −x or +x,
             * horizontal: check |x| and y, z exactly */
            double want_z = -0.3 + LENGTH * (back ? 1 - s : s);
            if (fabs(p[2] - want_z) > 1e-9 || fabs(fabs(p[0]) - pass * SPACING) > 1e-9 || fabs(p[1] - 1) > 1e-9)
                fail_msg("serpentine %d frame %d: (%g %g %g), want (±%g 1 %g)", serp, f, p[0], p[1], p[2],
                         pass * SPACING, want_z);
            double z[3];
            rig_z(q, z);
            assert_true(fabs(z[2] - (back ? -1 : 1)) < 1e-9); /* facing the way it travels */
        }
        /* passes all go the same side */
        double a[3], b[3];
        sim_motion_pose(&m, (FRAMES / PASSES) * FRAME_S, a, NULL, NULL);
        sim_motion_pose(&m, (FRAMES - 1) * FRAME_S, b, NULL, NULL);
        assert_true(a[0] * b[0] > 0);
    }
}

static void test_wobble(void **state)
{
    (void)state;
    sim_motion_t still, m;
    setup(&still, 1, 0, 0, 0);
    setup(&m, 1, 0, 0.002, 1.0);
    double sq = 0, ang = 0;
    int n = 4000;
    for (int i = 0; i < n; i++) {
        double t = (FRAMES - 1) * FRAME_S * i / (n - 1), p0[3], p1[3], q0[4], q1[4];
        sim_motion_pose(&still, t, p0, q0, NULL);
        sim_motion_pose(&m, t, p1, q1, NULL);
        for (int k = 0; k < 3; k++)
            sq += (p1[k] - p0[k]) * (p1[k] - p0[k]);
        double dot = fabs(q0[0] * q1[0] + q0[1] * q1[1] + q0[2] * q1[2] + q0[3] * q1[3]);
        double a = 2 * acos(dot > 1 ? 1 : dot);
        ang += a * a;
    }
    double rms_axis = sqrt(sq / n / 3), rms_deg = sqrt(ang / n) * 180 / 3.14159265358979323846;
    printf("wobble: %.3f mm rms per axis (asked 2), %.3f degrees rms (asked 1)\n", rms_axis * 1e3, rms_deg);
    /* two sines per component over 1.56 s: within 40% of the asked RMS */
    assert_true(rms_axis > 0.6 * 0.002 && rms_axis < 1.4 * 0.002);
    assert_true(rms_deg > 0.6 && rms_deg < 1.4);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_passes),
        cmocka_unit_test(test_wobble),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
