/* test-encoded.c — records staged, compressed and appended apart from the
 * writer (pseq.h, "Records encoded away from the writer"): read back, they
 * hold the bytes they were made from (the test's own planes), in the order
 * appended whatever the order compressed, and the file verifies clean. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "fixtures.h"
#include "pseq.h"
#include "pseq_records.h"

struct planes {
    uint32_t w, h, exposures;
    uint8_t *m, *e; /* mantissa [h][w], 4-bit exponents [h][(w+1)/2] */
};

/* Smooth planes (zstd shrinks them) or noise (it cannot). */
static struct planes make_planes(uint32_t w, uint32_t h, int noise, uint32_t seed)
{
    /* Noise: 16 exposures, so that any nibble is an exponent and every bit is random. */
    struct planes p = { w, h, noise ? 16 : 8, malloc((size_t)w * h), malloc((size_t)(w + 1) / 2 * h) };
    if (noise) {
        fixture_fill(p.m, (size_t)w * h, seed);
        fixture_fill(p.e, (size_t)(w + 1) / 2 * h, seed + 1);
    } else {
        for (uint32_t y = 0; y < h; y++)
            for (uint32_t x = 0; x < w; x++)
                p.m[(size_t)y * w + x] = (uint8_t)((x + y + seed) / 8);
        memset(p.e, 0x21, (size_t)(w + 1) / 2 * h);
    }
    if (w & 1u) /* the unused high nibble of an odd row's last byte is zero (spec/format.md §6.4) */
        for (uint32_t y = 0; y < h; y++)
            p.e[(size_t)y * ((w + 1) / 2) + w / 2] &= 0x0F;
    return p;
}

static pseq_raw_frame_t frame_of(const struct planes *p, uint32_t camera, int64_t frame)
{
    pseq_raw_frame_t f = { camera, frame, frame * 40000, p->w, p->h, p->exposures, 4, 9.5, p->m, p->e };
    return f;
}

static void show_problem(void *user, const pseq_problem_t *problem)
{
    (void)user;
    print_message("verify: offset %llu: %s\n", (unsigned long long)problem->offset, problem->message);
}

/* Record i is a raw frame of (camera, frame) holding exactly p's planes. */
static void expect_frame(pseq_reader_t *r, size_t i, const struct planes *p, uint32_t camera, int64_t frame,
                         int codec)
{
    pseq_record_info_t info;
    assert_int_equal(pseq_reader_info(r, i, &info), PSEQ_OK);
    assert_int_equal(info.kind, PSEQ_KIND_RAW_FRAME);
    assert_int_equal(info.codec, codec);
    assert_int_equal(info.camera, camera);
    assert_int_equal(info.frame, frame);
    pseq_payload_t pl;
    assert_int_equal(pseq_reader_load(r, i, &pl), PSEQ_OK);
    pseq_raw_frame_t f;
    assert_int_equal(pseq_parse_raw_frame(&pl, &f), PSEQ_OK);
    assert_int_equal(f.width, p->w);
    assert_int_equal(f.height, p->h);
    assert_int_equal(f.time_us, frame * 40000);
    assert_memory_equal(f.mantissa, p->m, (size_t)p->w * p->h);
    assert_memory_equal(f.exponent, p->e, (size_t)(p->w + 1) / 2 * p->h);
    pseq_payload_release(r, &pl);
}

/* The same frames through pseq_write_raw_frame and through the encoder:
 * equal payloads; zstd kept where it shrinks, codec none where it does not. */
