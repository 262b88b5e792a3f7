/* test-mapping.c — the four image mappings (libformat/mapping.c,
 * solid_angle.c; spec/conventions.md §4–5): known vectors from the sources
 * (OpenEXR ImfEnvmap.cpp, OpenImageIO's environment(), pbrt-v4, Debevec),
 * round trips, Jacobians and texel solid angles against spherical-polygon
 * areas, sums to 4π, and the equal-area property of the octahedral map. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>

#include <cmocka.h>

#include "geom_test.h"
#include "pseq_mapping.h"

static const uint32_t MAPS[4] = { PSEQ_MAP_LATLONG, PSEQ_MAP_OCTAHEDRAL, PSEQ_MAP_ANGULAR,
                                  PSEQ_MAP_MIRROR_BALL };

static void expect_dir(uint32_t m, double u, double v, double x, double y, double z)
{
    double d[3], want[3] = { x, y, z };
    assert_int_equal(pseq_mapping_direction(m, u, v, d), 1);
    double err = gt_angle(d, want);
    if (err > 1e-12)
        fail_msg("%s (%g, %g) -> (%g %g %g), want (%g %g %g)", pseq_mapping_name(m), u, v, d[0], d[1],
                 d[2], x, y, z);
    assert_true(fabs(pseq_length3(d) - 1) < 1e-14);
}

static void expect_pos(uint32_t m, double x, double y, double z, double u, double v)
{
    double d[3] = { x, y, z }, pu, pv;
    pseq_mapping_position(m, d, &pu, &pv);
    if (fabs(pu - u) > 1e-12 || fabs(pv - v) > 1e-12)
        fail_msg("%s (%g %g %g) -> (%.15g, %.15g), want (%g, %g)", pseq_mapping_name(m), x, y, z, pu,
                 pv, u, v);
}

/* OpenEXR LatLongMap::direction(dataWindow, pixelPosition) for a data window
 * (0,0)–(W−1,H−1), from ImfEnvmap.cpp (pixel centres on the borders). */
static void openexr_latlong_direction(int w, int h, double px, double py, double d[3])
{
    /* a one-pixel extent gives 0, as in OpenEXR */
    double lat = h > 1 ? -PSEQ_PI * (py / (h - 1) - 0.5) : 0;
    double lon = w > 1 ? -2 * PSEQ_PI * (px / (w - 1) - 0.5) : 0;
    d[0] = sin(lon) * cos(lat);
    d[1] = sin(lat);
    d[2] = cos(lon) * cos(lat);
}

/* OpenImageIO's vector_to_latlong for y-up maps (libtexture/environment.cpp). */
static void oiio_latlong_st(const double r[3], double *s, double *t)
{
    *s = atan2(-r[0], r[2]) / (2 * PSEQ_PI) + 0.5;
    *t = 0.5 - atan2(r[1], hypot(r[2], -r[0])) / PSEQ_PI;
}

static void test_names(void **state)
{
    (void)state;
    for (int k = 0; k < 4; k++) {
        uint32_t m = 0;
        assert_int_equal(pseq_mapping_from_name(pseq_mapping_name(MAPS[k]), &m), PSEQ_OK);
        assert_int_equal(m, MAPS[k]);
    }
    uint32_t m = 0;
    assert_int_equal(pseq_mapping_from_name("cubemap", &m), PSEQ_ERR_UNSUPPORTED);
    assert_null(pseq_mapping_name(99));
    double d[3];
    assert_int_equal(pseq_mapping_direction(99, 0.5, 0.5, d), 0);
    assert_int_equal(pseq_mapping_direction(PSEQ_MAP_LATLONG, 1.5, 0.5, d), 0);
}

