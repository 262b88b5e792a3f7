/* test-stream.c — the libpseq additions that bounded-memory conversion
 * rests on: the streaming volume writer (pseq_write_volume_begin/end),
 * pseq_writer_set_codec, pseq_reader_drop_pages and PSEQ_OPEN_STREAM. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "fixture.h"
#include "pseq.h"
#include "pseq_records.h"

#define W 16
#define H 8
#define K 5

static void entries(pseq_volume_entry_t *e)
{
    memset(e, 0, K * sizeof *e);
    for (int k = 0; k < K; k++) {
        e[k].z = 0.1 * k;
        e[k].frame = 10 + k;
        e[k].orientation[0] = 1;
    }
}

static void volume_desc(pseq_volume_t *v, pseq_volume_entry_t *e, const float *pixels)
{
    memset(v, 0, sizeof *v);
    v->mapping = PSEQ_MAP_LATLONG;
    v->width = W;
    v->height = H;
    v->channels = 3;
    v->pixel_type = PSEQ_PIXEL_FLOAT;
    v->count = K;
    v->axis_direction[2] = 1;
    v->entries = e;
    v->pixels = pixels;
}

/* A volume written in one piece and one written slice by slice are the same record. */
static void test_streamed_volume_equals_whole(void **state)
{
    (void)state;
    char *dir = fixture_tmpdir();
    assert_non_null(dir);
    static float px[K][H][W][3];
    for (size_t i = 0; i < sizeof px / sizeof(float); i++)
        ((float *)px)[i] = (float)(i % 97) * 0.25f;
    pseq_volume_entry_t e[K];
    entries(e);
    pseq_volume_t v;
    volume_desc(&v, e, &px[0][0][0][0]);
    for (int codec = PSEQ_CODEC_NONE; codec <= PSEQ_CODEC_ZSTD; codec++) {
        const char *a = fixture_path(dir, "whole.pseq", 0), *b = fixture_path(dir, "streamed.pseq", 1);
        pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
        o.flags = PSEQ_WRITE_OVERWRITE;
        o.sync = PSEQ_SYNC_NEVER;
        pseq_writer_t *w = NULL;
        assert_int_equal(pseq_writer_open(&w, a, NULL, &o), PSEQ_OK);
        assert_int_equal(pseq_write_volume(w, &v, codec), PSEQ_OK);
        assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
        pseq_writer_close(&w);
        assert_int_equal(pseq_writer_open(&w, b, NULL, &o), PSEQ_OK);
        assert_int_equal(pseq_write_volume_begin(w, &v, codec), PSEQ_OK);
        for (int k = 0; k < K; k++)
            assert_int_equal(pseq_writer_put(w, px[k], sizeof px[k]), PSEQ_OK);
        assert_int_equal(pseq_write_volume_end(w, &v), PSEQ_OK);
        assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
        pseq_writer_close(&w);

        pseq_reader_t *ra = NULL, *rb = NULL;
        assert_int_equal(pseq_reader_open(&ra, a, NULL, 0), PSEQ_OK);
        assert_int_equal(pseq_reader_open(&rb, b, NULL, PSEQ_OPEN_STREAM), PSEQ_OK);
        pseq_record_info_t ia, ib;
        assert_int_equal(pseq_reader_info(ra, 0, &ia), PSEQ_OK);
        assert_int_equal(pseq_reader_info(rb, 0, &ib), PSEQ_OK);
        assert_int_equal(ia.raw_size, ib.raw_size);
        assert_int_equal(ib.codec, codec);
        pseq_payload_t pa, pb;
        assert_int_equal(pseq_reader_load(ra, 0, &pa), PSEQ_OK);
        assert_int_equal(pseq_reader_load(rb, 0, &pb), PSEQ_OK);
        assert_memory_equal(pa.data, pb.data, pa.size);
        pseq_volume_t got;
        assert_int_equal(pseq_parse_volume(&pb, &got), PSEQ_OK);
        assert_int_equal(got.count, K);
        assert_memory_equal(got.pixels, px, sizeof px);
        /* Dropping pages leaves every pointer valid. */
        assert_int_equal(pseq_reader_drop_pages(rb, 0), PSEQ_OK);
        assert_memory_equal(got.pixels, px, sizeof px);
        assert_int_equal(pseq_reader_drop_pages(rb, 99), PSEQ_ERR_NOT_FOUND);
        pseq_payload_release(ra, &pa);
        pseq_payload_release(rb, &pb);
        pseq_reader_close(&ra);
        pseq_reader_close(&rb);
    }
    fixture_rmdir(dir);
}

