/* test-env1d.c — environment1D against known answers (spec/environment1d.md):
 *  - the single-viewpoint offset against brute-force ray tracing of a mirror
 *    sphere, orthographic and perspective;
 *  - the slice search (Eq. 5, offset, clamping) exactly, on a volume whose
 *    slices hold their own position;
 *  - reprojected lookups against the true radiance of a synthetic light field
 *    captured by brute-force mirror-sphere ray tracing, with nearest and
 *    "no offset" as the failures it must beat;
 *  - border addressing of latlong and octahedral slices;
 *  - the single mode's light tables: a density, unbiased, and their variance
 *    per sample against tables of the old, coarser cells;
 *  - placement, bad input, no allocation, thread safety. */
#include <math.h>
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "render/pseq_env.h"
#include "render/pseq_env_light.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "synth.h"

/* Allocation counting (linked with --wrap=malloc,calloc,realloc). */
void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t m);
void *__real_realloc(void *p, size_t n);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t n, size_t m);
void *__wrap_realloc(void *p, size_t n);
static volatile long allocations;
void *__wrap_malloc(size_t n)
{
    allocations++;
    return __real_malloc(n);
}
void *__wrap_calloc(size_t n, size_t m)
{
    allocations++;
    return __real_calloc(n, m);
}
void *__wrap_realloc(void *p, size_t n)
{
    allocations++;
    return __real_realloc(p, n);
}

static char dir_template[] = "/tmp/pseq-env1d-XXXXXX";
static char *tmpdir;

static void path_in_tmp(char *out, size_t n, const char *name)
{
    snprintf(out, n, "%s/%s", tmpdir, name);
}

static pseq_env_volume_t *open_volume(const char *path)
{
    pseq_env_volume_t *v = NULL;
    pseq_result_t rc = pseq_env_volume_open(&v, path, 0, 0);
    if (rc)
        fprintf(stderr, "open %s: %s\n", path, pseq_env_volume_message(v));
    assert_int_equal(rc, PSEQ_OK);
    return v;
}

static pseq_env1d_t *make_lookup(const pseq_env_volume_t *v, int mode)
{
    pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
    cfg.mode = mode;
    pseq_env1d_t *e = NULL;
    char msg[256];
    assert_int_equal(pseq_env1d_create(&e, v, &cfg, msg), PSEQ_OK);
    return e;
}

/* Where the line s + t·r crosses the z axis (r and s in the rig frame). */
static double crossing(const double s[3], const double r[3])
{
    double rr = r[0] * r[0] + r[1] * r[1];
    double t = -(s[0] * r[0] + s[1] * r[1]) / rr;
    return s[2] + t * r[2];
}

static void check_offset(uint32_t viewing)
{
    synth_capture_t c;
    synth_capture_default(&c);
    c.count = 2;
    c.width = 8;
    c.height = 4;
    c.viewing = viewing;
    c.distance_m = 0.12;
    float *px = calloc((size_t)8 * 4 * 3 * 2, sizeof *px);
    char path[512];
    path_in_tmp(path, sizeof path, "offset.pseq");
    assert_int_equal(synth_write_pixels(path, &c, px), PSEQ_OK);
    free(px);
    pseq_env_volume_t *v = open_volume(path);
    double worst = 0;
    double limit = viewing == PSEQ_VIEW_PERSPECTIVE ? PSEQ_PI - asin(c.radius_m / c.distance_m) - 0.2 : 2.9;
    for (double theta = 0.01; theta < limit; theta += 0.01) {
        double d[3] = { sin(theta), 0, cos(theta) }, s[3], r[3];
        synth_mirror_point(&c, d, s, r);
        double truth = crossing(s, r), got = pseq_env_volume_offset(v, 0, d);
        double err = fabs(got - truth) / truth;
        if (err > worst)
            worst = err;
        if (viewing == PSEQ_VIEW_ORTHOGRAPHIC) /* spec/mirror-sphere.md §3: R/(2 cos(θ/2)) */
            assert_true(fabs(truth - c.radius_m / (2 * cos(theta / 2))) < 1e-9);
    }
    printf("offset %s: worst relative error %.2e\n", viewing ? "perspective" : "orthographic", worst);
    assert_true(worst < 2e-3);
    pseq_env_volume_close(&v);
}

