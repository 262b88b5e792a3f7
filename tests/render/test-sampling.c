/* test-sampling.c — the densities MIS relies on (spec/environment1d.md §7,
 * spec/scene.md §4, §7): every sampling routine's reported pdf matches what
 * it draws and integrates to one; BSDFs conserve energy and their sample
 * weights equal f·cos/pdf. Quadrature over a fine latitude–longitude grid is
 * the reference; Monte Carlo checks use 4-sigma bounds and fixed seeds. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "render/bsdf.h"
#include "render/dist2d.h"
#include "render/pseq_light.h"
#include "libformat/util/vecmath.h"
#include "synth.h"

/* ∫ g(d) dω over the sphere by the midpoint rule on n × 2n cells. */
static double integrate_sphere(double (*g)(void *ctx, const double d[3]), void *ctx, int n)
{
    double sum = 0;
    for (int j = 0; j < n; j++) {
        double t0 = PSEQ_PI * j / n, t1 = PSEQ_PI * (j + 1) / n, tm = 0.5 * (t0 + t1);
        double omega = (cos(t0) - cos(t1)) * (PSEQ_PI / n);
        for (int i = 0; i < 2 * n; i++) {
            double p = PSEQ_PI * (i + 0.5) / n;
            double d[3] = { sin(tm) * cos(p), cos(tm), sin(tm) * sin(p) };
            sum += g(ctx, d) * omega;
        }
    }
    return sum;
}

static void test_dist2d(void **state)
{
    (void)state;
    enum { NU = 7, NV = 5 };
    double w[NU * NV];
    uint64_t seed = 3;
    for (int i = 0; i < NU * NV; i++)
        w[i] = (i % 6 == 0) ? 0 : synth_uniform(&seed) * (i % 4 == 0 ? 50 : 1);
    float cond[NU * NV], marg[NV];
    double total = dist2d_build(NU, NV, w, cond, marg);
    assert_true(total > 0);
    dist2d_t d = { NU, NV, marg, cond };
    double sum = 0;
    for (uint32_t j = 0; j < NV; j++)
        for (uint32_t i = 0; i < NU; i++) {
            double p = dist2d_prob(&d, i, j);
            sum += p;
            assert_true(fabs(p - w[j * NU + i] / total) < 1e-6);
        }
    assert_true(fabs(sum - 1) < 1e-9);
    long hist[NU * NV] = { 0 };
    int n = 400000;
    for (int k = 0; k < n; k++) {
        uint32_t i, j;
        double fu, fv;
        double p = dist2d_sample(&d, synth_uniform(&seed), synth_uniform(&seed), &i, &j, &fu, &fv);
        assert_true(p == dist2d_prob(&d, i, j));
        assert_true(fu >= 0 && fu < 1 && fv >= 0 && fv < 1);
        hist[j * NU + i]++;
    }
    for (int c = 0; c < NU * NV; c++) {
        double p = w[c] / total, expect = n * p, sigma = sqrt(n * p * (1 - p));
        if (w[c] == 0)
            assert_int_equal(hist[c], 0);
        else
            assert_true(fabs(hist[c] - expect) < 4 * sigma + 1);
    }
    /* all zero: uniform */
    memset(w, 0, sizeof w);
    assert_true(dist2d_build(NU, NV, w, cond, marg) == 0);
    assert_true(fabs(dist2d_prob(&d, 3, 2) - 1.0 / (NU * NV)) < 1e-6);
}

/* A light whose bright lobe moves with P's z (as a near source's parallax). */
static void lobe_radiance(const void *ctx, const double P[3], const double d[3], float rgb[3])
{
    (void)ctx;
    double c[3] = { sin(P[2] * 0.5), 0.3, cos(P[2] * 0.5) };
    pseq_normalize3(c);
    double x = pseq_dot3(c, d);
    float v = (float)(0.2 + 40 * exp((x - 1) * 60));
    rgb[0] = v;
    rgb[1] = 0.8f * v;
    rgb[2] = 0.5f * v;
}

