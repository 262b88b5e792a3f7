/* test-hostile.c — hostile sizes and counts (2^62, more than the file holds)
 * must give a clean error and no large allocation (spec/format.md §13). The
 * fixed structures are edited here straight from the spec, re-hashed with
 * XXH3-64, so these tests also check that the spec describes the bytes. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <xxhash.h>
#include <cmocka.h>

#include "fixtures.h"
#include "pseq.h"

/* An allocator that remembers the largest request. */
static size_t largest;
static void *watch_alloc(void *user, size_t n)
{
    (void)user;
    if (n > largest)
        largest = n;
    return malloc(n);
}
static void watch_free(void *user, void *p)
{
    (void)user;
    free(p);
}
static pseq_init_t watched(void)
{
    pseq_init_t init = PSEQ_INIT;
    init.alloc = watch_alloc;
    init.free = watch_free;
    largest = 0;
    return init;
}

static void put64(uint8_t *p, uint64_t v) { memcpy(p, &v, 8); }
static uint64_t get64(const uint8_t *p)
{
    uint64_t v;
    memcpy(&v, p, 8);
    return v;
}

/* §3: header_hash at 56 covers bytes 0..55. */
static void rehash_record_header(uint8_t *rec) { put64(rec + 56, XXH3_64bits(rec, 56)); }
/* §8: footer_hash at 48 covers bytes 0..47. */
static void rehash_footer(uint8_t *file, size_t size) { put64(file + size - 16, XXH3_64bits(file + size - 64, 48)); }

static uint8_t *sample(size_t *size)
{
    char path[1024];
    snprintf(path, sizeof path, "%s", fixture_path("hostile-base.pseq"));
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.codec = PSEQ_CODEC_NONE;
    o.sync = PSEQ_SYNC_NEVER;
    o.flags = PSEQ_WRITE_OVERWRITE;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, &o), PSEQ_OK);
    pseq_kv_t kv = { "name", "hostile" };
    assert_int_equal(pseq_write_session(w, &kv, 1), PSEQ_OK);
    assert_int_equal(pseq_write_session(w, &kv, 1), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    return fixture_read(path, size);
}

static pseq_result_t open_bytes(const uint8_t *d, size_t n, pseq_init_t *init)
{
    pseq_reader_t *r = NULL;
    pseq_result_t rc = pseq_reader_open_memory(&r, d, n, init, 0);
    if (rc == PSEQ_OK)
        for (size_t i = 0; i < pseq_reader_count(r); i++) {
            pseq_payload_t p;
            if (pseq_reader_load(r, i, &p) == PSEQ_OK)
                pseq_payload_release(r, &p);
        }
    pseq_reader_close(&r);
    return rc;
}

static void test_footer_record_count(void **state)
{
    (void)state;
    size_t n;
    uint8_t *d = sample(&n);
    put64(d + n - 64 + 8, 1ull << 62);
    rehash_footer(d, n);
    pseq_init_t init = watched();
    assert_int_equal(open_bytes(d, n, &init), PSEQ_ERR_LIMIT);
    assert_true(largest < 4096);
    /* With the limit raised, the file's own size still bounds the count. */
    init.max_records = UINT64_MAX;
    put64(d + n - 64 + 8, 1ull << 31);
    rehash_footer(d, n);
    assert_int_equal(open_bytes(d, n, &init), PSEQ_ERR_CORRUPT);
    assert_true(largest < 4096);
    /* A count a little too large for the file. */
    put64(d + n - 64 + 8, 3);
    rehash_footer(d, n);
    assert_int_equal(open_bytes(d, n, &init), PSEQ_ERR_CORRUPT);
    free(d);
}

static void test_index_offset_outside(void **state)
{
    (void)state;
    size_t n;
    uint8_t *d = sample(&n);
    put64(d + n - 64, 1ull << 62);
    rehash_footer(d, n);
    pseq_init_t init = watched();
    assert_int_equal(open_bytes(d, n, &init), PSEQ_ERR_CORRUPT);
    put64(d + n - 64, 65); /* misaligned */
    rehash_footer(d, n);
    assert_int_equal(open_bytes(d, n, &init), PSEQ_ERR_CORRUPT);
    free(d);
}