static void test_latlong_known(void **state)
{
    (void)state;
    const uint32_t L = PSEQ_MAP_LATLONG;
    expect_dir(L, 0.5, 0.5, 0, 0, 1);   /* centre column looks along +z */
    expect_dir(L, 0.75, 0.5, -1, 0, 0); /* longitude decreases to the right: −π/2 → −x */
    expect_dir(L, 0.25, 0.5, 1, 0, 0);
    expect_dir(L, 0.0, 0.5, 0, 0, -1);
    expect_dir(L, 1.0, 0.5, 0, 0, -1);
    expect_dir(L, 0.5, 0.0, 0, 1, 0); /* top row: +y */
    expect_dir(L, 0.3, 1.0, 0, -1, 0);
    expect_pos(L, 0, 0, 1, 0.5, 0.5);
    expect_pos(L, -1, 0, 0, 0.75, 0.5);
    expect_pos(L, 1, 0, 0, 0.25, 0.5);
    expect_pos(L, 0, 1, 0, 0.5, 0.0);
    expect_pos(L, 0, -1, 0, 0.5, 1.0);

    /* OpenEXR's pixel convention: pixel (px, py) of W×H at u = px/(W−1). */
    for (int w = 2; w <= 64; w *= 4)
        for (int px = 0; px < w; px += 3)
            for (int py = 0; py < w / 2; py += 5) {
                double u, v, ours[3], exr[3];
                pseq_latlong_openexr_uv(w, w / 2, px, py, &u, &v);
                assert_int_equal(pseq_mapping_direction(L, u, v, ours), 1);
                openexr_latlong_direction(w, w / 2, px, py, exr);
                assert_true(gt_angle(ours, exr) < 1e-12);
            }

    /* OpenImageIO's environment() st equals our (u, v) for every direction. */
    uint64_t seed = 11;
    for (int k = 0; k < 2000; k++) {
        double d[3], s, t, u, v;
        gt_direction(&seed, d);
        oiio_latlong_st(d, &s, &t);
        pseq_mapping_position(L, d, &u, &v);
        double du = fabs(s - u);
        du = fmin(du, 1 - du); /* the seam: 0 ≡ 1 */
        assert_true(du < 1e-12 && fabs(t - v) < 1e-12);
    }
}

static void test_other_known(void **state)
{
    (void)state;
    const uint32_t O = PSEQ_MAP_OCTAHEDRAL, A = PSEQ_MAP_ANGULAR, M = PSEQ_MAP_MIRROR_BALL;
    /* Octahedral (pbrt-v4 EqualAreaSquareToSphere with p = (u, 1−v)). */
    expect_dir(O, 0.5, 0.5, 0, 0, 1);
    expect_dir(O, 0, 0, 0, 0, -1);
    expect_dir(O, 1, 1, 0, 0, -1);
    expect_dir(O, 1, 0.5, 1, 0, 0);
    expect_dir(O, 0, 0.5, -1, 0, 0);
    expect_dir(O, 0.5, 0, 0, 1, 0);
    expect_dir(O, 0.5, 1, 0, -1, 0);
    expect_dir(O, 0.75, 0.75, 1, -1, 0); /* the diamond |a|+|b| = 1 is the equator */
    expect_dir(O, 0.75, 0.5, 0.5 * sqrt(1.75), 0, 0.75); /* r = ½: z = 1 − r², ρ = r·√(2−r²) */
    expect_pos(O, 0, 0, 1, 0.5, 0.5);
    expect_pos(O, 0, 1, 0, 0.5, 0);
    expect_pos(O, 1, 1, 0, 0.75, 0.25);

    /* Angular (Debevec): r = acos(Dz)/π from the centre. */
    expect_dir(A, 0.5, 0.5, 0, 0, 1);
    expect_dir(A, 0.75, 0.5, 1, 0, 0);
    expect_dir(A, 0.5, 0.25, 0, 1, 0);
    expect_dir(A, 1.0, 0.5, 0, 0, -1);
    expect_dir(A, 0.5 + 0.5 / 3, 0.5, sin(PSEQ_PI / 3), 0, cos(PSEQ_PI / 3));
    expect_pos(A, 0, -1, 0, 0.5, 0.75);
    expect_pos(A, 0, 0, -1, 1.0, 0.5);
    {
        double u0, v0, d[3];
        assert_int_equal(pseq_mapping_direction(A, 0.9, 0.9, d), 0); /* outside the disc */
        /* Debevec's formula literally: (u, v) = (Dx·r, Dy·r), r = acos(Dz)/(π·√(Dx²+Dy²)). */
        double D[3] = { 0.3, -0.5, 0.2 };
        pseq_normalize3(D);
        double r = acos(D[2]) / (PSEQ_PI * sqrt(D[0] * D[0] + D[1] * D[1]));
        pseq_mapping_position(A, D, &u0, &v0);
        assert_true(fabs((2 * u0 - 1) - D[0] * r) < 1e-12 && fabs((1 - 2 * v0) - D[1] * r) < 1e-12);
    }
    /* Mirror ball: θ = 2·asin(ρ). */
    expect_dir(M, 0.5, 0.5, 0, 0, 1);
    expect_dir(M, 0.5 + 0.5 * sin(PSEQ_PI / 4), 0.5, 1, 0, 0);
    expect_dir(M, 0.5, 0.5 - 0.5 * sin(PSEQ_PI / 4), 0, 1, 0);
    expect_dir(M, 1.0, 0.5, 0, 0, -1);
    {
        double d[3];
        double rho = 0.6, th = 2 * asin(rho);
        expect_dir(M, 0.5, 0.5 + 0.5 * rho, 0, -sin(th), cos(th));
        assert_int_equal(pseq_mapping_direction(M, 0.05, 0.05, d), 0);
    }
}