/* A wrong number of bytes is refused at end, and the record stays open. */
static void test_streamed_volume_wrong_size(void **state)
{
    (void)state;
    char *dir = fixture_tmpdir();
    static float slice[H][W][3];
    pseq_volume_entry_t e[K];
    entries(e);
    pseq_volume_t v;
    volume_desc(&v, e, NULL);
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.sync = PSEQ_SYNC_NEVER;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, fixture_path(dir, "short.pseq", 0), NULL, &o), PSEQ_OK);
    assert_int_equal(pseq_write_volume_begin(w, &v, PSEQ_CODEC_NONE), PSEQ_OK);
    for (int k = 0; k < K - 1; k++)
        assert_int_equal(pseq_writer_put(w, slice, sizeof slice), PSEQ_OK);
    assert_int_equal(pseq_write_volume_end(w, &v), PSEQ_ERR_STATE);
    assert_non_null(strstr(pseq_writer_message(w), "slices need"));
    assert_int_equal(pseq_writer_put(w, slice, sizeof slice), PSEQ_OK);
    assert_int_equal(pseq_write_volume_end(w, &v), PSEQ_OK);
    /* z must increase, as for the one-piece writer. */
    e[2].z = e[1].z;
    assert_int_equal(pseq_write_volume_begin(w, &v, PSEQ_CODEC_NONE), PSEQ_ERR_INVALID_ARGUMENT);
    pseq_writer_close(&w);
    fixture_rmdir(dir);
}

/* set_codec changes what typed writers store. */
static void test_set_codec(void **state)
{
    (void)state;
    char *dir = fixture_tmpdir();
    const char *path = fixture_path(dir, "codec.pseq", 0);
    static float px[64][128][3];
    pseq_probe_t p = { .frame = 1, .camera = PSEQ_NO_CAMERA, .mapping = PSEQ_MAP_LATLONG, .width = 128, .height = 64,
                       .channels = 3, .pixel_type = PSEQ_PIXEL_FLOAT, .orientation = { 1, 0, 0, 0 }, .pixels = px };
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.sync = PSEQ_SYNC_NEVER;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, &o), PSEQ_OK);
    assert_int_equal(pseq_write_probe(w, &p), PSEQ_OK); /* zstd: the writer's default */
    assert_int_equal(pseq_writer_set_codec(w, PSEQ_CODEC_NONE, 0), PSEQ_OK);
    p.frame = 2;
    assert_int_equal(pseq_write_probe(w, &p), PSEQ_OK);
    assert_int_equal(pseq_writer_set_codec(w, 7, 0), PSEQ_ERR_INVALID_ARGUMENT);
    assert_int_equal(pseq_writer_set_codec(w, PSEQ_CODEC_ZSTD, 99), PSEQ_ERR_INVALID_ARGUMENT);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    pseq_record_info_t a, b;
    pseq_reader_info(r, 0, &a);
    pseq_reader_info(r, 1, &b);
    assert_int_equal(a.codec, PSEQ_CODEC_ZSTD);
    assert_int_equal(b.codec, PSEQ_CODEC_NONE);
    pseq_reader_close(&r);
    fixture_rmdir(dir);
}

/* Checksums computed piecewise (PSEQ_OPEN_STREAM) find damage as the whole-payload ones do. */
static void test_stream_checksum(void **state)
{
    (void)state;
    char *dir = fixture_tmpdir();
    const char *path = fixture_path(dir, "big.pseq", 0);
    fixture_t f = FIXTURE_DEFAULTS;
    f.probes = 40;
    f.width = 512;
    f.height = 256;
    f.with_probes = 0;
    f.with_volume = 1; /* 40 × 1.5 MiB: larger than one 16 MiB piece */
    assert_int_equal(fixture_write(path, &f), PSEQ_OK);
    pseq_reader_t *r = NULL;
    size_t i;
    pseq_payload_t p;
    assert_int_equal(pseq_reader_open(&r, path, NULL, PSEQ_OPEN_STREAM), PSEQ_OK);
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
    assert_int_equal(pseq_reader_load(r, i, &p), PSEQ_OK);
    pseq_payload_release(r, &p);
    pseq_record_info_t info;
    pseq_reader_info(r, i, &info);
    pseq_reader_close(&r);
    /* Flip one byte deep inside the volume's pixels. */
    FILE *fp = fopen(path, "r+b");
    assert_non_null(fp);
    long at = (long)(info.offset + 64 + info.stored_size * 3 / 4);
    fseek(fp, at, SEEK_SET);
    int c = fgetc(fp);
    fseek(fp, at, SEEK_SET);
    fputc(c ^ 0x10, fp);
    fclose(fp);
    assert_int_equal(pseq_reader_open(&r, path, NULL, PSEQ_OPEN_STREAM), PSEQ_OK);
    assert_int_equal(pseq_reader_load(r, i, &p), PSEQ_ERR_CHECKSUM);
    pseq_reader_close(&r);
    fixture_rmdir(dir);
}

/* A small record first (compressed in one call) and a large one after it
 * (streamed): the streaming buffer must exist then too. This hung. */
