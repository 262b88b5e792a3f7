/* test-scene.c — the simulator's scene (capture/scene.h,
 * spec/sim-scene.md): the white furnace, the projector's analytic
 * irradiance against Monte Carlo over its emitter through the same tracer,
 * the grating's stripes along the default path, and bad scene files. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "libformat/util/vecmath.h"
#include "libformat/util/rng.h"
#include "capture/scene.h"

static pseq_scene_t *parse(const char *text)
{
    pseq_scene_t *s = NULL;
    char m[512];
    if (pseq_scene_parse(text, NULL, "test.json", &s, m) != PSEQ_OK) {
        fprintf(stderr, "%s\n", m);
        fail();
    }
    return s;
}

/* A uniform environment c: a miss returns c; a diffuse surface of albedo
 * ρ facing anywhere returns ρ·c (order-2 SH is exact for a constant). */
static void furnace(void **state)
{
    (void)state;
    pseq_scene_t *s = parse("{\"probeseq_scene\": 1, \"environment\": {\"color\": [0.5, 1, 2], \"scale\": 2},"
                            " \"path\": {\"start\": [0,0,0], \"end\": [0,0,1]},"
                            " \"objects\": [{\"type\": \"rect\", \"center\": [0,0,-1], \"u\": [1,0,0], \"v\": [0,1,0],"
                            " \"albedo\": [0.5, 0.25, 1]},"
                            " {\"type\": \"sphere\", \"center\": [3,0,0], \"radius\": 1, \"albedo\": [1, 1, 1]}]}");
    float rgb[3];
    pseq_scene_hit_t hit;
    const double p[3] = { 0, 0, 0 }, up[3] = { 0, 1, 0 }, back[3] = { 0, 0, -1 }, side[3] = { 1, 0.1, 0 };
    pseq_scene_trace(s, p, up, rgb, &hit);
    assert_int_equal(hit.what, PSEQ_SCENE_HIT_ENVIRONMENT);
    assert_true(fabs(rgb[0] - 1) < 1e-6 && fabs(rgb[1] - 2) < 1e-6 && fabs(rgb[2] - 4) < 1e-6);
    pseq_scene_trace(s, p, back, rgb, &hit);
    assert_int_equal(hit.what, PSEQ_SCENE_HIT_SURFACE);
    assert_int_equal(hit.object, 0);
    assert_true(fabs(hit.distance_m - 1) < 1e-12);
    assert_true(fabs(rgb[0] - 0.5) < 1e-5 && fabs(rgb[1] - 0.5) < 1e-5 && fabs(rgb[2] - 4) < 1e-5);
    pseq_scene_trace(s, p, side, rgb, &hit); /* the sphere, off its axis: any normal */
    assert_int_equal(hit.object, 1);
    assert_true(fabs(rgb[0] - 1) < 1e-5 && fabs(rgb[1] - 2) < 1e-5 && fabs(rgb[2] - 4) < 1e-5);
    /* The back of the rectangle too (two-sided). */
    const double q[3] = { 0, 0, -2 }, fwd[3] = { 0, 0, 1 };
    pseq_scene_trace(s, q, fwd, rgb, &hit);
    assert_int_equal(hit.object, 0);
    assert_true(fabs(rgb[1] - 0.5) < 1e-5);
    pseq_scene_free(&s);
    assert_null(s);
}

static const char *projector_scene =
    "{\"probeseq_scene\": 1, \"environment\": {\"color\": [0, 0, 0]},"
    " \"path\": {\"start\": [0,0,-0.5], \"end\": [0,0,0.5]},"
    " \"objects\": [{\"type\": \"projector\", \"position\": [0, 2, 0], \"aim\": [0, -1, 0],"
    " \"bar_direction\": [1, 0, 0], \"emitter_size\": [0.02, 0.03], \"radiance\": [1000, 2000, 3000],"
    " \"grating_distance\": 1, \"grating_size\": [0.6, 0.5], \"period\": 0.04, \"open_fraction\": 0.5,"
    " \"phase\": 0.1},"
    " {\"type\": \"rect\", \"center\": [0, 0, 0], \"u\": [2, 0, 0], \"v\": [0, 0, 2], \"albedo\": [1, 1, 1]},"
    " {\"type\": \"box\", \"min\": [0.3, 0.2, -0.1], \"max\": [0.5, 0.3, 0.1], \"albedo\": [1, 1, 1]}]}";

