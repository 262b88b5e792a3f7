/* test-codec.c — the wavelet codec of volume-coded records (pseq_codec.h,
 * spec/format.md §6.10.1): near-perfect reconstruction at a fine step, the
 * error target met, odd sizes, one slice, and refusal of damaged bytes. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "fixture.h"
#include "pseq_codec.h"

/* A smooth field with one bright spot that moves from slice to slice, like a
 * light source seen from a moving probe. */
static float *block(uint32_t w, uint32_t h, uint32_t s)
{
    float *b = malloc((size_t)w * h * s * 3 * sizeof(float));
    for (uint32_t z = 0; z < s; z++)
        for (uint32_t y = 0; y < h; y++)
            for (uint32_t x = 0; x < w; x++) {
                float *p = b + 3 * (((size_t)z * h + y) * w + x);
                double u = (x + 0.5) / w, v = (y + 0.5) / h;
                double spot = (fabs(x - (w / 3.0 + z)) < 1.5 && fabs(y - h / 2.0) < 1.5) ? 400.0 : 0.0;
                p[0] = (float)(0.5 + 0.3 * sin(6.28 * u) + 0.01 * z + spot);
                p[1] = (float)(0.4 + 0.2 * cos(3.14 * v) + spot * 0.8);
                p[2] = (float)(0.3 + 0.1 * u * v + spot * 0.5);
            }
    return b;
}

static void test_round_trip(void **state)
{
    (void)state;
    const uint32_t sizes[][3] = { { 64, 32, 16 }, { 37, 19, 5 }, { 16, 8, 1 }, { 2, 2, 2 } };
    for (int k = 0; k < 4; k++) {
        uint32_t w = sizes[k][0], h = sizes[k][1], s = sizes[k][2];
        size_t n = (size_t)w * h * s * 3;
        float *b = block(w, h, s), *out = malloc(n * sizeof(float));
        for (int mode = 0; mode < 4; mode++) {
            int colour = mode & 1, log_tone = mode >> 1;
            pseq_wavelet_options_t o = PSEQ_WAVELET_OPTIONS;
            o.step = 1e-5;
            o.colour = colour;
            o.tone = log_tone ? PSEQ_WAVELET_LOG : PSEQ_WAVELET_LINEAR;
            uint8_t *bytes;
            size_t size;
            double err, step;
            assert_int_equal(pseq_wavelet_encode(b, w, h, 3, s, &o, &bytes, &size, &err, &step), PSEQ_OK);
            assert_true(step == 1e-5);
            assert_int_equal(pseq_wavelet_decode(bytes, size, w, h, 3, s, out), PSEQ_OK);
            double got = fixture_rel_rmse(out, b, n);
            assert_true(got < (log_tone ? 1e-5 : 1e-6)); /* log coding's error is relative to each value */
            assert_true(fabs(got - err) < 1e-7); /* the encoder's measure is the decoder's result */
            /* The header must match the block it is decoded for. */
            assert_int_equal(pseq_wavelet_decode(bytes, size, w + 1, h, 3, s, out), PSEQ_ERR_CORRUPT);
            assert_int_equal(pseq_wavelet_decode(bytes, size, w, h, 3, s + 1, out), PSEQ_ERR_CORRUPT);
            free(bytes);
        }
        free(b);
        free(out);
    }
}

static void test_error_target(void **state)
{
    (void)state;
    uint32_t w = 64, h = 32, s = 16;
    size_t n = (size_t)w * h * s * 3;
    float *b = block(w, h, s), *out = malloc(n * sizeof(float));
    size_t last = SIZE_MAX;
    const double targets[] = { 0.0005, 0.002, 0.01, 0.05 };
    for (int k = 0; k < 4; k++) {
        pseq_wavelet_options_t o = PSEQ_WAVELET_OPTIONS;
        o.error = targets[k];
        uint8_t *bytes;
        size_t size;
        double err, step;
        assert_int_equal(pseq_wavelet_encode(b, w, h, 3, s, &o, &bytes, &size, &err, &step), PSEQ_OK);
        assert_int_equal(pseq_wavelet_decode(bytes, size, w, h, 3, s, out), PSEQ_OK);
        double got = fixture_rel_rmse(out, b, n);
        print_message("target %g: error %.5f, %zu bytes (%.1fx float32)\n", targets[k], got, size,
                      (double)n * 4 / size);
        assert_true(got <= targets[k] * 1.0001);
        assert_true(got > targets[k] * 0.3); /* the bisection found a step near the target */
        assert_true(size < last);            /* more error, fewer bytes */
        last = size;
        /* Damaged bytes are refused, not decoded into garbage. */
        bytes[size / 2] ^= 0x55;
        assert_int_not_equal(pseq_wavelet_decode(bytes, size, w, h, 3, s, out), PSEQ_OK);
        assert_int_equal(pseq_wavelet_decode(bytes, 40, w, h, 3, s, out), PSEQ_ERR_CORRUPT);
        free(bytes);
    }
    free(b);
    free(out);
}

/* Non-finite values code as 0 rather than poisoning the block. */
static void test_non_finite(void **state)
{
    (void)state;
    uint32_t w = 16, h = 8, s = 4;
    size_t n = (size_t)w * h * s * 3;
    float *b = block(w, h, s), *out = malloc(n * sizeof(float));
    b[100] = NAN;
    b[200] = INFINITY;
    pseq_wavelet_options_t o = PSEQ_WAVELET_OPTIONS;
    o.error = 0.001;
    uint8_t *bytes;
    size_t size;
    double err, step;
    assert_int_equal(pseq_wavelet_encode(b, w, h, 3, s, &o, &bytes, &size, &err, &step), PSEQ_OK);
    assert_true(isfinite(step) && err <= 0.001);
    assert_int_equal(pseq_wavelet_decode(bytes, size, w, h, 3, s, out), PSEQ_OK);
    b[100] = b[200] = 0;
    assert_true(fixture_rel_rmse(out, b, n) <= 0.001 * 1.0001);
    free(bytes);
    free(b);
    free(out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_error_target),
        cmocka_unit_test(test_non_finite),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
