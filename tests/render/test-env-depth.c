/* test-env-depth.c — the depth mode of environment1D (spec/depth-proxy.md)
 * against the synthetic light field of synth.h, whose near field (the walls
 * of a square tube) has a known distance from every point:
 *  - the proxy's distances from the path against the exact wall distance;
 *  - lookups off the path against the true radiance, with reprojected as
 *    the failure it must beat (the walls vary across the path as well as
 *    along it, so a parallel ray through the axis sees the wrong place);
 *  - on the path, depth and reprojected are the same lookup, bit for bit;
 *  - the batch returns what the scalar lookup returns. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "render/pseq_env.h"
#include "libformat/util/vecmath.h"
#include "synth.h"

static char dir_template[] = "/tmp/pseq-env-depth-XXXXXX";
static char *tmpdir;
static synth_field_t field;
static pseq_env_volume_t *volume;

static pseq_env1d_t *make_lookup(int mode)
{
    pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
    cfg.mode = mode;
    pseq_env1d_t *e = NULL;
    char msg[256];
    pseq_result_t rc = pseq_env1d_create(&e, volume, &cfg, msg);
    if (rc)
        fprintf(stderr, "create: %s\n", msg);
    assert_int_equal(rc, PSEQ_OK);
    return e;
}

/* A unit direction at random, its z part within ±zmax (walls within reach). */
static void random_direction(uint64_t *s, double zmax, double d[3])
{
    double z = zmax * (2 * synth_uniform(s) - 1), phi = 2 * PSEQ_PI * synth_uniform(s), r = sqrt(1 - z * z);
    d[0] = r * cos(phi);
    d[1] = r * sin(phi);
    d[2] = z;
}

/* The exact distance from P along d (unit) to the tube's walls |x|, |y| = half. */
static double wall_distance(const double P[3], const double d[3])
{
    double t = INFINITY;
    for (int a = 0; a < 2; a++)
        if (d[a] != 0) {
            double ta = (copysign(field.half, d[a]) - P[a]) / d[a];
            if (ta > 0 && ta < t)
                t = ta;
        }
    return t;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void test_names(void **state)
{
    (void)state;
    int mode = -1;
    assert_int_equal(pseq_env_mode_from_name("depth", &mode), PSEQ_OK);
    assert_int_equal(mode, PSEQ_ENV_DEPTH);
    assert_string_equal(pseq_env_mode_name(PSEQ_ENV_DEPTH), "depth");
    assert_null(pseq_env_mode_name(PSEQ_ENV_DEPTH + 1));
}

/* From points of the path the proxy must find the walls: the tube's texture
 * varies along z, so every wall point shows parallax. */
static void test_proxy_distance(void **state)
{
    (void)state;
    pseq_env1d_t *e = make_lookup(PSEQ_ENV_DEPTH);
    enum { N = 2000 };
    static double rel[N];
    uint64_t s = 7;
    int far = 0;
    for (int i = 0; i < N; i++) {
        double P[3] = { 0, 0, -0.2 + 0.4 * synth_uniform(&s) }, d[3];
        random_direction(&s, 0.6, d);
        double truth = wall_distance(P, d), got = pseq_env1d_proxy_distance(e, P, d);
        if (!isfinite(got))
            far++;
        rel[i] = isfinite(got) ? fabs(got - truth) / truth : INFINITY;
    }
    qsort(rel, N, sizeof *rel, by_value);
    printf("proxy distance from the path: relative error median %.3f, 80th percentile %.3f; %d of %d far\n",
           rel[N / 2], rel[4 * N / 5], far, N);
    assert_true(rel[N / 2] < 0.04);
    assert_true(rel[4 * N / 5] < 0.08);
    /* the other modes have no proxy */
    pseq_env1d_t *r = make_lookup(PSEQ_ENV_REPROJECTED);
    double P[3] = { 0, 0, 0 }, d[3] = { 1, 0, 0 };
    assert_true(isinf(pseq_env1d_proxy_distance(r, P, d)));
    pseq_env1d_destroy(&r);
    pseq_env1d_destroy(&e);
}

static double sq_error(const float a[3], const float b[3])
{
    double s = 0;
    for (int c = 0; c < 3; c++)
        s += ((double)a[c] - b[c]) * ((double)a[c] - b[c]);
    return s;
}

/* Off the path the depth mode sees the wall point the ray meets; reprojected
 * the one its parallel through the axis meets. */
static void test_off_path(void **state)
{
    (void)state;
    pseq_env1d_t *dep = make_lookup(PSEQ_ENV_DEPTH), *rep = make_lookup(PSEQ_ENV_REPROJECTED);
    for (int ring = 0; ring < 2; ring++) {
        double off = ring ? 0.2 : 0.1, e_dep = 0, e_rep = 0, norm = 0;
        uint64_t s = 11 + ring;
        for (int i = 0; i < 4000; i++) {
            double a = 2 * PSEQ_PI * synth_uniform(&s);
            double P[3] = { off * cos(a), off * sin(a), -0.15 + 0.3 * synth_uniform(&s) }, d[3];
            random_direction(&s, 0.6, d);
            float truth[3], x[3], y[3];
            synth_radiance(&field, P, d, truth);
            pseq_environment1d(dep, P, d, x);
            pseq_environment1d(rep, P, d, y);
            e_dep += sq_error(x, truth);
            e_rep += sq_error(y, truth);
            norm += sq_error(truth, (const float[3]){ 0, 0, 0 });
        }
        e_dep = sqrt(e_dep / norm);
        e_rep = sqrt(e_rep / norm);
        printf("%.1f m off the path: relative RMSE depth %.4f, reprojected %.4f (%.2f)\n", off, e_dep, e_rep,
               e_dep / e_rep);
        assert_true(e_dep < 0.5 * e_rep);
    }
    pseq_env1d_destroy(&dep);
    pseq_env1d_destroy(&rep);
}

/* On the axis the ray's own line passes through A(z_proj) = P, so Q is seen
 * along d itself: the same lookup as reprojected. */
static void test_on_path(void **state)
{
    (void)state;
    pseq_env1d_t *dep = make_lookup(PSEQ_ENV_DEPTH), *rep = make_lookup(PSEQ_ENV_REPROJECTED);
    uint64_t s = 3;
    int differ = 0;
    for (int i = 0; i < 1000; i++) {
        double P[3] = { 0, 0, -0.3 + 0.6 * synth_uniform(&s) }, d[3];
        random_direction(&s, 1, d);
        float x[3], y[3];
        pseq_environment1d(dep, P, d, x);
        pseq_environment1d(rep, P, d, y);
        differ += memcmp(x, y, sizeof x) != 0;
    }
    assert_int_equal(differ, 0);
    pseq_env1d_destroy(&dep);
    pseq_env1d_destroy(&rep);
}

static void test_batch(void **state)
{
    (void)state;
    pseq_env1d_t *dep = make_lookup(PSEQ_ENV_DEPTH);
    enum { N = 257 };
    double P[3 * N], d[3 * N];
    float a[3 * N], b[3 * N];
    uint64_t s = 5;
    for (int i = 0; i < N; i++) {
        P[3 * i] = 0.3 * synth_uniform(&s) - 0.15;
        P[3 * i + 1] = 0.3 * synth_uniform(&s) - 0.15;
        P[3 * i + 2] = 0.6 * synth_uniform(&s) - 0.3;
        random_direction(&s, 1, d + 3 * i);
        pseq_environment1d(dep, P + 3 * i, d + 3 * i, a + 3 * i);
    }
    pseq_environment1d_batch(dep, N, P, d, b);
    assert_memory_equal(a, b, sizeof a);
    pseq_env1d_destroy(&dep);
}

/* The field captured into tmpdir/NAME.pseq, opened. */
static pseq_env_volume_t *capture_volume(const char *name, const synth_field_t *f, const synth_capture_t *c)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s.pseq", tmpdir, name);
    assert_int_equal(synth_write_volume(path, f, c), PSEQ_OK);
    pseq_env_volume_t *v = NULL;
    assert_int_equal(pseq_env_volume_open(&v, path, 0, 0), PSEQ_OK);
    return v;
}

