/* test-hdr.c — shading correction and HDR assembly (capture/hdr.c) against
 * the known radiance of a synthetic capture: Eq. 3 stays within the
 * quantization bound of Fig. 5 over more than 10^7:1, Eq. 2 from the full
 * stacks agrees with it exactly, the Debevec–Malik merge stays within a few
 * percent, and leaving out the fixed-pattern correction breaks the bound.
 * The vectorized Eq. 3 equals its per-pixel definition to the bit. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "capture/hdr.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "synth.h"

typedef struct fixture {
    char dir[64], path[128];
    synth_options_t opt;
    pseq_reader_t *r;
} fixture_t;

static int setup(void **state)
{
    fixture_t *fx = calloc(1, sizeof *fx);
    snprintf(fx->dir, sizeof fx->dir, "/tmp/pseq-hdr-XXXXXX");
    if (!mkdtemp(fx->dir))
        return -1;
    snprintf(fx->path, sizeof fx->path, "%s/synth.pseq", fx->dir);
    synth_defaults(&fx->opt);
    fx->opt.size = 128;
    fx->opt.radius_px = 60;
    fx->opt.frames = 1;
    fx->opt.stacks = 1;
    fx->opt.speed_m_s = 0;
    if (synth_write(fx->path, &fx->opt))
        return -1;
    if (pseq_reader_open(&fx->r, fx->path, NULL, 0))
        return -1;
    *state = fx;
    return 0;
}

static int teardown(void **state)
{
    fixture_t *fx = *state;
    pseq_reader_close(&fx->r);
    unlink(fx->path);
    rmdir(fx->dir);
    free(fx);
    return 0;
}

typedef struct loaded {
    pseq_payload_t cal_p, raw_p, stack_p;
    pseq_calibration_t cal;
    pseq_raw_frame_t raw;
    pseq_exposure_stack_t stack;
} loaded_t;

static void load(fixture_t *fx, uint32_t camera, loaded_t *l)
{
    size_t i;
    assert_int_equal(pseq_find_calibration(fx->r, camera, 0, &i), PSEQ_OK);
    assert_int_equal(pseq_reader_load(fx->r, i, &l->cal_p), PSEQ_OK);
    assert_int_equal(pseq_parse_calibration(&l->cal_p, &l->cal), PSEQ_OK);
    assert_int_equal(pseq_reader_find(fx->r, PSEQ_KIND_RAW_FRAME, camera, 0, 0, &i), PSEQ_OK);
    assert_int_equal(pseq_reader_load(fx->r, i, &l->raw_p), PSEQ_OK);
    assert_int_equal(pseq_parse_raw_frame(&l->raw_p, &l->raw), PSEQ_OK);
    assert_int_equal(pseq_reader_find(fx->r, PSEQ_KIND_EXPOSURE_STACK, camera, 0, 0, &i), PSEQ_OK);
    assert_int_equal(pseq_reader_load(fx->r, i, &l->stack_p), PSEQ_OK);
    assert_int_equal(pseq_parse_exposure_stack(&l->stack_p, &l->stack), PSEQ_OK);
}

static void unload(fixture_t *fx, loaded_t *l)
{
    pseq_payload_release(fx->r, &l->cal_p);
    pseq_payload_release(fx->r, &l->raw_p);
    pseq_payload_release(fx->r, &l->stack_p);
}

/* True radiance at pixel (x, y) of channel c, or -1 off the usable sphere. */
static double truth(const fixture_t *fx, int c, uint32_t x, uint32_t y)
{
    pseq_sphere_view_t v;
    synth_sphere_view(&fx->opt, &v);
    double d[3], dref[3], dw[3], q[4], pos[3], align[4];
    if (!pseq_sphere_view_direction(&v, x + 0.5, y + 0.5, d))
        return -1;
    synth_alignment(&fx->opt, c, align);
    pseq_quat_rotate(align, d, dref);
    synth_pose(&fx->opt, 0, pos, q);
    pseq_quat_rotate(q, dref, dw);
    return synth_radiance(&fx->opt, c, dw);
}

