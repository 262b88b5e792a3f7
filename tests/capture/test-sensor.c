/* test-sensor.c — the sensor and timing model (capture/sensor_model.h)
 * against numbers computed by hand from the paper (§3.2, §3.3, Eq. 1), the
 * noise model's statistics, saturation, the selection rule, and the
 * mantissa/exponent encoding against Eq. 3. */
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
#include "capture/rig.h"
#include "libformat/util/rng.h"
#include "capture/sensor_model.h"

#define NEAR(a, b, tol) assert_true(fabs((a) - (b)) <= (tol))

static void paper_eq1(void **state)
{
    (void)state;
    pseq_sensor_config_t c;
    pseq_sensor_paper(&c);
    char m[512];
    assert_int_equal(pseq_sensor_validate(&c, m), PSEQ_OK);
    pseq_sensor_timing_t t;
    pseq_sensor_timing(&c, &t);
    /* By hand: T_c = 512 · 9.6 µs; T_d = 512 · 512 · 8 bit / 1 Gb/s. */
    NEAR(t.t_c, 4.9152e-3, 1e-12);
    NEAR(t.t_d, 2.097152e-3, 1e-12);
    NEAR(t.eq1_link_s, 16.777216e-3, 1e-12);
    /* T_p,j = max(T_c, T_j): six readouts of at most 1.5 ms, two of 37 ms. */
    for (int j = 0; j < 6; j++)
        NEAR(t.t_p[j], 4.9152e-3, 1e-12);
    NEAR(t.t_p[6], 37e-3, 1e-12);
    NEAR(t.t_p[7], 37e-3, 1e-12);
    NEAR(t.t_p_sum, 6 * 4.9152e-3 + 2 * 37e-3, 1e-12); /* 103.4912 ms */
    NEAR(t.eq1_frame_s, 0.1034912, 1e-12);
    NEAR(t.eq1_fps, 1 / 0.1034912, 1e-9);
}

static void paper_rolling(void **state)
{
    (void)state;
    pseq_sensor_config_t c;
    pseq_sensor_paper(&c);
    pseq_sensor_timing_t t;
    pseq_sensor_timing(&c, &t);
    NEAR(t.adc_s, 8 * 4.9152e-3, 1e-12);              /* 39.3216 ms */
    NEAR(t.integration_s, (2 + 11 + 64 + 1500 + 37000) * 1e-6, 1e-12);
    assert_int_equal(t.bound, PSEQ_BOUND_ADC);          /* "bounded by the A/D conversion time" */
    NEAR(t.frame_s, 39.3216e-3, 1e-12);
    NEAR(t.fps, 25.431315104, 1e-6);                    /* the paper's 25 fps */
    NEAR(t.row_time_s, 76.8e-6, 1e-12);                 /* "a time slot of 78 µs" */
    /* 4 pairs: 4 × 8 + 4 = 36 bits in 16-bit words: 48 of 64 bits, −25%. */
    assert_int_equal(t.selector_bits, 4);
    assert_int_equal(t.raw_bits, 64);
    assert_int_equal(t.payload_bits, 36);
    assert_int_equal(t.sent_bits, 48);
    NEAR(t.saving, 0.25, 1e-12);
    NEAR(t.link_s, 512.0 * 512 * 48 / 1e9, 1e-12);
    /* §4.1: "a data stream with a data rate of 0.315 Gb/s" per camera, at 25 fps. */
    NEAR(t.camera_bps / t.fps * 25, 314.5728e6, 1);
    /* §3.2: three 640×512 cameras write "around 300 Mb/s" (8 + 4 bits a pixel). */
    c.width = 640;
    pseq_sensor_timing(&c, &t);
    NEAR(3 * t.disk_bps / t.fps * 25, 294.912e6, 1);
}