static void test_raw_frames_round_trip(void **state)
{
    (void)state;
    const char *path = fixture_path("encoded.pseq");
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, NULL), PSEQ_OK); /* zstd level 1 */
    pseq_encoded_t *e = NULL;
    assert_int_equal(pseq_encoded_open(&e, w), PSEQ_OK);
    /* Small (one zstd call in the writer) and above the writer's 256 KiB streaming threshold. */
    struct planes p[4] = { make_planes(FIX_W, FIX_H, 0, 1), make_planes(FIX_W, FIX_H, 1, 2),
                           make_planes(640, 512, 0, 3), make_planes(641, 511, 1, 4) };
    for (int k = 0; k < 4; k++) {
        pseq_raw_frame_t f = frame_of(&p[k], (uint32_t)k, 2 * k);
        assert_int_equal(pseq_write_raw_frame(w, &f), PSEQ_OK);
        f.frame = 2 * k + 1;
        f.time_us = f.frame * 40000;
        assert_int_equal(pseq_stage_raw_frame(e, &f), PSEQ_OK);
        assert_int_equal(pseq_encoded_compress(e), PSEQ_OK);
        assert_int_equal(pseq_writer_append_encoded(w, e), PSEQ_OK);
        if (k % 2 == 0) /* smooth: smaller than the planes */
            assert_true(pseq_encoded_stored_size(e) < (uint64_t)p[k].w * p[k].h / 2);
    }
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    pseq_encoded_close(&e);
    assert_null(e);
    assert_int_equal(pseq_verify(path, NULL, show_problem, NULL, NULL), PSEQ_OK);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_reader_count(r), 8);
    for (int k = 0; k < 4; k++) {
        pseq_record_info_t a;
        assert_int_equal(pseq_reader_info(r, (size_t)(2 * k), &a), PSEQ_OK);
        expect_frame(r, (size_t)(2 * k), &p[k], (uint32_t)k, 2 * k, a.codec);
        /* The encoder keeps zstd only where it shrinks the payload (noise
         * with the fixed part's zeros may shrink by a few bytes). */
        pseq_record_info_t b;
        assert_int_equal(pseq_reader_info(r, (size_t)(2 * k + 1), &b), PSEQ_OK);
        if (k % 2 == 0)
            assert_int_equal(b.codec, PSEQ_CODEC_ZSTD);
        assert_true(b.codec == PSEQ_CODEC_ZSTD ? b.stored_size < b.raw_size : b.stored_size == b.raw_size);
        expect_frame(r, (size_t)(2 * k + 1), &p[k], (uint32_t)k, 2 * k + 1, b.codec);
    }
    pseq_reader_close(&r);
    for (int k = 0; k < 4; k++) {
        free(p[k].m);
        free(p[k].e);
    }
}

/* Compressed last to first, appended first to last: file order is append order. */
static void test_append_order_is_callers(void **state)
{
    (void)state;
    const char *path = fixture_path("order.pseq");
    pseq_writer_t *w = NULL;
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.zstd_level = -3;
    assert_int_equal(pseq_writer_open(&w, path, NULL, &o), PSEQ_OK);
    enum { N = 5 };
    pseq_encoded_t *e[N];
    struct planes p[N];
    for (int k = 0; k < N; k++) {
        p[k] = make_planes(96, 64, 0, (uint32_t)k * 7);
        assert_int_equal(pseq_encoded_open(&e[k], w), PSEQ_OK);
        pseq_raw_frame_t f = frame_of(&p[k], 3, k);
        assert_int_equal(pseq_stage_raw_frame(e[k], &f), PSEQ_OK);
    }
    assert_int_equal(pseq_writer_append_encoded(w, e[0]), PSEQ_ERR_STATE); /* staged, not compressed */
    for (int k = N - 1; k >= 0; k--)
        assert_int_equal(pseq_encoded_compress(e[k]), PSEQ_OK);
    assert_int_equal(pseq_encoded_compress(e[0]), PSEQ_ERR_STATE); /* once */
    for (int k = 0; k < N; k++)
        assert_int_equal(pseq_writer_append_encoded(w, e[k]), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_reader_count(r), N);
    for (int k = 0; k < N; k++)
        expect_frame(r, (size_t)k, &p[k], 3, k, PSEQ_CODEC_ZSTD);
    pseq_reader_close(&r);
    for (int k = 0; k < N; k++) {
        pseq_encoded_close(&e[k]);
        free(p[k].m);
        free(p[k].e);
    }
}

