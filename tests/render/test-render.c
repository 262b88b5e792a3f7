/* test-render.c — the path tracer against answers known in closed form:
 *  - furnace: convex objects under uniform radiance L reflect exactly
 *    albedo·L (diffuse ρ, mirror its colour, glossy its directional albedo
 *    from quadrature), with and without light sampling;
 *  - MIS: a small, very bright emitter rendered with light sampling + MIS
 *    and with BSDF sampling alone agree in the mean, and the MIS image has
 *    no fireflies;
 *  - shadows, OBJ meshes, motion;
 *  - determinism: regions, thread counts and repeated runs give
 *    bit-identical pixels. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "render/bsdf.h"
#include "render/pseq_light.h"
#include "libformat/util/vecmath.h"
#include "render/pseq_render.h"

static void uniform_radiance(const void *ctx, const double P[3], const double d[3], float rgb[3])
{
    (void)P;
    (void)d;
    const float *c = ctx;
    rgb[0] = c[0];
    rgb[1] = c[1];
    rgb[2] = c[2];
}

static pseq_render_scene_t *sphere_scene(pseq_material_t m, uint32_t size)
{
    pseq_render_scene_t *s = NULL;
    assert_int_equal(pseq_render_scene_new(&s), PSEQ_OK);
    uint32_t mat;
    assert_int_equal(pseq_render_scene_add_material(s, &m, &mat), PSEQ_OK);
    pseq_shape_t sh = { 0 };
    sh.type = PSEQ_SHAPE_SPHERE;
    sh.radius = 1;
    assert_int_equal(pseq_render_scene_add_object(s, &sh, NULL, mat, NULL, 0, NULL), PSEQ_OK);
    pseq_camera_desc_t cam = { PSEQ_CAMERA_ORTHOGRAPHIC, { 0, 0, 5 }, { 0, 0, 0 }, { 0, 1, 0 }, 0, 2.2, size, size };
    assert_int_equal(pseq_render_scene_set_camera(s, &cam), PSEQ_OK);
    return s;
}

/* Mean of channel c over the pixels within radius r (in pixels) of the centre. */
static double centre_mean(const float *rgba, uint32_t size, double r, int c, double *sd)
{
    double s = 0, s2 = 0;
    int n = 0;
    for (uint32_t y = 0; y < size; y++)
        for (uint32_t x = 0; x < size; x++) {
            double dx = x + 0.5 - size / 2.0, dy = y + 0.5 - size / 2.0;
            if (dx * dx + dy * dy > r * r)
                continue;
            double v = rgba[4 * (y * size + x) + c];
            s += v;
            s2 += v * v;
            n++;
        }
    double mean = s / n;
    if (sd)
        *sd = sqrt(fmax(0.0, s2 / n - mean * mean) / n);
    return mean;
}

static pseq_dir_tables_t *uniform_tables(const float *c)
{
    pseq_dir_tables_options_t o = PSEQ_DIR_TABLES_OPTIONS;
    o.nu = 16;
    o.nv = 8;
    pseq_dir_tables_t *t = NULL;
    assert_int_equal(pseq_dir_tables_build(&t, &o, uniform_radiance, c), PSEQ_OK);
    return t;
}

