/* test-image.c — bilinear lookups and the area-correct resampler
 * (libformat/image.c; spec/conventions.md §6): border wrapping per mapping,
 * exclusion of unusable pixels, sphere-view images, energy ∫L dω kept
 * within 1% between latlong, octahedral, angular and mirror ball (against
 * the analytic integral), and downsampling of a constant, a smooth field
 * and a pixel checkerboard by large factors. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "geom_test.h"
#include "pseq_image.h"

/* A smooth field with a sharp-ish lobe, and its exact integral over the sphere:
 * ∫1 = 4π, ∫x = ∫yz = 0, ∫z² = 4π/3, ∫e^{κ(d·s−1)} = 2π(1 − e^{−2κ})/κ. */
static const double LOBE_DIR[3] = { 0.48, 0.6, -0.64 };
#define KAPPA 40.0
static double field(const double d[3])
{
    double c = d[0] * LOBE_DIR[0] + d[1] * LOBE_DIR[1] + d[2] * LOBE_DIR[2];
    return 1 + 0.5 * d[0] + 0.3 * d[1] * d[2] + 0.2 * d[2] * d[2] + 8 * exp(KAPPA * (c - 1));
}
static double field_integral(void)
{
    return 4 * PSEQ_PI + 0.2 * 4 * PSEQ_PI / 3 + 8 * 2 * PSEQ_PI * (1 - exp(-2 * KAPPA)) / KAPPA;
}

static float *alloc_image(uint32_t w, uint32_t h, uint32_t c)
{
    float *p = calloc((size_t)w * h * c, sizeof *p);
    assert_non_null(p);
    return p;
}

static pseq_image_t image_of(uint32_t mapping, uint32_t w, uint32_t h, uint32_t c, const float *px)
{
    pseq_image_t img = { mapping, NULL, w, h, c, 0, 0, px, NULL, NULL, NULL };
    return img;
}

/* Fill a mapping image with the texel MEAN of the field (fine quadrature
 * weighted by the Jacobian), channel k scaled by (k+1). */
static void fill_mean(pseq_image_t *img, float *px, int sub)
{
    for (uint32_t y = 0; y < img->height; y++)
        for (uint32_t x = 0; x < img->width; x++) {
            double acc = 0, wsum = 0;
            for (int j = 0; j < sub; j++)
                for (int i = 0; i < sub; i++) {
                    double u = (x + (i + 0.5) / sub) / img->width, v = (y + (j + 0.5) / sub) / img->height;
                    double d[3];
                    if (!pseq_mapping_direction(img->mapping, u, v, d))
                        continue;
                    double jw = pseq_mapping_jacobian(img->mapping, u, v);
                    acc += jw * field(d);
                    wsum += jw;
                }
            for (uint32_t c = 0; c < img->channels; c++)
                px[((size_t)y * img->width + x) * img->channels + c] =
                    wsum > 0 ? (float)((c + 1) * acc / wsum) : 0.0f;
        }
}

/* A new image in `mapping` holding the field's texel means; free *px. */
static pseq_image_t field_image(uint32_t mapping, uint32_t w, uint32_t h, uint32_t c, int sub, float **px)
{
    pseq_image_t img = image_of(mapping, w, h, c, NULL);
    *px = alloc_image(w, h, c);
    fill_mean(&img, *px, sub);
    img.pixels = *px;
    return img;
}

static double energy(const pseq_image_t *img, const float *px, uint32_t channel)
{
    double e = 0;
    for (uint32_t y = 0; y < img->height; y++)
        for (uint32_t x = 0; x < img->width; x++)
            e += px[((size_t)y * img->width + x) * img->channels + channel] *
                 pseq_mapping_texel_solid_angle(img->mapping, img->width, img->height, x, y);
    return e;
}

/* ---- lookups ---- */