static void test_round_trips(void **state)
{
    (void)state;
    uint64_t seed = 20240601;
    for (int k = 0; k < 4; k++) {
        uint32_t m = MAPS[k];
        double worst = 0, worst_uv = 0;
        for (int n = 0; n < 200000; n++) {
            double d[3], back[3], u, v;
            gt_direction(&seed, d);
            if (n < 6) { /* the axes themselves */
                d[0] = d[1] = d[2] = 0;
                d[n / 2] = (n & 1) ? -1 : 1;
            }
            if (n == 6) { /* almost +z and almost −z */
                d[0] = 1e-9, d[1] = 2e-9, d[2] = 1;
            } else if (n == 7) {
                d[0] = -3e-7, d[1] = 1e-7, d[2] = -1;
            }
            pseq_mapping_position(m, d, &u, &v);
            assert_true(u >= 0 && u <= 1 && v >= 0 && v <= 1);
            if (!pseq_mapping_direction(m, u, v, back))
                fail_msg("%s: position of (%g %g %g) = (%g, %g) outside the domain (seed 20240601)",
                         pseq_mapping_name(m), d[0], d[1], d[2], u, v);
            pseq_normalize3(d);
            double e = gt_angle(d, back);
            /* Straight back (−z) is the whole rim of the disc maps; its
             * neighbours are ill-conditioned there (a 1e-7 move spans the rim). */
            if (m >= PSEQ_MAP_ANGULAR && d[2] < -1 + 1e-12)
                continue;
            if (e > worst)
                worst = e;
            /* position(direction(u, v)) = (u, v) inside the domain */
            double u2, v2, uu = gt_uniform(&seed), vv = gt_uniform(&seed), dd[3];
            if (pseq_mapping_direction(m, uu, vv, dd)) {
                double aa = 2 * uu - 1, bb = 1 - 2 * vv;
                if (m >= PSEQ_MAP_ANGULAR && aa * aa + bb * bb > 0.999)
                    continue; /* the rim folds onto −z */
                pseq_mapping_position(m, dd, &u2, &v2);
                double du = fabs(u2 - uu), dv = fabs(v2 - vv);
                if (m == PSEQ_MAP_LATLONG && (vv < 1e-6 || vv > 1 - 1e-6))
                    continue; /* the poles hold every u */
                if (fmax(du, dv) > worst_uv)
                    worst_uv = fmax(du, dv);
            }
        }
        print_message("%-11s direction→position→direction max error %.3g rad, "
                      "position→direction→position %.3g\n",
                      pseq_mapping_name(m), worst, worst_uv);
        assert_true(worst < 5e-8);
        assert_true(worst_uv < 1e-9);
    }
}

/* A texel's solid angle as the sum of spherical triangles over an n×n
 * subdivision (great-circle cells converge to the true area as n grows):
 * independent of the closed forms and of the Jacobians. */
static double texel_by_triangles(uint32_t m, uint32_t w, uint32_t h, uint32_t x, uint32_t y, int n)
{
    double sum = 0;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            double c[4][3];
            int ok = 1;
            static const int cx[4] = { 0, 1, 1, 0 }, cy[4] = { 0, 0, 1, 1 };
            for (int k = 0; k < 4; k++)
                ok &= pseq_mapping_direction(m, (x + (i + cx[k]) / (double)n) / w,
                                             (y + (j + cy[k]) / (double)n) / h, c[k]);
            if (ok)
                sum += gt_triangle_area(c[0], c[1], c[2]) + gt_triangle_area(c[0], c[2], c[3]);
        }
    return sum;
}

