/* test-records.c — round trip of every record kind through the writer and
 * the reader, random access, mapped access, streaming, reserved records and
 * copying. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "fixtures.h"
#include "pseq.h"
#include "pseq_records.h"
#include "pseq_temp.h"
#include <sys/stat.h>
#include <xxhash.h>

static void test_hash_vector(void **state)
{
    (void)state;
    /* spec/format.md §1 */
    assert_int_equal(pseq_hash64("123456789", 9), 0x72dcb18b67a17dffull);
    assert_int_equal(pseq_hash64("", 0), 0x2d06800538d394c2ull);
}

/* libpseq hashes through its AVX2 build of XXH3 where the CPU has AVX2:
 * the same value as libxxhash for every length class XXH3 treats apart
 * (0–16, 17–128, 129–240, long inputs, stripes and blocks, odd tails). */
static void test_hash_matches_libxxhash(void **state)
{
    (void)state;
    size_t big = (3u << 20) + 77;
    uint8_t *b = malloc(big);
    fixture_fill(b, big, 9);
    for (size_t n = 0; n <= 2048; n++)
        assert_int_equal(pseq_hash64(b + n % 13, n), XXH3_64bits(b + n % 13, n));
    static const size_t sizes[] = { 4095, 4096, 65536, 65537, 1u << 20, (3u << 20) + 77 };
    for (size_t k = 0; k < sizeof sizes / sizeof *sizes; k++)
        assert_int_equal(pseq_hash64(b, sizes[k]), XXH3_64bits(b, sizes[k]));
    free(b);
}

