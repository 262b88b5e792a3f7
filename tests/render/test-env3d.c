/* test-env3d.c — environment3D (render/pseq_env3d.h) against the synthetic
 * light field of synth.h, whose radiance along every ray is known in closed
 * form (the independent truth):
 * - one pass written as a probe set is the 1D case: every lookup equals
 *   environment1D's reprojected one bit for bit (the fallback);
 * - two passes 0.1 m apart in the plane y = 0 inside a tube whose walls are
 *   0.3 m away, with a bright spot on the ceiling: at random points between
 *   and around the passes and random directions, environment3D over the
 *   probe set must have a smaller RMSE against the field than environment1D
 *   reprojected over the same probes as a 1D volume (the ratio is printed);
 * - between two passes the blend is bilinear in the capture plane: over a
 *   set whose probes each hold one colour, linear in the probe's position,
 *   every lookup returns that linear function at the point where the ray's
 *   line crosses the plane of the passes, computed here in closed form;
 * - the open refuses a file without a probe set and a bad configuration. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "render/pseq_env.h"
#include "render/pseq_env3d.h"
#include "synth.h"

static char dir[4096];

static const char *path_of(const char *name)
{
    static char p[2][4200];
    static int which;
    which ^= 1;
    snprintf(p[which], sizeof p[which], "%s/%s", dir, name);
    return p[which];
}

static void random_dir(uint64_t *s, double d[3])
{
    double z = 2 * synth_uniform(s) - 1, a = 2 * 3.14159265358979323846 * synth_uniform(s), r = sqrt(1 - z * z);
    d[0] = r * cos(a), d[1] = r * sin(a), d[2] = z;
}

/* NAME-1d.pseq as environment1D reprojected and NAME-set.pseq as
 * environment3D, both with the default configurations. */
static void open_pair(const char *name, pseq_env_volume_t **v, pseq_env1d_t **e1, pseq_env3d_t **e3)
{
    char a[64], b[64], why[256];
    snprintf(a, sizeof a, "%s-1d.pseq", name);
    snprintf(b, sizeof b, "%s-set.pseq", name);
    pseq_env1d_config_t c1 = PSEQ_ENV1D_CONFIG;
    pseq_env3d_config_t c3 = PSEQ_ENV3D_CONFIG;
    assert_int_equal(pseq_env_volume_open(v, path_of(a), 0, 0), PSEQ_OK);
    assert_int_equal(pseq_env1d_create(e1, *v, &c1, why), PSEQ_OK);
    assert_int_equal(pseq_env3d_open(e3, path_of(b), 0, 0, &c3), PSEQ_OK);
}

static void test_fallback_is_1d(void **state)
{
    (void)state;
    synth_field_t f;
    synth_field_default(&f);
    synth_capture_t c;
    synth_capture_default(&c);
    c.count = 17;
    c.width = 32, c.height = 16;
    assert_int_equal(synth_write_volume(path_of("one-1d.pseq"), &f, &c), PSEQ_OK);
    assert_int_equal(synth_write_passes(path_of("one-set.pseq"), &f, &c, 1, 0, 1), PSEQ_OK);
    pseq_env_volume_t *v = NULL;
    pseq_env1d_t *e1 = NULL;
    pseq_env3d_t *e3 = NULL;
    pseq_env3d_config_t c3 = PSEQ_ENV3D_CONFIG;
    open_pair("one", &v, &e1, &e3);
    assert_true(pseq_env3d_is_single_path(e3));
    uint64_t s = 7;
    for (int i = 0; i < 2000; i++) {
        double P[3] = { 0.3 * synth_uniform(&s) - 0.15, 0.3 * synth_uniform(&s) - 0.15, 0.8 * synth_uniform(&s) - 0.4 }, d[3];
        random_dir(&s, d);
        float a[3], b[3];
        pseq_environment1d(e1, P, d, a);
        pseq_environment3d(e3, P, d, b);
        if (memcmp(a, b, sizeof a))
            fail_msg("lookup %d: environment3D (%g %g %g) != environment1D (%g %g %g)", i, b[0], b[1], b[2], a[0], a[1],
                     a[2]);
    }
    /* never falling back, the one-line set is still a light field of one pass */
    pseq_env3d_close(&e3);
    c3.line_tolerance_m = -1;
    assert_int_equal(pseq_env3d_open(&e3, path_of("one-set.pseq"), 0, 0, &c3), PSEQ_OK);
    assert_false(pseq_env3d_is_single_path(e3));
    pseq_env3d_close(&e3);
    pseq_env1d_destroy(&e1);
    pseq_env_volume_close(&v);
}