static void furnace(pseq_material_t m, double expect, int sampled, const char *what)
{
    static const float white[3] = { 1, 1, 1 };
    uint32_t size = 32;
    pseq_render_scene_t *s = sphere_scene(m, size);
    pseq_dir_tables_t *t = sampled ? uniform_tables(white) : NULL;
    pseq_light_t light = { .radiance = uniform_radiance, .ctx = white, .tables = t, .emitters = NULL, .emitter_count = 0, .emitter_share = 0 };
    pseq_render_options_t o = PSEQ_RENDER_OPTIONS;
    o.samples = 64;
    o.max_depth = 4;
    o.threads = 2;
    float *img = malloc(sizeof *img * 4 * size * size);
    assert_int_equal(pseq_render_frame(s, 0, &light, &o, img), PSEQ_OK);
    double sd, mean = centre_mean(img, size, size * 0.12, 1, &sd);
    double alpha = centre_mean(img, size, size * 0.3, 3, NULL);
    printf("furnace %s (%s): %.5f ± %.5f, expected %.5f\n", what, sampled ? "MIS" : "BSDF only", mean, sd, expect);
    assert_true(fabs(mean - expect) < 4 * sd + 2e-3);
    assert_true(alpha == 1);
    /* outside the sphere: no backplate, alpha 0 */
    assert_true(img[3] == 0 && img[0] == 0);
    free(img);
    pseq_dir_tables_free(&t);
    pseq_render_scene_free(&s);
}

/* Directional albedo of a material at normal incidence, by quadrature. */
static double albedo_normal(pseq_material_t m)
{
    double wo[3] = { 0, 0, 1 }, sum = 0;
    int n = 2000;
    for (int j = 0; j < n; j++) {
        double t0 = PSEQ_PI / 2 * j / n, t1 = PSEQ_PI / 2 * (j + 1) / n, tm = 0.5 * (t0 + t1);
        double wi[3] = { sin(tm), 0, cos(tm) }, f[3], pdf;
        bsdf_eval(&m, wo, wi, f, &pdf);
        sum += f[1] * cos(tm) * 2 * PSEQ_PI * (cos(t0) - cos(t1));
    }
    return sum;
}

static void test_furnace(void **state)
{
    (void)state;
    pseq_material_t diffuse = { PSEQ_MATERIAL_DIFFUSE, { 0.5f, 0.5f, 0.5f }, 0 };
    pseq_material_t mirror = { PSEQ_MATERIAL_MIRROR, { 0.8f, 0.8f, 0.8f }, 0 };
    pseq_material_t glossy = { PSEQ_MATERIAL_GLOSSY, { 1, 1, 1 }, 0.3f };
    furnace(diffuse, 0.5, 0, "diffuse");
    furnace(diffuse, 0.5, 1, "diffuse");
    furnace(mirror, 0.8, 1, "mirror");
    /* near the centre of an orthographic view θo ≈ 0 (within 7°) */
    furnace(glossy, albedo_normal(glossy), 1, "glossy α 0.3");
    furnace(glossy, albedo_normal(glossy), 0, "glossy α 0.3");
}

/* A dim sky and a tiny, very bright emitter above a diffuse floor. */
typedef struct spot_light {
    pseq_rect_emitter_t e;
} spot_light_t;

static void spot_radiance(const void *ctx, const double P[3], const double d[3], float rgb[3])
{
    const spot_light_t *l = ctx;
    rgb[0] = rgb[1] = rgb[2] = 0.05f;
    double dn = pseq_dot3(d, l->e.normal);
    if (dn >= 0)
        return;
    double cp[3] = { l->e.center[0] - P[0], l->e.center[1] - P[1], l->e.center[2] - P[2] };
    double t = pseq_dot3(cp, l->e.normal) / dn;
    if (t <= 0)
        return;
    double x[3] = { P[0] + t * d[0] - l->e.center[0], P[1] + t * d[1] - l->e.center[1],
                    P[2] + t * d[2] - l->e.center[2] };
    if (fabs(pseq_dot3(x, l->e.half_u)) <= pseq_dot3(l->e.half_u, l->e.half_u) &&
        fabs(pseq_dot3(x, l->e.half_v)) <= pseq_dot3(l->e.half_v, l->e.half_v))
        memcpy(rgb, l->e.radiance, sizeof(float) * 3);
}