static void test_lookup_wrapping(void **state)
{
    (void)state;
    const uint32_t W = 8, H = 4;
    float px[W * H];
    for (uint32_t i = 0; i < W * H; i++)
        px[i] = (float)i;
    float out;
    /* latlong: u wraps (the seam blends the first and last columns), v clamps */
    pseq_image_t ll = image_of(PSEQ_MAP_LATLONG, W, H, 1, px);
    assert_int_equal(pseq_image_lookup_uv(&ll, 0.0, 1.5 / H, &out), 1);
    assert_float_equal(out, 0.5f * (px[W * 1 + 0] + px[W * 1 + W - 1]), 1e-6);
    /* at the pole: row 0 here and half a turn round, the meridian's continuation */
    assert_int_equal(pseq_image_lookup_uv(&ll, 0.5 / W, 0.0, &out), 1);
    assert_float_equal(out, 0.5f * (px[0] + px[W / 2]), 1e-6);
    double dir[3] = { 0, 0, 1 }; /* +z: the centre, between columns 3 and 4 */
    pseq_image_lookup(&ll, dir, &out);
    assert_float_equal(out, 0.25f * (px[W + 3] + px[W + 4] + px[2 * W + 3] + px[2 * W + 4]), 1e-5);
    /* latlong, OpenEXR pixel centres: u = x/(W−1); the seam column is shared */
    ll.flags = PSEQ_IMAGE_SAMPLE_BORDER;
    assert_int_equal(pseq_image_lookup_uv(&ll, 3.0 / (W - 1), 2.0 / (H - 1), &out), 1);
    assert_float_equal(out, px[2 * W + 3], 1e-6);
    assert_int_equal(pseq_image_lookup_uv(&ll, 1.0, 1.0, &out), 1);
    assert_float_equal(out, px[(H - 1) * W + W - 1], 1e-6);
    /* octahedral: across the left edge, (u, v) meets (−u, 1 − v) */
    pseq_image_t oct = image_of(PSEQ_MAP_OCTAHEDRAL, W, W, 1, NULL);
    float po[W * W];
    for (uint32_t i = 0; i < W * W; i++)
        po[i] = (float)(i * i % 17);
    oct.pixels = po;
    for (uint32_t y = 0; y < W; y++) {
        assert_int_equal(pseq_image_lookup_uv(&oct, 0.0, (y + 0.5) / W, &out), 1);
        assert_float_equal(out, 0.5f * (po[y * W] + po[(W - 1 - y) * W]), 1e-5);
        assert_int_equal(pseq_image_lookup_uv(&oct, (y + 0.5) / W, 1.0, &out), 1);
        assert_float_equal(out, 0.5f * (po[(W - 1) * W + y] + po[(W - 1) * W + (W - 1 - y)]), 1e-5);
    }
    /* a corner: all four corners of the square are −z, and meet there */
    assert_int_equal(pseq_image_lookup_uv(&oct, 0.0, 0.0, &out), 1);
    assert_float_equal(out, 0.25f * (po[0] + po[W - 1] + po[(W - 1) * W] + po[W * W - 1]), 1e-5);
}

/* Lookups of a field sampled at pixel centres reproduce the field to
 * second order — also across the latlong seam and poles, where a wrong wrap
 * would leave a first-order error. The octahedral map is only piecewise
 * smooth (kinks along its axes and edges, where the octahedron folds), so
 * bilinear there is first order with a small constant. */
