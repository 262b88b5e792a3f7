/* test-convert.c — pseq_convert (pseq_convert.h) on fixture containers
 * whose content is known in closed form: records carried over byte for
 * byte, codecs, lossy probe storage within each encoding's bound, crops,
 * resampling along the axis exact for the fixture's linear profile,
 * provenance, and every refusal. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "fixture.h"
#include "libformat/export/pseq_convert.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "pseq_pixel.h"
#include "pseq_records.h"

static char *dir;
static const char *in_path;

static int setup(void **state)
{
    (void)state;
    dir = fixture_tmpdir();
    if (!dir)
        return -1;
    static char path[4096];
    snprintf(path, sizeof path, "%s/in.pseq", dir);
    in_path = path;
    fixture_t f = FIXTURE_DEFAULTS;
    f.probes = 9;
    f.with_volume = 1;
    f.with_truth = 1;
    return fixture_write(in_path, &f) == PSEQ_OK ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    fixture_rmdir(dir);
    return 0;
}

static pseq_result_t run(const pseq_convert_options_t *o, const char *out, pseq_convert_report_t *rep, char *msg)
{
    pseq_convert_options_t copy = *o;
    copy.flags |= PSEQ_WRITE_OVERWRITE;
    return pseq_convert(in_path, out, &copy, rep, msg);
}

/* The value of a key in the last provenance record. */
static char *last_provenance(pseq_reader_t *r, const char *key)
{
    size_t i = 0, last = SIZE_MAX;
    while (pseq_reader_find(r, PSEQ_KIND_PROVENANCE, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, i, &i) == PSEQ_OK)
        last = i++;
    pseq_kv_list_t kv;
    if (last == SIZE_MAX || pseq_read_kv(r, last, &kv))
        return NULL;
    const char *v = pseq_kv_get(&kv, key);
    char *s = v ? strdup(v) : NULL;
    pseq_kv_list_free(r, &kv);
    return s;
}

/* The first volume record of an open reader, parsed (release p after). */
static void load_volume(pseq_reader_t *r, pseq_payload_t *p, pseq_volume_t *v)
{
    size_t i;
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
    assert_int_equal(pseq_reader_load(r, i, p), PSEQ_OK);
    assert_int_equal(pseq_parse_volume(p, v), PSEQ_OK);
}

static void test_copy_everything(void **state)
{
    (void)state;
    pseq_convert_options_t o = PSEQ_CONVERT_OPTIONS;
    o.command = "pseq convert in.pseq out.pseq";
    pseq_convert_report_t rep;
    char msg[512];
    const char *out = fixture_path(dir, "copy.pseq", 1);
    assert_int_equal(run(&o, out, &rep, msg), PSEQ_OK);
    assert_int_equal(rep.copied, rep.records_in);
    assert_int_equal(rep.records_out, rep.records_in + 1);
    pseq_reader_t *a = NULL, *b = NULL;
    assert_int_equal(pseq_reader_open(&a, in_path, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_reader_open(&b, out, NULL, 0), PSEQ_OK);
    for (size_t i = 0; i < pseq_reader_count(a); i++) {
        pseq_record_info_t x, y;
        pseq_reader_info(a, i, &x);
        pseq_reader_info(b, i, &y);
        assert_int_equal(x.kind, y.kind);
        assert_int_equal(x.payload_hash, y.payload_hash); /* byte for byte */
    }
    pseq_record_info_t p;
    pseq_reader_info(b, pseq_reader_count(b) - 1, &p);
    assert_int_equal(p.kind, PSEQ_KIND_PROVENANCE);
    const char *keys[] = { "tool", "version", "command", "options", "inputs", "done", "time" };
    for (size_t k = 0; k < 7; k++) {
        char *v = last_provenance(b, keys[k]);
        assert_non_null(v);
        assert_true(strlen(v) > 0);
        free(v);
    }
    char *cmd = last_provenance(b, "command");
    assert_string_equal(cmd, "pseq convert in.pseq out.pseq");
    free(cmd);
    pseq_reader_close(&a);
    pseq_reader_close(&b);
    assert_int_equal(pseq_verify(out, NULL, NULL, NULL, NULL), PSEQ_OK);
}

static void test_codecs(void **state)
{
    (void)state;
    pseq_convert_options_t o = PSEQ_CONVERT_OPTIONS;
    pseq_convert_report_t rep;
    char msg[512];
    const char *out = fixture_path(dir, "none.pseq", 1);
    o.codec = PSEQ_CODEC_NONE;
    assert_int_equal(run(&o, out, &rep, msg), PSEQ_OK);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, out, NULL, 0), PSEQ_OK);
    for (size_t i = 0; i < pseq_reader_count(r); i++) {
        pseq_record_info_t e;
        pseq_reader_info(r, i, &e);
        assert_int_equal(e.codec, PSEQ_CODEC_NONE);
        const void *data;
        size_t size;
        assert_int_equal(pseq_reader_map(r, i, &data, &size), PSEQ_OK); /* mapped access */
    }
    pseq_reader_close(&r);
    out = fixture_path(dir, "zstd.pseq", 1);
    o.codec = PSEQ_CODEC_ZSTD;
    o.zstd_level = 19;
    assert_int_equal(run(&o, out, &rep, msg), PSEQ_OK);
    assert_int_equal(rep.copied, 0);
    assert_int_equal(pseq_reader_open(&r, out, NULL, 0), PSEQ_OK);
    size_t i;
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
    pseq_record_info_t e;
    pseq_reader_info(r, i, &e);
    assert_int_equal(e.codec, PSEQ_CODEC_ZSTD);
    assert_true(e.stored_size < e.raw_size);
    char *opts = last_provenance(r, "options");
    assert_non_null(strstr(opts, "codec=zstd level=19"));
    free(opts);
    pseq_reader_close(&r);
    assert_int_equal(pseq_verify(out, NULL, NULL, NULL, NULL), PSEQ_OK);
}