static pseq_render_scene_t *floor_scene(uint32_t size, int with_ball)
{
    pseq_render_scene_t *s = NULL;
    assert_int_equal(pseq_render_scene_new(&s), PSEQ_OK);
    pseq_material_t m = { PSEQ_MATERIAL_DIFFUSE, { 0.7f, 0.7f, 0.7f }, 0 };
    pseq_material_t g = { PSEQ_MATERIAL_GLOSSY, { 0.9f, 0.9f, 0.9f }, 0.2f };
    uint32_t mat, gm;
    assert_int_equal(pseq_render_scene_add_material(s, &m, &mat), PSEQ_OK);
    assert_int_equal(pseq_render_scene_add_material(s, &g, &gm), PSEQ_OK);
    pseq_shape_t floor = { 0 };
    floor.type = PSEQ_SHAPE_RECTANGLE;
    floor.half_u[0] = 2;
    floor.half_v[2] = 2;
    assert_int_equal(pseq_render_scene_add_object(s, &floor, NULL, mat, NULL, 0, NULL), PSEQ_OK);
    if (with_ball) {
        pseq_shape_t ball = { 0 };
        ball.type = PSEQ_SHAPE_SPHERE;
        ball.center[1] = 0.3;
        ball.radius = 0.3;
        assert_int_equal(pseq_render_scene_add_object(s, &ball, NULL, gm, NULL, 0, NULL), PSEQ_OK);
    }
    pseq_camera_desc_t cam = { PSEQ_CAMERA_PERSPECTIVE, { 0, 2.5, 2.5 }, { 0, 0, 0 }, { 0, 1, 0 }, 50, 1, size, size };
    assert_int_equal(pseq_render_scene_set_camera(s, &cam), PSEQ_OK);
    return s;
}

static void stats(const float *img, size_t n, double *mean, double *max, double *relsd)
{
    double s = 0, s2 = 0, m = 0;
    for (size_t i = 0; i < n; i++) {
        double v = img[4 * i + 1];
        s += v;
        s2 += v * v;
        if (v > m)
            m = v;
    }
    *mean = s / n;
    *max = m;
    *relsd = sqrt(fmax(0.0, s2 / n - *mean * *mean)) / *mean;
}

/* Render `l` at `spp` samples; returns the image (free it). */
static float *render_with(pseq_render_scene_t *s, const pseq_light_t *l, uint32_t spp, uint64_t seed, uint32_t size)
{
    pseq_render_options_t ro = PSEQ_RENDER_OPTIONS;
    ro.max_depth = 2;
    ro.threads = 2;
    ro.samples = spp;
    ro.seed = seed;
    float *img = malloc(sizeof *img * 4 * size * size);
    assert_int_equal(pseq_render_frame(s, 0, l, &ro, img), PSEQ_OK);
    return img;
}

/* Pixels far above a reference of many more samples, and the relative RMS difference. */
static int fireflies(const float *a, const float *ref, size_t n, double *rel)
{
    double se = 0, ss = 0, mean = 0;
    for (size_t i = 0; i < n; i++)
        mean += ref[4 * i + 1] / n;
    int fire = 0;
    for (size_t i = 0; i < n; i++) {
        double va = a[4 * i + 1], vb = ref[4 * i + 1];
        se += (va - vb) * (va - vb);
        ss += vb * vb;
        /* a light sample the light's density failed to expect is worth
         * L·f/p_bsdf, hundreds of times a pixel's value: count those */
        if (va > 10 * vb + mean)
            fire++;
    }
    *rel = sqrt(se / ss);
    return fire;
}

static pseq_dir_tables_t *spot_tables(spot_light_t *spot)
{
    pseq_dir_tables_options_t o = PSEQ_DIR_TABLES_OPTIONS;
    o.nu = 256;
    o.nv = 128;
    o.subsamples = 2;
    pseq_dir_tables_t *t = NULL;
    assert_int_equal(pseq_dir_tables_build(&t, &o, spot_radiance, spot), PSEQ_OK);
    return t;
}