static void test_lookup_accuracy(void **state)
{
    (void)state;
    const uint32_t maps[4] = { PSEQ_MAP_LATLONG, PSEQ_MAP_OCTAHEDRAL, PSEQ_MAP_ANGULAR, PSEQ_MAP_MIRROR_BALL };
    const uint32_t sizes[4][2] = { { 256, 128 }, { 128, 128 }, { 160, 160 }, { 160, 160 } };
    for (int m = 0; m < 4; m++) {
        uint32_t W = sizes[m][0], H = sizes[m][1];
        float *px = alloc_image(W, H, 1);
        for (uint32_t y = 0; y < H; y++)
            for (uint32_t x = 0; x < W; x++) {
                double d[3], u = (x + 0.5) / W, v = (y + 0.5) / H;
                if (!pseq_mapping_direction(maps[m], u, v, d) &&
                    pseq_mapping_texel_solid_angle(maps[m], W, H, x, y) > 0) {
                    /* a pixel cut by the rim, centre outside: the value at the rim */
                    double a = 2 * u - 1, b = 1 - 2 * v, r = hypot(a, b) / (1 - 1e-12);
                    pseq_mapping_direction(maps[m], 0.5 * (a / r + 1), 0.5 * (1 - b / r), d);
                } else if (!pseq_mapping_direction(maps[m], u, v, d)) {
                    px[y * W + x] = 1e6f; /* wholly outside: no lookup may use it */
                    continue;
                }
                px[y * W + x] = (float)(1 + 0.5 * d[0] + 0.3 * d[1] * d[2] + 0.2 * d[2] * d[2]);
            }
        pseq_image_t img = image_of(maps[m], W, H, 1, px);
        uint64_t seed = 5;
        double worst = 0;
        for (int k = 0; k < 50000; k++) {
            double d[3];
            gt_direction(&seed, d);
            if (maps[m] >= PSEQ_MAP_ANGULAR && d[2] < -0.9)
                continue; /* the disc maps' rim: tested separately */
            float out;
            assert_int_equal(pseq_image_lookup(&img, d, &out), 1);
            double want = 1 + 0.5 * d[0] + 0.3 * d[1] * d[2] + 0.2 * d[2] * d[2];
            worst = fmax(worst, fabs(out - want));
        }
        print_message("%-11s %ux%u lookups: max error %.2g\n", pseq_mapping_name(maps[m]), W, H, worst);
        /* (the mirror ball compresses θ towards its rim: dθ/dρ = 2/√(1−ρ²)) */
        const double tol[4] = { 5e-4, 1e-2, 1e-3, 5e-3 };
        assert_true(worst < tol[m]);
        /* no lookup anywhere reaches the excluded corners */
        for (int k = 0; k < 20000; k++) {
            double d[3];
            float out;
            gt_direction(&seed, d);
            pseq_image_lookup(&img, d, &out);
            assert_true(out < 10);
        }
        free(px);
    }
}

/* The lookup's own positions (a polynomial atan, spec/conventions.md §6)
 * against the exact pseq_mapping_position: on an image of random values the
 * two lookups differ by at most the image's slope times the position error. */
static void test_lookup_fast_positions(void **state)
{
    (void)state;
    const uint32_t maps[2] = { PSEQ_MAP_LATLONG, PSEQ_MAP_OCTAHEDRAL };
    const uint32_t W = 4096, H[2] = { 2048, 4096 };
    uint64_t seed = 99;
    for (int m = 0; m < 2; m++) {
        float *px = alloc_image(W, H[m], 1);
        for (size_t i = 0; i < (size_t)W * H[m]; i++)
            px[i] = (float)gt_uniform(&seed);
        pseq_image_t img = image_of(maps[m], W, H[m], 1, px);
        double worst = 0;
        for (int k = 0; k < 200000; k++) {
            double d[3], u, v;
            gt_direction(&seed, d);
            double scale = k % 3 == 0 ? 1e-3 : (k % 3 == 1 ? 1.0 : 1e5); /* not unit length */
            d[0] *= scale, d[1] *= scale, d[2] *= scale;
            float a, b;
            pseq_mapping_position(maps[m], d, &u, &v);
            assert_int_equal(pseq_image_lookup(&img, d, &a), 1);
            assert_int_equal(pseq_image_lookup_uv(&img, u, v, &b), 1);
            worst = fmax(worst, fabs(a - b));
        }
        print_message("%-11s 4096 wide: direction lookup vs exact position within %.2g\n",
                      pseq_mapping_name(maps[m]), worst);
        assert_true(worst < 1e-4); /* 1e-4 of a pixel's step at most */
        /* hostile directions: zero, infinite, NaN look along +z (or give zeros) */
        double bad[3][3] = { { 0, 0, 0 }, { INFINITY, 1, 0 }, { NAN, 0, 1 } };
        for (int k = 0; k < 3; k++) {
            float a = -1;
            pseq_image_lookup(&img, bad[k], &a);
            assert_true(a >= 0 && a <= 1);
        }
        float a = -1;
        assert_int_equal(pseq_image_lookup_uv(&img, 1e300, -1e300, &a), 1);
        assert_int_equal(pseq_image_lookup_uv(&img, NAN, 0.5, &a), 0);
        free(px);
    }
}

