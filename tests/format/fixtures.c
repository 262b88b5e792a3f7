/* fixtures.c — shared helpers of the libformat tests (see fixtures.h). */
#include "fixtures.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char dir[512];
static char path_buf[1024];

const char *fixture_dir(void)
{
    if (!dir[0]) {
        const char *t = getenv("TMPDIR");
        snprintf(dir, sizeof dir, "%s/pseq-test-XXXXXX", t && *t ? t : "/tmp");
        if (!mkdtemp(dir)) {
            perror("mkdtemp");
            exit(99);
        }
    }
    return dir;
}

const char *fixture_path(const char *name)
{
    snprintf(path_buf, sizeof path_buf, "%s/%s", fixture_dir(), name);
    return path_buf;
}

void fixture_cleanup(void)
{
    if (!dir[0])
        return;
    DIR *d = opendir(dir);
    if (d) {
        struct dirent *e;
        while ((e = readdir(d)))
            if (e->d_name[0] != '.') {
                char p[1024];
                snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
                unlink(p);
            }
        closedir(d);
    }
    rmdir(dir);
    dir[0] = 0;
}

void fixture_fill(uint8_t *p, size_t n, uint32_t seed)
{
    uint32_t x = seed * 2654435761u + 1u;
    for (size_t i = 0; i < n; i++) {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        p[i] = (uint8_t)(x >> 8);
    }
}

uint8_t *fixture_read(const char *path, size_t *size)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    uint8_t *b = malloc((size_t)n + 1);
    if (b && fread(b, 1, (size_t)n, f) != (size_t)n) {
        free(b);
        b = NULL;
    }
    fclose(f);
    *size = (size_t)n;
    return b;
}

void fixture_write(const char *path, const uint8_t *data, size_t size)
{
    FILE *f = fopen(path, "wb");
    if (!f || fwrite(data, 1, size, f) != size) {
        perror(path);
        exit(99);
    }
    fclose(f);
}

