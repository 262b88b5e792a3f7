/* test-light-tables.c — a light's set-up stored once (spec/format.md §6.11,
 * spec/environment1d.md §7.3): a light mapped from a light-tables record has
 * bit-equal tables and sources to the light built from the volume, and
 * renders the bit-equal image; a record made for another volume, other
 * options or damaged in the file is never used (the light is rebuilt and
 * says so); a light from known sources cannot be stored as searched ones.
 * The truth each stored light is held to is a light built from the volume
 * in the same run, never the stored bytes themselves. */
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
#include "render/pseq_render.h"
#include "synth.h"

static char dir_template[] = "/tmp/pseq-light-tables-XXXXXX";
static char *tmpdir;
static char plain[600], other[600];

static void path_in_tmp(char *out, size_t n, const char *name)
{
    snprintf(out, n, "%s/%s", tmpdir, name);
}

/* A field with a small bright spot, so the light triangulates a source. */
static pseq_result_t write_spot_volume(const char *path, double spot_x)
{
    synth_field_t f;
    synth_field_default(&f);
    f.spot[0] = spot_x, f.spot[1] = 0.3, f.spot[2] = 0.15;
    f.spot_radius = 0.008;
    f.spot_rgb[0] = f.spot_rgb[1] = f.spot_rgb[2] = 20000;
    synth_capture_t c;
    synth_capture_default(&c);
    c.count = 24;
    c.width = 96, c.height = 48;
    return synth_write_volume(path, &f, &c);
}

static int setup(void **state)
{
    (void)state;
    tmpdir = mkdtemp(dir_template);
    if (!tmpdir)
        return -1;
    path_in_tmp(plain, sizeof plain, "plain.pseq");
    path_in_tmp(other, sizeof other, "other.pseq");
    return write_spot_volume(plain, 0.2) || write_spot_volume(other, -0.2);
}

static int teardown(void **state)
{
    (void)state;
    char cmd[700];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd);
}

typedef struct lit {
    pseq_env_volume_t *v;
    pseq_env1d_t *e;
    pseq_env_light_t *l;
} lit_t;

static void lit_open(lit_t *x, const char *path, int mode, const pseq_env_light_options_t *lo)
{
    memset(x, 0, sizeof *x);
    pseq_result_t rc = pseq_env_volume_open(&x->v, path, 0, 0);
    if (rc)
        fprintf(stderr, "%s: %s\n", path, pseq_env_volume_message(x->v));
    assert_int_equal(rc, PSEQ_OK);
    pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
    cfg.mode = mode;
    char msg[256];
    assert_int_equal(pseq_env1d_create(&x->e, x->v, &cfg, msg), PSEQ_OK);
    assert_int_equal(pseq_env_light_create(&x->l, x->e, lo), PSEQ_OK);
}

static void lit_close(lit_t *x)
{
    pseq_env_light_free(&x->l);
    pseq_env1d_destroy(&x->e);
    pseq_env_volume_close(&x->v);
}

/* OUT = every record of IN (verbatim) and the light-tables records of l[n]. */
static void store_all(const char *in, const char *out, pseq_env_light_t *const *l, size_t n)
{
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, in, NULL, 0), PSEQ_OK);
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.flags = PSEQ_WRITE_OVERWRITE;
    wo.sync = PSEQ_SYNC_NEVER;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, out, NULL, &wo), PSEQ_OK);
    for (size_t i = 0; i < pseq_reader_count(r); i++)
        assert_int_equal(pseq_writer_copy(w, r, i), PSEQ_OK);
    for (size_t i = 0; i < n; i++)
        assert_int_equal(pseq_env_light_write(l[i], w), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    pseq_reader_close(&r);
}

static void store(const char *in, const char *out, pseq_env_light_t *l)
{
    store_all(in, out, &l, 1);
}

static float *render(const pseq_env_light_t *l)
{
    pseq_render_scene_t *s = NULL;
    assert_int_equal(pseq_render_scene_new(&s), PSEQ_OK);
    pseq_material_t m[2] = { { PSEQ_MATERIAL_DIFFUSE, { 0.7f, 0.7f, 0.7f }, 0 },
                             { PSEQ_MATERIAL_GLOSSY, { 0.9f, 0.8f, 0.5f }, 0.2f } };
    uint32_t id[2];
    for (int i = 0; i < 2; i++)
        pseq_render_scene_add_material(s, &m[i], &id[i]);
    pseq_shape_t floor = { 0 };
    floor.type = PSEQ_SHAPE_RECTANGLE;
    floor.center[1] = -0.05;
    floor.half_u[0] = 0.1;
    floor.half_v[2] = 0.3;
    pseq_render_scene_add_object(s, &floor, NULL, id[0], NULL, 0, NULL);
    pseq_shape_t ball = { 0 };
    ball.type = PSEQ_SHAPE_SPHERE;
    ball.center[1] = -0.01;
    ball.radius = 0.04;
    pseq_render_scene_add_object(s, &ball, NULL, id[1], NULL, 0, NULL);
    pseq_camera_desc_t cam = { PSEQ_CAMERA_PERSPECTIVE, { 0.3, 0.1, 0 }, { 0, -0.02, 0 }, { 0, 1, 0 }, 50, 0, 40, 30 };
    pseq_render_scene_set_camera(s, &cam);
    pseq_render_options_t o = PSEQ_RENDER_OPTIONS;
    o.samples = 8;
    o.max_depth = 3;
    o.threads = 2;
    float *img = malloc(sizeof *img * 4 * 40 * 30);
    assert_non_null(img);
    assert_int_equal(pseq_render_frame(s, 0, pseq_env_light_get(l), &o, img), PSEQ_OK);
    pseq_render_scene_free(&s);
    return img;
}