static int odd_columns_invalid(void *ctx, uint32_t x, uint32_t y)
{
    (void)ctx, (void)y;
    return (x & 1) == 0;
}

static void test_lookup_exclusion(void **state)
{
    (void)state;
    const uint32_t W = 32, H = 16;
    float px[W * H];
    uint8_t mask[W * H];
    for (uint32_t i = 0; i < W * H; i++) {
        mask[i] = (i % 5) != 0;
        px[i] = mask[i] ? 3.0f : 1e6f;
    }
    pseq_image_t img = image_of(PSEQ_MAP_LATLONG, W, H, 1, px);
    img.mask = mask;
    uint64_t seed = 9;
    for (int k = 0; k < 5000; k++) {
        double d[3];
        float out;
        gt_direction(&seed, d);
        if (pseq_image_lookup(&img, d, &out))
            assert_float_equal(out, 3.0f, 1e-5);
    }
    /* a callback: the same with odd columns */
    for (uint32_t i = 0; i < W * H; i++)
        px[i] = (i % W) & 1 ? 1e6f : 2.0f;
    img.mask = NULL;
    img.valid = odd_columns_invalid;
    for (int k = 0; k < 5000; k++) {
        double d[3];
        float out;
        gt_direction(&seed, d);
        assert_int_equal(pseq_image_lookup(&img, d, &out), 1); /* an even column is always a tap */
        assert_float_equal(out, 2.0f, 1e-5);
    }
    /* nothing usable: 0 and zeros */
    memset(mask, 0, sizeof mask);
    img.valid = NULL;
    img.mask = mask;
    float out3[3] = { 9, 9, 9 };
    pseq_image_t img3 = image_of(PSEQ_MAP_OCTAHEDRAL, 4, 4, 3, px);
    img3.mask = mask;
    double d[3] = { 0.2, 0.3, 0.4 };
    assert_int_equal(pseq_image_lookup(&img3, d, out3), 0);
    assert_true(out3[0] == 0 && out3[1] == 0 && out3[2] == 0);
}

/* A camera image of the sphere: pixels inside the usable disc hold the field
 * of their direction, the rest garbage; lookups reproduce the field. */
static void test_lookup_sphere_view(void **state)
{
    (void)state;
    const uint32_t viewings[2] = { PSEQ_VIEW_ORTHOGRAPHIC, PSEQ_VIEW_PERSPECTIVE };
    for (int k = 0; k < 2; k++) {
        pseq_sphere_view_t v = { { 100.5, 98.0 }, 95.0, 0.025, viewings[k], 0.25, 0.03 };
        const uint32_t W = 200, H = 196;
        float *px = alloc_image(W, H, 1);
        for (uint32_t y = 0; y < H; y++)
            for (uint32_t x = 0; x < W; x++) {
                double d[3];
                px[y * W + x] = pseq_sphere_view_direction(&v, x + 0.5, y + 0.5, d)
                                    ? (float)(1 + 0.5 * d[0] + 0.3 * d[1] * d[2])
                                    : -1e6f;
            }
        pseq_image_t img = image_of(0, W, H, 1, px);
        img.view = &v;
        uint64_t seed = 3;
        double worst = 0;
        int seen = 0;
        for (int n = 0; n < 20000; n++) {
            double d[3];
            float out;
            gt_direction(&seed, d);
            double th = acos(d[2]);
            if (!pseq_image_lookup(&img, d, &out)) {
                /* only the rim band and the blind cone are unusable */
                assert_true(th > pseq_sphere_view_theta(&v, 0.96));
                continue;
            }
            seen++;
            if (th > pseq_sphere_view_theta(&v, 0.9))
                continue; /* the compressed band near the rim: coarse there */
            worst = fmax(worst, fabs(out - (1 + 0.5 * d[0] + 0.3 * d[1] * d[2])));
        }
        print_message("sphere view %u: %d of 20000 directions usable, max error %.2g\n", viewings[k],
                      seen, worst);
        assert_true(worst < 2e-3);
        assert_true(seen > 15000);
        free(px);
    }
}