size_t fixture_write_sample(const char *path, int codec, const pseq_init_t *init)
{
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.codec = (uint8_t)codec;
    o.sync = PSEQ_SYNC_NEVER;
    o.flags = PSEQ_WRITE_OVERWRITE;
    pseq_writer_t *w = NULL;
    size_t n = 0;
    if (pseq_writer_open(&w, path, init, &o))
        goto fail;
    pseq_kv_t kv[] = { { "name", "fixture" }, { "rig", "three cameras, mirror sphere" }, { "notes", "" } };
    if (pseq_write_session(w, kv, 3))
        goto fail;
    n++;
    for (uint32_t cam = 0; cam < 3; cam++) {
        pseq_camera_t c = { .id = cam, .band = PSEQ_BAND_RED + cam, .width = FIX_W, .height = FIX_H,
                            .bit_depth = 8, .exposure_count = FIX_N };
        snprintf(c.name, sizeof c.name, "cam%u", cam);
        if (pseq_write_camera(w, &c))
            goto fail;
        n++;
    }
    pseq_exposure_t ex[FIX_N];
    for (int j = 0; j < FIX_N; j++)
        ex[j] = (pseq_exposure_t){ 2e-6 * (1 << (2 * j)), j % 2 ? 4.0 : 1.0, 1.0 / (2e-6 * (1 << (2 * j))) };
    static float dark[FIX_N * FIX_W * FIX_H], flat[FIX_W * FIX_H];
    for (size_t i = 0; i < sizeof dark / sizeof dark[0]; i++)
        dark[i] = (float)(i % 7) * 0.25f;
    for (size_t i = 0; i < sizeof flat / sizeof flat[0]; i++)
        flat[i] = 1.0f + (float)(i % 5) * 0.01f;
    pseq_calibration_t cal = { .camera = 0, .valid_from_frame = 0, .width = FIX_W, .height = FIX_H,
                               .exposure_count = FIX_N, .exposures = ex, .black_level = 4, .saturation_level = 250,
                               .dark = dark, .flat = flat,
                               .sphere = { { 18.5, 11.5 }, 11, 0.025, PSEQ_VIEW_PERSPECTIVE, 1.2, 0.02 },
                               .reference_camera = 1, .alignment = { 1, 0, 0, 0 } };
    if (pseq_write_calibration(w, &cal))
        goto fail;
    n++;
    static uint8_t mant[FIX_W * FIX_H], expo[FIX_H * ((FIX_W + 1) / 2)], e8[FIX_W];
    for (int frame = 0; frame < 4; frame++)
        for (uint32_t cam = 0; cam < 3; cam++) {
            fixture_fill(mant, sizeof mant, (uint32_t)(frame * 3 + cam));
            for (int y = 0; y < FIX_H; y++) {
                for (int x = 0; x < FIX_W; x++)
                    e8[x] = (uint8_t)((x + y + frame) % FIX_N);
                pseq_exponent_pack_row(e8, FIX_W, 4, expo + y * ((FIX_W + 1) / 2));
            }
            pseq_raw_frame_t fr = { cam, frame, 40000 * frame, FIX_W, FIX_H, FIX_N, 4, 78.125, mant, expo };
            if (pseq_write_raw_frame(w, &fr))
                goto fail;
            n++;
        }
    static uint8_t stack[FIX_N * FIX_W * FIX_H];
    fixture_fill(stack, sizeof stack, 77);
    pseq_exposure_stack_t st = { 1, 2, 80000, FIX_W, FIX_H, FIX_N, 8, stack };
    if (pseq_write_exposure_stack(w, &st))
        goto fail;
    n++;
    pseq_tracking_sample_t ts[5];
    for (int i = 0; i < 5; i++)
        ts[i] = (pseq_tracking_sample_t){ i, 40000 * i, { 0.01 * i, 1.5, -0.2 }, { 1, 0, 0, 0 }, 1.0 };
    if (pseq_write_tracking(w, ts, 5))
        goto fail;
    n++;
    static float probe_px[16 * 8 * 3];
    for (size_t i = 0; i < sizeof probe_px / sizeof probe_px[0]; i++)
        probe_px[i] = (float)i * 0.5f;
    pseq_probe_t pr = { .frame = 1, .time_us = 40000, .camera = PSEQ_NO_CAMERA, .mapping = PSEQ_MAP_LATLONG,
                        .width = 16, .height = 8, .channels = 3, .pixel_type = PSEQ_PIXEL_FLOAT,
                        .flags = PSEQ_PROBE_GROUND_TRUTH, .position = { 0.01, 1.5, -0.2 },
                        .orientation = { 1, 0, 0, 0 }, .axis_z = 0.01, .pixels = probe_px };
    if (pseq_write_probe(w, &pr))
        goto fail;
    n++;
    static float vol_px[3 * 16 * 8 * 3];
    for (size_t i = 0; i < sizeof vol_px / sizeof vol_px[0]; i++)
        vol_px[i] = (float)(i % 97);
    pseq_volume_entry_t ent[3];
    for (int k = 0; k < 3; k++)
        ent[k] = (pseq_volume_entry_t){ 0.001 * k, k, { 0.001 * k, 1.5, -0.2 }, { 1, 0, 0, 0 } };
    pseq_volume_t vol = { .mapping = PSEQ_MAP_LATLONG, .width = 16, .height = 8, .channels = 3,
                          .pixel_type = PSEQ_PIXEL_FLOAT, .count = 3, .axis_origin = { 0, 1.5, -0.2 },
                          .axis_direction = { 1, 0, 0 }, .sphere = cal.sphere, .entries = ent, .pixels = vol_px };
    if (pseq_write_volume(w, &vol, -1))
        goto fail;
    n++;
    pseq_gap_t g = { 2, PSEQ_GAP_DROPPED, 4, 2, 160000 };
    if (pseq_write_gap(w, &g))
        goto fail;
    n++;
    pseq_kv_t prov[] = { { "tool", "fixtures" }, { "version", pseq_version_string() } };
    if (pseq_write_provenance(w, prov, 2))
        goto fail;
    n++;
    if (pseq_writer_finish(w))
        goto fail;
    pseq_writer_close(&w);
    return n;
fail:
    fprintf(stderr, "fixture_write_sample: %s\n", pseq_writer_message(w));
    pseq_writer_close(&w);
    return 0;
}