static void test_offset_orthographic(void **state)
{
    (void)state;
    check_offset(PSEQ_VIEW_ORTHOGRAPHIC);
}

static void test_offset_perspective(void **state)
{
    (void)state;
    check_offset(PSEQ_VIEW_PERSPECTIVE);
}

/* Slices that hold their own z (in every texel and channel): lookups return
 * the interpolated slice position itself. */
static void write_position_volume(const char *path, synth_capture_t *c)
{
    size_t texels = (size_t)c->width * c->height;
    float *px = malloc(texels * 3 * c->count * sizeof *px);
    for (uint32_t k = 0; k < c->count; k++)
        for (size_t i = 0; i < texels * 3; i++)
            px[k * texels * 3 + i] = (float)synth_probe_z(c, k);
    assert_int_equal(synth_write_pixels(path, c, px), PSEQ_OK);
    free(px);
}

static double clampd(double x, double lo, double hi)
{
    return x < lo ? lo : x > hi ? hi : x;
}

static void test_slice_search(void **state)
{
    (void)state;
    synth_capture_t c;
    synth_capture_default(&c);
    c.width = 16;
    c.height = 8;
    c.count = 41;
    char path[512];
    path_in_tmp(path, sizeof path, "position.pseq");
    write_position_volume(path, &c);
    pseq_env_volume_t *v = open_volume(path);
    pseq_env1d_t *rep = make_lookup(v, PSEQ_ENV_REPROJECTED), *near = make_lookup(v, PSEQ_ENV_NEAREST);
    uint64_t seed = 12345;
    double worst = 0;
    for (int n = 0; n < 20000; n++) {
        double P[3] = { 0.6 * (synth_uniform(&seed) - 0.5), 0.6 * (synth_uniform(&seed) - 0.5),
                        1.2 * (synth_uniform(&seed) - 0.5) };
        double d[3] = { synth_uniform(&seed) - 0.5, synth_uniform(&seed) - 0.5, synth_uniform(&seed) - 0.5 };
        pseq_normalize3(d);
        /* Eq. 5, independently: the line's closest approach to the z axis */
        double dd = d[0] * d[0] + d[1] * d[1];
        double u = dd > 0 ? -(P[0] * d[0] + P[1] * d[1]) / dd : 0;
        double zproj = P[2] + u * d[2];
        double sigma = c.radius_m / (2 * cos(acos(d[2]) / 2));
        double expect = clampd(zproj - sigma, c.z_first, c.z_last);
        float rgb[3];
        pseq_environment1d(rep, P, d, rgb);
        double err = fabs(rgb[0] - expect);
        if (err > worst)
            worst = err;
        if (err > 2e-6) {
            printf("P (%g %g %g) d (%g %g %g): got %.9g, expected %.9g\n", P[0], P[1], P[2], d[0], d[1], d[2], rgb[0],
                   expect);
            fail();
        }
        /* nearest: the slice nearest P's own axial position */
        pseq_environment1d(near, P, d, rgb);
        double zp = clampd(P[2], c.z_first, c.z_last), dz = (c.z_last - c.z_first) / (c.count - 1);
        double nearest = c.z_first + dz * floor((zp - c.z_first) / dz + 0.5);
        assert_true(fabs(rgb[0] - nearest) < 1e-6 || fabs(fabs(rgb[0] - zp) - dz / 2) < 1e-6);
    }
    printf("slice search: worst error %.2e m\n", worst);
    /* single mode, by index and by point */
    pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
    cfg.mode = PSEQ_ENV_SINGLE;
    cfg.probe = 7;
    pseq_env1d_t *single = NULL;
    char msg[256];
    assert_int_equal(pseq_env1d_create(&single, v, &cfg, msg), PSEQ_OK);
    double P[3] = { 0.1, 0.2, 0.3 }, d[3] = { 0, 1, 0 };
    float rgb[3];
    pseq_environment1d(single, P, d, rgb);
    assert_true(fabs(rgb[0] - synth_probe_z(&c, 7)) < 1e-7);
    pseq_env1d_destroy(&single);
    cfg.probe_by_point = 1;
    cfg.point[2] = synth_probe_z(&c, 30) + 0.001;
    assert_int_equal(pseq_env1d_create(&single, v, &cfg, msg), PSEQ_OK);
    assert_int_equal(pseq_env1d_probe_at(single, P), 30);
    pseq_environment1d(single, P, d, rgb);
    assert_true(fabs(rgb[0] - synth_probe_z(&c, 30)) < 1e-7);
    pseq_env1d_destroy(&single);
    /* out of range */
    cfg.probe_by_point = 0;
    cfg.probe = 41;
    assert_int_equal(pseq_env1d_create(&single, v, &cfg, msg), PSEQ_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(msg, "probe 41"));
    pseq_env1d_destroy(&rep);
    pseq_env1d_destroy(&near);
    pseq_env_volume_close(&v);
}