static void test_small_then_large(void **state)
{
    (void)state;
    char *dir = fixture_tmpdir();
    const char *path = fixture_path(dir, "small-large.pseq", 0);
    static float px[256][512][3];
    for (size_t i = 0; i < sizeof px / sizeof(float); i++)
        ((float *)px)[i] = (float)(i % 1013) * 0.5f;
    pseq_probe_t p = { .frame = 1, .camera = PSEQ_NO_CAMERA, .mapping = PSEQ_MAP_LATLONG, .width = 512, .height = 256,
                       .channels = 3, .pixel_type = PSEQ_PIXEL_FLOAT, .orientation = { 1, 0, 0, 0 }, .pixels = px };
    pseq_kv_t kv = { "name", "small" };
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.sync = PSEQ_SYNC_NEVER;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, &o), PSEQ_OK);
    assert_int_equal(pseq_write_session(w, &kv, 1), PSEQ_OK);
    assert_int_equal(pseq_write_probe(w, &p), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    assert_int_equal(pseq_verify(path, NULL, NULL, NULL, NULL), PSEQ_OK);
    fixture_rmdir(dir);
}

/* volume-coded records (§6.10): round trip, verify, and block tables that
 * do not cover the slices are refused by writer and parser alike. */
static void test_volume_coded_record(void **state)
{
    (void)state;
    char *dir = fixture_tmpdir();
    const char *path = fixture_path(dir, "coded.pseq", 0);
    pseq_volume_entry_t e[K];
    entries(e);
    uint8_t data[300];
    for (int i = 0; i < 300; i++)
        data[i] = (uint8_t)i;
    pseq_volume_block_t b[2] = { { 0, 3, 0, 100, 0 }, { 3, 2, 100, 200, 0 } };
    pseq_volume_coded_t c = { .codec = PSEQ_VOLUME_CODEC_WAVELET, .block_count = 2, .blocks = b, .data = data,
                              .data_size = 300, .error = 0.004 };
    volume_desc(&c.volume, e, NULL);
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.sync = PSEQ_SYNC_NEVER;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, &o), PSEQ_OK);
    assert_int_equal(pseq_write_volume_coded(w, &c), PSEQ_OK);
    b[1].first_slice = 2; /* overlaps block 0 */
    assert_int_equal(pseq_write_volume_coded(w, &c), PSEQ_ERR_INVALID_ARGUMENT);
    b[1].first_slice = 3;
    b[1].slice_count = 1; /* leaves slice 4 out */
    assert_int_equal(pseq_write_volume_coded(w, &c), PSEQ_ERR_INVALID_ARGUMENT);
    b[1].slice_count = 2;
    b[1].size = 201; /* past the data */
    assert_int_equal(pseq_write_volume_coded(w, &c), PSEQ_ERR_INVALID_ARGUMENT);
    b[1].size = 200;
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    assert_int_equal(pseq_verify(path, NULL, NULL, NULL, NULL), PSEQ_OK);
    assert_string_equal(pseq_kind_name(PSEQ_KIND_VOLUME_CODED), "volume-coded");

    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    size_t i;
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_VOLUME_CODED, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
    pseq_payload_t p;
    pseq_volume_coded_t got;
    assert_int_equal(pseq_reader_load(r, i, &p), PSEQ_OK);
    assert_int_equal(pseq_parse_volume_coded(&p, &got), PSEQ_OK);
    assert_int_equal(got.volume.count, K);
    assert_int_equal(got.volume.width, W);
    assert_int_equal(got.block_count, 2);
    assert_int_equal(got.blocks[1].first_slice, 3);
    assert_int_equal(got.data_size, 300);
    assert_memory_equal(got.data, data, 300);
    assert_true(got.error == 0.004);
    assert_true(got.volume.entries[4].z == e[4].z);
    /* A damaged block table is corrupt. */
    uint8_t *copy = malloc(p.size + 64);
    uint8_t *aligned = copy + (64 - (uintptr_t)copy % 64) % 64;
    memcpy(aligned, p.data, p.size);
    pseq_payload_t bad = { aligned, p.size, NULL };
    ((pseq_volume_block_t *)(void *)(aligned + ((const uint8_t *)got.blocks - (const uint8_t *)p.data)))[1].slice_count = 9;
    assert_int_equal(pseq_parse_volume_coded(&bad, &got), PSEQ_ERR_CORRUPT);
    free(copy);
    pseq_payload_release(r, &p);
    pseq_reader_close(&r);
    fixture_rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_streamed_volume_equals_whole),
        cmocka_unit_test(test_streamed_volume_wrong_size),
        cmocka_unit_test(test_set_codec),
        cmocka_unit_test(test_stream_checksum),
        cmocka_unit_test(test_small_then_large),
        cmocka_unit_test(test_volume_coded_record),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
