/* test-env-batch.c — pseq_environment1d_batch and each of its paths
 * (scalar, SSE2, AVX2 + F16C; render/env_batch.c) return bit for bit what
 * pseq_environment1d returns, point by point: random points inside and
 * outside the path, random directions, every mode, float and half volumes,
 * latlong and octahedral, identity and rotated placement, a batch length
 * that is no multiple of the block, and n = 0; among the directions the
 * poles, the axis, signed zeros and zero, infinite and NaN ones (the AVX2
 * bracketing hands a group of four holding one back to the scalar path);
 * and a volume with cameras that turn along the path and uneven spacing. A path the CPU lacks is
 * skipped (and says so). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "render/env_internal.h"
#include "render/pseq_env.h"
#include "libformat/util/vecmath.h"
#include "synth.h"

#define POINTS 1037

static char dir_template[] = "/tmp/pseq-env-batch-XXXXXX";
static char *tmpdir;

static int cpu_has(int path)
{
    return path <= env_batch_best_path();
}

/* A volume whose probes' cameras turn a little along the path and whose
 * slice positions are taken as unevenly spaced: the per-slice search of
 * reprojected_bracket and env_bracket's bisection, which the batch's lanes
 * leave to each lookup. Set in the opened volume itself (both paths read
 * it alike); the directions stay unit and the positions unchanged. */
static void vary_cameras(pseq_env_volume_t *v)
{
    for (uint32_t k = 0; k < v->rec.count; k++) {
        double a = 0.02 * k, *c = v->camera[k];
        double x = c[0] * cos(a) + c[2] * sin(a), z = -c[0] * sin(a) + c[2] * cos(a);
        c[0] = x, c[2] = z;
        pseq_normalize3(c);
        v->camera_axial[k] = pseq_dot3(c, v->rec.axis_direction);
    }
    v->uniform_camera = 0;
    v->uniform_spacing = 0;
}