/* A probe whose camera sits on the −z side (rig rotated half a turn about
 * y): the offset then points down the axis. */
static void test_camera_facing_back(void **state)
{
    (void)state;
    synth_capture_t c;
    synth_capture_default(&c);
    c.width = 16;
    c.height = 8;
    c.count = 21;
    double axis[3] = { 0, 1, 0 };
    pseq_quat_from_axis_angle(axis, PSEQ_PI, c.orientation);
    char path[512];
    path_in_tmp(path, sizeof path, "back.pseq");
    write_position_volume(path, &c);
    pseq_env_volume_t *v = open_volume(path);
    pseq_env1d_t *rep = make_lookup(v, PSEQ_ENV_REPROJECTED);
    double P[3] = { 0, 0, 0.05 }, d[3] = { 0.6, 0, -0.8 };
    float rgb[3];
    pseq_environment1d(rep, P, d, rgb);
    /* camera direction is −z: cos θ = d·(−z) = 0.8, viewpoint at z_k − σ, so z_k = z_P + σ */
    double sigma = c.radius_m / (2 * cos(acos(0.8) / 2));
    assert_true(fabs(rgb[0] - (0.05 + sigma)) < 1e-6);
    pseq_env1d_destroy(&rep);
    pseq_env_volume_close(&v);
}

/* Rays whose line crosses the capture axis inside the captured range: the
 * 1-D light field holds them exactly, up to sampling. */
typedef struct errors {
    double reprojected, nearest, no_offset;
} errors_t;

static errors_t field_errors(synth_capture_t *c, const synth_field_t *f, int count)
{
    char path[512], path0[512];
    path_in_tmp(path, sizeof path, "field.pseq");
    path_in_tmp(path0, sizeof path0, "field-no-offset.pseq");
    size_t n = (size_t)c->width * c->height * 3 * c->count;
    float *px = malloc(n * sizeof *px);
    assert_int_equal(synth_capture_pixels(f, c, px), PSEQ_OK);
    assert_int_equal(synth_write_pixels(path, c, px), PSEQ_OK);
    synth_capture_t c0 = *c;
    c0.radius_m = 0; /* same pixels, but the volume claims no sphere: no offset */
    assert_int_equal(synth_write_pixels(path0, &c0, px), PSEQ_OK);
    free(px);
    pseq_env_volume_t *v = open_volume(path), *v0 = open_volume(path0);
    pseq_env1d_t *rep = make_lookup(v, PSEQ_ENV_REPROJECTED), *near = make_lookup(v, PSEQ_ENV_NEAREST),
                 *rep0 = make_lookup(v0, PSEQ_ENV_REPROJECTED);
    uint64_t seed = 99;
    double se[3] = { 0, 0, 0 }, ss = 0;
    for (int k = 0; k < count; k++) {
        /* a point up to 0.3 m off the axis and a direction through an axis point */
        double zp = -0.25 + 0.5 * synth_uniform(&seed), za = -0.25 + 0.5 * synth_uniform(&seed);
        double ang = 2 * PSEQ_PI * synth_uniform(&seed), rho = 0.3 * synth_uniform(&seed);
        double P[3] = { rho * cos(ang), rho * sin(ang), zp }, A[3] = { 0, 0, za }, d[3];
        double sign = synth_uniform(&seed) < 0.5 ? 1 : -1; /* towards the axis or away from it */
        for (int i = 0; i < 3; i++)
            d[i] = (A[i] - P[i]) * sign;
        /* within 60° of the axis the walls are seen so obliquely that the
         * slices' angular sampling, not the lookup, would decide the error */
        if (!(pseq_normalize3(d) > 0) || fabs(d[2]) > 0.5)
            continue;
        float truth[3], a[3], b[3], z[3];
        synth_radiance(f, P, d, truth);
        pseq_environment1d(rep, P, d, a);
        pseq_environment1d(near, P, d, b);
        pseq_environment1d(rep0, P, d, z);
        for (int i = 0; i < 3; i++) {
            se[0] += (a[i] - truth[i]) * (a[i] - truth[i]);
            se[1] += (b[i] - truth[i]) * (b[i] - truth[i]);
            se[2] += (z[i] - truth[i]) * (z[i] - truth[i]);
            ss += truth[i] * truth[i];
        }
    }
    errors_t r = { sqrt(se[0] / ss), sqrt(se[1] / ss), sqrt(se[2] / ss) };
    pseq_env1d_destroy(&rep);
    pseq_env1d_destroy(&near);
    pseq_env1d_destroy(&rep0);
    pseq_env_volume_close(&v);
    pseq_env_volume_close(&v0);
    return r;
}

