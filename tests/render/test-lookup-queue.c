/* test-lookup-queue.c — the renderer's deferred, batched light lookups
 * (render/lookup_queue.h) against lookups made one at a time as the path
 * goes, the way the renderer made them before:
 *  - one path: its queued contributions, looked up and added afterwards,
 *    equal bit for bit what the path gives with direct lookups, and it
 *    never queues more than max_depth + 1;
 *  - a frame: pseq_render_frame (tiles, queues flushed mid-tile, threads,
 *    the environment backplate) equals bit for bit a per-pixel loop written
 *    here with direct lookups, and the renderer does call the light's batch
 *    lookup, with many lookups a call. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "libformat/util/vecmath.h"
#include "render/pseq_light.h"
#include "render/pseq_render.h"
#include "render/render_internal.h"
#include "stage_scene.h"

/* A light that varies with P along z and with d, with a small bright spot. */
static void field(const void *ctx, const double P[3], const double d[3], float rgb[3])
{
    (void)ctx;
    double up = d[1] > 0 ? d[1] : 0, stripe = 1 + 0.5 * sin(20 * P[2] + 3 * d[0]);
    double spot = pseq_dot3(d, (double[3]){ -0.48, 0.64, 0.6 }) > 0.995 ? 200 : 0;
    for (int i = 0; i < 3; i++)
        rgb[i] = (float)(0.2 + 0.8 * up * stripe * (1 + 0.2 * i) + spot);
}

static size_t batch_calls, batch_lookups, batch_largest;

/* The field n at a time, counting (tests run single-threaded renders where they count). */
static void field_batch(const void *ctx, size_t n, const double *P, const double *d, float *rgb)
{
    __atomic_add_fetch(&batch_calls, 1, __ATOMIC_RELAXED);
    __atomic_add_fetch(&batch_lookups, n, __ATOMIC_RELAXED);
    if (n > batch_largest)
        batch_largest = n;
    for (size_t i = 0; i < n; i++)
        field(ctx, P + 3 * i, d + 3 * i, rgb + 3 * i);
}

/* bench-render's stage, lit by the environment behind it too (the backplate's lookups queue as well). */
static pseq_render_scene_t *scene_new(uint32_t w, uint32_t h)
{
    pseq_render_scene_t *s = stage_scene_new(w, h);
    assert_non_null(s);
    assert_int_equal(pseq_render_scene_set_backplate(s, PSEQ_BACKPLATE_ENVIRONMENT, NULL, 0, 0), PSEQ_OK);
    return s;
}

static pseq_dir_tables_t *tables_new(void)
{
    pseq_dir_tables_options_t o = PSEQ_DIR_TABLES_OPTIONS;
    o.z_first = -0.3, o.z_last = 0.3, o.count = 4;
    o.nu = 32, o.nv = 16;
    o.global_weight = 0.1;
    pseq_dir_tables_t *t = NULL;
    assert_int_equal(pseq_dir_tables_build(&t, &o, field, NULL), PSEQ_OK);
    return t;
}

static void test_path(void **state)
{
    (void)state;
    pseq_render_scene_t *s = scene_new(64, 48);
    pseq_dir_tables_t *t = tables_new();
    pseq_light_t light = { .radiance = field, .tables = t, .radiance_batch = field_batch };
    frame_geometry_t g;
    assert_true(frame_geometry_build(s, 0, &g));
    integrator_t it = { s, &g, &light, 5 };
    camera_t cam;
    camera_init(&cam, &s->camera);
    lookup_queue_t q;
    assert_true(lookup_queue_init(&q, it.max_depth + 1));
    size_t paths = 0, several = 0, nonzero = 0;
    for (uint32_t pixel = 0; pixel < 64 * 48; pixel += 7)
        for (uint32_t k = 0; k < 4; k++) {
            double jx, jy, o[3], d[3], direct[3], queued[3];
            sampler_t a, b;
            sampler_start(&a, 1, 0, pixel, k, 4);
            sampler_start(&b, 1, 0, pixel, k, 4);
            sampler_2d(&a, &jx, &jy);
            sampler_2d(&b, &jx, &jy);
            camera_ray(&cam, pixel % 64 + jx, pixel / 64 + jy, o, d);
            int hit = integrate_path(&it, o, d, &a, direct, NULL);
            q.count = 0;
            assert_int_equal(integrate_path(&it, o, d, &b, queued, &q), hit);
            assert_true(q.count <= it.max_depth + 1);
            if (!hit)
                continue;
            lookup_queue_evaluate(&q, &light);
            lookup_queue_add(&q, 0, q.count, queued);
            if (memcmp(direct, queued, sizeof direct))
                fail_msg("pixel %u sample %u: direct %.17g %.17g %.17g, queued %.17g %.17g %.17g", pixel, k,
                         direct[0], direct[1], direct[2], queued[0], queued[1], queued[2]);
            paths++;
            several += q.count >= 2;
            nonzero += direct[0] != 0;
        }
    printf("%zu paths, %zu with 2 or more lookups, %zu with light\n", paths, several, nonzero);
    assert_true(several > paths / 4 && nonzero > paths / 2); /* the comparison is not vacuous */
    lookup_queue_free(&q);
    frame_geometry_free(&g);
    pseq_dir_tables_free(&t);
    pseq_render_scene_free(&s);
}