static void test_mis_unbiased(void **state)
{
    (void)state;
    uint32_t size = 24;
    size_t n = (size_t)size * size;
    pseq_render_scene_t *s = floor_scene(size, 1);
    /* a source large enough for BSDF sampling alone to converge */
    spot_light_t spot = { { { 0.8, 1.5, 0 }, { 0.3, 0, 0 }, { 0, 0, 0.3 }, { 0, -1, 0 }, { 20, 20, 20 } } };
    pseq_dir_tables_t *t = spot_tables(&spot);
    pseq_light_t mis = { .radiance = spot_radiance, .ctx = &spot, .tables = t, .emitters = &spot.e, .emitter_count = 1, .emitter_share = 0.5 };
    pseq_light_t bsdf_only = { .radiance = spot_radiance, .ctx = &spot, .tables = NULL, .emitters = NULL, .emitter_count = 0, .emitter_share = 0 };
    float *a = render_with(s, &mis, 256, 1, size), *b = render_with(s, &bsdf_only, 4096, 2, size);
    double ma, xa, sa, mb, xb, sb;
    stats(a, n, &ma, &xa, &sa);
    stats(b, n, &mb, &xb, &sb);
    printf("area source: MIS (256 spp) mean %.5f; BSDF only (4096 spp) mean %.5f\n", ma, mb);
    assert_true(fabs(ma - mb) < 0.015 * mb);
    free(a);
    free(b);
    pseq_dir_tables_free(&t);
    pseq_render_scene_free(&s);
}

static void test_mis_small_bright_source(void **state)
{
    (void)state;
    uint32_t size = 24;
    size_t n = (size_t)size * size;
    pseq_render_scene_t *s = floor_scene(size, 1);
    /* 4 cm × 4 cm at 1.5 m, 40 000 times the sky: a projector's lens */
    spot_light_t spot = { { { 0.8, 1.5, 0 }, { 0.02, 0, 0 }, { 0, 0, 0.02 }, { 0, -1, 0 }, { 2000, 2000, 2000 } } };
    pseq_dir_tables_t *t = spot_tables(&spot);
    pseq_light_t with_emitter = { .radiance = spot_radiance, .ctx = &spot, .tables = t, .emitters = &spot.e, .emitter_count = 1, .emitter_share = 0.5 };
    /* tables and a point-source cone: how a probe volume light, which knows
     * no emitters but triangulates compact sources, finds it */
    pseq_point_source_t src = { { 0.8, 1.5, 0 }, 0.03, 1.0 };
    pseq_light_t tables_only = { .radiance = spot_radiance, .ctx = &spot, .tables = t, .sources = &src,
                                 .source_count = 1, .source_share = 0.5 };
    float *ref = render_with(s, &with_emitter, 1024, 7, size);
    float *a = render_with(s, &with_emitter, 16, 1, size), *b = render_with(s, &tables_only, 16, 1, size);
    double mr, xr, sr, ma, xa, sa, mb, xb, sb, ra, rb;
    stats(ref, n, &mr, &xr, &sr);
    stats(a, n, &ma, &xa, &sa);
    stats(b, n, &mb, &xb, &sb);
    int fa = fireflies(a, ref, n, &ra), fb = fireflies(b, ref, n, &rb);
    printf("bright source, 16 spp: emitter+tables mean %.5f (RMS %.3f, %d fireflies), cone+tables %.5f (RMS %.3f, %d "
           "fireflies); reference %.5f\n",
           ma, ra, fa, mb, rb, fb, mr);
    /* means within 4 standard errors of the image mean */
    assert_true(fabs(ma - mr) < 4 * ra / sqrt((double)n) * mr + 0.01 * mr);
    assert_true(fabs(mb - mr) < 4 * rb / sqrt((double)n) * mr + 0.01 * mr);
    assert_int_equal(fa, 0);
    assert_int_equal(fb, 0);
    assert_true(ra < 0.4 && rb < 1.2);
    free(ref);
    free(a);
    free(b);
    pseq_dir_tables_free(&t);
    pseq_render_scene_free(&s);
}