static void check_field(uint32_t mapping, uint32_t pixel_type, uint32_t viewing, const char *what)
{
    synth_capture_t c;
    synth_capture_default(&c);
    c.mapping = mapping;
    c.pixel_type = pixel_type;
    c.viewing = viewing;
    c.radius_m = 0.08;
    c.distance_m = 0.4;
    c.count = 48;
    c.width = 192;
    c.height = 96;
    if (mapping == PSEQ_MAP_OCTAHEDRAL)
        c.width = c.height = 128;
    synth_field_t f;
    synth_field_default(&f);
    f.period_z = 0.5;
    errors_t e = field_errors(&c, &f, 20000);
    printf("%s: relative RMSE reprojected %.4f, nearest %.4f, reprojected without offset %.4f\n", what,
           e.reprojected, e.nearest, e.no_offset);
    assert_true(e.reprojected < 0.02);
    assert_true(e.reprojected * 3 < e.nearest);
    assert_true(e.reprojected * 2 < e.no_offset);
}

static void test_field_latlong_orthographic(void **state)
{
    (void)state;
    check_field(PSEQ_MAP_LATLONG, PSEQ_PIXEL_FLOAT, PSEQ_VIEW_ORTHOGRAPHIC, "latlong float orthographic");
}

static void test_field_octahedral_perspective_half(void **state)
{
    (void)state;
    check_field(PSEQ_MAP_OCTAHEDRAL, PSEQ_PIXEL_HALF, PSEQ_VIEW_PERSPECTIVE, "octahedral half perspective");
}

/* Slices whose texels hold their own centre direction: a bilinear lookup
 * anywhere, edges and poles included, returns (nearly) the direction asked
 * for. A wrong fold or wrap would blend far-away texels. */
static void check_borders(uint32_t mapping, uint32_t w, uint32_t h)
{
    synth_capture_t c;
    synth_capture_default(&c);
    c.mapping = mapping;
    c.width = w;
    c.height = h;
    c.count = 1;
    float *px = malloc((size_t)w * h * 3 * sizeof *px);
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            double d[3];
            pseq_mapping_direction(mapping, (x + 0.5) / w, (y + 0.5) / h, d);
            for (int i = 0; i < 3; i++)
                px[3 * ((size_t)y * w + x) + i] = (float)d[i];
        }
    char path[512];
    path_in_tmp(path, sizeof path, "borders.pseq");
    assert_int_equal(synth_write_pixels(path, &c, px), PSEQ_OK);
    free(px);
    pseq_env_volume_t *v = open_volume(path);
    uint64_t seed = 7;
    double worst = 0;
    for (int n = 0; n < 200000; n++) {
        double z = 2 * synth_uniform(&seed) - 1, a = 2 * PSEQ_PI * synth_uniform(&seed), r = sqrt(1 - z * z);
        double d[3] = { r * cos(a), r * sin(a), z };
        float got[3];
        pseq_env_volume_environment(v, 0, d, got);
        double g[3] = { got[0], got[1], got[2] };
        pseq_normalize3(g);
        double ang = acos(fmin(1.0, pseq_dot3(g, d)));
        if (ang > worst)
            worst = ang;
    }
    /* a texel spans π/h in latitude (2/h of the square for octahedral) */
    double texel = mapping == PSEQ_MAP_LATLONG ? PSEQ_PI / h : PSEQ_PI / h * 1.6;
    printf("borders %s %ux%u: worst angle %.4f rad, texel %.4f\n", pseq_mapping_name(mapping), w, h, worst, texel);
    assert_true(worst < texel);
    pseq_env_volume_close(&v);
}

