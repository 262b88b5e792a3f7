/* test-sh.c — order-2 spherical harmonics and the lighting volume
 * (pseq_sh.h, pseq_lighting.h) against closed forms: orthonormality on the
 * quadrature, the coefficients and irradiance of linear radiance, and the
 * voxel geometry around a path. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "render/pseq_lighting.h"
#include "libformat/util/vecmath.h"
#include "libformat/export/pseq_sh.h"

static void test_orthonormal(void **state)
{
    (void)state;
    pseq_sphere_quadrature_t q;
    assert_int_equal(pseq_sphere_quadrature_latlong(64, 32, &q), PSEQ_OK);
    double g[9][9] = { { 0 } }, total = 0;
    for (size_t d = 0; d < q.count; d++) {
        double y[9];
        pseq_sh_basis(q.directions + 3 * d, y);
        total += q.weights[d];
        for (int i = 0; i < 9; i++)
            for (int j = 0; j < 9; j++)
                g[i][j] += q.weights[d] * y[i] * y[j];
    }
    assert_true(fabs(total - 4 * PSEQ_PI) < 1e-9); /* cell weights are exact solid angles */
    for (int i = 0; i < 9; i++)
        for (int j = 0; j < 9; j++)
            assert_true(fabs(g[i][j] - (i == j)) < 1e-12); /* exact: degree 4 < 2·64 */
    pseq_sphere_quadrature_free(&q);
    int l, m;
    pseq_sh_degree_order(6, &l, &m);
    assert_int_equal(l, 2);
    assert_int_equal(m, 0);
    pseq_sh_degree_order(1, &l, &m);
    assert_int_equal(l, 1);
    assert_int_equal(m, -1);
}

/* Radiance a_c + b_c·(d·e_c): channel c grows along world axis c. */
static const double A[3] = { 1.0, 2.0, 0.5 }, B[3] = { 0.6, -0.8, 0.3 };

static pseq_result_t linear_light(void *user, const double p[3], const double *dirs, size_t n, float *rgb)
{
    (void)user;
    (void)p;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++)
            rgb[3 * i + c] = (float)(A[c] + B[c] * dirs[3 * i + c]);
    return PSEQ_OK;
}

/* Radiance equal to the world x of the point, from every direction. */
static pseq_result_t positional_light(void *user, const double p[3], const double *dirs, size_t n, float *rgb)
{
    (void)user;
    (void)dirs;
    for (size_t i = 0; i < 3 * n; i++)
        rgb[i] = (float)p[0];
    return PSEQ_OK;
}

static pseq_result_t failing_light(void *user, const double p[3], const double *dirs, size_t n, float *rgb)
{
    (void)user, (void)p, (void)dirs, (void)n, (void)rgb;
    return PSEQ_ERR_IO;
}

/* A straight path along +x from (0, 1, 0), 11 entries 5 cm apart. */
static void path(pseq_volume_t *v, pseq_volume_entry_t *e)
{
    memset(v, 0, sizeof *v);
    for (int k = 0; k < 11; k++) {
        memset(&e[k], 0, sizeof e[k]);
        e[k].z = 0.05 * k;
        e[k].position[0] = 0.05 * k;
        e[k].position[1] = 1.0;
        e[k].orientation[0] = 1;
    }
    v->count = 11;
    v->entries = e;
    v->axis_origin[1] = 1;
    v->axis_direction[0] = 1;
}

static void test_linear_radiance(void **state)
{
    (void)state;
    pseq_volume_t v;
    pseq_volume_entry_t e[11];
    path(&v, e);
    pseq_lighting_options_t o = PSEQ_LIGHTING_OPTIONS;
    o.voxel_m = 0.1;
    o.radius_m = 0.12;
    o.threads = 2;
    pseq_lighting_t L;
    char msg[512];
    assert_int_equal(pseq_lighting_compute(&v, &o, linear_light, NULL, &L, msg), PSEQ_OK);
    assert_true(L.count > 0);
    /* Per channel: L_00 = a·2√π; the linear band holds b·√(4π/3) on the
     * channel's own axis (Y_1,-1 ∝ y, Y_10 ∝ z, Y_11 ∝ x); nothing else. */
    const int band_of_axis[3] = { 3, 1, 2 };
    for (uint64_t q = 0; q < L.count; q++) {
        const float(*sh)[3] = (const float(*)[3])(L.sh + 27 * q);
        for (int c = 0; c < 3; c++) {
            assert_true(fabs(sh[0][c] - A[c] * 2 * sqrt(PSEQ_PI)) < 1e-5);
            for (int i = 1; i < 9; i++) {
                double want = i == band_of_axis[c] ? B[c] * sqrt(4 * PSEQ_PI / 3) : 0;
                assert_true(fabs(sh[i][c] - want) < 1e-5);
            }
            assert_true(fabs(L.irradiance[3 * q + c] - PSEQ_PI * A[c]) < 1e-5);
        }
        /* E(n) = π·a + (2π/3)·b·(n·e_c), exactly what the first two bands give. */
        double n[3] = { 0.48, -0.6, 0.64 }, E[3];
        pseq_sh_irradiance(sh, n, E);
        for (int c = 0; c < 3; c++)
            assert_true(fabs(E[c] - (PSEQ_PI * A[c] + 2 * PSEQ_PI / 3 * B[c] * n[c])) < 1e-4);
    }
    pseq_lighting_free(&L);
}

static void test_voxels_around_path(void **state)
{
    (void)state;
    pseq_volume_t v;
    pseq_volume_entry_t e[11];
    path(&v, e);
    pseq_lighting_options_t o = PSEQ_LIGHTING_OPTIONS;
    o.voxel_m = 0.02;
    o.radius_m = 0.1;
    o.directions_w = 8;
    o.directions_h = 4;
    pseq_lighting_t L;
    char msg[512];
    assert_int_equal(pseq_lighting_compute(&v, &o, positional_light, NULL, &L, msg), PSEQ_OK);
    /* A capsule of length 0.5 m and radius 0.1 m holds about its volume in voxels. */
    double capsule = PSEQ_PI * 0.01 * 0.5 + 4.0 / 3 * PSEQ_PI * 0.001;
    double voxels = capsule / (0.02 * 0.02 * 0.02);
    assert_true(fabs((double)L.count - voxels) < 0.1 * voxels);
    for (uint64_t q = 0; q < L.count; q++) {
        double p[3];
        for (int a = 0; a < 3; a++) {
            assert_true(L.ijk[3 * q + a] >= 0 && (uint32_t)L.ijk[3 * q + a] < L.dims[a]);
            p[a] = L.origin[a] + L.voxel_m * L.ijk[3 * q + a];
        }
        double dx = p[0] < 0 ? p[0] : p[0] > 0.5 ? p[0] - 0.5 : 0;
        assert_true(sqrt(dx * dx + (p[1] - 1) * (p[1] - 1) + p[2] * p[2]) <= 0.1 + 1e-12);
        /* the lookup saw this voxel's centre: irradiance = π·x */
        assert_true(fabs(L.irradiance[3 * q] - PSEQ_PI * p[0]) < 1e-4);
    }
    pseq_lighting_free(&L);
    assert_int_equal(pseq_lighting_compute(&v, &o, failing_light, NULL, &L, msg), PSEQ_ERR_IO);
    assert_non_null(strstr(msg, "lookup failed"));
    o.max_voxels = 100;
    assert_int_equal(pseq_lighting_compute(&v, &o, positional_light, NULL, &L, msg), PSEQ_ERR_LIMIT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_orthonormal),
        cmocka_unit_test(test_linear_radiance),
        cmocka_unit_test(test_voxels_around_path),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