static void check_sample(const char *path, int codec)
{
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_reader_count(r), 23);
    size_t i;
    pseq_kv_list_t kv;

    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_SESSION, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
    assert_int_equal(pseq_read_kv(r, i, &kv), PSEQ_OK);
    assert_int_equal(kv.count, 3);
    assert_string_equal(pseq_kv_get(&kv, "rig"), "three cameras, mirror sphere");
    assert_string_equal(pseq_kv_get(&kv, "notes"), "");
    assert_null(pseq_kv_get(&kv, "absent"));
    pseq_kv_list_free(r, &kv);

    pseq_camera_t c;
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_CAMERA, 2, PSEQ_NO_FRAME, 0, &i), PSEQ_OK);
    assert_int_equal(pseq_read_camera(r, i, &c), PSEQ_OK);
    assert_int_equal(c.id, 2);
    assert_int_equal(c.band, PSEQ_BAND_BLUE);
    assert_int_equal(c.width, FIX_W);
    assert_string_equal(c.name, "cam2");
    assert_int_equal(pseq_read_camera(r, 0, &c), PSEQ_ERR_WRONG_KIND);

    pseq_payload_t p;
    assert_int_equal(pseq_find_calibration(r, 0, 3, &i), PSEQ_OK);
    assert_int_equal(pseq_reader_load(r, i, &p), PSEQ_OK);
    assert_int_equal((uintptr_t)p.data % 64, 0);
    pseq_calibration_t cal;
    assert_int_equal(pseq_parse_calibration(&p, &cal), PSEQ_OK);
    assert_int_equal(cal.exposure_count, FIX_N);
    assert_true(cal.exposures[3].time_s == 2e-6 * 64);
    assert_true(cal.exposures[3].gain == 4.0);
    assert_non_null(cal.dark);
    assert_non_null(cal.flat);
    assert_true(cal.dark[FIX_W * FIX_H + 3] == (float)((FIX_W * FIX_H + 3) % 7) * 0.25f);
    assert_true(cal.sphere.viewing == PSEQ_VIEW_PERSPECTIVE && cal.sphere.distance_m == 1.2);
    assert_int_equal(cal.reference_camera, 1);
    pseq_payload_release(r, &p);
    assert_int_equal(pseq_find_calibration(r, 1, 3, &i), PSEQ_ERR_NOT_FOUND);
    assert_int_equal(pseq_find_calibration(r, 0, -1, &i), PSEQ_ERR_NOT_FOUND); /* before it holds */
    assert_int_equal(pseq_find_calibration(r, 0, INT64_MAX, &i), PSEQ_OK);
    /* the latest frame at or before: raw frames of camera 1 are 0..3 */
    assert_int_equal(pseq_reader_find_before(r, PSEQ_KIND_RAW_FRAME, 1, 2, &i), PSEQ_OK);
    pseq_record_info_t before;
    pseq_reader_info(r, i, &before);
    assert_true(before.camera == 1 && before.frame == 2);
    assert_int_equal(pseq_reader_find_before(r, PSEQ_KIND_RAW_FRAME, 1, 1000, &i), PSEQ_OK);
    pseq_reader_info(r, i, &before);
    assert_true(before.frame == 3);
    assert_int_equal(pseq_reader_find_before(r, PSEQ_KIND_RAW_FRAME, 1, -5, &i), PSEQ_ERR_NOT_FOUND);

    /* Random access by (kind, camera, frame). */
    uint8_t mant[FIX_W * FIX_H];
    for (int frame = 3; frame >= 0; frame--)
        for (uint32_t cam = 0; cam < 3; cam++) {
            assert_int_equal(pseq_reader_find(r, PSEQ_KIND_RAW_FRAME, cam, frame, 0, &i), PSEQ_OK);
            assert_int_equal(pseq_reader_load(r, i, &p), PSEQ_OK);
            pseq_raw_frame_t fr;
            assert_int_equal(pseq_parse_raw_frame(&p, &fr), PSEQ_OK);
            assert_int_equal(fr.camera, cam);
            assert_int_equal(fr.frame, frame);
            assert_int_equal(fr.time_us, 40000 * frame);
            assert_true(fr.row_time_us == 78.125);
            fixture_fill(mant, sizeof mant, (uint32_t)(frame * 3 + cam));
            assert_memory_equal(fr.mantissa, mant, sizeof mant);
            size_t stride = pseq_exponent_stride(FIX_W, 4);
            for (int y = 0; y < FIX_H; y++)
                for (int x = 0; x < FIX_W; x++)
                    assert_int_equal(pseq_exponent_at(fr.exponent + y * stride, (uint32_t)x, 4), (x + y + frame) % FIX_N);
            pseq_payload_release(r, &p);
        }
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_RAW_FRAME, 1, 9, 0, &i), PSEQ_ERR_NOT_FOUND);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_RAW_FRAME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 12);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_RAW_FRAME, 1, PSEQ_ANY_FRAME), 4);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_ANY_KIND, PSEQ_ANY_CAMERA, 2), 3 + 1);

    /* Iteration with start. */
    size_t seen = 0;
    for (size_t at = 0; pseq_reader_find(r, PSEQ_KIND_RAW_FRAME, 0, PSEQ_ANY_FRAME, at, &i) == PSEQ_OK; at = i + 1)
        seen++;
    assert_int_equal(seen, 4);

    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_EXPOSURE_STACK, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
    assert_int_equal(pseq_reader_load(r, i, &p), PSEQ_OK);
    pseq_exposure_stack_t st;
    assert_int_equal(pseq_parse_exposure_stack(&p, &st), PSEQ_OK);
    uint8_t stack[FIX_N * FIX_W * FIX_H];
    fixture_fill(stack, sizeof stack, 77);
    assert_memory_equal(st.samples, stack, sizeof stack);
    pseq_payload_release(r, &p);

    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_TRACKING, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
    assert_int_equal(pseq_reader_load(r, i, &p), PSEQ_OK);
    pseq_tracking_t t;
    assert_int_equal(pseq_parse_tracking(&p, &t), PSEQ_OK);
    assert_int_equal(t.count, 5);
    assert_true(t.samples[4].position[0] == 0.04 && t.samples[4].time_us == 160000);
    pseq_payload_release(r, &p);

    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_PROBE, PSEQ_NO_CAMERA, 1, 0, &i), PSEQ_OK);
    pseq_record_info_t info;
    assert_int_equal(pseq_reader_info(r, i, &info), PSEQ_OK);
    assert_int_equal(info.flags & PSEQ_RECORD_GROUND_TRUTH, PSEQ_RECORD_GROUND_TRUTH);
    assert_int_equal(pseq_reader_load(r, i, &p), PSEQ_OK);
    pseq_probe_t pr;
    assert_int_equal(pseq_parse_probe(&p, &pr), PSEQ_OK);
    assert_int_equal(pr.mapping, PSEQ_MAP_LATLONG);
    assert_int_equal((uintptr_t)pr.pixels % 64, 0);
    assert_true(((const float *)pr.pixels)[100] == 50.0f);
    pseq_payload_release(r, &p);

    /* The volume is stored uncompressed whatever the writer's codec: it maps. */
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
    const void *data;
    size_t size;
    assert_int_equal(pseq_reader_map(r, i, &data, &size), PSEQ_OK);
    assert_int_equal((uintptr_t)data % 64, 0);
    pseq_payload_t mp = { data, size, NULL };
    pseq_volume_t v;
    assert_int_equal(pseq_parse_volume(&mp, &v), PSEQ_OK);
    assert_int_equal(v.count, 3);
    assert_true(v.entries[2].z == 0.002 && v.entries[2].frame == 2);
    assert_true(((const float *)v.pixels)[16 * 8 * 3 + 5] == (float)((16 * 8 * 3 + 5) % 97));
    assert_int_equal((uintptr_t)v.pixels % 64, 0);

    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_GAP, 2, 4, 0, &i), PSEQ_OK);
    assert_int_equal(pseq_reader_load(r, i, &p), PSEQ_OK);
    pseq_gap_t g;
    assert_int_equal(pseq_parse_gap(&p, &g), PSEQ_OK);
    assert_true(g.reason == PSEQ_GAP_DROPPED && g.count == 2);
    pseq_payload_release(r, &p);

    /* Compressed records refuse mapping; read decodes into the caller's buffer. */
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_RAW_FRAME, 0, 0, 0, &i), PSEQ_OK);
    assert_int_equal(pseq_reader_info(r, i, &info), PSEQ_OK);
    if (codec == PSEQ_CODEC_ZSTD) {
        assert_int_equal(info.codec, PSEQ_CODEC_ZSTD);
        assert_int_equal(pseq_reader_map(r, i, &data, &size), PSEQ_ERR_UNSUPPORTED);
    }
    uint8_t *buf = malloc(info.raw_size);
    assert_int_equal(pseq_reader_read(r, i, buf, info.raw_size - 1), PSEQ_ERR_BUFFER_TOO_SMALL);
    assert_int_equal(pseq_reader_read(r, i, buf, info.raw_size), PSEQ_OK);
    free(buf);
    assert_int_equal(pseq_reader_check(r, i), PSEQ_OK);
    pseq_reader_close(&r);
    assert_null(r);
    pseq_reader_close(&r); /* NULL is fine */

    pseq_verify_report_t rep;
    assert_int_equal(pseq_verify(path, NULL, NULL, NULL, &rep), PSEQ_OK);
    assert_int_equal(rep.records, 23);
    assert_int_equal(rep.problems, 0);
}