/* Planes as the raw stream lays them (a 64-byte header, then both planes)
 * are staged where they lie, and the record is the one a copy makes. */
static void test_raw_frame_in_place(void **state)
{
    (void)state;
    const char *path = fixture_path("in-place.pseq");
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, NULL), PSEQ_OK);
    pseq_encoded_t *e = NULL;
    assert_int_equal(pseq_encoded_open(&e, w), PSEQ_OK);
    struct planes p[2] = { make_planes(64, 48, 0, 8), make_planes(640, 512, 1, 9) };
    for (int k = 0; k < 2; k++) {
        size_t m = (size_t)p[k].w * p[k].h, x = (size_t)(p[k].w + 1) / 2 * p[k].h;
        uint8_t *wire = malloc(64 + m + x);
        memset(wire, 0xEE, 64); /* a stream header, to be overwritten */
        memcpy(wire + 64, p[k].m, m);
        memcpy(wire + 64 + m, p[k].e, x);
        pseq_raw_frame_t f = frame_of(&p[k], 1, k);
        f.mantissa = wire + 64;
        f.exponent = wire + 64 + m;
        assert_int_equal(pseq_stage_raw_frame_in_place(e, &f, wire + 1), PSEQ_ERR_UNSUPPORTED);
        assert_int_equal(pseq_stage_raw_frame_in_place(e, &f, wire), PSEQ_OK);
        assert_int_equal(pseq_encoded_compress(e), PSEQ_OK);
        assert_int_equal(pseq_writer_append_encoded(w, e), PSEQ_OK);
        assert_memory_equal(wire + 64, p[k].m, m); /* the planes are only read */
        assert_memory_equal(wire + 64 + m, p[k].e, x);
        free(wire);
    }
    /* Planes that do not lie as the record's: a copy must be staged. */
    struct planes odd = make_planes(FIX_W, FIX_H, 0, 10);
    uint8_t room[64];
    pseq_raw_frame_t f = frame_of(&odd, 1, 5);
    assert_int_equal(pseq_stage_raw_frame_in_place(e, &f, room), PSEQ_ERR_UNSUPPORTED);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    pseq_encoded_close(&e);
    assert_int_equal(pseq_verify(path, NULL, show_problem, NULL, NULL), PSEQ_OK);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_reader_count(r), 2);
    expect_frame(r, 0, &p[0], 1, 0, PSEQ_CODEC_ZSTD);
    pseq_record_info_t b;
    assert_int_equal(pseq_reader_info(r, 1, &b), PSEQ_OK);
    /* Noise over 16 exposures does not shrink: stored as it is, copied out of the lent memory. */
    assert_int_equal(b.codec, PSEQ_CODEC_NONE);
    expect_frame(r, 1, &p[1], 1, 1, PSEQ_CODEC_NONE);
    pseq_reader_close(&r);
    for (int k = 0; k < 2; k++) {
        free(p[k].m);
        free(p[k].e);
    }
    free(odd.m);
    free(odd.e);
}