static void paper_range(void **state)
{
    (void)state;
    pseq_sensor_config_t c;
    pseq_sensor_paper(&c);
    pseq_sensor_range_t r;
    pseq_sensor_range(&c, &r);
    NEAR(r.bits, 8 + log2(4 * 37000.0 / 2), 1e-12); /* §3.3 */
    NEAR(r.bits, 24.1752377, 1e-6);                   /* "more than 24 bit" */
    NEAR(r.stops, r.bits, 0);
    NEAR(r.span_stops, log2(74000.0), 1e-12);        /* "as many as 16 f-stops" */
    NEAR(r.ratio, 255 * 74000.0, 1e-6);              /* about 10^7 : 1 */
    NEAR(r.min_step_stops, 2.0, 1e-12);
    NEAR(r.max_step_stops, log2(37000.0 / 6000), 1e-12);
    assert_true(r.max_step_stops <= 3); /* "2 to 3 f-stops apart" */
}

static void quantization(void **state)
{
    (void)state;
    pseq_sensor_config_t c;
    pseq_sensor_paper(&c);
    double e;
    /* 100 DN above black in the longest readout (148 ms effective). */
    assert_int_equal(pseq_sensor_quantization_error(&c, 100 / 0.148, &e), 7);
    NEAR(e, 0.005, 1e-12);
    /* Just above where readout 7 saturates (244 DN of room), readout 6 (37 ms) takes over. */
    double b = 244 / 0.148;
    assert_int_equal(pseq_sensor_quantization_error(&c, b * 1.0001, &e), 6);
    NEAR(e, 0.5 / (b * 1.0001 * 0.037), 1e-12);
    assert_int_equal(pseq_sensor_quantization_error(&c, b * 0.9999, &e), 7);
    /* Beyond the shortest readout: nothing left. */
    assert_int_equal(pseq_sensor_quantization_error(&c, 300 / 2e-6, &e), -1);
    assert_true(isnan(e));
    /* Below half a DN in the longest: 100%. */
    assert_int_equal(pseq_sensor_quantization_error(&c, 0.1 / 0.148, &e), 7);
    NEAR(e, 1.0, 0);
    /* The worst error inside the range is at the largest gap: 0.5·2^2.62/244. */
    double lo, hi;
    assert_true(pseq_sensor_range_within(&c, 0.5 * (37.0 / 6) / 244 * 1.002, &lo, &hi));
    NEAR(hi, 244 / 2e-6, 244 / 2e-6 * 0.002);
    NEAR(lo, 0.5 / 0.148 / (0.5 * (37.0 / 6) / 244 * 1.002), lo * 0.002);
    /* The DSLR-like set: 2 f-stops apart, so 0.5·4/244 bounds it; it never reaches 2 µs. */
    pseq_sensor_config_t d;
    pseq_sensor_dslr(&d);
    assert_true(pseq_sensor_range_within(&d, 2.0 / 244 * 1.002, &lo, &hi));
    NEAR(hi, 244 / 125e-6, 244 / 125e-6 * 0.002);
}

static void validation(void **state)
{
    (void)state;
    pseq_sensor_config_t c;
    char m[512];
    pseq_sensor_paper(&c);
    c.readouts[3].gain = 1; /* 64 µs twice at gain 1: not increasing */
    assert_int_equal(pseq_sensor_validate(&c, m), PSEQ_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(m, "readout 3"));
    pseq_sensor_paper(&c);
    c.pairs[1][0] = 0; /* readout 0 in two pairs */
    assert_int_equal(pseq_sensor_validate(&c, m), PSEQ_ERR_INVALID_ARGUMENT);
    pseq_sensor_paper(&c);
    c.saturation_dn = 300; /* beyond 8 bits */
    assert_int_equal(pseq_sensor_validate(&c, m), PSEQ_ERR_INVALID_ARGUMENT);
    pseq_sensor_paper(&c);
    c.readout_count = 0;
    assert_int_equal(pseq_sensor_validate(&c, m), PSEQ_ERR_INVALID_ARGUMENT);
}

static void poisson(void **state)
{
    (void)state;
    const double lambdas[] = { 0.5, 3, 20, 29.9, 30, 500, 40000 };
    for (size_t k = 0; k < sizeof lambdas / sizeof *lambdas; k++) {
        double l = lambdas[k], s = 0, s2 = 0;
        const int n = 200000;
        rng_t r = rng_stream(rng_key(7, k, 0, 0));
        for (int i = 0; i < n; i++) {
            double x = rng_poisson(&r, l);
            s += x;
            s2 += x * x;
        }
        double mean = s / n, var = s2 / n - mean * mean;
        /* 5 standard errors of the mean and of the variance. */
        if (fabs(mean - l) > 5 * sqrt(l / n) || fabs(var - l) > 5 * l * sqrt(2.0 / n) + 5 * sqrt(l / n)) {
            fprintf(stderr, "lambda %g: mean %g var %g\n", l, mean, var);
            fail();
        }
    }
}

