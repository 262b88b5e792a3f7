/* test-env-position.c — the polynomial (u, v) of environment1D's lookups
 * (render/env_position.h, vecmath.h's pseq_*_position_fast) against closed
 * forms evaluated here in long double, independently of that code: the
 * atan polynomial on a fine grid of [0, 1], latlong and equal-area
 * octahedral positions of random and special directions, each within the
 * error bound vecmath.h states (and which this test prints as measured);
 * and env_batch_avx2.c's latlong and octahedral lanes bit for bit against the scalar
 * position on the same directions (skipped, and said so, without AVX2). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include <cmocka.h>

#include "render/env_batch.h"
#include "render/env_internal.h"
#include "render/env_position.h"

#define DIRECTIONS 400000
/* vecmath.h: |atan error| < 6e-9 rad; u spans 2π and v π of latlong
 * (6e-9/π < 2e-9), octahedral's φ·r spans π/2 of a unit (u, v) half-width. */
#define ATAN_BOUND 6e-9
#define UV_BOUND 2e-9

static const long double PI_L = 3.141592653589793238462643383279502884L;

static uint64_t rng_state = 0x9e3779b97f4a7c15ull;

static double uniform(void)
{
    rng_state ^= rng_state << 13, rng_state ^= rng_state >> 7, rng_state ^= rng_state << 17;
    return (double)(rng_state >> 11) * (1.0 / 9007199254740992.0);
}

/* Direction i of the test set: special ones first, then uniform on the sphere. */
static void direction(size_t i, double d[3])
{
    static const double special[][3] = {
        { 0, 1, 0 }, { 0, -1, 0 }, { 0, 0, 1 }, { 0, 0, -1 }, { 1, 0, 0 }, { -1, 0, 0 },
        { 1, 1, 0 }, { 1, 0, 1 }, { 0, 1, 1 }, { -1, 0, -1 }, { 1e-9, 1, 0 }, { 1, 1e-12, 1 },
        { -0.0, 0, 1 }, { 0, -0.0, -1 }, { 0.6, 0.8, 0 }, { 0.3, -0.4, -0.866 },
    };
    size_t ns = sizeof special / sizeof special[0];
    if (i < ns) {
        memcpy(d, special[i], sizeof special[i]);
    } else {
        double z = 2 * uniform() - 1, a = 2 * M_PI * uniform(), r = sqrt(1 - z * z);
        d[0] = r * cos(a), d[1] = z, d[2] = r * sin(a);
    }
    double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    d[0] /= n, d[1] /= n, d[2] /= n;
}

/* Longitude as spec/conventions.md §4.1 defines it, with the pole's own
 * convention taken from the result (at |x| = |z| = 0 every u is the pole). */
static void latlong_closed(const double d[3], long double *u, long double *v)
{
    long double x = d[0], y = d[1], z = d[2], h = sqrtl(x * x + z * z);
    *u = 0.5L - atan2l(x, z) / (2 * PI_L);
    *v = 0.5L - atan2l(y, h) / PI_L;
}

/* Clarberg's equal-area octahedral map (spec/conventions.md §4.2), written
 * out from its definition: r = sqrt(1 − |z|), φ = atan(min/max)·2/π folded
 * about the diagonal, the lower hemisphere mirrored to the corners. */
static void octahedral_closed(const double d[3], long double *u, long double *v)
{
    long double x = fabsl(d[0]), y = fabsl(d[1]), z = fabsl(d[2]);
    long double r = sqrtl(1 - z);
    long double phi = (x == 0 && y == 0) ? 0 : atan2l(fminl(x, y), fmaxl(x, y)) * 2 / PI_L;
    if (x < y)
        phi = 1 - phi;
    long double b = phi * r, a = r - b;
    if (d[2] < 0) {
        long double t = a;
        a = 1 - b, b = 1 - t;
    }
    *u = 0.5L * (copysignl(a, d[0]) + 1);
    *v = 0.5L * (1 - copysignl(b, d[1]));
}

static void test_atan_polynomial(void **state)
{
    (void)state;
    long double worst = 0;
    for (int i = 0; i <= 1 << 20; i++) {
        double t = (double)i / (1 << 20);
        long double e = fabsl((long double)pseq_atan01_fast(t) - atanl(t));
        if (e > worst)
            worst = e;
    }
    printf("# atan on [0, 1]: max error %.2Le rad (bound %.0e)\n", worst, ATAN_BOUND);
    assert_true(worst < ATAN_BOUND);
}

static void check_mapping(uint32_t mapping, const char *name)
{
    long double worst_u = 0, worst_v = 0;
    for (size_t i = 0; i < DIRECTIONS; i++) {
        double d[3], u, v;
        long double cu, cv;
        direction(i, d);
        env_position(mapping, d, &u, &v);
        if (mapping == PSEQ_MAP_LATLONG)
            latlong_closed(d, &cu, &cv);
        else
            octahedral_closed(d, &cu, &cv);
        long double du = fabsl(u - cu), dv = fabsl(v - cv);
        if (mapping == PSEQ_MAP_LATLONG && d[0] == 0 && d[2] == 0)
            du = 0; /* the pole: every u names the same point */
        if (mapping == PSEQ_MAP_LATLONG && du > 0.5L)
            du = 1 - du; /* the seam: u = 0 and u = 1 are one column */
        if (du > worst_u)
            worst_u = du;
        if (dv > worst_v)
            worst_v = dv;
        assert_true(u >= 0 && u <= 1 && v >= 0 && v <= 1);
    }
    printf("# %s: max |u − closed form| %.2Le, max |v − closed form| %.2Le (bound %.0e)\n", name, worst_u, worst_v,
           UV_BOUND);
    assert_true(worst_u < UV_BOUND);
    assert_true(worst_v < UV_BOUND);
}

static void test_latlong(void **state)
{
    (void)state;
    check_mapping(PSEQ_MAP_LATLONG, "latlong");
}

static void test_octahedral(void **state)
{
    (void)state;
    check_mapping(PSEQ_MAP_OCTAHEDRAL, "octahedral");
}

static void check_lanes(uint32_t mapping)
{
    if (env_batch_best_path() < ENV_BATCH_AVX2) {
        printf("# no AVX2 on this CPU: the lanes are not run, skipped\n");
        skip();
    }
    for (size_t i = 0; i < DIRECTIONS; i += 4) {
        double d[12], u[4], v[4];
        for (int k = 0; k < 4; k++)
            direction(i + (size_t)k, d + 3 * k);
        env_position4_avx2(mapping, d, u, v);
        for (int k = 0; k < 4; k++) {
            double su, sv;
            env_position(mapping, d + 3 * k, &su, &sv);
            if (memcmp(&su, &u[k], sizeof su) || memcmp(&sv, &v[k], sizeof sv)) {
                fprintf(stderr, "direction %zu (%.17g %.17g %.17g): lanes (%.17g, %.17g), scalar (%.17g, %.17g)\n",
                        i + (size_t)k, d[3 * k], d[3 * k + 1], d[3 * k + 2], u[k], v[k], su, sv);
                fail();
            }
        }
    }
}

static void test_lanes_equal_scalar(void **state)
{
    (void)state;
    check_lanes(PSEQ_MAP_LATLONG);
    check_lanes(PSEQ_MAP_OCTAHEDRAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_atan_polynomial),
        cmocka_unit_test(test_latlong),
        cmocka_unit_test(test_octahedral),
        cmocka_unit_test(test_lanes_equal_scalar),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