/* Any record: parts gathered (NULL: zeros), the header's own codec. */
static void test_generic_record(void **state)
{
    (void)state;
    const char *path = fixture_path("generic.pseq");
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, NULL), PSEQ_OK);
    pseq_encoded_t *e = NULL;
    assert_int_equal(pseq_encoded_open(&e, w), PSEQ_OK);
    uint8_t a[100], b[33];
    fixture_fill(a, sizeof a, 5);
    fixture_fill(b, sizeof b, 6);
    pseq_span_t parts[3] = { { a, sizeof a }, { NULL, 27 }, { b, sizeof b } };
    pseq_record_header_t h = PSEQ_RECORD_HEADER(0x7001);
    h.codec = PSEQ_CODEC_NONE;
    assert_int_equal(pseq_encoded_stage(e, &h, parts, 3), PSEQ_OK);
    assert_int_equal(pseq_encoded_compress(e), PSEQ_OK);
    assert_int_equal(pseq_encoded_stored_size(e), 160);
    assert_int_equal(pseq_writer_append_encoded(w, e), PSEQ_OK);
    /* The writer's zstd on noise: larger, so stored as it is. */
    pseq_record_header_t h2 = PSEQ_RECORD_HEADER(0x7002);
    assert_int_equal(pseq_encoded_stage(e, &h2, parts + 2, 1), PSEQ_OK);
    assert_int_equal(pseq_encoded_compress(e), PSEQ_OK);
    assert_int_equal(pseq_encoded_stored_size(e), sizeof b);
    assert_int_equal(pseq_writer_append_encoded(w, e), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    pseq_encoded_close(&e);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    pseq_record_info_t info;
    assert_int_equal(pseq_reader_info(r, 1, &info), PSEQ_OK);
    assert_int_equal(info.codec, PSEQ_CODEC_NONE);
    uint8_t got2[sizeof b];
    assert_int_equal(pseq_reader_read(r, 1, got2, sizeof got2), PSEQ_OK);
    assert_memory_equal(got2, b, sizeof b);
    assert_int_equal(pseq_reader_info(r, 0, &info), PSEQ_OK);
    assert_int_equal(info.kind, 0x7001);
    assert_int_equal(info.codec, PSEQ_CODEC_NONE);
    uint8_t got[160], want[160] = { 0 };
    memcpy(want, a, sizeof a);
    memcpy(want + 127, b, sizeof b);
    assert_int_equal(pseq_reader_read(r, 0, got, sizeof got), PSEQ_OK);
    assert_memory_equal(got, want, sizeof want);
    pseq_reader_close(&r);
}

/* A refused record fails when appended, with its reason; limits hold. */
static void test_refusals(void **state)
{
    (void)state;
    const char *path = fixture_path("refused.pseq");
    pseq_init_t init = PSEQ_INIT;
    init.max_record_bytes = 4096;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, &init, NULL), PSEQ_OK);
    pseq_encoded_t *e = NULL;
    assert_int_equal(pseq_encoded_open(&e, w), PSEQ_OK);
    assert_int_equal(pseq_encoded_compress(e), PSEQ_ERR_STATE); /* nothing staged */
    assert_int_equal(pseq_writer_append_encoded(w, e), PSEQ_ERR_STATE);

    struct planes big = make_planes(96, 64, 0, 1); /* 9 KiB: over the writer's limit */
    pseq_raw_frame_t f = frame_of(&big, 0, 0);
    assert_int_equal(pseq_stage_raw_frame(e, &f), PSEQ_ERR_LIMIT);
    assert_int_equal(pseq_encoded_compress(e), PSEQ_ERR_LIMIT);
    assert_int_equal(pseq_writer_append_encoded(w, e), PSEQ_ERR_LIMIT);
    assert_non_null(strstr(pseq_writer_message(w), "limit"));

    f.exposure_count = 17; /* more than 4-bit exponents can name */
    assert_int_equal(pseq_stage_raw_frame(e, &f), PSEQ_ERR_INVALID_ARGUMENT);
    assert_int_equal(pseq_writer_append_encoded(w, e), PSEQ_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(pseq_writer_message(w), "raw frame"));
    assert_non_null(strstr(pseq_encoded_message(e), "raw frame"));
    assert_int_equal(pseq_writer_count(w), 0);
    pseq_writer_close(&w);
    pseq_encoded_close(&e);
    free(big.m);
    free(big.e);
    assert_int_equal(pseq_encoded_open(&e, NULL), PSEQ_ERR_INVALID_ARGUMENT);
    pseq_encoded_close(NULL);
}

static int teardown(void **state)
{
    (void)state;
    fixture_cleanup();
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_raw_frames_round_trip),
        cmocka_unit_test(test_append_order_is_callers),
        cmocka_unit_test(test_raw_frame_in_place),
        cmocka_unit_test(test_generic_record),
        cmocka_unit_test(test_refusals),
    };
    return cmocka_run_group_tests(tests, NULL, teardown);
}