/* Noise statistics of one readout pair (dual gain: readouts 4 and 5, 1.5 ms
 * at 1× and 4×): mean g·S·T + dark + black, variance g²·S·T/e + read² +
 * 1/12 (rounding), covariance g4·g5·S·T/e from the shared electrons. */
static void noise_statistics(void **state)
{
    (void)state;
    pseq_sensor_config_t c;
    pseq_sensor_paper(&c);
    const double signal = 20000; /* DN/s: 30 DN at 1.5 ms, 120 DN at 4× */
    const float dark[8] = { 0.1f, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f, 0.7f, 0.8f };
    const int n = 200000;
    double s4 = 0, s5 = 0, s44 = 0, s55 = 0, s45 = 0;
    for (int i = 0; i < n; i++) {
        uint16_t v[8];
        pseq_sensor_expose(&c, signal, dark, 1, 1, rng_key(3, 1, 0, (uint64_t)i), v);
        s4 += v[4];
        s5 += v[5];
        s44 += (double)v[4] * v[4];
        s55 += (double)v[5] * v[5];
        s45 += (double)v[4] * v[5];
    }
    double m4 = s4 / n, m5 = s5 / n;
    double var4 = s44 / n - m4 * m4, var5 = s55 / n - m5 * m5, cov = s45 / n - m4 * m5;
    double x = signal * 1.5e-3, e = c.noise.electrons_per_dn, rd = c.noise.read_dn;
    double want_m4 = x + 0.5 + c.black_level_dn, want_m5 = 4 * x + 0.6 + c.black_level_dn;
    double want_v4 = x / e + rd * rd + 1.0 / 12, want_v5 = 16 * x / e + rd * rd + 1.0 / 12;
    double want_cov = 4 * x / e;
    if (fabs(m4 - want_m4) > 5 * sqrt(want_v4 / n) || fabs(m5 - want_m5) > 5 * sqrt(want_v5 / n) ||
        fabs(var4 / want_v4 - 1) > 0.03 || fabs(var5 / want_v5 - 1) > 0.03 || fabs(cov / want_cov - 1) > 0.05) {
        fprintf(stderr, "means %g %g (want %g %g), variances %g %g (want %g %g), covariance %g (want %g)\n", m4, m5,
                want_m4, want_m5, var4, var5, want_v4, want_v5, cov, want_cov);
        fail();
    }
    /* Without noise: exact, rounded. */
    uint16_t v[8];
    pseq_sensor_expose(&c, signal, dark, 1, 0, 0, v);
    assert_int_equal(v[4], (int)floor(30 + 0.5 + 6 + 0.5));
    assert_int_equal(v[5], (int)floor(120 + 0.6 + 6 + 0.5));
}

static void saturation(void **state)
{
    (void)state;
    pseq_sensor_config_t c;
    pseq_sensor_paper(&c);
    const float dark[8] = { 0 };
    uint16_t v[8];
    uint8_t m, e;
    /* Everything saturates: full scale, and the shortest readout is kept. */
    pseq_sensor_expose(&c, 1e9, dark, 1, 1, 5, v);
    for (int j = 0; j < 8; j++)
        assert_int_equal(v[j], 255);
    pseq_sensor_select(&c, v, &m, &e);
    assert_int_equal(e, 0);
    assert_true(m >= c.saturation_dn);
    /* Only the 2 µs readout stays below saturation. */
    pseq_sensor_expose(&c, 100 / 2e-6, dark, 1, 1, 6, v);
    pseq_sensor_select(&c, v, &m, &e);
    assert_int_equal(e, 0);
    assert_true(m < c.saturation_dn && m > 90);
    /* Nothing reaches a negative value: clipped to 0. */
    const float negative[8] = { -50, -50, -50, -50, -50, -50, -50, -50 };
    pseq_sensor_expose(&c, 0, negative, 1, 1, 7, v);
    for (int j = 0; j < 8; j++)
        assert_int_equal(v[j], 0);
}