/* The floor's radiance from the analytic model (spec/sim-scene.md §4)
 * against a Monte Carlo integral over the emitter of the radiance the
 * tracer returns towards each sample (grating, housing and occluder
 * included): albedo/π · Σ L·cosθ_x·cosθ_e/r² · A/N. */
static void projector_irradiance(void **state)
{
    (void)state;
    pseq_scene_t *s = parse(projector_scene);
    assert_int_equal(pseq_scene_emitter_count(s), 1);
    pseq_scene_emitter_t e;
    assert_int_equal(pseq_scene_get_emitter(s, 0, &e), PSEQ_OK);
    assert_int_equal(pseq_scene_get_emitter(s, 1, &e), PSEQ_ERR_INVALID_ARGUMENT);
    assert_int_equal(pseq_scene_get_emitter(s, 0, &e), PSEQ_OK);
    assert_true(fabs(e.area_m2 - 0.0006) < 1e-12);
    assert_true(fabs(e.normal[1] + 1) < 1e-12);
    rng_t r = rng_stream(5);
    int lit = 0, dark = 0, partial = 0;
    const double full = 1000 * e.area_m2 / (PSEQ_PI * 4); /* the whole emitter seen straight, 2 m away */
    for (int i = 0; i < 90; i++) {
        /* Points across the stripes (world z) and along them (x), clear of
         * the box's shadow (x >= 0.25), whose model is the hard shadow of
         * the emitter's centre. */
        double x = -0.4 + 0.6 * i / 90.0, z = -0.2 + 0.4 * fmod(i * 0.6180339887, 1.0);
        double p[3] = { x, 1e-3, z }, down[3] = { 0, -1, 0 };
        float rgb[3];
        pseq_scene_hit_t hit;
        pseq_scene_trace(s, p, down, rgb, &hit); /* the floor just below p, seen from above */
        assert_int_equal(hit.object, 1);
        double f[3] = { x, 0, z };
        const int n = 4000;
        double sum = 0;
        int visible = 0;
        for (int j = 0; j < n; j++) {
            double a = 2 * rng_uniform(&r) - 1, b = 2 * rng_uniform(&r) - 1, q[3], w[3];
            for (int k = 0; k < 3; k++) {
                q[k] = e.center[k] + a * e.half_u[k] + b * e.half_v[k];
                w[k] = q[k] - f[k];
            }
            double r2 = pseq_dot3(w, w), len = sqrt(r2);
            float l[3];
            pseq_scene_radiance(s, f, w, l);
            if (l[0] > 0)
                visible++;
            sum += l[0] * (w[1] / len) * (-pseq_dot3(e.normal, w) / len) / r2;
        }
        double mc = sum * e.area_m2 / n / PSEQ_PI;
        double tol = 0.01 * mc + 5 * 0.5 / sqrt(n) * full; /* small-source model + 5 sigma of Monte Carlo */
        if (fabs(rgb[0] - mc) > tol) {
            fprintf(stderr, "(%g, %g): analytic %g, Monte Carlo %g\n", x, z, rgb[0], mc);
            fail();
        }
        assert_true(fabs(rgb[2] - 3 * rgb[0]) <= 1e-4 * rgb[2] + 1e-9);
        if (visible == n)
            lit++;
        else if (visible == 0)
            dark++;
        else
            partial++;
    }
    /* z = 0.028 maps to the middle of a slit (g = z/2 = 0.014 ± 0.005):
     * fully lit beside the box, in its shadow under it. */
    const double beside[3] = { 0.1, 1e-3, 0.028 }, under[3] = { 0.4, 1e-3, 0.028 }, down[3] = { 0, -1, 0 };
    float rgb[3];
    pseq_scene_radiance(s, beside, down, rgb);
    assert_true(rgb[0] > 0.9 * full);
    pseq_scene_radiance(s, under, down, rgb);
    assert_true(rgb[0] == 0);
    assert_true(lit > 5 && dark > 5 && partial > 5); /* stripes with penumbrae, and the box's shadow */
    pseq_scene_free(&s);
}