static void test_two_passes_beat_1d(void **state)
{
    (void)state;
    synth_field_t f;
    synth_field_default(&f);
    f.half = 0.3;
    f.spot[0] = 0.0, f.spot[1] = 0.3, f.spot[2] = 0.02;
    f.spot_radius = 0.02;
    f.spot_rgb[0] = f.spot_rgb[1] = f.spot_rgb[2] = 40;
    synth_capture_t c;
    synth_capture_default(&c);
    c.count = 41;
    c.z_first = -0.2, c.z_last = 0.2;
    c.width = 96, c.height = 48;
    c.origin[0] = -0.05;
    assert_int_equal(synth_write_passes(path_of("two-1d.pseq"), &f, &c, 2, 0.1, 0), PSEQ_OK);
    assert_int_equal(synth_write_passes(path_of("two-set.pseq"), &f, &c, 2, 0.1, 1), PSEQ_OK);
    pseq_env_volume_t *v = NULL;
    pseq_env1d_t *e1 = NULL;
    pseq_env3d_t *e3 = NULL;
    open_pair("two", &v, &e1, &e3);
    assert_false(pseq_env3d_is_single_path(e3));
    size_t ns;
    const pseq_env3d_source_t *src = pseq_env3d_sources(e3, &ns);
    for (size_t k = 0; k < ns; k++)
        printf("source %zu at (%.4f, %.4f, %.4f), radius %.4f m (the spot: (0, 0.3, 0.02), 0.02 m)\n", k,
               src[k].position[0], src[k].position[1], src[k].position[2], src[k].radius_m);
    uint64_t s = 11;
    double err1 = 0, err3 = 0, ref = 0;
    for (int i = 0; i < 20000; i++) {
        double P[3] = { 0.14 * synth_uniform(&s) - 0.07, 0.02 * synth_uniform(&s) - 0.01, 0.2 * synth_uniform(&s) - 0.1 },
               d[3];
        random_dir(&s, d);
        float a[3], b[3], t[3];
        synth_radiance(&f, P, d, t);
        pseq_environment1d(e1, P, d, a);
        pseq_environment3d(e3, P, d, b);
        for (int k = 0; k < 3; k++) {
            err1 += (a[k] - t[k]) * (a[k] - t[k]);
            err3 += (b[k] - t[k]) * (b[k] - t[k]);
            ref += t[k] * t[k];
        }
    }
    double r1 = sqrt(err1 / ref), r3 = sqrt(err3 / ref);
    printf("two passes 0.1 m apart, walls 0.3 m away: relative RMSE environment3D %.4f, environment1D %.4f, "
           "ratio %.3f\n", r3, r1, r3 / r1);
    assert_true(r3 < r1);
    pseq_env3d_close(&e3);
    pseq_env1d_destroy(&e1);
    pseq_env_volume_close(&v);
}

/* Two passes at x = 0 and x = 0.1 in the plane y = 0, 21 probes each over
 * z in [−0.2, 0.2] (the second pass offset by half a step), every texel of
 * probe i the colour linear(position_i); a sphere of 1 µm so that the
 * viewpoint offset σ is nil and the viewpoints are the centres. */
static void linear_colour(const double p[3], float rgb[3])
{
    rgb[0] = (float)(1 + 3 * p[0] + 2 * p[2]);
    rgb[1] = (float)(2 - 5 * p[0] + p[2]);
    rgb[2] = (float)(0.5 + p[2]);
}

static void write_linear_set(const char *path)
{
    enum { PER = 21, W = 16, H = 8 };
    pseq_volume_entry_t entries[2 * PER];
    static float pixels[2 * PER][H * W * 3];
    for (int i = 0; i < 2 * PER; i++) {
        int k = i / 2, j = i % 2; /* entries in z order */
        double z = -0.2 + 0.02 * k + 0.01 * j;
        memset(&entries[i], 0, sizeof entries[i]);
        entries[i].z = z;
        entries[i].frame = j * PER + k;
        entries[i].position[0] = 0.1 * j, entries[i].position[2] = z;
        entries[i].orientation[0] = 1;
        float c[3];
        linear_colour(entries[i].position, c);
        for (int t = 0; t < W * H; t++)
            memcpy(&pixels[i][3 * t], c, sizeof c);
    }
    pseq_volume_t v;
    memset(&v, 0, sizeof v);
    v.mapping = PSEQ_MAP_LATLONG;
    v.width = W, v.height = H, v.channels = 3;
    v.pixel_type = PSEQ_PIXEL_FLOAT;
    v.count = 2 * PER;
    v.axis_origin[0] = 0.05;
    v.axis_direction[2] = 1;
    v.sphere.radius_m = 1e-6;
    v.sphere.radius_px = 256;
    v.sphere.center_px[0] = v.sphere.center_px[1] = 256;
    v.sphere.viewing = PSEQ_VIEW_ORTHOGRAPHIC;
    v.sphere.distance_m = 0.5;
    v.entries = entries;
    v.pixels = pixels;
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.flags = PSEQ_WRITE_OVERWRITE;
    wo.sync = PSEQ_SYNC_NEVER;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, &wo), PSEQ_OK);
    assert_int_equal(pseq_write_probe_set(w, &v), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
}