static void test_borders(void **state)
{
    (void)state;
    check_borders(PSEQ_MAP_LATLONG, 64, 32);
    check_borders(PSEQ_MAP_OCTAHEDRAL, 32, 32);
}

static void test_placement(void **state)
{
    (void)state;
    synth_capture_t c;
    synth_capture_default(&c);
    c.width = 32;
    c.height = 16;
    c.count = 16;
    synth_field_t f;
    synth_field_default(&f);
    char path[512];
    path_in_tmp(path, sizeof path, "placed.pseq");
    assert_int_equal(synth_write_volume(path, &f, &c), PSEQ_OK);
    pseq_env_volume_t *v = open_volume(path);
    pseq_env1d_t *plain = make_lookup(v, PSEQ_ENV_REPROJECTED), *placed = NULL;
    pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
    double ax[3] = { 0.3, 0.8, -0.2 };
    pseq_normalize3(ax);
    pseq_quat_from_axis_angle(ax, 1.1, cfg.placement.rotate);
    cfg.placement.translate[0] = 2;
    cfg.placement.translate[1] = -1;
    cfg.placement.translate[2] = 0.5;
    cfg.placement.scale = 2.5;
    cfg.intensity = 3;
    char msg[256];
    assert_int_equal(pseq_env1d_create(&placed, v, &cfg, msg), PSEQ_OK);
    uint64_t seed = 5;
    for (int n = 0; n < 1000; n++) {
        double P[3] = { synth_uniform(&seed) - 0.5, synth_uniform(&seed) - 0.5, synth_uniform(&seed) - 0.5 };
        double d[3] = { synth_uniform(&seed) - 0.5, synth_uniform(&seed) - 0.5, synth_uniform(&seed) - 0.5 };
        pseq_normalize3(d);
        double Ps[3], ds[3];
        pseq_quat_rotate(cfg.placement.rotate, P, Ps);
        pseq_quat_rotate(cfg.placement.rotate, d, ds);
        for (int i = 0; i < 3; i++)
            Ps[i] = cfg.placement.translate[i] + cfg.placement.scale * Ps[i];
        float a[3], b[3];
        pseq_environment1d(plain, P, d, a);
        pseq_environment1d(placed, Ps, ds, b);
        for (int i = 0; i < 3; i++)
            assert_true(fabs(3 * a[i] - b[i]) < 1e-4 * (1 + fabs(b[i])));
    }
    double o[3], dir[3], z0, z1;
    pseq_env1d_axis(placed, o, dir, &z0, &z1);
    assert_true(fabs(o[0] - 2) < 1e-12 && fabs(o[1] + 1) < 1e-12 && fabs(o[2] - 0.5) < 1e-12);
    assert_true(fabs(z0 - 2.5 * c.z_first) < 1e-12 && fabs(z1 - 2.5 * c.z_last) < 1e-12);
    cfg.placement.scale = 0;
    pseq_env1d_destroy(&placed);
    assert_int_equal(pseq_env1d_create(&placed, v, &cfg, msg), PSEQ_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(msg, "scale"));
    pseq_env1d_destroy(&plain);
    pseq_env_volume_close(&v);
}

typedef struct thread_job {
    const pseq_env1d_t *e;
    uint64_t seed;
    float *out;
    int n;
} thread_job_t;

static void *lookups(void *arg)
{
    thread_job_t *j = arg;
    uint64_t s = j->seed;
    for (int i = 0; i < j->n; i++) {
        double P[3] = { synth_uniform(&s) - 0.5, synth_uniform(&s) - 0.5, synth_uniform(&s) - 0.5 };
        double d[3] = { synth_uniform(&s) - 0.5, synth_uniform(&s) - 0.5, synth_uniform(&s) - 0.5 };
        pseq_environment1d(j->e, P, d, j->out + 3 * i);
    }
    return NULL;
}