/* The two stages (pairs on the sensor, then the host) keep the same readout
 * as the host's rule over all eight: the rule is associative. And the rule
 * is the sequential update: the longest unsaturated exposure. */
static void selection_rule(void **state)
{
    (void)state;
    pseq_sensor_config_t c;
    pseq_sensor_paper(&c);
    rng_t r = rng_stream(11);
    for (int trial = 0; trial < 100000; trial++) {
        uint16_t v[8];
        for (int j = 0; j < 8; j++)
            v[j] = (uint16_t)(rng_next(&r) % 256);
        uint32_t sel;
        uint32_t sent = pseq_sensor_pair_select(&c, v, &sel);
        assert_int_equal(__builtin_popcount(sent), 4);
        for (int p = 0; p < 4; p++) /* a selector bit names the readout sent */
            assert_true(sent >> (2 * p + ((sel >> p) & 1)) & 1);
        int host = pseq_sensor_pick(&c, v, sent), all = pseq_sensor_pick(&c, v, 0xff);
        assert_int_equal(host, all);
        int want = 0;
        for (int j = 0; j < 8; j++)
            if (v[j] < c.saturation_dn)
                want = j;
        assert_int_equal(all, want);
        uint8_t m, e;
        pseq_sensor_select(&c, v, &m, &e);
        assert_int_equal(e, want);
        assert_int_equal(m, v[want]);
    }
}

/* Eq. 3: an ideal sensor's mantissa and exponent give the radiance back
 * within half a DN of the readout kept, over the whole dynamic range. */
static void eq3_consistency(void **state)
{
    (void)state;
    pseq_sensor_config_t c;
    pseq_sensor_paper(&c);
    const float dark[8] = { 0 };
    const double sens = 3800;
    long checked = 0;
    for (double lum = 1e-3; lum < 40000; lum *= 1.01) {
        uint16_t v[8];
        uint8_t m, e;
        pseq_sensor_expose(&c, lum * sens, dark, 1, 0, 0, v);
        pseq_sensor_select(&c, v, &m, &e);
        double err;
        int expect = pseq_sensor_quantization_error(&c, lum * sens, &err);
        if (expect < 0) { /* beyond the range: saturated, and flagged so */
            assert_true(m >= c.saturation_dn);
            continue;
        }
        assert_int_equal(e, expect);
        double est = (m - c.black_level_dn) * pseq_sensor_k(&c, sens, e);
        double k = pseq_sensor_k(&c, sens, e);
        assert_true(fabs(est - lum) <= 0.5 * k * (1 + 1e-9));
        if (m - c.black_level_dn >= 10)
            assert_true(fabs(est - lum) / lum <= err * (1 + 1e-9));
        checked++;
    }
    assert_true(checked > 1500); /* 7 decades at 1% steps */
}

static void fixed_pattern(void **state)
{
    (void)state;
    pseq_sensor_config_t c;
    pseq_sensor_paper(&c);
    c.width = 64;
    c.height = 48;
    const size_t plane = 64 * 48;
    float *dark = malloc(plane * 8 * sizeof(float)), *flat = malloc(plane * sizeof(float));
    assert_non_null(dark);
    assert_non_null(flat);
    pseq_sensor_fixed_pattern(&c, 9, 2, dark, flat);
    double sum = 0, s2 = 0;
    for (size_t i = 0; i < plane; i++) {
        sum += flat[i];
        s2 += (flat[i] - 1.0) * (flat[i] - 1.0);
        /* dark_j / gain_j is affine in T_j: offset + rate·T_j, rate >= 0. */
        double a = dark[0 * plane + i] / 1.0, b = dark[6 * plane + i] / 1.0, d = dark[7 * plane + i] / 4.0;
        assert_true(b - a >= -1e-4);
        NEAR(b, d, 1e-4); /* 37 ms at 1× and 4×: the same dark signal, amplified */
    }
    NEAR(sum / plane, 1.0, 1e-6);
    double sd = sqrt(s2 / plane);
    assert_true(sd > 0.5 * c.noise.prnu && sd < 1.5 * c.noise.prnu);
    /* Another seed or camera: another pattern; the same: the same. */
    float *dark2 = malloc(plane * 8 * sizeof(float)), *flat2 = malloc(plane * sizeof(float));
    pseq_sensor_fixed_pattern(&c, 9, 2, dark2, flat2);
    assert_memory_equal(flat, flat2, plane * sizeof(float));
    pseq_sensor_fixed_pattern(&c, 9, 1, dark2, flat2);
    assert_memory_not_equal(flat, flat2, plane * sizeof(float));
    free(dark);
    free(flat);
    free(dark2);
    free(flat2);
}