/* The fixture's radiance at probe pixel (x, y) of a probe at axis position z. */
static void truth(const pseq_probe_t *p, uint32_t x, uint32_t y, double L[3])
{
    double d[3], w[3];
    fixture_latlong_direction(p->width, p->height, x, y, d);
    pseq_quat_rotate(fixture_orientation, d, w);
    fixture_radiance(w, p->axis_z, L);
}

/* Worst error of a file's probes against the truth, relative to each
 * pixel's largest channel (what a shared exponent can promise). */
static double probe_error(const char *path, uint32_t want_type, int truth_flag)
{
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    size_t i = 0, n = 0;
    double worst = 0;
    while (pseq_reader_find(r, PSEQ_KIND_PROBE, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, i, &i) == PSEQ_OK) {
        pseq_payload_t pl;
        pseq_probe_t p;
        assert_int_equal(pseq_reader_load(r, i, &pl), PSEQ_OK);
        assert_int_equal(pseq_parse_probe(&pl, &p), PSEQ_OK);
        if (((p.flags & PSEQ_PROBE_GROUND_TRUTH) != 0) == truth_flag) {
            n++;
            assert_int_equal(p.pixel_type, want_type);
            size_t count = (size_t)p.width * p.height;
            float *v = malloc(count * 3 * sizeof(float));
            assert_int_equal(pseq_pixels_decode(p.pixel_type, 3, p.pixels, count, v), PSEQ_OK);
            for (uint32_t y = 0; y < p.height; y++)
                for (uint32_t x = 0; x < p.width; x++) {
                    double L[3];
                    truth(&p, x, y, L);
                    double m = fmax(L[0], fmax(L[1], L[2]));
                    for (int c = 0; c < 3; c++)
                        worst = fmax(worst, fabs(v[3 * ((size_t)y * p.width + x) + c] - L[c]) / m);
                }
            free(v);
        }
        pseq_payload_release(r, &pl);
        i++;
    }
    pseq_reader_close(&r);
    assert_true(n > 0);
    return worst;
}