/* Eq. 3 is within half a DN of every unsaturated pixel's truth. */
static void test_eq3_within_quantization_bound(void **state)
{
    fixture_t *fx = *state;
    double lo = INFINITY, hi = 0, lo5 = INFINITY, hi5 = 0, worst_ratio = 0;
    size_t checked = 0;
    for (int c = 0; c < 3; c++) {
        loaded_t l;
        load(fx, (uint32_t)c + 1, &l);
        pseq_shading_t sh;
        assert_int_equal(pseq_shading_init(&sh, &l.cal), PSEQ_OK);
        char why[256];
        assert_int_equal(pseq_shading_check_frame(&sh, &l.raw, why), PSEQ_OK);
        uint32_t n = l.raw.width;
        float *E = malloc((size_t)n * n * sizeof *E);
        pseq_hdr_stats_t st = { 0 };
        /* Two row ranges, as threads would split the frame. */
        pseq_hdr_eq3_rows(&sh, &l.raw, 0, n / 2, E, &st);
        pseq_hdr_eq3_rows(&sh, &l.raw, n / 2, n, E, &st);
        assert_int_equal(st.pixels, (uint64_t)n * n);
        assert_int_equal(st.bad_exponents, 0);
        size_t stride = pseq_exponent_stride(n, l.raw.exponent_bits);
        for (uint32_t y = 0; y < n; y++)
            for (uint32_t x = 0; x < n; x++) {
                double L = truth(fx, c, x, y);
                if (L < 0)
                    continue;
                size_t i = (size_t)y * n + x;
                unsigned e = pseq_exponent_at(l.raw.exponent + y * stride, x, l.raw.exponent_bits);
                if (l.raw.mantissa[i] >= l.cal.saturation_level) {
                    assert_true(E[i] <= L * 1.0001); /* a lower bound */
                    continue;
                }
                double bound = synth_pixel_bound(&fx->opt, c, x, y, e);
                double err = fabs(E[i] - L);
                double ratio = err / (bound * 1.0001 + 1e-6 * L);
                if (ratio > worst_ratio)
                    worst_ratio = ratio;
                if (ratio > 1)
                    fail_msg("channel %d pixel (%u,%u): E=%g L=%g error %g > bound %g (exponent %u, m %u)", c, x, y,
                             E[i], L, err, bound, e, l.raw.mantissa[i]);
                lo = fmin(lo, L);
                hi = fmax(hi, L);
                if (bound / L <= 0.05) {
                    lo5 = fmin(lo5, L);
                    hi5 = fmax(hi5, L);
                }
                checked++;
            }
        free(E);
        pseq_shading_free(&sh);
        unload(fx, &l);
    }
    printf("# Eq. 3: %zu pixels within the quantization bound (worst %.3f of it); unsaturated radiance spans "
           "%.3g:1 (%.3g..%.3g), %.3g:1 with bound <= 5%%\n",
           checked, worst_ratio, hi / lo, lo, hi, hi5 / lo5);
    assert_true(checked > 30000);
    assert_true(hi / lo >= 1e7);
}

/* Eq. 2 on full stacks picks what the camera's host picked: the same values. */
static void test_eq2_matches_eq3(void **state)
{
    fixture_t *fx = *state;
    for (int c = 0; c < 3; c++) {
        loaded_t l;
        load(fx, (uint32_t)c + 1, &l);
        pseq_shading_t sh;
        assert_int_equal(pseq_shading_init(&sh, &l.cal), PSEQ_OK);
        uint32_t n = l.raw.width;
        float *a = malloc((size_t)n * n * sizeof *a), *b = malloc((size_t)n * n * sizeof *b);
        pseq_hdr_eq3_rows(&sh, &l.raw, 0, n, a, NULL);
        pseq_hdr_eq2_rows(&sh, &l.stack, 0, n, b, NULL);
        for (size_t i = 0; i < (size_t)n * n; i++)
            if (a[i] != b[i])
                fail_msg("channel %d pixel %zu: Eq. 3 %g, Eq. 2 %g", c, i, a[i], b[i]);
        free(a);
        free(b);
        pseq_shading_free(&sh);
        unload(fx, &l);
    }
}

/* Debevec–Malik averages several readouts: a few percent on average above
 * the noise floor (the low readouts' quantization leaks into the mean), and
 * less precise than Eq. 3's best readout. */