typedef struct pdf_ctx {
    const pseq_dir_tables_t *t;
    const pseq_light_t *l;
    const pseq_rect_emitter_t *e;
    double P[3];
} pdf_ctx_t;

static double tables_pdf(void *ctx, const double d[3])
{
    pdf_ctx_t *c = ctx;
    return pseq_dir_tables_pdf(c->t, c->P, d);
}

static double light_pdf(void *ctx, const double d[3])
{
    pdf_ctx_t *c = ctx;
    return pseq_light_pdf(c->l, c->P, d);
}

static double lobe_lum(void *ctx, const double d[3])
{
    pdf_ctx_t *c = ctx;
    float rgb[3];
    lobe_radiance(NULL, c->P, d, rgb);
    return rgb[0];
}

static void test_dir_tables(void **state)
{
    (void)state;
    pseq_dir_tables_options_t o = PSEQ_DIR_TABLES_OPTIONS;
    o.z_first = -0.5;
    o.z_last = 0.5;
    o.count = 9;
    o.nu = 64;
    o.nv = 32;
    o.global_weight = 0.1;
    o.threads = 2;
    pseq_dir_tables_t *t = NULL;
    assert_int_equal(pseq_dir_tables_build(&t, &o, lobe_radiance, NULL), PSEQ_OK);
    uint64_t seed = 11;
    double zs[3] = { -0.7, 0.13, 0.5 }; /* beyond the end, between tables, on one */
    for (int k = 0; k < 3; k++) {
        pdf_ctx_t c = { t, NULL, NULL, { 0.05, -0.02, zs[k] } };
        /* 800 rows: the 32 cell rows' edges fall on quadrature strip edges,
         * so the midpoint rule is exact for the piecewise-constant density;
         * at 400 the midpoints lay on cell edges and the figure turned on
         * which side rounding put them (±3e-3) */
        double norm = integrate_sphere(tables_pdf, &c, 800);
        printf("tables at z %.2f: integral of pdf %.6f\n", zs[k], norm);
        assert_true(fabs(norm - 1) < 2e-3);
        /* E[L/pdf] = ∫L dω, and the density follows the lobe (low variance) */
        double truth = integrate_sphere(lobe_lum, &c, 800), s = 0, s2 = 0;
        int n = 100000;
        for (int i = 0; i < n; i++) {
            double u[3] = { synth_uniform(&seed), synth_uniform(&seed), synth_uniform(&seed) }, d[3], pdf;
            pseq_dir_tables_sample(t, c.P, u, d, &pdf);
            assert_true(fabs(pseq_length3(d) - 1) < 1e-9);
            assert_true(fabs(pdf - pseq_dir_tables_pdf(t, c.P, d)) <= 1e-9 * pdf);
            double x = lobe_lum(&c, d) / pdf;
            s += x;
            s2 += x * x;
        }
        double mean = s / n, sd = sqrt((s2 / n - mean * mean) / n);
        printf("  E[L/pdf] %.5f ± %.5f, quadrature %.5f, relative sd per sample %.3f\n", mean, sd, truth,
               sd * sqrt(n) / mean);
        assert_true(fabs(mean - truth) < 4 * sd + 1e-3 * truth);
        if (zs[k] >= o.z_first) /* beyond the ends the lobe has moved on: only unbiased */
            assert_true(sd * sqrt(n) / mean < 0.5); /* uniform sampling gives ≈ 7 */
    }
    pseq_dir_tables_free(&t);
}

static double constant_one(void *ctx, const double d[3])
{
    (void)ctx;
    (void)d;
    return 1;
}

static void flat_radiance(const void *ctx, const double P[3], const double d[3], float rgb[3])
{
    (void)ctx;
    (void)P;
    (void)d;
    rgb[0] = rgb[1] = rgb[2] = 1;
}