/* The image as render_frame made it before lookups were queued: each
 * sample's path with direct lookups, the environment where the camera ray
 * leaves, pixels summed over their samples in order. */
static void reference_frame(const pseq_render_scene_t *s, const pseq_light_t *light, const pseq_render_options_t *o,
                            float *rgba)
{
    frame_geometry_t g;
    assert_true(frame_geometry_build(s, 0, &g));
    integrator_t it = { s, &g, light, o->max_depth };
    camera_t cam;
    camera_init(&cam, &s->camera);
    uint32_t w = s->camera.width, h = s->camera.height;
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            double sum[3] = { 0, 0, 0 }, covered = 0;
            for (uint32_t k = 0; k < o->samples; k++) {
                sampler_t smp;
                sampler_start(&smp, o->seed, 0, (uint64_t)y * w + x, k, o->samples);
                double jx, jy, org[3], d[3], L[3];
                sampler_2d(&smp, &jx, &jy);
                camera_ray(&cam, x + jx, y + jy, org, d);
                if (integrate_path(&it, org, d, &smp, L, NULL)) {
                    covered += 1;
                } else {
                    float le[3];
                    light->radiance(light->ctx, org, d, le);
                    for (int i = 0; i < 3; i++)
                        L[i] = le[i];
                }
                for (int i = 0; i < 3; i++)
                    if (isfinite(L[i]))
                        sum[i] += L[i];
            }
            float *out = rgba + 4 * ((size_t)y * w + x);
            for (int i = 0; i < 3; i++)
                out[i] = (float)(sum[i] / o->samples);
            out[3] = (float)(covered / o->samples);
        }
    frame_geometry_free(&g);
}

static void test_frame(void **state)
{
    (void)state;
    uint32_t w = 40, h = 30;
    pseq_render_scene_t *s = scene_new(w, h);
    pseq_dir_tables_t *t = tables_new();
    pseq_light_t light = { .radiance = field, .tables = t, .radiance_batch = field_batch };
    pseq_render_options_t o = PSEQ_RENDER_OPTIONS;
    o.samples = 48; /* a 16×16 tile queues several batches' worth */
    o.max_depth = 4;
    o.threads = 1;
    size_t n = (size_t)w * h * 4;
    float *img = malloc(sizeof *img * n), *ref = malloc(sizeof *ref * n), *two = malloc(sizeof *two * n);
    batch_calls = batch_lookups = batch_largest = 0;
    assert_int_equal(pseq_render_frame(s, 0, &light, &o, img), PSEQ_OK);
    printf("%zu batch calls, %zu lookups, at most %zu a call\n", batch_calls, batch_lookups, batch_largest);
    assert_true(batch_calls > 0 && batch_lookups > 20 * batch_calls && batch_largest >= 256);
    reference_frame(s, &light, &o, ref);
    size_t differ = 0;
    for (size_t i = 0; i < n; i++)
        differ += memcmp(&img[i], &ref[i], sizeof *img) != 0;
    assert_int_equal(differ, 0);
    /* without a batch lookup (one at a time from the queue), on two threads */
    light.radiance_batch = NULL;
    o.threads = 2;
    assert_int_equal(pseq_render_frame(s, 0, &light, &o, two), PSEQ_OK);
    assert_memory_equal(two, ref, sizeof *ref * n);
    free(img);
    free(ref);
    free(two);
    pseq_dir_tables_free(&t);
    pseq_render_scene_free(&s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_path),
        cmocka_unit_test(test_frame),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