static void test_no_allocation_and_threads(void **state)
{
    (void)state;
    synth_capture_t c;
    synth_capture_default(&c);
    c.width = 32;
    c.height = 16;
    c.count = 16;
    c.pixel_type = PSEQ_PIXEL_HALF;
    synth_field_t f;
    synth_field_default(&f);
    char path[512];
    path_in_tmp(path, sizeof path, "threads.pseq");
    assert_int_equal(synth_write_volume(path, &f, &c), PSEQ_OK);
    pseq_env_volume_t *v = open_volume(path);
    assert_int_equal(pseq_env_volume_is_mapped(v), 1);
    int n = 50000;
    for (int mode = 0; mode <= PSEQ_ENV_REPROJECTED; mode++) {
        pseq_env1d_t *e = make_lookup(v, mode);
        float *one = malloc(sizeof *one * 3 * n * 2), *two = malloc(sizeof *two * 3 * n * 2);
        long before = allocations;
        thread_job_t a = { e, 1, one, n }, b = { e, 2, one + 3 * n, n };
        lookups(&a);
        lookups(&b);
        assert_int_equal(allocations, before);
        pthread_t t1, t2;
        thread_job_t c1 = { e, 1, two, n }, c2 = { e, 2, two + 3 * n, n };
        pthread_create(&t1, NULL, lookups, &c1);
        pthread_create(&t2, NULL, lookups, &c2);
        pthread_join(t1, NULL);
        pthread_join(t2, NULL);
        assert_memory_equal(one, two, sizeof *one * 3 * n * 2);
        free(one);
        free(two);
        pseq_env1d_destroy(&e);
    }
    pseq_env_volume_close(&v);
}


/* A small bright sphere in the field: triangulated from the probes within a
 * centimetre, and environment1D shows it to off-axis points in the direction
 * the apparent viewpoint predicts (spec/environment1d.md §7.2). */
static void test_find_sources(void **state)
{
    (void)state;
    synth_capture_t c;
    synth_field_t f;
    synth_spot_default(&f, &c);
    const double *X = f.spot;
    char path[512];
    path_in_tmp(path, sizeof path, "spot.pseq");
    assert_int_equal(synth_write_volume(path, &f, &c), PSEQ_OK);
    pseq_env_volume_t *v = open_volume(path);
    for (int mode = PSEQ_ENV_NEAREST; mode <= PSEQ_ENV_REPROJECTED; mode++) {
        pseq_env1d_t *e = make_lookup(v, mode);
        pseq_point_source_t src[4];
        size_t n = 0;
        assert_int_equal(pseq_env1d_find_sources(e, src, 4, &n), PSEQ_OK);
        assert_int_equal(n, 1);
        double err = sqrt(pow(src[0].position[0] - X[0], 2) + pow(src[0].position[1] - X[1], 2) +
                          pow(src[0].position[2] - X[2], 2));
        printf("%s: source at (%.4f %.4f %.4f), %.1f mm off, radius %.4f rad\n", pseq_env_mode_name(mode),
               src[0].position[0], src[0].position[1], src[0].position[2], 1000 * err, src[0].radius_rad);
        assert_true(err < 0.01);
        /* from points off the axis the lookup shows it where predicted */
        uint64_t seed = 3;
        int seen = 0, tries = 200;
        for (int k = 0; k < tries; k++) {
            double P[3] = { 0.3 * (synth_uniform(&seed) - 0.5), 0.3 * (synth_uniform(&seed) - 0.5),
                            0.5 * (synth_uniform(&seed) - 0.5) }, V[3], d[3];
            pseq_env1d_apparent_viewpoint(e, P, src[0].position, V);
            for (int i = 0; i < 3; i++)
                d[i] = src[0].position[i] - V[i];
            float rgb[3];
            pseq_environment1d(e, P, d, rgb);
            seen += rgb[1] > 200;
        }
        printf("  seen in the predicted direction from %d of %d off-axis points\n", seen, tries);
        assert_true(seen >= tries * 9 / 10);
        /* the light's density (tables, and the source's image in the probes)
         * integrates to one, and E[L/p] is the irradiance-free integral ∫L dω */
        pseq_env_light_options_t lo = PSEQ_ENV_LIGHT_OPTIONS;
        pseq_env_light_t *el = NULL;
        assert_int_equal(pseq_env_light_create(&el, e, &lo), PSEQ_OK);
        const pseq_light_t *L = pseq_env_light_get(el);
        assert_int_equal(L->source_count, 1);
        double pts[2][3] = { { 0.05, -0.04, 0.1 }, { -0.03, 0.06, -0.2 } };
        for (int k = 0; k < 2; k++) {
            pseq_light_point_t lp;
            pseq_light_prepare(L, pts[k], &lp);
            int m = 1600;
            double norm = 0, truth = 0;
            for (int j = 0; j < m; j++) {
                double t0 = PSEQ_PI * j / m, t1 = PSEQ_PI * (j + 1) / m, tm = 0.5 * (t0 + t1);
                double om = (cos(t0) - cos(t1)) * PSEQ_PI / m;
                for (int i = 0; i < 2 * m; i++) {
                    double ph = PSEQ_PI * (i + 0.5) / m, d[3] = { sin(tm) * cos(ph), cos(tm), sin(tm) * sin(ph) };
                    norm += pseq_light_pdf_at(L, &lp, d) * om;
                    float rgb[3];
                    pseq_environment1d(e, pts[k], d, rgb);
                    truth += rgb[1] * om;
                }
            }
            double sum = 0, sum2 = 0;
            int samples = 100000, bad = 0;
            for (int i = 0; i < samples; i++) {
                double u[3] = { synth_uniform(&seed), synth_uniform(&seed), synth_uniform(&seed) }, d[3], pdf;
                double x = 0;
                if (pseq_light_sample_at(L, &lp, u, d, &pdf)) {
                    bad += fabs(pdf - pseq_light_pdf_at(L, &lp, d)) > 1e-6 * pdf;
                    float rgb[3];
                    pseq_environment1d(e, pts[k], d, rgb);
                    x = rgb[1] / pdf;
                }
                sum += x;
                sum2 += x * x;
            }
            double mean = sum / samples, sd = sqrt((sum2 / samples - mean * mean) / samples);
            printf("  light density at point %d: integral %.4f, E[L/p] %.4f ± %.4f, quadrature %.4f, "
                   "relative sd per sample %.2f\n", k, norm, mean, sd, truth, sd * sqrt(samples) / mean);
            assert_int_equal(bad, 0);
            assert_true(fabs(norm - 1) < 0.01);
            assert_true(fabs(mean - truth) < 4 * sd + 0.01 * truth);
        }
        pseq_env_light_free(&el);
        pseq_env1d_destroy(&e);
    }
    pseq_env_volume_close(&v);
}