static void test_lossy_probes(void **state)
{
    (void)state;
    /* Shared exponents keep 9 (RGB9E5) or 8 (RGBE) bits of the largest
     * channel: rounding costs half a step, truncation (RGBE) a whole one,
     * on top of the input's half precision (2^-11). */
    const struct {
        uint32_t type;
        double bound;
    } cases[] = { { PSEQ_PIXEL_RGB9E5, 1.0 / 512 + 1.0 / 2048 }, { PSEQ_PIXEL_RGBE, 1.0 / 128 + 1.0 / 2048 },
                  { PSEQ_PIXEL_FLOAT, 1.0 / 2048 }, { PSEQ_PIXEL_HALF, 1.0 / 2048 } };
    for (size_t k = 0; k < 4; k++) {
        pseq_convert_options_t o = PSEQ_CONVERT_OPTIONS;
        o.probe_pixel = cases[k].type;
        pseq_convert_report_t rep;
        char msg[512];
        const char *out = fixture_path(dir, "lossy.pseq", 1);
        assert_int_equal(run(&o, out, &rep, msg), PSEQ_OK);
        double e = probe_error(out, cases[k].type, 0);
        assert_true(e <= cases[k].bound);
        assert_true(e > 0);
        /* ground truth keeps its float pixels, exactly */
        assert_true(probe_error(out, PSEQ_PIXEL_FLOAT, 1) < 1e-6);
        assert_int_equal(pseq_verify(out, NULL, NULL, NULL, NULL), PSEQ_OK);
    }
}

static void test_crop(void **state)
{
    (void)state;
    pseq_convert_options_t o = PSEQ_CONVERT_OPTIONS;
    o.frame_first = 102;
    o.frame_last = 105;
    pseq_convert_report_t rep;
    char msg[512];
    const char *out = fixture_path(dir, "crop.pseq", 1);
    assert_int_equal(run(&o, out, &rep, msg), PSEQ_OK);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, out, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_PROBE, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 8);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_CALIBRATION, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 1);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_TRACKING, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 1);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_SESSION, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 1);
    pseq_payload_t p;
    pseq_volume_t v;
    load_volume(r, &p, &v);
    assert_int_equal(v.count, 4);
    assert_int_equal(v.entries[0].frame, 102);
    assert_int_equal(v.entries[3].frame, 105);
    pseq_payload_release(r, &p);
    pseq_reader_close(&r);

    o = (pseq_convert_options_t)PSEQ_CONVERT_OPTIONS;
    o.z_first_m = 0.035;
    o.z_last_m = 0.061; /* frames 104..106 */
    assert_int_equal(run(&o, out, &rep, msg), PSEQ_OK);
    assert_int_equal(rep.probes_out, 6);
    assert_int_equal(rep.slices_out, 3);
}

static void test_spacing(void **state)
{
    (void)state;
    pseq_convert_options_t o = PSEQ_CONVERT_OPTIONS;
    o.spacing_m = 0.0037;
    o.volume_pixel = PSEQ_PIXEL_HALF;
    pseq_convert_report_t rep;
    char msg[512];
    const char *out = fixture_path(dir, "spacing.pseq", 1);
    assert_int_equal(run(&o, out, &rep, msg), PSEQ_OK);
    assert_int_equal(rep.slices_out, 22); /* 0 .. 0.08 in steps of 0.0037 */
    pseq_reader_t *r = NULL;
    pseq_payload_t p;
    pseq_volume_t v;
    assert_int_equal(pseq_reader_open(&r, out, NULL, 0), PSEQ_OK);
    load_volume(r, &p, &v);
    assert_int_equal(v.pixel_type, PSEQ_PIXEL_HALF);
    size_t n = (size_t)v.width * v.height;
    float *s = malloc(n * 3 * sizeof(float));
    double worst = 0;
    for (uint32_t k = 0; k < v.count; k++) {
        assert_true(fabs(v.entries[k].z - 0.0037 * k) < 1e-12);
        /* positions follow the axis: origin + z·(1, 0, 0) */
        assert_true(fabs(v.entries[k].position[0] - (fixture_axis_origin[0] + v.entries[k].z)) < 1e-12);
        pseq_pixels_decode(v.pixel_type, 3, (const uint8_t *)v.pixels + k * pseq_volume_slice_bytes(&v), n, s);
        for (uint32_t y = 0; y < v.height; y++)
            for (uint32_t x = 0; x < v.width; x++) {
                double d[3], L[3];
                fixture_latlong_direction(v.width, v.height, x, y, d);
                fixture_radiance(d, v.entries[k].z, L); /* world frame: volumes */
                for (int c = 0; c < 3; c++)
                    worst = fmax(worst, fabs(s[3 * ((size_t)y * v.width + x) + c] - L[c]) / L[c]);
            }
    }
    assert_true(worst < 1.0 / 1024); /* linear in z: exact but for half precision */
    free(s);
    pseq_payload_release(r, &p);
    pseq_reader_close(&r);
}