/* A small bright sphere beside the path (test-env1d's): triangulated, it
 * sets the proxy where its image is, so from points off the path the depth
 * lookup shows it where it is, along X − P, and the light aims there. */
static void test_compact_source(void **state)
{
    (void)state;
    synth_capture_t c;
    synth_field_t f;
    synth_spot_default(&f, &c);
    const double *X = f.spot;
    pseq_env_volume_t *keep = volume, *v = volume = capture_volume("spot", &f, &c);
    pseq_env1d_t *dep = make_lookup(PSEQ_ENV_DEPTH), *rep = make_lookup(PSEQ_ENV_REPROJECTED);
    uint64_t seed = 3;
    int tries = 200, seen_dep = 0, seen_rep = 0, at_p = 0;
    for (int k = 0; k < tries; k++) {
        double P[3] = { 0.3 * (synth_uniform(&seed) - 0.5), 0.3 * (synth_uniform(&seed) - 0.5),
                        0.5 * (synth_uniform(&seed) - 0.5) }, d[3], V[3];
        for (int i = 0; i < 3; i++)
            d[i] = X[i] - P[i];
        float a[3], b[3];
        pseq_environment1d(dep, P, d, a);
        pseq_environment1d(rep, P, d, b);
        seen_dep += a[1] > 200;
        seen_rep += b[1] > 200;
        pseq_env1d_apparent_viewpoint(dep, P, X, V);
        at_p += V[0] == P[0] && V[1] == P[1] && V[2] == P[2];
    }
    printf("the source along X - P from %d off-axis points: depth shows it from %d, reprojected from %d; "
           "apparent viewpoint P for %d\n", tries, seen_dep, seen_rep, at_p);
    assert_true(seen_dep >= tries * 9 / 10);
    assert_true(seen_rep < seen_dep / 2);
    assert_true(at_p >= tries * 9 / 10);
    pseq_env1d_destroy(&dep);
    pseq_env1d_destroy(&rep);
    volume = keep;
    pseq_env_volume_close(&v);
}