static void test_bilinear_across_passes(void **state)
{
    (void)state;
    write_linear_set(path_of("linear-set.pseq"));
    pseq_env3d_t *e = NULL;
    pseq_env3d_config_t cfg = PSEQ_ENV3D_CONFIG;
    cfg.find_sources = 0;
    assert_int_equal(pseq_env3d_open(&e, path_of("linear-set.pseq"), 0, 0, &cfg), PSEQ_OK);
    assert_false(pseq_env3d_is_single_path(e));
    uint64_t s = 5;
    int checked = 0;
    double worst = 0;
    for (int i = 0; i < 20000; i++) {
        double P[3] = { 0.1 * synth_uniform(&s), 0.2 * synth_uniform(&s) - 0.1, 0.3 * synth_uniform(&s) - 0.15 }, d[3];
        random_dir(&s, d);
        if (fabs(d[1]) < 0.2)
            continue;
        /* where the line P + u·d meets y = 0; inside the passes' extent */
        double u = -P[1] / d[1], X[3] = { P[0] + u * d[0], 0, P[2] + u * d[2] };
        if (X[0] < 0 || X[0] > 0.1 || X[2] < -0.19 || X[2] > 0.19)
            continue;
        float want[3], got[3];
        linear_colour(X, want);
        pseq_environment3d(e, P, d, got);
        for (int k = 0; k < 3; k++)
            worst = fmax(worst, fabs(got[k] - want[k]));
        checked++;
    }
    printf("bilinear across two passes: %d lookups, largest difference from the linear field %.2g\n", checked, worst);
    assert_true(checked > 2000);
    assert_true(worst < 1e-4);
    pseq_env3d_close(&e);
    /* k = 1 reads the nearest of the four alone: the colour of that probe;
     * a NaN ray finds no probe and is black, in either mode */
    cfg.k = 1;
    assert_int_equal(pseq_env3d_open(&e, path_of("linear-set.pseq"), 0, 0, &cfg), PSEQ_OK);
    double P[3] = { 0.003, 0.05, 0.021 }, up[3] = { 0, 1, 0 }, bad[3] = { NAN, 0, 0 }, c[3] = { 0, 0, 0.02 };
    float want[3], got[3];
    linear_colour(c, want);
    pseq_environment3d(e, P, up, got);
    for (int k = 0; k < 3; k++)
        assert_true(fabs(got[k] - want[k]) < 1e-5);
    pseq_environment3d(e, P, bad, got);
    assert_true(got[0] == 0 && got[1] == 0 && got[2] == 0);
    pseq_env3d_close(&e);
}

static void test_refusals(void **state)
{
    (void)state;
    synth_field_t f;
    synth_field_default(&f);
    synth_capture_t c;
    synth_capture_default(&c);
    c.count = 3, c.width = 8, c.height = 4;
    assert_int_equal(synth_write_volume(path_of("only-volume.pseq"), &f, &c), PSEQ_OK);
    pseq_env3d_t *e = NULL;
    pseq_env3d_config_t cfg = PSEQ_ENV3D_CONFIG;
    assert_int_equal(pseq_env3d_open(&e, path_of("only-volume.pseq"), 0, 0, &cfg), PSEQ_ERR_NOT_FOUND);
    assert_non_null(strstr(pseq_env3d_message(e), "has no probe set"));
    pseq_env3d_close(&e);
    assert_null(e);
    cfg.k = 0;
    assert_int_equal(pseq_env3d_open(&e, path_of("only-volume.pseq"), 0, 0, &cfg), PSEQ_ERR_INVALID_ARGUMENT);
    pseq_env3d_close(&e);
    cfg.k = 3;
    cfg.focus_m = -1;
    assert_int_equal(pseq_env3d_open(&e, path_of("only-volume.pseq"), 0, 0, &cfg), PSEQ_ERR_INVALID_ARGUMENT);
    pseq_env3d_close(&e);
    pseq_env3d_close(NULL);
}

int main(void)
{
    const char *t = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
    snprintf(dir, sizeof dir, "%s/test-env3d-XXXXXX", t);
    if (!mkdtemp(dir))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fallback_is_1d),
        cmocka_unit_test(test_two_passes_beat_1d),
        cmocka_unit_test(test_bilinear_across_passes),
        cmocka_unit_test(test_refusals),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    char cmd[4200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        rc = rc ? rc : 1;
    return rc;
}