/* One probe's light (the single mode, traditional IBL) on a latlong volume
 * with a small bright source: the default tables (cells of half a texel,
 * spec/environment1d.md §7.1) are a density (integral 1 by quadrature,
 * sampling and density agree), E[L/p] is ∫L dω, and their relative variance
 * per sample of L/p, ∫L²/p dω / (∫L dω)² − 1 by quadrature, is well below
 * that of tables of 2×2 texels a cell (the default before issue 14). */
static double single_light_check(const pseq_env1d_t *e, uint32_t rows, const double P[3], uint64_t *seed)
{
    pseq_env_light_options_t lo = PSEQ_ENV_LIGHT_OPTIONS;
    lo.table_rows = rows;
    pseq_env_light_t *el = NULL;
    assert_int_equal(pseq_env_light_create(&el, e, &lo), PSEQ_OK);
    const pseq_light_t *L = pseq_env_light_get(el);
    pseq_light_point_t lp;
    pseq_light_prepare(L, P, &lp);
    int m = 1024;
    double norm = 0, truth = 0, second = 0;
    for (int j = 0; j < m; j++) {
        double t0 = PSEQ_PI * j / m, t1 = PSEQ_PI * (j + 1) / m, tm = 0.5 * (t0 + t1);
        double om = (cos(t0) - cos(t1)) * PSEQ_PI / m;
        for (int i = 0; i < 2 * m; i++) {
            double ph = PSEQ_PI * (i + 0.5) / m, d[3] = { sin(tm) * cos(ph), cos(tm), sin(tm) * sin(ph) };
            double p = pseq_light_pdf_at(L, &lp, d);
            float rgb[3];
            pseq_environment1d(e, P, d, rgb);
            double y = 0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2];
            norm += p * om;
            truth += y * om;
            second += y > 0 ? (p > 0 ? y * y / p * om : INFINITY) : 0;
        }
    }
    double sum = 0, sum2 = 0;
    int samples = 50000, bad = 0;
    for (int i = 0; i < samples; i++) {
        double u[3] = { synth_uniform(seed), synth_uniform(seed), synth_uniform(seed) }, d[3], pdf, x = 0;
        if (pseq_light_sample_at(L, &lp, u, d, &pdf)) {
            bad += fabs(pdf - pseq_light_pdf_at(L, &lp, d)) > 1e-6 * pdf;
            float rgb[3];
            pseq_environment1d(e, P, d, rgb);
            x = (0.2126 * rgb[0] + 0.7152 * rgb[1] + 0.0722 * rgb[2]) / pdf;
        }
        sum += x;
        sum2 += x * x;
    }
    double mean = sum / samples, sd = sqrt((sum2 / samples - mean * mean) / samples);
    double var = second / (truth * truth) - 1;
    printf("  single, %s rows: integral %.4f, E[L/p] %.4f ± %.4f, quadrature %.4f, relative variance per "
           "sample %.4f\n", rows ? "coarse" : "default", norm, mean, sd, truth, var);
    assert_int_equal(bad, 0);
    assert_true(fabs(norm - 1) < 0.01);
    assert_true(fabs(mean - truth) < 4 * sd + 0.005 * truth);
    pseq_env_light_free(&el);
    return var;
}