static void test_record_sizes(void **state)
{
    (void)state;
    size_t n;
    uint8_t *d = sample(&n);
    uint8_t *rec = d + 64; /* the first record */
    pseq_init_t init = watched();
    uint64_t sizes[] = { 1ull << 62, 1ull << 40, UINT64_MAX, n };
    for (size_t k = 0; k < sizeof sizes / sizeof sizes[0]; k++) {
        uint8_t *c = malloc(n);
        memcpy(c, d, n);
        put64(c + 64 + 32, sizes[k]); /* stored_size */
        put64(c + 64 + 40, sizes[k]); /* raw_size */
        rehash_record_header(c + 64);
        char path[1024];
        snprintf(path, sizeof path, "%s", fixture_path("hostile-size.pseq"));
        fixture_write(path, c, n);
        pseq_verify_report_t rep;
        largest = 0;
        assert_int_not_equal(pseq_verify(path, &init, NULL, NULL, &rep), PSEQ_OK);
        assert_true(rep.bad_records >= 1);
        assert_true(largest < (1u << 20));
        /* the reader sees the index first: the header disagrees with it */
        assert_int_equal(open_bytes(c, n, &init), PSEQ_OK);
        pseq_reader_t *r = NULL;
        assert_int_equal(pseq_reader_open_memory(&r, c, n, &init, 0), PSEQ_OK);
        pseq_payload_t p;
        pseq_result_t rc = pseq_reader_load(r, 0, &p);
        assert_true(rc == PSEQ_ERR_CORRUPT || rc == PSEQ_ERR_LIMIT);
        pseq_reader_close(&r);
        free(c);
    }
    (void)rec;
    /* zstd with a raw size no zstd payload can reach (§3's 32768× rule). */
    rec[8] = 1;
    put64(rec + 40, get64(rec + 32) * 40000);
    rehash_record_header(rec);
    char path[1024];
    snprintf(path, sizeof path, "%s", fixture_path("hostile-zstd.pseq"));
    fixture_write(path, d, n);
    largest = 0;
    assert_int_equal(pseq_verify(path, &init, NULL, NULL, NULL), PSEQ_ERR_CORRUPT);
    assert_true(largest < (1u << 20));
    free(d);
}

/* Typed payloads with hostile counts, written through the generic writer. */
static void write_raw_record(const char *path, uint16_t kind, const void *payload, size_t size)
{
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.sync = PSEQ_SYNC_NEVER;
    o.flags = PSEQ_WRITE_OVERWRITE;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, &o), PSEQ_OK);
    pseq_record_header_t h = PSEQ_RECORD_HEADER(kind);
    pseq_span_t s = { payload, size };
    assert_int_equal(pseq_writer_append(w, &h, &s, 1), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
}

static void test_typed_counts(void **state)
{
    (void)state;
    char path[1024];
    snprintf(path, sizeof path, "%s", fixture_path("hostile-typed.pseq"));
    pseq_init_t init = watched();
    uint8_t buf[256];

    /* key/value count 2^31 in an 8-byte payload */
    memset(buf, 0, sizeof buf);
    uint32_t big = 1u << 31;
    memcpy(buf, &big, 4);
    write_raw_record(path, PSEQ_KIND_SESSION, buf, 8);
    largest = 0;
    assert_int_equal(pseq_verify(path, &init, NULL, NULL, NULL), PSEQ_ERR_CORRUPT);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, &init, 0), PSEQ_OK);
    pseq_kv_list_t kv;
    assert_int_equal(pseq_read_kv(r, 0, &kv), PSEQ_ERR_CORRUPT);
    pseq_reader_close(&r);
    assert_true(largest < (1u << 20));

    /* tracking count 2^62 */
    memset(buf, 0, sizeof buf);
    uint32_t fixed = 16, ss = 80;
    memcpy(buf, &fixed, 4);
    memcpy(buf + 4, &ss, 4);
    put64(buf + 8, 1ull << 62);
    write_raw_record(path, PSEQ_KIND_TRACKING, buf, 96);
    assert_int_equal(pseq_verify(path, &init, NULL, NULL, NULL), PSEQ_ERR_CORRUPT);

    /* volume: width × height × count far beyond the payload */
    memset(buf, 0, sizeof buf);
    uint32_t vf[7] = { 256, 1, 65536, 65536, 3, 2, 0xFFFFFFFFu };
    memcpy(buf, vf, sizeof vf);
    write_raw_record(path, PSEQ_KIND_VOLUME, buf, 256);
    assert_int_equal(pseq_verify(path, &init, NULL, NULL, NULL), PSEQ_ERR_CORRUPT);

    /* raw frame claiming 32768 × 32768 in a tiny payload */
    memset(buf, 0, sizeof buf);
    uint32_t rf[10] = { 64, 0, 0, 0, 0, 0, 32768, 32768, 8, 4 };
    memcpy(buf, rf, sizeof rf);
    put64(buf + 48, 64);
    put64(buf + 56, 128);
    write_raw_record(path, PSEQ_KIND_RAW_FRAME, buf, 192);
    assert_int_equal(pseq_verify(path, &init, NULL, NULL, NULL), PSEQ_ERR_CORRUPT);

    /* fixed part claiming to be larger than the payload */
    memset(buf, 0, sizeof buf);
    uint32_t huge = 0xFFFFFFF0u;
    memcpy(buf, &huge, 4);
    write_raw_record(path, PSEQ_KIND_PROBE, buf, 192);
    assert_int_equal(pseq_verify(path, &init, NULL, NULL, NULL), PSEQ_ERR_CORRUPT);
    assert_true(largest < (1u << 20));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_footer_record_count),
        cmocka_unit_test(test_index_offset_outside),
        cmocka_unit_test(test_record_sizes),
        cmocka_unit_test(test_typed_counts),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    fixture_cleanup();
    return failed;
}