/* ---- the resampler ---- */

static void test_resample_energy(void **state)
{
    (void)state;
    const double truth = field_integral();
    float *sp;
    pseq_image_t src = field_image(PSEQ_MAP_LATLONG, 512, 256, 3, 4, &sp);
    double e_src = energy(&src, sp, 0);
    print_message("analytic ∫L dω = %.6f; latlong 512×256 source %.6f\n", truth, e_src);
    assert_true(fabs(e_src - truth) / truth < 1e-3);

    /* latlong → octahedral → mirror ball → angular → latlong, and back the
     * other way round (latlong → mirror ball → octahedral → latlong): each
     * step within 1% of the source's energy */
    const uint32_t chain[7][3] = { { PSEQ_MAP_OCTAHEDRAL, 192, 192 }, { PSEQ_MAP_MIRROR_BALL, 256, 256 },
                                   { PSEQ_MAP_ANGULAR, 256, 256 },    { PSEQ_MAP_LATLONG, 256, 128 },
                                   { PSEQ_MAP_MIRROR_BALL, 200, 200 }, { PSEQ_MAP_OCTAHEDRAL, 128, 128 },
                                   { PSEQ_MAP_LATLONG, 512, 256 } };
    pseq_image_t prev = src;
    float *prev_px = sp;
    for (int k = 0; k < 7; k++) {
        pseq_image_t dst = image_of(chain[k][0], chain[k][1], chain[k][2], 3, NULL);
        float *dp = alloc_image(dst.width, dst.height, 3);
        assert_int_equal(pseq_image_resample(&prev, &dst, dp, NULL, NULL), PSEQ_OK);
        double e = energy(&dst, dp, 0), e2 = energy(&dst, dp, 2);
        print_message("  → %-11s %ux%u: ∫L dω = %.6f (%+.3f%% of the source, %+.3f%% of analytic)\n",
                      pseq_mapping_name(dst.mapping), dst.width, dst.height, e,
                      100 * (e - e_src) / e_src, 100 * (e - truth) / truth);
        assert_true(fabs(e - e_src) / e_src < 0.01);
        assert_true(fabs(e2 - 3 * e) / e < 1e-5); /* channels are independent */
        if (prev_px != sp)
            free(prev_px);
        prev = dst;
        prev.pixels = dp;
        prev_px = dp;
    }
    free(prev_px);
    free(sp);
}

static void test_resample_constant(void **state)
{
    (void)state;
    const uint32_t W = 1024, H = 512;
    float *sp = alloc_image(W, H, 1);
    for (size_t i = 0; i < (size_t)W * H; i++)
        sp[i] = 2.5f;
    pseq_image_t src = image_of(PSEQ_MAP_LATLONG, W, H, 1, sp);
    const uint32_t dsts[5][3] = { { PSEQ_MAP_OCTAHEDRAL, 8, 8 }, { PSEQ_MAP_LATLONG, 16, 8 },
                                  { PSEQ_MAP_MIRROR_BALL, 16, 16 }, { PSEQ_MAP_ANGULAR, 16, 16 },
                                  { PSEQ_MAP_LATLONG, 3, 1 } };
    for (int k = 0; k < 5; k++) {
        pseq_image_t dst = image_of(dsts[k][0], dsts[k][1], dsts[k][2], 1, NULL);
        float dp[256], cov[256];
        assert_int_equal(pseq_image_resample(&src, &dst, dp, cov, NULL), PSEQ_OK);
        for (uint32_t i = 0; i < dst.width * dst.height; i++) {
            double om = pseq_mapping_texel_solid_angle(dst.mapping, dst.width, dst.height, i % dst.width,
                                                       i / dst.width);
            if (om == 0) {
                assert_true(dp[i] == 0 && cov[i] == 0);
                continue;
            }
            assert_float_equal(dp[i], 2.5f, 1e-5);
            assert_float_equal(cov[i], 1.0f, 1e-6);
        }
    }
    free(sp);
}