static void test_single_light_tables(void **state)
{
    (void)state;
    synth_capture_t c;
    synth_field_t f;
    synth_spot_default(&f, &c);
    c.count = 8;
    char path[512];
    path_in_tmp(path, sizeof path, "single.pseq");
    assert_int_equal(synth_write_volume(path, &f, &c), PSEQ_OK);
    pseq_env_volume_t *v = open_volume(path);
    pseq_env1d_t *e = make_lookup(v, PSEQ_ENV_SINGLE);
    uint64_t seed = 11;
    double P[3] = { 0.02, -0.03, 0.05 };
    double fine = single_light_check(e, 0, P, &seed);
    double coarse = single_light_check(e, c.height / 2, P, &seed);
    assert_true(fine < 0.5 * coarse);
    pseq_env1d_destroy(&e);
    pseq_env_volume_close(&v);
}

static void test_bad_input(void **state)
{
    (void)state;
    pseq_env_volume_t *v = NULL;
    char path[512];
    path_in_tmp(path, sizeof path, "missing.pseq");
    assert_int_equal(pseq_env_volume_open(&v, path, 0, 0), PSEQ_ERR_IO);
    printf("%s\n", pseq_env_volume_message(v));
    assert_non_null(strstr(pseq_env_volume_message(v), "missing.pseq"));
    pseq_env_volume_close(&v);
    /* a container without a volume */
    path_in_tmp(path, sizeof path, "empty.pseq");
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, NULL), PSEQ_OK);
    pseq_kv_t kv = { "name", "no volume here" };
    assert_int_equal(pseq_write_session(w, &kv, 1), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    assert_int_equal(pseq_env_volume_open(&v, path, 0, 0), PSEQ_ERR_NOT_FOUND);
    assert_non_null(strstr(pseq_env_volume_message(v), "no probe volume"));
    pseq_env_volume_close(&v);
    /* a second volume that is not there */
    synth_capture_t c;
    synth_capture_default(&c);
    c.width = 8;
    c.height = 4;
    c.count = 2;
    path_in_tmp(path, sizeof path, "one.pseq");
    write_position_volume(path, &c);
    assert_int_equal(pseq_env_volume_open(&v, path, 1, 0), PSEQ_ERR_NOT_FOUND);
    pseq_env_volume_close(&v);
    assert_null(v);
}

int main(void)
{
    tmpdir = mkdtemp(dir_template);
    if (!tmpdir)
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_offset_orthographic),
        cmocka_unit_test(test_offset_perspective),
        cmocka_unit_test(test_slice_search),
        cmocka_unit_test(test_camera_facing_back),
        cmocka_unit_test(test_field_latlong_orthographic),
        cmocka_unit_test(test_field_octahedral_perspective_half),
        cmocka_unit_test(test_borders),
        cmocka_unit_test(test_placement),
        cmocka_unit_test(test_no_allocation_and_threads),
        cmocka_unit_test(test_find_sources),
        cmocka_unit_test(test_single_light_tables),
        cmocka_unit_test(test_bad_input),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    if (system(cmd) != 0)
        rc = rc ? rc : 1;
    return rc;
}