static void test_debevec_merge(void **state)
{
    fixture_t *fx = *state;
    double sum_dm = 0, sum_eq3 = 0, worst_dm = 0;
    size_t n_checked = 0;
    for (int c = 0; c < 3; c++) {
        loaded_t l;
        load(fx, (uint32_t)c + 1, &l);
        pseq_shading_t sh;
        assert_int_equal(pseq_shading_init(&sh, &l.cal), PSEQ_OK);
        uint32_t n = l.raw.width;
        float *a = malloc((size_t)n * n * sizeof *a), *b = malloc((size_t)n * n * sizeof *b);
        pseq_hdr_eq3_rows(&sh, &l.raw, 0, n, a, NULL);
        pseq_hdr_debevec_rows(&sh, &l.stack, 0, n, b, NULL);
        for (uint32_t y = 0; y < n; y++)
            for (uint32_t x = 0; x < n; x++) {
                double L = truth(fx, c, x, y);
                size_t i = (size_t)y * n + x;
                if (L < 200 || l.raw.mantissa[i] >= l.cal.saturation_level)
                    continue;
                double e_dm = fabs(b[i] - L) / L, e3 = fabs(a[i] - L) / L;
                if (e_dm > worst_dm)
                    worst_dm = e_dm;
                sum_dm += e_dm;
                sum_eq3 += e3;
                n_checked++;
            }
        free(a);
        free(b);
        pseq_shading_free(&sh);
        unload(fx, &l);
    }
    printf("# mean relative error over %zu pixels: Eq. 3 %.4f%%, Debevec–Malik %.4f%% (worst %.2f%%)\n", n_checked,
           100 * sum_eq3 / n_checked, 100 * sum_dm / n_checked, 100 * worst_dm);
    assert_true(n_checked > 20000);
    assert_true(sum_dm / n_checked < 0.03);
    assert_true(worst_dm < 0.25);
    /* The paper's point: with a calibrated linear sensor the best readout
     * alone beats averaging. */
    assert_true(sum_eq3 < sum_dm);
}

/* Without the dark and flat corrections the bound fails: the correction is
 * what makes Eq. 3 photometric. */
static void test_uncorrected_fails(void **state)
{
    fixture_t *fx = *state;
    loaded_t l;
    load(fx, 2, &l);
    pseq_calibration_t bare = l.cal;
    bare.dark = NULL;
    bare.flat = NULL;
    pseq_shading_t sh;
    assert_int_equal(pseq_shading_init(&sh, &bare), PSEQ_OK);
    uint32_t n = l.raw.width;
    float *E = malloc((size_t)n * n * sizeof *E);
    pseq_hdr_eq3_rows(&sh, &l.raw, 0, n, E, NULL);
    size_t stride = pseq_exponent_stride(n, l.raw.exponent_bits), over = 0, total = 0;
    for (uint32_t y = 0; y < n; y++)
        for (uint32_t x = 0; x < n; x++) {
            double L = truth(fx, 1, x, y);
            size_t i = (size_t)y * n + x;
            if (L < 0 || l.raw.mantissa[i] >= l.cal.saturation_level)
                continue;
            unsigned e = pseq_exponent_at(l.raw.exponent + y * stride, x, l.raw.exponent_bits);
            over += fabs(E[i] - L) > synth_pixel_bound(&fx->opt, 1, x, y, e) * 1.0001;
            total++;
        }
    printf("# without fixed-pattern correction %zu of %zu pixels break the bound\n", over, total);
    assert_true(over > total / 4);
    free(E);
    pseq_shading_free(&sh);
    unload(fx, &l);
}

/* Bad tables and mismatched frames are refused. */
static void test_bad_calibration(void **state)
{
    fixture_t *fx = *state;
    loaded_t l;
    load(fx, 1, &l);
    pseq_shading_t sh;
    pseq_calibration_t bad = l.cal;
    bad.saturation_level = bad.black_level;
    assert_int_equal(pseq_shading_init(&sh, &bad), PSEQ_ERR_INVALID_ARGUMENT);
    bad = l.cal;
    bad.exposure_count = 0;
    assert_int_equal(pseq_shading_init(&sh, &bad), PSEQ_ERR_INVALID_ARGUMENT);
    assert_int_equal(pseq_shading_init(&sh, &l.cal), PSEQ_OK);
    pseq_raw_frame_t f = l.raw;
    f.width += 1;
    char why[256];
    assert_int_equal(pseq_shading_check_frame(&sh, &f, why), PSEQ_ERR_CORRUPT);
    assert_non_null(strstr(why, "97x") ? why : strstr(why, "129x128"));
    pseq_shading_free(&sh);
    unload(fx, &l);
}

static uint64_t lcg(uint64_t *x)
{
    *x = *x * 6364136223846793005ull + 1442695040888963407ull;
    return *x >> 33;
}

/* Every vector path of Eq. 3 (AVX-512 for N <= 8, AVX2, scalar; row tails
 * that are no multiple of 8) gives exactly pseq_shading_correct(m, e)·k(e),
 * the per-pixel definition Eq. 2 also uses, and the same counts: random
 * mantissas (some saturated, some below black), exponents including ones
 * naming no exposure (read as the last), with and without dark and flat. */