/* Large downsampling: per-texel means of a smooth field, and a pixel-level
 * checkerboard that must average out (no aliasing). */
static void test_resample_downsample(void **state)
{
    (void)state;
    float *sp;
    pseq_image_t src = field_image(PSEQ_MAP_LATLONG, 1024, 512, 1, 2, &sp);
    const uint32_t dsts[3][3] = { { PSEQ_MAP_OCTAHEDRAL, 16, 16 }, { PSEQ_MAP_LATLONG, 16, 8 },
                                  { PSEQ_MAP_MIRROR_BALL, 24, 24 } };
    for (int k = 0; k < 3; k++) {
        pseq_image_t dst = image_of(dsts[k][0], dsts[k][1], dsts[k][2], 1, NULL);
        float dp[576], want[576];
        assert_int_equal(pseq_image_resample(&src, &dst, dp, NULL, NULL), PSEQ_OK);
        fill_mean(&dst, want, 64);
        double worst = 0;
        for (uint32_t i = 0; i < dst.width * dst.height; i++)
            if (want[i] > 0)
                worst = fmax(worst, fabs(dp[i] - want[i]) / want[i]);
        print_message("latlong 1024×512 → %-11s %ux%u: texel means within %.3g%%\n",
                      pseq_mapping_name(dst.mapping), dst.width, dst.height, 100 * worst);
        assert_true(worst < 0.01);
    }
    /* checkerboard 0/2 by pixel, 1024×512 → octahedral 8×8 */
    for (uint32_t y = 0; y < 512; y++)
        for (uint32_t x = 0; x < 1024; x++)
            sp[y * 1024 + x] = ((x ^ y) & 1) ? 2.0f : 0.0f;
    pseq_image_t dst = image_of(PSEQ_MAP_OCTAHEDRAL, 8, 8, 1, NULL);
    float dp[64];
    assert_int_equal(pseq_image_resample(&src, &dst, dp, NULL, NULL), PSEQ_OK);
    double worst = 0;
    for (int i = 0; i < 64; i++)
        worst = fmax(worst, fabs(dp[i] - 1.0));
    print_message("pixel checkerboard 1024×512 → octahedral 8×8: within %.3g of its mean 1\n", worst);
    assert_true(worst < 0.02);
    free(sp);
}