static void test_round_trip_zstd(void **state)
{
    (void)state;
    const char *path = fixture_path("zstd.pseq");
    assert_int_equal(fixture_write_sample(path, PSEQ_CODEC_ZSTD, NULL), 23);
    check_sample(path, PSEQ_CODEC_ZSTD);
}

static void test_round_trip_none(void **state)
{
    (void)state;
    const char *path = fixture_path("none.pseq");
    assert_int_equal(fixture_write_sample(path, PSEQ_CODEC_NONE, NULL), 23);
    check_sample(path, PSEQ_CODEC_NONE);
}

static void test_scan_without_index(void **state)
{
    (void)state;
    char path[1024];
    snprintf(path, sizeof path, "%s", fixture_path("scan.pseq"));
    fixture_write_sample(path, PSEQ_CODEC_ZSTD, NULL);
    size_t n;
    uint8_t *d = fixture_read(path, &n);
    /* Cut off the footer: the index is gone; open refuses, scanning works. */
    fixture_write(path, d, n - 64);
    free(d);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_ERR_NO_INDEX);
    assert_true(strlen(pseq_reader_message(r)) > 0);
    pseq_reader_close(&r);
    assert_int_equal(pseq_reader_open(&r, path, NULL, PSEQ_OPEN_SCAN), PSEQ_OK);
    assert_int_equal(pseq_reader_count(r), 23);
    size_t i;
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_RAW_FRAME, 2, 3, 0, &i), PSEQ_OK);
    assert_int_equal(pseq_reader_check(r, i), PSEQ_OK);
    pseq_reader_close(&r);
}