/* Looking at the emitter through a slit shows its radiance; through a bar,
 * the grating's dark face; from outside the housing, the housing. */
static void projector_views(void **state)
{
    (void)state;
    pseq_scene_t *s = parse(projector_scene);
    float rgb[3];
    pseq_scene_hit_t hit;
    /* phase 0.1, period 0.04, open half: α ∈ [0.004, 0.024) mod 0.04 is open.
     * Along the axis (α = 0 on the grating) is a bar; α = 0.014 a slit. */
    const double below[3] = { 0, 0.5, 0 }, up[3] = { 0, 1, 0 };
    pseq_scene_trace(s, below, up, rgb, &hit);
    assert_int_equal(hit.what, PSEQ_SCENE_HIT_SURFACE);
    assert_true(fabs(hit.distance_m - 0.5) < 1e-9);
    /* c = a × b = (0,−1,0) × (1,0,0) = (0, 0, 1): α is world z. */
    const double slit[3] = { 0, 0.5, 0.014 }, to_emitter[3] = { 0, 1.5, -0.014 };
    pseq_scene_trace(s, slit, to_emitter, rgb, &hit);
    assert_int_equal(hit.what, PSEQ_SCENE_HIT_EMITTER);
    assert_true(rgb[0] == 1000 && rgb[1] == 2000 && rgb[2] == 3000);
    /* Through a slit but past the emitter: the housing's black inside. */
    const double askew[3] = { 0.2, 1.5, -0.014 };
    pseq_scene_trace(s, slit, askew, rgb, &hit);
    assert_int_equal(hit.what, PSEQ_SCENE_HIT_SURFACE);
    assert_true(rgb[0] == 0 && rgb[1] == 0 && rgb[2] == 0);
    /* The housing from the side. */
    const double side[3] = { 2, 1.5, 0 }, west[3] = { -1, 0, 0 };
    pseq_scene_trace(s, side, west, rgb, &hit);
    assert_int_equal(hit.object, 0);
    assert_true(fabs(hit.distance_m - 1.75) < 1e-9); /* grating_size h = 0.5 along the bars (x) */
    pseq_scene_free(&s);
}

static char *data_file(const char *name, char *buf, size_t size)
{
    const char *top = getenv("top_srcdir");
    snprintf(buf, size, "%s/data/%s", top ? top : ".", name);
    return buf;
}

/* The default scene: loads, and the emitter appears and disappears along the
 * path as the probe crosses the stripes (the paper's Fig. 9 setup). */
static void default_scene(void **state)
{
    (void)state;
    char path[4096], m[512];
    pseq_scene_t *s = NULL;
    if (pseq_scene_load(data_file("sim-scene.json", path, sizeof path), &s, m) != PSEQ_OK) {
        fprintf(stderr, "%s\n", m);
        fail();
    }
    assert_string_equal(pseq_scene_name(s), "fig9-stripes");
    double a[3], b[3];
    pseq_scene_path(s, a, b);
    pseq_scene_emitter_t e;
    assert_int_equal(pseq_scene_get_emitter(s, 0, &e), PSEQ_OK);
    int changes = 0, prev = -1;
    for (int i = 0; i <= 700; i++) {
        double p[3], w[3];
        for (int k = 0; k < 3; k++) {
            p[k] = a[k] + (b[k] - a[k]) * i / 700.0;
            w[k] = e.center[k] - p[k];
        }
        float l[3];
        pseq_scene_radiance(s, p, w, l);
        int on = l[1] > 1000;
        if (prev >= 0 && on != prev)
            changes++;
        prev = on;
    }
    assert_true(changes >= 12); /* at least six stripes along the 70 cm */
    /* The environment is there (not black) and the bounds hold the objects. */
    const double up[3] = { 0, 1, 0 };
    float l[3];
    pseq_scene_environment(s, up, l);
    assert_true(l[0] >= 0 && isfinite(l[0]));
    double lo[3], hi[3];
    pseq_scene_bounds(s, lo, hi);
    assert_true(lo[1] <= -0.4 && hi[1] >= 1.0);
    pseq_scene_free(&s);
}