static void test_shadow(void **state)
{
    (void)state;
    uint32_t size = 32;
    pseq_render_scene_t *s = floor_scene(size, 1);
    /* a big emitter straight above: the ball's shadow lies right under it */
    spot_light_t spot = { { { 0, 3, 0 }, { 0.1, 0, 0 }, { 0, 0, 0.1 }, { 0, -1, 0 }, { 100, 100, 100 } } };
    pseq_light_t l = { .radiance = spot_radiance, .ctx = &spot, .tables = NULL, .emitters = &spot.e, .emitter_count = 1, .emitter_share = 1 };
    /* look straight down at the floor beside the ball: a ring of light, a dark disc */
    pseq_camera_desc_t cam = { PSEQ_CAMERA_ORTHOGRAPHIC, { 0, 5, 0 }, { 0, 0, 0 }, { 0, 0, -1 }, 0, 1.2, size, size };
    assert_int_equal(pseq_render_scene_set_camera(s, &cam), PSEQ_OK);
    pseq_render_options_t o = PSEQ_RENDER_OPTIONS;
    o.samples = 16;
    o.max_depth = 1;
    float *img = malloc(sizeof *img * 4 * size * size);
    assert_int_equal(pseq_render_frame(s, 0, &l, &o, img), PSEQ_OK);
    /* corner pixels see the lit floor; E = L·A·cos²/d² over π gives the radiance */
    double corner = img[4 * 0 + 1];
    /* the corner pixel's centre sees the floor at (±0.5625, ±0.5625) */
    double h = 0.6 - 0.6 / size, d2 = 9 + 2 * h * h, cosv = 3 / sqrt(d2);
    double expect = 0.7 / PSEQ_PI * (100 * 0.04 * cosv * cosv / d2 + 0.05 * PSEQ_PI);
    printf("lit floor %.4f (expected ≈ %.4f)\n", corner, expect);
    assert_true(fabs(corner - expect) < 0.03 * expect);
    free(img);
    pseq_render_scene_free(&s);
}

static void test_determinism_and_regions(void **state)
{
    (void)state;
    uint32_t size = 40;
    pseq_render_scene_t *s = floor_scene(size, 1);
    spot_light_t spot = { { { 0.8, 1.5, 0 }, { 0.05, 0, 0 }, { 0, 0, 0.05 }, { 0, -1, 0 }, { 300, 300, 300 } } };
    pseq_light_t l = { .radiance = spot_radiance, .ctx = &spot, .tables = NULL, .emitters = &spot.e, .emitter_count = 1, .emitter_share = 1 };
    pseq_render_options_t o = PSEQ_RENDER_OPTIONS;
    o.samples = 3;
    o.threads = 1;
    size_t n = (size_t)size * size * 4;
    float *whole = malloc(sizeof *whole * n), *again = malloc(sizeof *again * n), *parts = calloc(n, sizeof *parts);
    assert_int_equal(pseq_render_frame(s, 0, &l, &o, whole), PSEQ_OK);
    o.threads = 3;
    assert_int_equal(pseq_render_frame(s, 0, &l, &o, again), PSEQ_OK);
    assert_memory_equal(whole, again, sizeof *whole * n);
    /* uneven regions that cut through the 16-pixel tiles */
    uint32_t cuts_x[] = { 0, 7, 29, 40 }, cuts_y[] = { 0, 13, 40 };
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 2; j++) {
            o.x0 = cuts_x[i], o.x1 = cuts_x[i + 1], o.y0 = cuts_y[j], o.y1 = cuts_y[j + 1];
            uint32_t w = o.x1 - o.x0, h = o.y1 - o.y0;
            float *tile = malloc(sizeof *tile * 4 * w * h);
            assert_int_equal(pseq_render_frame(s, 0, &l, &o, tile), PSEQ_OK);
            for (uint32_t y = 0; y < h; y++)
                memcpy(parts + 4 * ((size_t)(o.y0 + y) * size + o.x0), tile + 4 * (size_t)y * w, sizeof *tile * 4 * w);
            free(tile);
        }
    assert_memory_equal(whole, parts, sizeof *whole * n);
    /* another seed differs */
    o.x0 = o.x1 = o.y0 = o.y1 = 0;
    o.seed = 99;
    assert_int_equal(pseq_render_frame(s, 0, &l, &o, again), PSEQ_OK);
    assert_true(memcmp(whole, again, sizeof *whole * n) != 0);
    /* bad regions */
    o.x1 = size + 1;
    o.y1 = 4;
    assert_int_equal(pseq_render_frame(s, 0, &l, &o, again), PSEQ_ERR_INVALID_ARGUMENT);
    free(whole);
    free(again);
    free(parts);
    pseq_render_scene_free(&s);
}