/* The spot behind bars (synth.h): from points off the path the lamp's
 * visibility is decided at the bars, which the path saw only along one line.
 * The depth mode fits the bars' direction from the lit stripes on the walls
 * and reads the spot from the axis point on P's shadow plane
 * (spec/depth-proxy.md §2.4, §3 step 2). Truth: the field's own rays (synth.c
 * traces the bars), summed over a cone about the spot as a light sampler
 * would integrate it; reprojected is the failure it must beat. */
static void test_spot_behind_bars(void **state)
{
    (void)state;
    synth_capture_t c;
    synth_field_t f;
    synth_spot_default(&f, &c);
    c.count = 96;
    f.spot_radius = 0.015; /* 1.7 texels: single-ray texels do not lose it */
    const double *X = f.spot;
    /* a grating 10 cm in front of the spot, facing the axis, bars at 45°
     * to the path: 4 cm period, the walls lit 3× through it */
    double n[3] = { -X[0], -X[1], 0 }, z[3] = { 0, 0, 1 }, t2[3];
    pseq_normalize3(n);
    pseq_cross3(n, z, t2);
    for (int i = 0; i < 3; i++) {
        f.bars_normal[i] = n[i];
        f.bars_along[i] = (z[i] + t2[i]) / sqrt(2);
    }
    f.bars_distance = 0.1, f.bars_period = 0.04, f.bars_gain = 2, f.bars_rgb = 0.05f;
    pseq_env_volume_t *keep = volume, *v = volume = capture_volume("bars", &f, &c);
    pseq_env1d_t *dep = make_lookup(PSEQ_ENV_DEPTH), *rep = make_lookup(PSEQ_ENV_REPROJECTED);
    uint64_t seed = 9;
    enum { POINTS = 120, N = 21 };
    double e_dep = 0, e_rep = 0, norm = 0, light[POINTS], most = 0;
    for (int k = 0; k < POINTS; k++) {
        /* within 5 cm of the path, like Fig. 9's objects */
        double P[3] = { 0.1 * (synth_uniform(&seed) - 0.5), 0.1 * (synth_uniform(&seed) - 0.5),
                        0.4 * (synth_uniform(&seed) - 0.5) }, w[3], e1[3], e2[3];
        for (int i = 0; i < 3; i++)
            w[i] = X[i] - P[i];
        double r = pseq_normalize3(w), half = 3 * f.spot_radius / r; /* the spot and its blur */
        pseq_cross3(w, z, e1);
        pseq_normalize3(e1);
        pseq_cross3(w, e1, e2);
        double T = 0, D = 0, R = 0;
        for (int a = 0; a < N; a++)
            for (int b = 0; b < N; b++) {
                double x = half * (2.0 * a / (N - 1) - 1), y = half * (2.0 * b / (N - 1) - 1), d[3];
                for (int i = 0; i < 3; i++)
                    d[i] = w[i] + x * e1[i] + y * e2[i];
                pseq_normalize3(d);
                float t[3], p[3], q[3];
                synth_radiance(&f, P, d, t);
                pseq_environment1d(dep, P, d, p);
                pseq_environment1d(rep, P, d, q);
                T += t[1], D += p[1], R += q[1];
            }
        light[k] = T;
        most = fmax(most, T);
        e_dep += (D - T) * (D - T);
        e_rep += (R - T) * (R - T);
        norm += T * T;
    }
    int lit = 0;
    for (int k = 0; k < POINTS; k++)
        lit += light[k] > 0.5 * most;
    e_dep = sqrt(e_dep / norm);
    e_rep = sqrt(e_rep / norm);
    printf("the spot behind bars from %d points off the path (%d see more than half of it): relative RMSE of its light, "
           "depth %.3f, reprojected %.3f (%.2f)\n", POINTS, lit, e_dep, e_rep, e_dep / e_rep);
    assert_true(lit > POINTS / 5 && lit < POINTS * 4 / 5); /* the bars do cut it */
    assert_true(e_dep < 0.5 * e_rep);
    pseq_env1d_destroy(&dep);
    pseq_env1d_destroy(&rep);
    volume = keep;
    pseq_env_volume_close(&v);
}

static int setup(void **state)
{
    (void)state;
    tmpdir = mkdtemp(dir_template);
    if (!tmpdir)
        return 1;
    synth_field_default(&field);
    synth_capture_t c;
    synth_capture_default(&c);
    char path[512];
    snprintf(path, sizeof path, "%s/tube.pseq", tmpdir);
    if (synth_write_volume(path, &field, &c) != PSEQ_OK)
        return 1;
    return pseq_env_volume_open(&volume, path, 0, 0) != PSEQ_OK;
}

static int teardown(void **state)
{
    (void)state;
    pseq_env_volume_close(&volume);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) != 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_proxy_distance),
        cmocka_unit_test(test_off_path),
        cmocka_unit_test(test_on_path),
        cmocka_unit_test(test_batch),
        cmocka_unit_test(test_compact_source),
        cmocka_unit_test(test_spot_behind_bars),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