static void test_streaming_and_copy(void **state)
{
    (void)state;
    char src[1024], dst[1024];
    snprintf(src, sizeof src, "%s", fixture_path("stream.pseq"));
    snprintf(dst, sizeof dst, "%s", fixture_path("copy.pseq"));
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.sync = PSEQ_SYNC_NEVER;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, src, NULL, &o), PSEQ_OK);
    pseq_record_header_t h = PSEQ_RECORD_HEADER(300); /* a kind this version does not know */
    h.camera = 7;
    h.frame = 11;
    /* 5 MiB in odd-sized pieces: crosses the writer's buffer and the direct path. */
    uint8_t *big = malloc(5u << 20);
    fixture_fill(big, 5u << 20, 5);
    assert_int_equal(pseq_writer_begin(w, &h), PSEQ_OK);
    assert_int_equal(pseq_writer_append(w, &h, NULL, 0), PSEQ_ERR_STATE);
    size_t at = 0, step = 1;
    while (at < (5u << 20)) {
        size_t n = step < (5u << 20) - at ? step : (5u << 20) - at;
        assert_int_equal(pseq_writer_put(w, big + at, n), PSEQ_OK);
        at += n;
        step = step * 3 + 1;
    }
    assert_int_equal(pseq_writer_end(w), PSEQ_OK);
    h.codec = PSEQ_CODEC_NONE;
    h.frame = 12;
    pseq_span_t parts[3] = { { big, 1000 }, { NULL, 24 }, { big + 1000, (2u << 20) } };
    assert_int_equal(pseq_writer_append(w, &h, parts, 3), PSEQ_OK);
    assert_int_equal(pseq_writer_count(w), 2);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_ERR_STATE);
    pseq_writer_close(&w);

    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, src, NULL, 0), PSEQ_OK);
    pseq_record_info_t info;
    assert_int_equal(pseq_reader_info(r, 0, &info), PSEQ_OK);
    assert_int_equal(info.kind, 300);
    assert_int_equal(info.raw_size, 5u << 20);
    uint8_t *back = malloc(5u << 20);
    assert_int_equal(pseq_reader_read(r, 0, back, 5u << 20), PSEQ_OK);
    assert_memory_equal(back, big, 5u << 20);
    const void *data;
    size_t size;
    assert_int_equal(pseq_reader_map(r, 1, &data, &size), PSEQ_OK);
    assert_int_equal(size, 1000 + 24 + (2u << 20));
    assert_memory_equal(data, big, 1000);
    assert_true(((const uint8_t *)data)[1010] == 0);
    assert_memory_equal((const uint8_t *)data + 1024, big + 1000, 2u << 20);

    /* Copy both records verbatim into another file. */
    assert_int_equal(pseq_writer_open(&w, dst, NULL, &o), PSEQ_OK);
    assert_int_equal(pseq_writer_copy(w, r, 1), PSEQ_OK);
    assert_int_equal(pseq_writer_copy(w, r, 0), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    pseq_reader_close(&r);
    assert_int_equal(pseq_reader_open(&r, dst, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_reader_info(r, 1, &info), PSEQ_OK);
    assert_int_equal(info.frame, 11);
    assert_int_equal(pseq_reader_read(r, 1, back, 5u << 20), PSEQ_OK);
    assert_memory_equal(back, big, 5u << 20);
    pseq_reader_close(&r);
    pseq_verify_report_t rep;
    assert_int_equal(pseq_verify(dst, NULL, NULL, NULL, &rep), PSEQ_OK);
    assert_int_equal(rep.unknown_kinds, 2);
    free(big);
    free(back);
}

/* A reserved record (the volume) filled slice by slice while other records
 * follow it: the same bytes as the volume written in one go, every record
 * intact, and misuse refused without damage. */
static void test_reserved_volume(void **state)
{
    (void)state;
    char path[1024], whole[1024];
    snprintf(path, sizeof path, "%s", fixture_path("reserved.pseq"));
    snprintf(whole, sizeof whole, "%s", fixture_path("reserved-whole.pseq"));
    enum { W = 16, H = 8, N = 5 };
    pseq_volume_entry_t ent[N];
    float px[N][H * W * 3];
    for (int k = 0; k < N; k++) {
        ent[k] = (pseq_volume_entry_t){ 0.01 * k, k, { 0.01 * k, 1.5, -0.2 }, { 1, 0, 0, 0 } };
        for (int i = 0; i < H * W * 3; i++)
            px[k][i] = (float)(k * 1000 + i);
    }
    pseq_volume_t v = { .mapping = PSEQ_MAP_LATLONG, .width = W, .height = H, .channels = 3,
                        .pixel_type = PSEQ_PIXEL_FLOAT, .count = N, .entries = ent };
    v.axis_direction[0] = 1;
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.sync = PSEQ_SYNC_NEVER;
    o.codec = PSEQ_CODEC_ZSTD; /* the probes in between are compressed; the volume never is */
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, &o), PSEQ_OK);
    assert_int_equal(pseq_writer_fill(w, px[0], 4), PSEQ_ERR_STATE); /* nothing reserved */
    assert_int_equal(pseq_write_volume_reserve(w, &v), PSEQ_OK);
    assert_int_equal(pseq_write_volume_reserve(w, &v), PSEQ_ERR_STATE); /* one at a time */
    pseq_record_header_t h = PSEQ_RECORD_HEADER(300);
    for (int k = 0; k < N; k++) {
        h.frame = k;
        pseq_span_t part = { px[k], sizeof px[k] };
        assert_int_equal(pseq_writer_append(w, &h, &part, 1), PSEQ_OK);
        if (k == 2)
            assert_int_equal(pseq_writer_fill_end(w), PSEQ_ERR_STATE); /* 2 of 5 slices */
        assert_int_equal(pseq_writer_fill(w, px[k], sizeof px[k]), PSEQ_OK);
    }
    assert_int_equal(pseq_writer_fill(w, px[0], 4), PSEQ_ERR_STATE); /* beyond the reservation */
    assert_int_equal(pseq_writer_finish(w), PSEQ_ERR_STATE);           /* not completed */
    assert_int_equal(pseq_writer_fill_end(w), PSEQ_OK);
    assert_int_equal(pseq_writer_count(w), N + 1);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);

    v.pixels = px;
    assert_int_equal(pseq_writer_open(&w, whole, NULL, &o), PSEQ_OK);
    assert_int_equal(pseq_write_volume(w, &v, -1), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);

    pseq_verify_report_t rep;
    assert_int_equal(pseq_verify(path, NULL, NULL, NULL, &rep), PSEQ_OK);
    pseq_reader_t *r = NULL, *r1 = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_reader_open(&r1, whole, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_reader_count(r), N + 1);
    pseq_record_info_t a, b;
    assert_int_equal(pseq_reader_info(r, 0, &a), PSEQ_OK);
    assert_int_equal(pseq_reader_info(r1, 0, &b), PSEQ_OK);
    assert_int_equal(a.kind, PSEQ_KIND_VOLUME);
    assert_int_equal(a.codec, PSEQ_CODEC_NONE);
    assert_int_equal(a.raw_size, b.raw_size);
    assert_int_equal(a.payload_hash, b.payload_hash);
    const void *d1, *d2;
    size_t n1, n2;
    assert_int_equal(pseq_reader_map(r, 0, &d1, &n1), PSEQ_OK);
    assert_int_equal(pseq_reader_map(r1, 0, &d2, &n2), PSEQ_OK);
    assert_int_equal(n1, n2);
    assert_memory_equal(d1, d2, n1);
    pseq_payload_t pl = { d1, n1, NULL };
    pseq_volume_t back;
    assert_int_equal(pseq_parse_volume(&pl, &back), PSEQ_OK);
    assert_int_equal(back.count, N);
    assert_memory_equal(back.pixels, px, sizeof px);
    for (int k = 0; k < N; k++) {
        assert_int_equal(pseq_reader_info(r, (size_t)k + 1, &a), PSEQ_OK);
        assert_int_equal(a.frame, k);
        float got[H * W * 3];
        assert_int_equal(pseq_reader_read(r, (size_t)k + 1, got, sizeof got), PSEQ_OK);
        assert_memory_equal(got, px[k], sizeof got);
    }
    pseq_reader_close(&r);
    pseq_reader_close(&r1);
}