static void test_eq3_vector_paths_exact(void **state)
{
    (void)state;
    static const uint32_t counts[] = { 1, 3, 8, 16 };
    static const uint32_t widths[] = { 37, 64, 203 };
    uint64_t seed = 12345;
    for (size_t ci = 0; ci < sizeof counts / sizeof *counts; ci++)
        for (size_t wi = 0; wi < sizeof widths / sizeof *widths; wi++)
            for (int shading = 0; shading < 4; shading++) {
                const uint32_t N = counts[ci], W = widths[wi], H = 5, bits = N > 8 ? 8 : 4;
                const size_t n = (size_t)W * H, stride = pseq_exponent_stride(W, bits);
                pseq_exposure_t ex[16];
                for (uint32_t j = 0; j < N; j++)
                    ex[j] = (pseq_exposure_t){ 1e-3 / (j + 1), 1, 1000.0 * (j + 1) * (j + 1) };
                float *dark = malloc(N * n * sizeof *dark), *flat = malloc(n * sizeof *flat);
                uint8_t *mant = malloc(n), *expo = calloc(stride * H, 1);
                float *got = malloc(n * sizeof *got);
                for (size_t i = 0; i < N * n; i++)
                    dark[i] = (float)(lcg(&seed) % 4000) / 300.0f - 3.0f;
                for (size_t i = 0; i < n; i++) {
                    flat[i] = 0.8f + (float)(lcg(&seed) % 1000) / 2500.0f;
                    mant[i] = (uint8_t)(lcg(&seed) % 256);
                }
                uint32_t emax = bits == 4 ? 15 : N + 3; /* some name no exposure */
                for (uint32_t y = 0; y < H; y++)
                    for (uint32_t x = 0; x < W; x++) {
                        unsigned v = (unsigned)(lcg(&seed) % (emax + 1));
                        uint8_t *b = expo + y * stride + (bits == 8 ? x : x / 2);
                        *b = bits == 8 ? (uint8_t)v : (uint8_t)(*b | v << (x & 1) * 4);
                    }
                pseq_calibration_t cal;
                memset(&cal, 0, sizeof cal);
                cal.width = W, cal.height = H, cal.exposure_count = N, cal.exposures = ex;
                cal.black_level = 6, cal.saturation_level = 250;
                cal.dark = shading & 1 ? dark : NULL;
                cal.flat = shading & 2 ? flat : NULL;
                pseq_shading_t sh;
                assert_int_equal(pseq_shading_init(&sh, &cal), PSEQ_OK);
                pseq_raw_frame_t f;
                memset(&f, 0, sizeof f);
                f.width = W, f.height = H, f.exposure_count = N, f.exponent_bits = bits;
                f.mantissa = mant, f.exponent = expo;
                pseq_hdr_stats_t st;
                memset(&st, 0, sizeof st);
                pseq_hdr_eq3_rows(&sh, &f, 0, H, got, &st);
                uint64_t sat = 0, neg = 0, bad = 0;
                for (uint32_t y = 0; y < H; y++)
                    for (uint32_t x = 0; x < W; x++) {
                        size_t i = (size_t)y * W + x;
                        unsigned e = pseq_exponent_at(expo + y * stride, x, bits);
                        bad += e >= N;
                        e = e >= N ? N - 1 : e;
                        sat += mant[i] >= cal.saturation_level;
                        float raw = mant[i] - sh.black;
                        if (sh.dark_by_pixel)
                            raw -= (float)sh.dark_by_pixel[i * N + e] * (1.0f / PSEQ_DARK_UNITS);
                        if (sh.inv_flat)
                            raw *= sh.inv_flat[i];
                        neg += raw < 0;
                        float want = pseq_shading_correct(&sh, mant[i], e, i) * sh.k[e];
                        if (memcmp(&want, &got[i], sizeof want) != 0)
                            fail_msg("N=%u W=%u shading=%d pixel (%u,%u): %.9g, the definition %.9g", N, W, shading, x,
                                     y, got[i], want);
                    }
                assert_int_equal(st.saturated, sat);
                assert_int_equal(st.below_black, neg);
                assert_int_equal(st.bad_exponents, bad);
                assert_int_equal(st.pixels, n);
                pseq_shading_free(&sh);
                free(dark), free(flat), free(mant), free(expo), free(got);
            }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_eq3_within_quantization_bound),
        cmocka_unit_test(test_eq2_matches_eq3),
        cmocka_unit_test(test_debevec_merge),
        cmocka_unit_test(test_uncorrected_fails),
        cmocka_unit_test(test_bad_calibration),
        cmocka_unit_test(test_eq3_vector_paths_exact),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