static void test_emitters(void **state)
{
    (void)state;
    pseq_rect_emitter_t e = { { 0, 1, 0 }, { 0.05, 0, 0 }, { 0, 0, 0.02 }, { 0, -1, 0 }, { 100, 100, 100 } };
    pseq_light_t l = { .radiance = flat_radiance, .ctx = NULL, .tables = NULL, .emitters = &e, .emitter_count = 1, .emitter_share = 1.0 };
    pdf_ctx_t c = { NULL, &l, &e, { 0.1, 0, 0.05 } };
    /* ∫ pdf = 1 needs a grid fine enough for a ≈ 0.004 sr target */
    double norm = integrate_sphere(light_pdf, &c, 3000);
    printf("rectangle emitter: integral of pdf %.5f\n", norm);
    assert_true(fabs(norm - 1) < 5e-3);
    uint64_t seed = 5;
    double s = 0;
    int n = 200000;
    for (int i = 0; i < n; i++) {
        double u[3] = { synth_uniform(&seed), synth_uniform(&seed), synth_uniform(&seed) }, d[3], pdf;
        assert_int_equal(pseq_light_sample(&l, c.P, u, d, &pdf), 1);
        assert_true(fabs(pdf - pseq_light_pdf(&l, c.P, d)) < 1e-9 * pdf);
        s += 1 / pdf;
    }
    /* E[1/pdf] is the emitter's solid angle, which ∫ [pdf > 0] dω measures */
    double omega = s / n;
    double by_quadrature = 0;
    {
        int m = 3000;
        for (int j = 0; j < m; j++) {
            double t0 = PSEQ_PI * j / m, t1 = PSEQ_PI * (j + 1) / m, tm = 0.5 * (t0 + t1);
            for (int i = 0; i < 2 * m; i++) {
                double p = PSEQ_PI * (i + 0.5) / m, d[3] = { sin(tm) * cos(p), cos(tm), sin(tm) * sin(p) };
                if (pseq_light_pdf(&l, c.P, d) > 0)
                    by_quadrature += (cos(t0) - cos(t1)) * (PSEQ_PI / m);
            }
        }
    }
    printf("rectangle solid angle: sampling %.6f, quadrature %.6f\n", omega, by_quadrature);
    assert_true(fabs(omega - by_quadrature) < 0.01 * by_quadrature);
    /* behind the emitter nothing is sampled and the density is 0 */
    double behind[3] = { 0, 2, 0 }, u[3] = { 0.3, 0.3, 0.3 }, d[3], pdf;
    assert_int_equal(pseq_light_sample(&l, behind, u, d, &pdf), 0);
    double up[3] = { 0, 1, 0 };
    assert_true(pseq_light_pdf(&l, behind, up) == 0);
    (void)constant_one;
}

static void test_mixture(void **state)
{
    (void)state;
    pseq_dir_tables_options_t o = PSEQ_DIR_TABLES_OPTIONS;
    o.nu = 32;
    o.nv = 16;
    pseq_dir_tables_t *t = NULL;
    assert_int_equal(pseq_dir_tables_build(&t, &o, lobe_radiance, NULL), PSEQ_OK);
    pseq_rect_emitter_t e = { { 0, 1, 0 }, { 0.2, 0, 0 }, { 0, 0, 0.2 }, { 0, -1, 0 }, { 10, 10, 10 } };
    pseq_light_t l = { .radiance = lobe_radiance, .ctx = NULL, .tables = t, .emitters = &e, .emitter_count = 1, .emitter_share = 0.3 };
    pdf_ctx_t c = { t, &l, &e, { 0, 0, 0 } };
    double norm = integrate_sphere(light_pdf, &c, 1500);
    printf("mixture: integral of pdf %.5f\n", norm);
    assert_true(fabs(norm - 1) < 3e-3);
    pseq_dir_tables_free(&t);
}

/* ---- BSDFs ---- */
typedef struct bsdf_ctx {
    pseq_material_t m;
    double wo[3];
    int what; /* 0: f·cos (albedo), 1: pdf */
} bsdf_ctx_t;

static double bsdf_integrand(void *ctx, const double dy[3])
{
    bsdf_ctx_t *c = ctx;
    /* integrate_sphere's pole is +y; the shading normal is +z */
    double wi[3] = { dy[0], dy[2], dy[1] }, f[3], pdf;
    bsdf_eval(&c->m, c->wo, wi, f, &pdf);
    return c->what ? pdf : f[0] * (wi[2] > 0 ? wi[2] : 0);
}