/* Regression: only small records, then an index big enough to compress
 * (the streaming encoder's buffer must exist even though the small-record
 * path made the encoder). */
static void test_many_small_records(void **state)
{
    (void)state;
    char path[1024];
    snprintf(path, sizeof path, "%s", fixture_path("small-records.pseq"));
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.sync = PSEQ_SYNC_NEVER;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, &o), PSEQ_OK);
    for (int i = 0; i < 500; i++) {
        pseq_gap_t g = { 1, PSEQ_GAP_DROPPED, i, 1, i };
        assert_int_equal(pseq_write_gap(w, &g), PSEQ_OK);
    }
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_reader_count(r), 500);
    pseq_reader_close(&r);
}

/* What a signal handler removes: registered files, then registered folders
 * (the folder first in the table, as a scratch folder is); nothing forgotten. */
static void test_temp_registry(void **state)
{
    (void)state;
    char dir[1024], inside[1100], kept[1100];
    snprintf(dir, sizeof dir, "%s", fixture_path("scratch.d"));
    snprintf(inside, sizeof inside, "%s/file", dir);
    snprintf(kept, sizeof kept, "%s", fixture_path("kept.tmp"));
    assert_int_equal(mkdir(dir, 0777), 0);
    FILE *f = fopen(inside, "wb");
    assert_non_null(f);
    fclose(f);
    assert_non_null(f = fopen(kept, "wb"));
    fclose(f);
    int t_dir = pseq_temp_register(dir), t_inside = pseq_temp_register(inside), t_kept = pseq_temp_register(kept);
    assert_true(t_dir >= 0 && t_inside >= 0 && t_kept >= 0);
    pseq_temp_forget(t_kept); /* renamed into place, say: not the handler's any more */
    pseq_temp_remove_all();
    struct stat st;
    assert_int_not_equal(stat(inside, &st), 0);
    assert_int_not_equal(stat(dir, &st), 0);
    assert_int_equal(stat(kept, &st), 0);
    remove(kept);
    assert_int_equal(pseq_temp_register(""), -1);
}