static void check_volume(uint32_t mapping, uint32_t pixel_type, int varied)
{
    char path[600];
    snprintf(path, sizeof path, "%s/v-%u-%u-%d.pseq", tmpdir, mapping, pixel_type, varied);
    synth_field_t f;
    synth_field_default(&f);
    f.spot[0] = 0.2, f.spot[1] = 0.3, f.spot_radius = 0.02; /* a bright spot: large values in half */
    f.spot_rgb[0] = f.spot_rgb[1] = f.spot_rgb[2] = 5000;
    synth_capture_t c;
    synth_capture_default(&c);
    c.count = 24, c.mapping = mapping, c.pixel_type = pixel_type;
    c.width = mapping == PSEQ_MAP_LATLONG ? 64 : 48, c.height = mapping == PSEQ_MAP_LATLONG ? 32 : 48;
    assert_int_equal(synth_write_volume(path, &f, &c), PSEQ_OK);
    pseq_env_volume_t *v = NULL;
    assert_int_equal(pseq_env_volume_open(&v, path, 0, 0), PSEQ_OK);
    if (varied)
        vary_cameras(v);
    double *P = malloc(sizeof *P * 3 * POINTS), *d = malloc(sizeof *d * 3 * POINTS);
    float *want = malloc(sizeof *want * 3 * POINTS), *got = malloc(sizeof *got * 3 * POINTS);
    assert_non_null(P), assert_non_null(d), assert_non_null(want), assert_non_null(got);
    uint64_t rng = 0x1234 + mapping * 17 + pixel_type;
    for (int placed = 0; placed < 2; placed++)
        for (int mode = PSEQ_ENV_SINGLE; mode <= PSEQ_ENV_REPROJECTED; mode++) {
            pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
            cfg.mode = mode;
            cfg.probe = 5;
            cfg.intensity = 1.5f;
            if (placed) {
                double axis[3] = { 0.3, 1, -0.2 };
                pseq_normalize3(axis);
                pseq_quat_from_axis_angle(axis, 0.7, cfg.placement.rotate);
                cfg.placement.scale = 1.3;
                cfg.placement.translate[0] = 0.1, cfg.placement.translate[2] = -0.05;
            }
            pseq_env1d_t *e = NULL;
            char msg[256];
            assert_int_equal(pseq_env1d_create(&e, v, &cfg, msg), PSEQ_OK);
            for (size_t i = 0; i < POINTS; i++) {
                for (int k = 0; k < 3; k++) {
                    P[3 * i + k] = (synth_uniform(&rng) - 0.5) * (k == 2 ? 1.2 : 0.3); /* beyond the ends too */
                    d[3 * i + k] = synth_uniform(&rng) - 0.5;
                }
            }
            /* directions the lanes must hand back or treat as the scalar
             * path does: the poles and the axis (atan2 of zeros, the ray
             * parallel to the axis), signed zeros, a zero, an infinite and a
             * NaN direction, some in the middle of a group of four */
            static const double edge[][3] = { { 0, 1, 0 },  { 0, -1, 0 }, { 0, 0, 1 },  { 0, 0, -1 },
                                              { -0.0, 1, 0 }, { 1, 0, -0.0 }, { 0, 0, 0 }, { INFINITY, 0, 1 },
                                              { NAN, 0, 1 }, { 1e-300, 0, 0 }, { -1, -0.0, 0 } };
            for (size_t k = 0; k < sizeof edge / sizeof edge[0]; k++)
                memcpy(d + 3 * (5 + 3 * k), edge[k], sizeof edge[k]);
            for (size_t i = 0; i < POINTS; i++)
                pseq_environment1d(e, P + 3 * i, d + 3 * i, want + 3 * i);
            for (int p = ENV_BATCH_SCALAR; p <= ENV_BATCH_AVX2; p++) {
                if (!cpu_has(p)) {
                    printf("# path %d: not on this CPU, skipped\n", p);
                    continue;
                }
                memset(got, 0xff, sizeof *got * 3 * POINTS);
                env_batch_path(e, POINTS, P, d, got, p);
                for (size_t i = 0; i < 3 * POINTS; i++)
                    if (memcmp(&got[i], &want[i], sizeof *got) && !(isnan(got[i]) && isnan(want[i]))) {
                        fprintf(stderr, "mapping %u type %u mode %d placed %d path %d: value %zu: %.9g != %.9g\n",
                                mapping, pixel_type, mode, placed, p, i, got[i], want[i]);
                        fail();
                    }
            }
            memset(got, 0xff, sizeof *got * 3 * POINTS);
            pseq_environment1d_batch(e, POINTS, P, d, got);
            for (size_t i = 0; i < 3 * POINTS; i++)
                assert_true(memcmp(&got[i], &want[i], sizeof *got) == 0 || (isnan(got[i]) && isnan(want[i])));
            float untouched = -7;
            pseq_environment1d_batch(e, 0, P, d, &untouched);
            assert_true(untouched == -7);
            pseq_env1d_destroy(&e);
        }
    free(P), free(d), free(want), free(got);
    pseq_env_volume_close(&v);
    remove(path);
}

static void test_latlong_float(void **state)
{
    (void)state;
    check_volume(PSEQ_MAP_LATLONG, PSEQ_PIXEL_FLOAT, 0);
}

static void test_latlong_half(void **state)
{
    (void)state;
    check_volume(PSEQ_MAP_LATLONG, PSEQ_PIXEL_HALF, 0);
}

static void test_octahedral_half(void **state)
{
    (void)state;
    check_volume(PSEQ_MAP_OCTAHEDRAL, PSEQ_PIXEL_HALF, 0);
}

static void test_shared_exponent(void **state)
{
    (void)state;
    check_volume(PSEQ_MAP_LATLONG, PSEQ_PIXEL_RGB9E5, 0);
}

static void test_varied_cameras(void **state)
{
    (void)state;
    check_volume(PSEQ_MAP_LATLONG, PSEQ_PIXEL_HALF, 1);
}

int main(void)
{
    tmpdir = mkdtemp(dir_template);
    if (!tmpdir)
        return 1;
    printf("# best path on this CPU: %d (0 scalar, 1 SSE2, 2 AVX2 + F16C)\n", env_batch_best_path());
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_latlong_float),
        cmocka_unit_test(test_latlong_half),
        cmocka_unit_test(test_octahedral_half),
        cmocka_unit_test(test_shared_exponent),
        cmocka_unit_test(test_varied_cameras),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    rmdir(tmpdir);
    return rc;
}