/* Sampling and densities of two lights agree bit for bit at scattered
 * points and directions (what a render of each consumes). */
static void same_sampling(const pseq_light_t *a, const pseq_light_t *b)
{
    assert_int_equal(a->source_count, b->source_count);
    assert_memory_equal(a->sources, b->sources, a->source_count * sizeof *a->sources);
    uint64_t seed = 11;
    for (int k = 0; k < 2000; k++) {
        double P[3] = { 0.2 * (synth_uniform(&seed) - 0.5), 0.2 * (synth_uniform(&seed) - 0.5),
                        0.8 * (synth_uniform(&seed) - 0.5) };
        double u[3] = { synth_uniform(&seed), synth_uniform(&seed), synth_uniform(&seed) };
        double da[3], db[3], pa = 0, pb = 0;
        int ra = pseq_light_sample(a, P, u, da, &pa), rb = pseq_light_sample(b, P, u, db, &pb);
        assert_int_equal(ra, rb);
        if (ra) {
            assert_memory_equal(da, db, sizeof da);
            assert_memory_equal(&pa, &pb, sizeof pa);
            double qa = pseq_light_pdf(a, P, da), qb = pseq_light_pdf(b, P, da);
            assert_memory_equal(&qa, &qb, sizeof qa);
        }
    }
}

static void test_stored_equals_built(void **state)
{
    (void)state;
    char stored[600];
    path_in_tmp(stored, sizeof stored, "stored.pseq");
    for (int mode = PSEQ_ENV_SINGLE; mode <= PSEQ_ENV_REPROJECTED; mode += PSEQ_ENV_REPROJECTED - PSEQ_ENV_SINGLE) {
        pseq_env_light_options_t lo = PSEQ_ENV_LIGHT_OPTIONS;
        lo.threads = 2;
        lit_t built, mapped;
        lit_open(&built, plain, mode, &lo);
        assert_int_equal(pseq_env_light_origin(built.l), PSEQ_ENV_LIGHT_BUILT);
        if (mode == PSEQ_ENV_REPROJECTED)
            assert_int_equal(pseq_env_light_get(built.l)->source_count, 1);
        store(plain, stored, built.l);
        lit_open(&mapped, stored, mode, &lo);
        assert_int_equal(pseq_env_light_origin(mapped.l), PSEQ_ENV_LIGHT_STORED);
        assert_int_equal(pseq_env_light_bytes(mapped.l), pseq_env_light_bytes(built.l));
        same_sampling(pseq_env_light_get(built.l), pseq_env_light_get(mapped.l));
        float *a = render(built.l), *b = render(mapped.l);
        assert_memory_equal(a, b, sizeof *a * 4 * 40 * 30);
        free(a);
        free(b);
        /* without use_stored the same file builds them again */
        lo.use_stored = 0;
        lit_t again;
        lit_open(&again, stored, mode, &lo);
        assert_int_equal(pseq_env_light_origin(again.l), PSEQ_ENV_LIGHT_BUILT);
        lit_close(&again);
        lit_close(&mapped);
        lit_close(&built);
    }
}