static void test_outputs_appear_only_when_complete(void **state)
{
    (void)state;
    char path[1024], partial[1100];
    snprintf(path, sizeof path, "%s", fixture_path("atomic.pseq"));
    snprintf(partial, sizeof partial, "%s.partial", path);
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, NULL), PSEQ_OK);
    pseq_kv_t kv = { "name", "x" };
    assert_int_equal(pseq_write_session(w, &kv, 1), PSEQ_OK);
    FILE *f = fopen(path, "rb");
    assert_null(f);
    f = fopen(partial, "rb");
    assert_non_null(f);
    fclose(f);
    /* A second writer must not clobber the unfinished one, and knows it is
     * live: the first holds the .partial's lock (pseq_temp.h). */
    pseq_writer_t *w2 = NULL;
    assert_int_equal(pseq_writer_open(&w2, path, NULL, NULL), PSEQ_ERR_EXISTS);
    assert_non_null(strstr(pseq_writer_message(w2), "being written by a running process"));
    assert_int_equal(pseq_temp_state(partial, 1), PSEQ_TEMP_LIVE); /* and never removed */
    assert_non_null(f = fopen(partial, "rb"));
    fclose(f);
    pseq_writer_close(&w2);
    assert_int_equal(pseq_writer_flush(w), PSEQ_OK);
    pseq_writer_close(&w); /* abandoned: the partial file goes */
    assert_null(fopen(partial, "rb"));
    assert_null(fopen(path, "rb"));
    /* One that no writer holds (a killed one's) is stale: recover it. */
    f = fopen(partial, "wb");
    assert_non_null(f);
    fclose(f);
    assert_int_equal(pseq_temp_state(partial, 0), PSEQ_TEMP_STALE);
    assert_int_equal(pseq_writer_open(&w2, path, NULL, NULL), PSEQ_ERR_EXISTS);
    assert_non_null(strstr(pseq_writer_message(w2), "recover"));
    pseq_writer_close(&w2);
    assert_int_equal(pseq_temp_state(partial, 1), PSEQ_TEMP_STALE);
    assert_int_equal(pseq_temp_state(partial, 0), PSEQ_TEMP_ABSENT);

    assert_int_equal(pseq_writer_open(&w, path, NULL, NULL), PSEQ_OK);
    assert_int_equal(pseq_write_session(w, &kv, 1), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    f = fopen(path, "rb");
    assert_non_null(f);
    fclose(f);
    /* An existing file is not replaced without PSEQ_WRITE_OVERWRITE. */
    assert_int_equal(pseq_writer_open(&w, path, NULL, NULL), PSEQ_ERR_EXISTS);
    pseq_writer_close(&w);
}

