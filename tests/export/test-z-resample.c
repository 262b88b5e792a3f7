/* test-z-resample.c — resampling a volume along its axis (z_resample.h):
 * a profile linear in z comes out exact at any spacing, downsampling
 * averages over each output's interval, weights sum to one. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "libformat/export/z_resample.h"

static void make_entries(pseq_volume_entry_t *e, uint32_t n, int uneven)
{
    double z = 0.25;
    for (uint32_t k = 0; k < n; k++) {
        memset(&e[k], 0, sizeof e[k]);
        e[k].z = z;
        e[k].frame = 100 + k;
        e[k].position[0] = 2 * z;
        e[k].orientation[0] = 1;
        z += uneven ? 0.01 + 0.007 * (k % 3) : 0.01;
    }
}

/* Σ w·f(z_source) for the plan's output k. */
static double apply(const z_plan_t *p, const pseq_volume_entry_t *e, uint32_t k, double (*f)(double))
{
    double s = 0, wsum = 0;
    for (size_t q = p->first[k]; q < p->first[k + 1]; q++) {
        s += p->weights[q].weight * f(e[p->weights[q].slice].z);
        wsum += p->weights[q].weight;
    }
    assert_true(fabs(wsum - 1) < 1e-12);
    return s;
}

static double linear(double z)
{
    return 3 - 2 * z;
}

static void test_linear_exact(void **state)
{
    (void)state;
    pseq_volume_entry_t e[40];
    for (int uneven = 0; uneven < 2; uneven++) {
        make_entries(e, 40, uneven);
        const double spacings[] = { 0.003, 0.01, 0.0237, 0.1 };
        for (size_t s = 0; s < 4; s++) {
            z_plan_t p;
            assert_int_equal(z_plan_make(e, 3, 35, spacings[s], 1u << 20, &p), PSEQ_OK);
            assert_true(p.count >= 2);
            for (uint32_t k = 0; k < p.count; k++) {
                double c = p.entries[k].z;
                assert_true(fabs(c - (e[3].z + k * spacings[s])) < 1e-12 || k == p.count - 1);
                assert_true(c >= e[3].z - 1e-12 && c <= e[35].z + 1e-12);
                assert_true(fabs(apply(&p, e, k, linear) - linear(c)) < 1e-12);
                /* positions follow the slices' (linear in z here) */
                assert_true(fabs(p.entries[k].position[0] - 2 * c) < 1e-12);
            }
            z_plan_free(&p);
        }
    }
}

/* Downsampling by 4 over a uniform grid: each inner output is the mean of
 * the profile over its 4-slice interval (trapezoid weights 1/8, 1/4, 1/4, 1/4, 1/8). */
static void test_box_average(void **state)
{
    (void)state;
    pseq_volume_entry_t e[17];
    make_entries(e, 17, 0);
    z_plan_t p;
    assert_int_equal(z_plan_make(e, 0, 16, 0.04, 100, &p), PSEQ_OK);
    assert_int_equal(p.count, 5);
    /* output 2 sits on slice 8 and spans slices 6..10 */
    assert_int_equal(p.first[3] - p.first[2], 5);
    const double want[5] = { 0.125, 0.25, 0.25, 0.25, 0.125 };
    for (int q = 0; q < 5; q++) {
        assert_int_equal(p.weights[p.first[2] + q].slice, 6 + q);
        assert_true(fabs(p.weights[p.first[2] + q].weight - want[q]) < 1e-12);
    }
    /* the ends shrink symmetrically to a point: exactly the end slices */
    assert_int_equal(p.first[1] - p.first[0], 1);
    assert_int_equal(p.weights[0].slice, 0);
    assert_int_equal(p.weights[p.first[4]].slice, 16);
    z_plan_free(&p);
}

static void test_keep_subset_limits(void **state)
{
    (void)state;
    pseq_volume_entry_t e[10];
    make_entries(e, 10, 1);
    z_plan_t p;
    assert_int_equal(z_plan_make(e, 2, 6, 0, 100, &p), PSEQ_OK); /* spacing 0: slices as they are */
    assert_int_equal(p.count, 5);
    for (uint32_t k = 0; k < 5; k++) {
        assert_int_equal(p.weights[p.first[k]].slice, 2 + k);
        assert_true(p.entries[k].z == e[2 + k].z);
        assert_int_equal(p.entries[k].frame, e[2 + k].frame);
    }
    z_plan_free(&p);
    uint32_t kept[3] = { 1, 4, 9 };
    assert_int_equal(z_plan_subset(e, kept, 3, &p), PSEQ_OK);
    assert_int_equal(p.count, 3);
    assert_int_equal(p.weights[2].slice, 9);
    z_plan_free(&p);
    assert_int_equal(z_plan_make(e, 0, 9, 1e-7, 1000, &p), PSEQ_ERR_LIMIT);
    assert_int_equal(z_plan_make(e, 5, 4, 0.01, 1000, &p), PSEQ_ERR_INVALID_ARGUMENT);
    /* one slice: one output whatever the spacing */
    assert_int_equal(z_plan_make(e, 3, 3, 0.05, 10, &p), PSEQ_OK);
    assert_int_equal(p.count, 1);
    z_plan_free(&p);
    double mean;
    make_entries(e, 10, 0);
    assert_true(z_spacing_deviation(e, 0, 9, &mean) < 1e-9);
    assert_true(fabs(mean - 0.01) < 1e-12);
    make_entries(e, 10, 1);
    assert_true(z_spacing_deviation(e, 0, 9, &mean) > 0.1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_linear_exact),
        cmocka_unit_test(test_box_average),
        cmocka_unit_test(test_keep_subset_limits),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