/* Another mode, other table options, another volume: each a stale record. */
static void test_stale_is_rebuilt(void **state)
{
    (void)state;
    char stored[600], moved[600];
    path_in_tmp(stored, sizeof stored, "stale.pseq");
    path_in_tmp(moved, sizeof moved, "moved.pseq");
    pseq_env_light_options_t lo = PSEQ_ENV_LIGHT_OPTIONS;
    lit_t built;
    lit_open(&built, plain, PSEQ_ENV_REPROJECTED, &lo);
    store(plain, stored, built.l);

    lit_t x;
    lit_open(&x, stored, PSEQ_ENV_NEAREST, &lo);
    assert_int_equal(pseq_env_light_origin(x.l), PSEQ_ENV_LIGHT_REBUILT);
    lit_close(&x);
    pseq_env_light_options_t fewer = lo;
    fewer.max_tables = 8;
    lit_open(&x, stored, PSEQ_ENV_REPROJECTED, &fewer);
    assert_int_equal(pseq_env_light_origin(x.l), PSEQ_ENV_LIGHT_REBUILT);
    lit_close(&x);
    pseq_env_light_options_t no_sources = lo;
    no_sources.find_sources = 0;
    lit_open(&x, stored, PSEQ_ENV_REPROJECTED, &no_sources);
    assert_int_equal(pseq_env_light_origin(x.l), PSEQ_ENV_LIGHT_REBUILT);
    lit_close(&x);

    /* the record of `plain` stored beside the volume of `other` */
    store(other, moved, built.l);
    lit_open(&x, moved, PSEQ_ENV_REPROJECTED, &lo);
    assert_int_equal(pseq_env_light_origin(x.l), PSEQ_ENV_LIGHT_REBUILT);
    lit_t truth;
    lit_open(&truth, other, PSEQ_ENV_REPROJECTED, &lo);
    same_sampling(pseq_env_light_get(truth.l), pseq_env_light_get(x.l));
    lit_close(&truth);
    lit_close(&x);
    lit_close(&built);
}

/* Records of several lights in one file: each light maps its own. */
static void test_several_lights(void **state)
{
    (void)state;
    char stored[600];
    path_in_tmp(stored, sizeof stored, "several.pseq");
    pseq_env_light_options_t lo = PSEQ_ENV_LIGHT_OPTIONS;
    lit_t built[3];
    pseq_env_light_t *l[3];
    for (int mode = 0; mode < 3; mode++) {
        lit_open(&built[mode], plain, mode, &lo);
        l[mode] = built[mode].l;
    }
    store_all(plain, stored, l, 3);
    for (int mode = 2; mode >= 0; mode--) {
        lit_t x;
        lit_open(&x, stored, mode, &lo);
        assert_int_equal(pseq_env_light_origin(x.l), PSEQ_ENV_LIGHT_STORED);
        same_sampling(pseq_env_light_get(built[mode].l), pseq_env_light_get(x.l));
        lit_close(&x);
    }
    for (int mode = 0; mode < 3; mode++)
        lit_close(&built[mode]);
}

/* One byte of the stored tables changed in the file: the record fails its
 * checksum and is not used. */
static void test_damaged_is_rebuilt(void **state)
{
    (void)state;
    char stored[600];
    path_in_tmp(stored, sizeof stored, "damaged.pseq");
    pseq_env_light_options_t lo = PSEQ_ENV_LIGHT_OPTIONS;
    lit_t built;
    lit_open(&built, plain, PSEQ_ENV_REPROJECTED, &lo);
    store(plain, stored, built.l);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, stored, NULL, 0), PSEQ_OK);
    size_t i;
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_LIGHT_TABLES, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
    pseq_record_info_t info;
    assert_int_equal(pseq_reader_info(r, i, &info), PSEQ_OK);
    pseq_reader_close(&r);
    FILE *f = fopen(stored, "r+b");
    assert_non_null(f);
    long at = (long)(info.offset + 64 + 256 + 100); /* inside the first table's CDFs */
    assert_int_equal(fseek(f, at, SEEK_SET), 0);
    int c = fgetc(f);
    assert_int_equal(fseek(f, at, SEEK_SET), 0);
    fputc(c ^ 0x40, f);
    fclose(f);
    lit_t x;
    lit_open(&x, stored, PSEQ_ENV_REPROJECTED, &lo);
    assert_int_equal(pseq_env_light_origin(x.l), PSEQ_ENV_LIGHT_REBUILT);
    same_sampling(pseq_env_light_get(built.l), pseq_env_light_get(x.l));
    lit_close(&x);
    lit_close(&built);
}

/* Sources the caller gave are not what the record would claim (searched). */
static void test_known_sources_not_stored(void **state)
{
    (void)state;
    pseq_point_source_t src = { { 0.1, 0.2, 0.3 }, 0.05, 1.0 };
    pseq_env_light_options_t lo = PSEQ_ENV_LIGHT_OPTIONS;
    lo.known_sources = &src;
    lo.known_source_count = 1;
    lit_t x;
    lit_open(&x, plain, PSEQ_ENV_REPROJECTED, &lo);
    char out[600];
    path_in_tmp(out, sizeof out, "known.pseq");
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.sync = PSEQ_SYNC_NEVER;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, out, NULL, &wo), PSEQ_OK);
    assert_int_equal(pseq_env_light_write(x.l, w), PSEQ_ERR_INVALID_ARGUMENT);
    pseq_writer_close(&w);
    lit_close(&x);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stored_equals_built),
        cmocka_unit_test(test_stale_is_rebuilt),
        cmocka_unit_test(test_several_lights),
        cmocka_unit_test(test_damaged_is_rebuilt),
        cmocka_unit_test(test_known_sources_not_stored),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