static void test_bad_arguments(void **state)
{
    (void)state;
    pseq_writer_t *w = NULL;
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.zstd_level = 99;
    assert_int_equal(pseq_writer_open(&w, fixture_path("x.pseq"), NULL, &o), PSEQ_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(pseq_writer_message(w), "level"));
    pseq_writer_close(&w);
    pseq_init_t bad = PSEQ_INIT;
    bad.size = 3;
    assert_int_equal(pseq_writer_open(&w, fixture_path("x.pseq"), &bad, NULL), PSEQ_ERR_INVALID_ARGUMENT);
    pseq_writer_close(&w);
    assert_int_equal(pseq_writer_open(&w, "/nonexistent-dir/x.pseq", NULL, NULL), PSEQ_ERR_IO);
    assert_non_null(strstr(pseq_writer_message(w), "nonexistent-dir"));
    pseq_writer_close(&w);

    assert_int_equal(pseq_writer_open(&w, fixture_path("args.pseq"), NULL, NULL), PSEQ_OK);
    pseq_raw_frame_t fr = { 0 };
    assert_int_equal(pseq_write_raw_frame(w, &fr), PSEQ_ERR_INVALID_ARGUMENT);
    pseq_volume_entry_t ent[2] = { { 0.1, 0, { 0 }, { 1, 0, 0, 0 } }, { 0.1, 1, { 0 }, { 1, 0, 0, 0 } } };
    float px[2 * 3];
    pseq_volume_t v = { .mapping = PSEQ_MAP_LATLONG, .width = 1, .height = 1, .channels = 3,
                        .pixel_type = PSEQ_PIXEL_FLOAT, .count = 2, .axis_direction = { 0, 0, 1 },
                        .entries = ent, .pixels = px };
    assert_int_equal(pseq_write_volume(w, &v, -1), PSEQ_ERR_INVALID_ARGUMENT); /* z not increasing */
    pseq_kv_t kv = { "", "v" };
    assert_int_equal(pseq_write_session(w, &kv, 1), PSEQ_ERR_INVALID_ARGUMENT);
    /* FFFFFFFF is "no camera", never a camera's id (issue 12, spec/format.md §6.2, §6.4) */
    pseq_camera_t cam = { PSEQ_NO_CAMERA, PSEQ_BAND_RED, 4, 4, 8, 4, "red" };
    assert_int_equal(pseq_write_camera(w, &cam), PSEQ_ERR_INVALID_ARGUMENT);
    uint8_t m[16] = { 0 }, e[8] = { 0 };
    pseq_raw_frame_t nocam = { PSEQ_NO_CAMERA, 0, 0, 4, 4, 4, 4, 0, m, e };
    assert_int_equal(pseq_write_raw_frame(w, &nocam), PSEQ_ERR_INVALID_ARGUMENT);
    nocam.camera = 0;
    assert_int_equal(pseq_write_raw_frame(w, &nocam), PSEQ_OK);
    pseq_writer_close(&w);

    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, "/nonexistent.pseq", NULL, 0), PSEQ_ERR_IO);
    assert_non_null(strstr(pseq_reader_message(r), "No such file"));
    pseq_reader_close(&r);
    assert_string_equal(pseq_strerror(PSEQ_ERR_CHECKSUM), "checksum mismatch");
    assert_non_null(pseq_strerror(12345));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hash_vector),
        cmocka_unit_test(test_hash_matches_libxxhash),
        cmocka_unit_test(test_round_trip_zstd),
        cmocka_unit_test(test_round_trip_none),
        cmocka_unit_test(test_scan_without_index),
        cmocka_unit_test(test_streaming_and_copy),
        cmocka_unit_test(test_reserved_volume),
        cmocka_unit_test(test_many_small_records),
        cmocka_unit_test(test_outputs_appear_only_when_complete),
        cmocka_unit_test(test_temp_registry),
        cmocka_unit_test(test_bad_arguments),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    fixture_cleanup();
    return failed;
}