/* The mean of the fixture's field over texel (x, y) of a W×H image in
 * `mapping` (rig frame when `rig`), by an n×n grid of samples weighted by
 * the mapping's Jacobian: what an area-correct resampler must produce. */
static void texel_mean(uint32_t mapping, uint32_t w, uint32_t h, uint32_t x, uint32_t y, double z, int rig,
                       double out[3])
{
    const int n = 12;
    double sum[3] = { 0 }, wsum = 0;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            double u = (x + (i + 0.5) / n) / w, v = (y + (j + 0.5) / n) / h, d[3], wd[3], L[3];
            if (!pseq_mapping_direction(mapping, u, v, d))
                continue;
            double jac = pseq_mapping_jacobian(mapping, u, v);
            if (rig)
                pseq_quat_rotate(fixture_orientation, d, wd);
            else
                memcpy(wd, d, sizeof wd);
            fixture_radiance(wd, z, L);
            for (int c = 0; c < 3; c++)
                sum[c] += jac * L[c];
            wsum += jac;
        }
    for (int c = 0; c < 3; c++)
        out[c] = sum[c] / wsum;
}

/* Worst relative difference of a float image from the texel means. */
static double resampled_error(uint32_t mapping, uint32_t w, uint32_t h, const float *px, double z, int rig)
{
    double worst = 0;
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            double L[3];
            texel_mean(mapping, w, h, x, y, z, rig, L);
            for (int c = 0; c < 3; c++)
                worst = fmax(worst, fabs(px[3 * (y * w + x) + c] - L[c]) / L[c]);
        }
    return worst;
}

/* Angular resampling: a smaller latlong, and the volume as octahedral;
 * each texel must be the mean of the field over its solid angle. */
static void test_resample_angular(void **state)
{
    (void)state;
    pseq_convert_options_t o = PSEQ_CONVERT_OPTIONS;
    o.width = 32;
    o.height = 16;
    o.probe_pixel = PSEQ_PIXEL_FLOAT;
    pseq_convert_report_t rep;
    char msg[512];
    const char *out = fixture_path(dir, "small.pseq", 1);
    assert_int_equal(run(&o, out, &rep, msg), PSEQ_OK);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, out, NULL, 0), PSEQ_OK);
    size_t i;
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_PROBE, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
    pseq_payload_t pl;
    pseq_probe_t p;
    assert_int_equal(pseq_reader_load(r, i, &pl), PSEQ_OK);
    assert_int_equal(pseq_parse_probe(&pl, &p), PSEQ_OK);
    assert_int_equal(p.width, 32);
    assert_int_equal(p.height, 16);
    double err = resampled_error(PSEQ_MAP_LATLONG, 32, 16, p.pixels, p.axis_z, 1);
    print_message("latlong 64x32 -> 32x16: texel means within %g\n", err);
    /* The source's own pixels are point samples reconstructed bilinearly,
     * which near the poles costs about half a percent; point sampling the
     * destination instead of averaging would be off by 2.7% there. */
    assert_true(err < 0.01);
    pseq_payload_release(r, &pl);
    pseq_reader_close(&r);

    o = (pseq_convert_options_t)PSEQ_CONVERT_OPTIONS;
    o.mapping = PSEQ_MAP_OCTAHEDRAL;
    out = fixture_path(dir, "octa.pseq", 1);
    assert_int_equal(run(&o, out, &rep, msg), PSEQ_OK);
    assert_int_equal(pseq_reader_open(&r, out, NULL, 0), PSEQ_OK);
    pseq_volume_t v;
    load_volume(r, &pl, &v);
    assert_int_equal(v.mapping, PSEQ_MAP_OCTAHEDRAL);
    assert_int_equal(v.width, 32); /* H×H at the same angular resolution */
    assert_int_equal(v.height, 32);
    const float *s = (const float *)v.pixels + 4 * (size_t)32 * 32 * 3; /* slice 4 */
    err = resampled_error(PSEQ_MAP_OCTAHEDRAL, 32, 32, s, v.entries[4].z, 0);
    print_message("volume latlong 64x32 -> octahedral 32x32: texel means within %g\n", err);
    assert_true(err < 0.01);
    pseq_payload_release(r, &pl);
    pseq_reader_close(&r);
}