static void test_obj_and_motion(void **state)
{
    (void)state;
    char dir[] = "/tmp/pseq-render-XXXXXX", path[600];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/tet.obj", dir);
    FILE *f = fopen(path, "w");
    fputs("# a quad and a triangle\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\n"
          "f 1//1 2//1 3//1 4//1\nf -4 -3 -1\n",
          f);
    fclose(f);
    pseq_mesh_t mesh;
    char msg[256];
    assert_int_equal(pseq_obj_load(path, &mesh, msg), PSEQ_OK);
    assert_int_equal(mesh.triangle_count, 3);
    assert_non_null(mesh.normals);
    pseq_render_scene_t *s = NULL;
    assert_int_equal(pseq_render_scene_new(&s), PSEQ_OK);
    pseq_material_t m = { PSEQ_MATERIAL_DIFFUSE, { 0.5f, 0.5f, 0.5f }, 0 };
    uint32_t mat, id;
    assert_int_equal(pseq_render_scene_add_material(s, &m, &mat), PSEQ_OK);
    pseq_shape_t sh = { 0 };
    sh.type = PSEQ_SHAPE_MESH;
    sh.vertices = mesh.vertices;
    sh.normals = mesh.normals;
    sh.vertex_count = mesh.vertex_count;
    sh.triangles = mesh.triangles;
    sh.triangle_count = mesh.triangle_count;
    pseq_motion_key_t keys[2] = { { 10, { 0, 0, 0 } }, { 20, { 2, 0, 0 } } };
    assert_int_equal(pseq_render_scene_add_object(s, &sh, NULL, mat, keys, 2, &id), PSEQ_OK);
    pseq_mesh_free(&mesh);
    double lo[3], hi[3];
    assert_int_equal(pseq_render_scene_object_bounds(s, id, 0, lo, hi), PSEQ_OK);
    assert_true(fabs(lo[0]) < 1e-6 && fabs(hi[0] - 1) < 1e-6);
    assert_int_equal(pseq_render_scene_object_bounds(s, id, 15, lo, hi), PSEQ_OK);
    assert_true(fabs(lo[0] - 1) < 1e-6 && fabs(hi[0] - 2) < 1e-6);
    assert_int_equal(pseq_render_scene_object_bounds(s, id, 99, lo, hi), PSEQ_OK);
    assert_true(fabs(lo[0] - 2) < 1e-6);
    /* a face index out of range names the line */
    f = fopen(path, "w");
    fputs("v 0 0 0\nv 1 0 0\nf 1 2 3\n", f);
    fclose(f);
    assert_int_equal(pseq_obj_load(path, &mesh, msg), PSEQ_ERR_CORRUPT);
    assert_non_null(strstr(msg, "tet.obj:3:"));
    remove(path);
    rmdir(dir);
    pseq_render_scene_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_furnace),
        cmocka_unit_test(test_mis_unbiased),
        cmocka_unit_test(test_mis_small_bright_source),
        cmocka_unit_test(test_shadow),
        cmocka_unit_test(test_determinism_and_regions),
        cmocka_unit_test(test_obj_and_motion),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