/* Rotation, row ranges, OpenEXR pixel centres, destination masks. */
static void test_resample_options(void **state)
{
    (void)state;
    float *sp;
    pseq_image_t src = field_image(PSEQ_MAP_OCTAHEDRAL, 256, 256, 1, 2, &sp);
    /* a destination in a frame rotated 30° about x: d_src = q·d_dst */
    double axis[3] = { 1, 0, 0 }, q[4];
    pseq_quat_from_axis_angle(axis, PSEQ_PI / 6, q);
    pseq_resample_options_t opt = PSEQ_RESAMPLE_OPTIONS_INIT;
    opt.rotation = q;
    pseq_image_t dst = image_of(PSEQ_MAP_LATLONG, 64, 32, 1, NULL);
    float a[64 * 32], b[64 * 32];
    assert_int_equal(pseq_image_resample(&src, &dst, a, NULL, &opt), PSEQ_OK);
    double worst = 0;
    for (uint32_t y = 4; y < 28; y++)
        for (uint32_t x = 0; x < 64; x++) {
            double d[3], ds[3];
            pseq_mapping_direction(PSEQ_MAP_LATLONG, (x + 0.5) / 64, (y + 0.5) / 32, d);
            pseq_quat_rotate(q, d, ds);
            double f = field(ds);
            worst = fmax(worst, fabs(a[y * 64 + x] - f) / f);
        }
    assert_true(worst < 0.03); /* texel mean vs centre value of a smooth field */
    /* two row ranges give the same as one call */
    opt.row_begin = 0, opt.row_end = 13;
    assert_int_equal(pseq_image_resample(&src, &dst, b, NULL, &opt), PSEQ_OK);
    opt.row_begin = 13, opt.row_end = 32;
    assert_int_equal(pseq_image_resample(&src, &dst, b, NULL, &opt), PSEQ_OK);
    assert_memory_equal(a, b, sizeof a);
    /* OpenEXR-centred latlong destination: pixel (x, y) ≈ field at
     * LatLongMap's direction for (x, y); the seam columns agree */
    pseq_image_t exr = image_of(PSEQ_MAP_LATLONG, 65, 33, 1, NULL);
    exr.flags = PSEQ_IMAGE_SAMPLE_BORDER;
    float e[65 * 33];
    assert_int_equal(pseq_image_resample(&src, &exr, e, NULL, NULL), PSEQ_OK);
    worst = 0;
    for (uint32_t y = 1; y < 32; y++) {
        assert_float_equal(e[y * 65], e[y * 65 + 64], 1e-6 * e[y * 65]);
        for (uint32_t x = 0; x < 65; x++) {
            double u, v, d[3];
            pseq_latlong_openexr_uv(65, 33, x, y, &u, &v);
            pseq_mapping_direction(PSEQ_MAP_LATLONG, u, v, d);
            worst = fmax(worst, fabs(e[y * 65 + x] - field(d)) / field(d));
        }
    }
    assert_true(worst < 0.03);
    /* destination mask: excluded texels stay untouched, the rest as without it */
    uint8_t mask[64 * 32];
    assert_int_equal(pseq_image_resample(&src, &dst, a, NULL, NULL), PSEQ_OK);
    for (int i = 0; i < 64 * 32; i++) {
        mask[i] = i % 3 != 0;
        b[i] = -7;
    }
    dst.mask = mask;
    assert_int_equal(pseq_image_resample(&src, &dst, b, NULL, NULL), PSEQ_OK);
    for (int i = 0; i < 64 * 32; i++)
        assert_true(mask[i] ? b[i] == a[i] : b[i] == -7);
    /* bad arguments */
    pseq_image_t bad = dst;
    bad.channels = 2;
    assert_int_equal(pseq_image_resample(&src, &bad, b, NULL, NULL), PSEQ_ERR_INVALID_ARGUMENT);
    opt.row_begin = 5, opt.row_end = 40;
    assert_int_equal(pseq_image_resample(&src, &dst, b, NULL, &opt), PSEQ_ERR_INVALID_ARGUMENT);
    opt.size = 3;
    assert_int_equal(pseq_image_resample(&src, &dst, b, NULL, &opt), PSEQ_ERR_INVALID_ARGUMENT);
    free(sp);
}

/* A perspective camera image into latlong: coverage marks the blind cone,
 * and energy over the seen part matches the field's. */
static void test_resample_from_view(void **state)
{
    (void)state;
    pseq_sphere_view_t v = { { 128.0, 128.0 }, 120.0, 0.025, PSEQ_VIEW_PERSPECTIVE, 0.1, 0.02 };
    const uint32_t W = 256, H = 256;
    float *cam = alloc_image(W, H, 1);
    for (uint32_t y = 0; y < H; y++)
        for (uint32_t x = 0; x < W; x++) {
            double d[3];
            cam[y * W + x] = pseq_sphere_view_direction(&v, x + 0.5, y + 0.5, d) ? (float)field(d) : 1e6f;
        }
    pseq_image_t src = image_of(0, W, H, 1, cam);
    src.view = &v;
    pseq_image_t dst = image_of(PSEQ_MAP_LATLONG, 128, 64, 1, NULL);
    float out[128 * 64], cov[128 * 64];
    assert_int_equal(pseq_image_resample(&src, &dst, out, cov, NULL), PSEQ_OK);
    double th_max = pseq_sphere_view_theta(&v, 1 - v.rim_exclude);
    double worst = 0;
    for (uint32_t y = 0; y < 64; y++)
        for (uint32_t x = 0; x < 128; x++) {
            double d[3];
            pseq_mapping_direction(PSEQ_MAP_LATLONG, (x + 0.5) / 128, (y + 0.5) / 64, d);
            double th = acos(d[2]);
            if (th < th_max - 0.1) {
                assert_float_equal(cov[y * 128 + x], 1.0f, 1e-6);
                if (th < th_max - 0.5)
                    worst = fmax(worst, fabs(out[y * 128 + x] - field(d)) / field(d));
            } else if (th > th_max + 0.1) {
                assert_true(cov[y * 128 + x] == 0 && out[y * 128 + x] == 0);
            }
            assert_true(out[y * 128 + x] < 100);
        }
    print_message("perspective camera image → latlong: within %.3g of the field\n", worst);
    assert_true(worst < 0.05);
    free(cam);
}