static void test_texel_solid_angle(void **state)
{
    (void)state;
    /* Interior texels against spherical triangles (disc texels fully inside). */
    struct { uint32_t m, w, h, x, y; } cases[] = {
        { PSEQ_MAP_LATLONG, 64, 32, 5, 0 },      { PSEQ_MAP_LATLONG, 64, 32, 40, 15 },
        { PSEQ_MAP_LATLONG, 7, 3, 2, 1 },        { PSEQ_MAP_OCTAHEDRAL, 16, 16, 0, 0 },
        { PSEQ_MAP_OCTAHEDRAL, 16, 16, 7, 8 },   { PSEQ_MAP_OCTAHEDRAL, 16, 16, 3, 11 },
        { PSEQ_MAP_ANGULAR, 32, 32, 16, 16 },    { PSEQ_MAP_ANGULAR, 32, 32, 5, 12 },
        { PSEQ_MAP_ANGULAR, 32, 32, 24, 28 },    { PSEQ_MAP_MIRROR_BALL, 32, 32, 16, 15 },
        { PSEQ_MAP_MIRROR_BALL, 32, 32, 27, 9 },
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        double exact = pseq_mapping_texel_solid_angle(cases[k].m, cases[k].w, cases[k].h, cases[k].x,
                                                      cases[k].y);
        double tri = texel_by_triangles(cases[k].m, cases[k].w, cases[k].h, cases[k].x, cases[k].y, 96);
        double rel = fabs(exact - tri) / tri;
        if (rel > 2e-4)
            fail_msg("%s %ux%u texel (%u,%u): %.10g vs triangles %.10g", pseq_mapping_name(cases[k].m),
                     cases[k].w, cases[k].h, cases[k].x, cases[k].y, exact, tri);
        /* The Jacobian at the centre times the texel's (u, v) area. */
        double jc = pseq_mapping_jacobian(cases[k].m, (cases[k].x + 0.5) / cases[k].w,
                                          (cases[k].y + 0.5) / cases[k].h) /
                    (cases[k].w * (double)cases[k].h);
        assert_true(fabs(jc - exact) / exact < 0.05);
    }
    assert_true(pseq_mapping_texel_solid_angle(PSEQ_MAP_ANGULAR, 32, 32, 0, 0) == 0);
    assert_true(pseq_mapping_texel_solid_angle(PSEQ_MAP_LATLONG, 32, 16, 32, 0) == 0);
}

static void test_solid_angle_sums(void **state)
{
    (void)state;
    const uint32_t sizes[][2] = { { 1, 1 }, { 2, 1 }, { 3, 3 }, { 5, 7 }, { 64, 32 }, { 255, 255 },
                                  { 512, 512 }, { 1024, 512 } };
    for (int k = 0; k < 4; k++)
        for (size_t s = 0; s < sizeof sizes / sizeof sizes[0]; s++) {
            uint32_t w = sizes[s][0], h = sizes[s][1];
            double sum = 0;
            for (uint32_t y = 0; y < h; y++)
                for (uint32_t x = 0; x < w; x++)
                    sum += pseq_mapping_texel_solid_angle(MAPS[k], w, h, x, y);
            if (fabs(sum - 4 * PSEQ_PI) > 1e-9)
                fail_msg("%s %ux%u: sum %.15g != 4π", pseq_mapping_name(MAPS[k]), w, h, sum);
        }
    /* The disc edge: a pixel cut by the rim, against triangles over its inner part. */
    double cut = pseq_mapping_texel_solid_angle(PSEQ_MAP_MIRROR_BALL, 16, 16, 15, 8);
    /* mirror ball is equal-area: 4 × the area of the pixel inside the unit disc */
    double area = 0;
    const int n = 4000;
    for (int i = 0; i < n; i++) {
        double a0 = 2 * 15 / 16.0 - 1 + (2 / 16.0) * (i + 0.5) / n; /* column centre */
        double top = 1 - 2 * 8 / 16.0, bot = 1 - 2 * 9 / 16.0;  /* b from −0.125 to 0 */
        double half = sqrt(fmax(0, 1 - a0 * a0));
        double lo = fmax(bot, -half), hi = fmin(top, half);
        if (hi > lo)
            area += (hi - lo) * (2 / 16.0) / n;
    }
    assert_true(fabs(cut - 4 * area) < 1e-6);
}

/* Equal area: every texel of the octahedral map covers 4π/(W·H), measured
 * independently by spherical triangles. */
static void test_octahedral_equal_area(void **state)
{
    (void)state;
    const uint32_t n = 8;
    double want = 4 * PSEQ_PI / (n * n), worst = 0;
    for (uint32_t y = 0; y < n; y++)
        for (uint32_t x = 0; x < n; x++) {
            double a = texel_by_triangles(PSEQ_MAP_OCTAHEDRAL, n, n, x, y, 64);
            worst = fmax(worst, fabs(a - want) / want);
        }
    print_message("octahedral 8×8: texel areas within %.2g of 4π/64\n", worst);
    assert_true(worst < 2e-4);
    /* and the Jacobian is the constant 4π everywhere */
    assert_true(pseq_mapping_jacobian(PSEQ_MAP_OCTAHEDRAL, 0.1, 0.93) == 4 * PSEQ_PI);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_names),
        cmocka_unit_test(test_latlong_known),
        cmocka_unit_test(test_other_known),
        cmocka_unit_test(test_round_trips),
        cmocka_unit_test(test_texel_solid_angle),
        cmocka_unit_test(test_solid_angle_sums),
        cmocka_unit_test(test_octahedral_equal_area),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