/* All float slices of the first volume (plain or coded, decoded by a
 * convert into `scratch`), and its entries. */
static float *volume_values(const char *path, const char *scratch, uint32_t *count, uint32_t *w, uint32_t *h,
                            pseq_volume_entry_t **entries)
{
    pseq_convert_options_t o = PSEQ_CONVERT_OPTIONS;
    o.volume_codec = PSEQ_CODEC_NONE;
    o.volume_pixel = PSEQ_PIXEL_FLOAT;
    o.flags = PSEQ_WRITE_OVERWRITE;
    pseq_convert_report_t rep;
    char msg[512];
    assert_int_equal(pseq_convert(path, scratch, &o, &rep, msg), PSEQ_OK);
    pseq_reader_t *r = NULL;
    pseq_payload_t p;
    pseq_volume_t v;
    assert_int_equal(pseq_reader_open(&r, scratch, NULL, 0), PSEQ_OK);
    load_volume(r, &p, &v);
    size_t n = (size_t)v.count * v.width * v.height * 3;
    float *out = malloc(n * sizeof(float));
    memcpy(out, v.pixels, n * sizeof(float));
    *entries = malloc(v.count * sizeof **entries);
    memcpy(*entries, v.entries, v.count * sizeof **entries);
    *count = v.count;
    *w = v.width;
    *h = v.height;
    pseq_payload_release(r, &p);
    pseq_reader_close(&r);
    return out;
}

/* The wavelet codec through convert: smaller, within the error asked for,
 * decodable back into a mappable volume, and re-codable. */