/* An environment into a camera image (what a simulator renders): pixels
 * hold the mean over their solid angle, the rim band and background get
 * coverage 0, and the image's energy is the field's over the usable cone. */
static void test_resample_to_view(void **state)
{
    (void)state;
    float *sp;
    pseq_image_t src = field_image(PSEQ_MAP_LATLONG, 512, 256, 1, 4, &sp);
    const uint32_t viewings[2] = { PSEQ_VIEW_ORTHOGRAPHIC, PSEQ_VIEW_PERSPECTIVE };
    for (int k = 0; k < 2; k++) {
        pseq_sphere_view_t v = { { 96.0, 95.5 }, 90.0, 0.025, viewings[k], 0.2, 0.03 };
        pseq_image_t dst = image_of(0, 192, 192, 1, NULL);
        dst.view = &v;
        float *out = alloc_image(192, 192, 1), *cov = alloc_image(192, 192, 1);
        assert_int_equal(pseq_image_resample(&src, &dst, out, cov, NULL), PSEQ_OK);
        double worst = 0, e = 0, e_truth = 0;
        for (uint32_t y = 0; y < 192; y++)
            for (uint32_t x = 0; x < 192; x++) {
                double d[3], om = pseq_sphere_view_pixel_solid_angle(&v, x, y);
                e += out[y * 192 + x] * om;
                if (om == 0) {
                    assert_true(cov[y * 192 + x] == 0 && out[y * 192 + x] == 0);
                    continue;
                }
                assert_float_equal(cov[y * 192 + x], 1.0f, 1e-6);
                double a = (x + 0.5 - v.center_px[0]) / v.radius_px, b = (v.center_px[1] - y - 0.5) / v.radius_px;
                if (a * a + b * b < 0.8 && pseq_sphere_view_direction(&v, x + 0.5, y + 0.5, d))
                    worst = fmax(worst, fabs(out[y * 192 + x] - field(d)) / field(d));
            }
        /* the field's integral over the usable cone, by fine quadrature in θ, ψ */
        double th_max = pseq_sphere_view_theta(&v, 1 - v.rim_exclude);
        const int nt = 800, np = 800;
        for (int i = 0; i < nt; i++)
            for (int j = 0; j < np; j++) {
                double th = th_max * (i + 0.5) / nt, ps = 2 * PSEQ_PI * (j + 0.5) / np;
                double d[3] = { sin(th) * cos(ps), sin(th) * sin(ps), cos(th) };
                e_truth += field(d) * sin(th) * (th_max / nt) * (2 * PSEQ_PI / np);
            }
        print_message("latlong → sphere view %u: pixels within %.3g of the field, energy %+.3f%%\n",
                      viewings[k], worst, 100 * (e - e_truth) / e_truth);
        assert_true(worst < 0.02);
        assert_true(fabs(e - e_truth) / e_truth < 0.01);
        free(out), free(cov);
    }
    free(sp);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_lookup_wrapping),    cmocka_unit_test(test_lookup_accuracy),
        cmocka_unit_test(test_lookup_exclusion),   cmocka_unit_test(test_lookup_sphere_view),
        cmocka_unit_test(test_lookup_fast_positions),
        cmocka_unit_test(test_resample_energy),    cmocka_unit_test(test_resample_constant),
        cmocka_unit_test(test_resample_downsample), cmocka_unit_test(test_resample_options),
        cmocka_unit_test(test_resample_from_view), cmocka_unit_test(test_resample_to_view),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