static void rig_files(void **state)
{
    (void)state;
    pseq_rig_t rig;
    char m[512];
    const char *good = "{\"probeseq_rig\": 1, \"name\": \"test\","
                       " \"sensor\": {\"width\": 640, \"readouts\": [{\"time_us\": 10}, {\"time_us\": 40, \"gain\": 1},"
                       " {\"time_us\": 40, \"gain\": 4}], \"pairs\": [[1, 2]]},"
                       " \"optics\": {\"viewing\": \"perspective\", \"distance_m\": 0.4},"
                       " \"cameras\": [{\"name\": \"g\", \"band\": \"green\", \"sensitivity\": 10, \"rotation_deg\": 90,"
                       " \"rotation_axis\": [0, 0, 1]}], \"reference_camera\": 0}";
    assert_int_equal(pseq_rig_parse(good, "good.json", &rig, m), PSEQ_OK);
    assert_string_equal(rig.name, "test");
    assert_int_equal(rig.sensor.width, 640);
    assert_int_equal(rig.sensor.height, 512); /* kept from the paper's */
    assert_int_equal(rig.sensor.readout_count, 3);
    assert_int_equal(rig.sensor.pair_count, 1);
    assert_int_equal(rig.viewing, PSEQ_VIEW_PERSPECTIVE);
    assert_int_equal(rig.camera_count, 1);
    NEAR(rig.cameras[0].rotation[0], cos(PSEQ_PI / 4), 1e-12);
    NEAR(rig.cameras[0].rotation[3], sin(PSEQ_PI / 4), 1e-12);
    static const struct {
        const char *text, *says;
    } bad[] = {
        { "{\"probeseq_rig\": 1, \"sensr\": {}}", "sensr: unknown key" },
        { "{\"probeseq_rig\": 2}", "probeseq_rig" },
        { "{\"probeseq_rig\": 1, \"sensor\": {\"bits\": \"8\"}}", "sensor.bits" },
        { "{\"probeseq_rig\": 1, \"sensor\": {\"readouts\": [{\"time_us\": 5}, {\"time_us\": 2}]}}", "increase" },
        { "{\"probeseq_rig\": 1, \"cameras\": [{\"name\": \"x\", \"band\": \"infra\", \"sensitivity\": 1}]}", "band" },
        { "{\"probeseq_rig\": 1, \"optics\": {\"viewing\": \"fisheye\"}}", "viewing" },
        { "{\"probeseq_rig\": 1,", "line 1" },
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        assert_int_equal(pseq_rig_parse(bad[i].text, "bad.json", &rig, m), PSEQ_ERR_CORRUPT);
        if (!strstr(m, "bad.json: ") || !strstr(m, bad[i].says)) {
            fprintf(stderr, "case %zu: '%s'\n", i, m);
            fail();
        }
    }
    assert_int_equal(pseq_rig_load("/nonexistent/rig.json", &rig, m), PSEQ_ERR_IO);
    assert_non_null(strstr(m, "/nonexistent/rig.json"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(paper_eq1),      cmocka_unit_test(paper_rolling),    cmocka_unit_test(paper_range),
        cmocka_unit_test(quantization),   cmocka_unit_test(validation),       cmocka_unit_test(poisson),
        cmocka_unit_test(noise_statistics), cmocka_unit_test(saturation),     cmocka_unit_test(selection_rule),
        cmocka_unit_test(eq3_consistency), cmocka_unit_test(fixed_pattern),   cmocka_unit_test(rig_files),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