static void test_volume_codec(void **state)
{
    (void)state;
    const char *coded = fixture_path(dir, "coded.pseq", 1), *back = fixture_path(dir, "back.pseq", 2);
    uint32_t k0, w0, h0, k1, w1, h1;
    pseq_volume_entry_t *e0, *e1;
    float *orig = volume_values(in_path, back, &k0, &w0, &h0, &e0);
    const double targets[] = { 0.001, 0.01 };
    for (int t = 0; t < 2; t++) {
        pseq_convert_options_t o = PSEQ_CONVERT_OPTIONS;
        o.volume_codec = PSEQ_VOLUME_CODEC_WAVELET;
        o.codec_error = targets[t];
        o.codec_block = 4; /* three blocks: 4 + 4 + 1 slices */
        pseq_convert_report_t rep;
        char msg[512];
        assert_int_equal(run(&o, coded, &rep, msg), PSEQ_OK);
        assert_true(rep.volume_error <= targets[t] * 1.0001);
        uint64_t plain = (uint64_t)k0 * w0 * h0 * 3 * 4;
        print_message("codec error %g: %llu bytes, %.1fx float32\n", targets[t], (unsigned long long)rep.volume_bytes,
                      (double)plain / rep.volume_bytes);
        assert_true(rep.volume_bytes * 4 < plain);
        assert_int_equal(pseq_verify(coded, NULL, NULL, NULL, NULL), PSEQ_OK);
        pseq_reader_t *r = NULL;
        size_t i;
        assert_int_equal(pseq_reader_open(&r, coded, NULL, 0), PSEQ_OK);
        assert_int_equal(pseq_reader_find(r, PSEQ_KIND_VOLUME_CODED, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
        assert_int_not_equal(pseq_reader_find(r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
        pseq_reader_close(&r);
        float *dec = volume_values(coded, back, &k1, &w1, &h1, &e1);
        assert_int_equal(k1, k0);
        double err = fixture_rel_rmse(dec, orig, (size_t)k0 * w0 * h0 * 3);
        assert_true(err <= targets[t] * 1.0001);
        assert_true(err > targets[t] * 0.2);
        for (uint32_t k = 0; k < k0; k++)
            assert_true(e1[k].z == e0[k].z && e1[k].frame == e0[k].frame);
        free(dec);
        free(e1);
    }
    /* A coded volume cropped while staying coded. */
    pseq_convert_options_t o = PSEQ_CONVERT_OPTIONS;
    o.frame_first = 103;
    pseq_convert_report_t rep;
    char msg[512];
    const char *cropped = fixture_path(dir, "coded-crop.pseq", 3);
    assert_int_equal(pseq_convert(coded, cropped, &o, &rep, msg), PSEQ_OK);
    assert_int_equal(rep.slices_out, 6);
    float *dec = volume_values(cropped, back, &k1, &w1, &h1, &e1);
    assert_int_equal(k1, 6);
    assert_int_equal(e1[0].frame, 103);
    assert_true(fixture_rel_rmse(dec, orig + (size_t)3 * w0 * h0 * 3, (size_t)6 * w0 * h0 * 3) < 0.02);
    free(dec);
    free(e1);
    free(orig);
    free(e0);
}

/* Dropping slices: every dropped one is reproduced by interpolation within
 * the tolerance; the fixture is linear in z, so all but the ends go. */
static void test_adaptive(void **state)
{
    (void)state;
    pseq_convert_options_t o = PSEQ_CONVERT_OPTIONS;
    o.adaptive_error = 0.001;
    pseq_convert_report_t rep;
    char msg[512];
    const char *out = fixture_path(dir, "adaptive.pseq", 1);
    assert_int_equal(run(&o, out, &rep, msg), PSEQ_OK);
    assert_int_equal(rep.slices_out, 2);
    assert_true(rep.volume_error < 1e-6);
    /* A volume that is not linear in z keeps what it needs, and no more:
     * slice k is f(d)·(1 + sin 3z_k). */
    const uint32_t K = 40, W = 16, H = 8;
    static float px[40][8][16][3];
    pseq_volume_entry_t e[40];
    for (uint32_t k = 0; k < K; k++) {
        memset(&e[k], 0, sizeof e[k]);
        e[k].z = 0.05 * k;
        e[k].frame = k;
        e[k].orientation[0] = 1;
        for (uint32_t y = 0; y < H; y++)
            for (uint32_t x = 0; x < W; x++)
                for (int c = 0; c < 3; c++)
                    px[k][y][x][c] = (float)((1 + 0.1 * x + 0.2 * c + 0.05 * y) * (1.5 + sin(3 * e[k].z)));
    }
    pseq_volume_t v = { .mapping = PSEQ_MAP_LATLONG, .width = W, .height = H, .channels = 3,
                        .pixel_type = PSEQ_PIXEL_FLOAT, .count = K, .axis_direction = { 1, 0, 0 }, .entries = e,
                        .pixels = px };
    const char *curved = fixture_path(dir, "curved.pseq", 2);
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.flags = PSEQ_WRITE_OVERWRITE;
    wo.sync = PSEQ_SYNC_NEVER;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, curved, NULL, &wo), PSEQ_OK);
    assert_int_equal(pseq_write_volume(w, &v, PSEQ_CODEC_NONE), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    o.adaptive_error = 0.01;
    o.flags = PSEQ_WRITE_OVERWRITE;
    assert_int_equal(pseq_convert(curved, out, &o, &rep, msg), PSEQ_OK);
    print_message("adaptive 1%%: %llu of %u slices kept, worst dropped slice %.4f\n",
                  (unsigned long long)rep.slices_out, K, rep.volume_error);
    assert_true(rep.slices_out > 2 && rep.slices_out < 2 * K / 3); /* lerp error 9 sin(3z) L²/8 allows L ≈ 2 spacings */
    assert_true(rep.volume_error <= 0.01);
    /* Check the promise directly: each original slice from the kept ones around it. */
    uint32_t kc, kw, kh;
    pseq_volume_entry_t *ke;
    float *kv = volume_values(out, fixture_path(dir, "kept.pseq", 3), &kc, &kw, &kh, &ke);
    size_t slice = (size_t)W * H * 3;
    uint32_t a = 0;
    for (uint32_t k = 0; k < K; k++) {
        while (a + 1 < kc && ke[a + 1].z <= e[k].z)
            a++;
        uint32_t b = a + 1 < kc ? a + 1 : a;
        double t = b == a ? 0 : (e[k].z - ke[a].z) / (ke[b].z - ke[a].z);
        float lerp[8 * 16 * 3];
        for (size_t q = 0; q < slice; q++)
            lerp[q] = (float)((1 - t) * kv[a * slice + q] + t * kv[b * slice + q]);
        /* uniform weights stand in for solid angles: 1.3 for the difference */
        assert_true(fixture_rel_rmse(lerp, &px[k][0][0][0], slice) <= 0.01 * 1.3);
    }
    free(kv);
    free(ke);
}

static void test_refusals(void **state)
{
    (void)state;
    pseq_convert_options_t o = PSEQ_CONVERT_OPTIONS;
    pseq_convert_report_t rep;
    char msg[512];
    const char *out = fixture_path(dir, "refused.pseq", 1);
    assert_int_equal(pseq_convert(in_path, in_path, &o, &rep, msg), PSEQ_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(msg, "is the input"));
    assert_int_equal(run(&o, out, &rep, msg), PSEQ_OK);
    assert_int_equal(pseq_convert(in_path, out, &o, &rep, msg), PSEQ_ERR_EXISTS);
    o.frame_first = 500;
    assert_int_equal(run(&o, out, &rep, msg), PSEQ_ERR_NOT_FOUND);
    assert_non_null(strstr(msg, "keep none"));
    o = (pseq_convert_options_t)PSEQ_CONVERT_OPTIONS;
    o.frame_first = 10;
    o.frame_last = 5;
    assert_int_equal(run(&o, out, &rep, msg), PSEQ_ERR_INVALID_ARGUMENT);
    o = (pseq_convert_options_t)PSEQ_CONVERT_OPTIONS;
    o.volume_pixel = PSEQ_PIXEL_RGBE;
    assert_int_equal(run(&o, out, &rep, msg), PSEQ_ERR_INVALID_ARGUMENT);
    o = (pseq_convert_options_t)PSEQ_CONVERT_OPTIONS;
    o.mapping = 42;
    assert_int_equal(run(&o, out, &rep, msg), PSEQ_ERR_UNSUPPORTED);
    /* a file without a volume cannot be resampled along the axis */
    fixture_t f = FIXTURE_DEFAULTS;
    const char *novol = fixture_path(dir, "novol.pseq", 2);
    assert_int_equal(fixture_write(novol, &f), PSEQ_OK);
    o = (pseq_convert_options_t)PSEQ_CONVERT_OPTIONS;
    o.spacing_m = 0.01;
    assert_int_equal(pseq_convert(novol, out, &o, &rep, msg), PSEQ_ERR_NOT_FOUND);
    assert_non_null(strstr(msg, "holds no probe volume (--spacing works on volumes)"));
    o.spacing_m = 0;
    o.adaptive_error = 0.01;
    assert_int_equal(pseq_convert(novol, out, &o, &rep, msg), PSEQ_ERR_NOT_FOUND);
    o.adaptive_error = 0;
    o.volume_codec = PSEQ_VOLUME_CODEC_WAVELET;
    assert_int_equal(pseq_convert(novol, out, &o, &rep, msg), PSEQ_ERR_NOT_FOUND);
    o = (pseq_convert_options_t)PSEQ_CONVERT_OPTIONS;
    o.adaptive_error = 0.01;
    o.spacing_m = 0.01;
    assert_int_equal(run(&o, out, &rep, msg), PSEQ_ERR_INVALID_ARGUMENT);
    /* an unwritable output: nothing appears, the input is untouched */
    o = (pseq_convert_options_t)PSEQ_CONVERT_OPTIONS;
    assert_int_equal(pseq_convert(in_path, "/nonexistent-dir/out.pseq", &o, &rep, msg), PSEQ_ERR_IO);
    assert_int_equal(pseq_verify(in_path, NULL, NULL, NULL, NULL), PSEQ_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_copy_everything), cmocka_unit_test(test_codecs), cmocka_unit_test(test_lossy_probes),
        cmocka_unit_test(test_crop),           cmocka_unit_test(test_spacing), cmocka_unit_test(test_resample_angular),
        cmocka_unit_test(test_volume_codec),   cmocka_unit_test(test_adaptive),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