static void check_material(pseq_material_t m, double theta_o, int *count)
{
    bsdf_ctx_t c = { m, { sin(theta_o), 0, cos(theta_o) }, 0 };
    double albedo = integrate_sphere(bsdf_integrand, &c, 600);
    c.what = 1;
    double pdf_norm = integrate_sphere(bsdf_integrand, &c, 600);
    uint64_t seed = 17 + (uint64_t)*count;
    double s = 0, s2 = 0;
    int n = 200000;
    for (int i = 0; i < n; i++) {
        bsdf_sample_t bs;
        double x = 0;
        if (bsdf_sample(&m, c.wo, synth_uniform(&seed), synth_uniform(&seed), &bs)) {
            double f[3], pdf;
            bsdf_eval(&m, c.wo, bs.wi, f, &pdf);
            assert_true(fabs(pdf - bs.pdf) <= 1e-9 * pdf);
            assert_true(fabs(bs.weight[0] - f[0] * bs.wi[2] / pdf) <= 1e-9 * bs.weight[0] + 1e-12);
            assert_true(bs.weight[0] <= 1 + 1e-12); /* never amplifies */
            x = bs.weight[0];
        }
        s += x;
        s2 += x * x;
    }
    double mean = s / n, sd = sqrt((s2 / n - mean * mean) / n);
    printf("%s α %.2f θo %.2f: albedo %.4f (sampled %.4f ± %.4f), ∫pdf %.4f\n",
           m.type == PSEQ_MATERIAL_DIFFUSE ? "diffuse" : "glossy", m.roughness, theta_o, albedo, mean, sd, pdf_norm);
    assert_true(albedo <= 1 + 2e-3);
    assert_true(pdf_norm <= 1 + 2e-3);
    assert_true(fabs(mean - albedo) < 4 * sd + 4e-3);
    (*count)++;
}

static void test_bsdfs(void **state)
{
    (void)state;
    int count = 0;
    pseq_material_t diffuse = { PSEQ_MATERIAL_DIFFUSE, { 1, 1, 1 }, 0 };
    check_material(diffuse, 0.3, &count);
    check_material(diffuse, 1.3, &count);
    double alphas[] = { 0.1, 0.3, 0.7, 1.0 };
    for (int i = 0; i < 4; i++) {
        pseq_material_t g = { PSEQ_MATERIAL_GLOSSY, { 1, 1, 1 }, (float)alphas[i] };
        check_material(g, 0.2, &count);
        check_material(g, 1.2, &count);
    }
    /* GGX D is normalised: ∫ D(h) cos θh dω = 1 */
    for (int i = 0; i < 4; i++) {
        double sum = 0;
        int n = 2000;
        for (int j = 0; j < n; j++) {
            double t0 = PSEQ_PI / 2 * j / n, t1 = PSEQ_PI / 2 * (j + 1) / n, tm = 0.5 * (t0 + t1);
            double h[3] = { sin(tm), 0, cos(tm) };
            sum += ggx_d(alphas[i], h) * cos(tm) * 2 * PSEQ_PI * (cos(t0) - cos(t1));
        }
        assert_true(fabs(sum - 1) < 1e-3);
    }
    /* the mirror: delta, weight = color */
    pseq_material_t mirror = { PSEQ_MATERIAL_MIRROR, { 0.9f, 0.5f, 0.1f }, 0 };
    double wo[3] = { 0.6, 0, 0.8 };
    bsdf_sample_t bs;
    assert_int_equal(bsdf_sample(&mirror, wo, 0.5, 0.5, &bs), 1);
    assert_true(bs.delta && fabs(bs.wi[0] + 0.6) < 1e-12 && fabs(bs.wi[2] - 0.8) < 1e-12);
    assert_true(fabs(bs.weight[1] - 0.5) < 1e-7);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dist2d),     cmocka_unit_test(test_dir_tables), cmocka_unit_test(test_emitters),
        cmocka_unit_test(test_mixture),    cmocka_unit_test(test_bsdfs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