static void bad_scenes(void **state)
{
    (void)state;
    static const struct {
        const char *text, *says;
        pseq_result_t code;
    } bad[] = {
        { "{\"probeseq_scene\": 1, \"environment\": {\"color\": [1,1,1]}, \"path\": {\"start\": [0,0,0], "
          "\"end\": [1,0,0]}, \"objekts\": []}",
          "objekts: unknown key", PSEQ_ERR_CORRUPT },
        { "{\"probeseq_scene\": 1, \"path\": {\"start\": [0,0,0], \"end\": [1,0,0]}}", "environment: missing",
          PSEQ_ERR_CORRUPT },
        { "{\"probeseq_scene\": 1, \"environment\": {\"color\": [1,1,1]}, \"path\": {\"start\": [0,0], "
          "\"end\": [1,0,0]}}",
          "path.start", PSEQ_ERR_CORRUPT },
        { "{\"probeseq_scene\": 1, \"environment\": {\"color\": [1,1,1]}, \"path\": {\"start\": [0,0,0], "
          "\"end\": [1,0,0]}, \"objects\": [{\"type\": \"cone\"}]}",
          "objects[0].type", PSEQ_ERR_CORRUPT },
        { "{\"probeseq_scene\": 1, \"environment\": {\"color\": [1,1,1]}, \"path\": {\"start\": [0,0,0], "
          "\"end\": [1,0,0]}, \"objects\": [{\"type\": \"rect\", \"center\": [0,0,0], \"u\": [1,0,0], "
          "\"v\": [1,1,0], \"albedo\": [1,1,1]}]}",
          "perpendicular", PSEQ_ERR_CORRUPT },
        { "{\"probeseq_scene\": 1, \"environment\": {\"color\": [1,1,1]}, \"path\": {\"start\": [0,0,0], "
          "\"end\": [1,0,0]}, \"objects\": [{\"type\": \"sphere\", \"center\": [0,0,0], \"radius\": 1, "
          "\"albedo\": [2,1,1]}]}",
          "albedo[0]", PSEQ_ERR_CORRUPT },
        { "{\"probeseq_scene\": 1, \"environment\": {\"file\": \"no-such.exr\"}, \"path\": {\"start\": [0,0,0], "
          "\"end\": [1,0,0]}}",
          "no-such.exr", PSEQ_ERR_IO },
        { "[1, 2]", "not a JSON object", PSEQ_ERR_CORRUPT },
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        pseq_scene_t *s = NULL;
        char m[512];
        pseq_result_t rc = pseq_scene_parse(bad[i].text, "/tmp", "bad.json", &s, m);
        if (rc != bad[i].code || s || !strstr(m, "bad.json: ") || !strstr(m, bad[i].says)) {
            fprintf(stderr, "case %zu: code %d, '%s'\n", i, rc, m);
            fail();
        }
    }
    pseq_scene_t *s = NULL;
    char m[512];
    assert_int_equal(pseq_scene_load("/nonexistent/scene.json", &s, m), PSEQ_ERR_IO);
    assert_non_null(strstr(m, "/nonexistent/scene.json"));
    pseq_scene_free(&s); /* NULL is fine */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(furnace),       cmocka_unit_test(projector_irradiance), cmocka_unit_test(projector_views),
        cmocka_unit_test(default_scene), cmocka_unit_test(bad_scenes),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
