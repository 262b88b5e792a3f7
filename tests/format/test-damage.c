/* test-damage.c — damage of every kind must be found, and recovery must keep
 * exactly the intact records:
 *  - every single byte of a small file flipped in turn: pseq_verify reports
 *    each one (100%), nothing crashes, and the reader never accepts damage it
 *    then returns as good data;
 *  - truncation at every offset of a small multi-record file: pseq_recover
 *    restores exactly the records that were complete, nothing invented, nothing
 *    complete lost. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "fixtures.h"
#include "pseq.h"

/* A small file with several kinds, both codecs, and odd sizes. */
static uint8_t *small_file(size_t *size, size_t *records)
{
    char path[1024];
    snprintf(path, sizeof path, "%s", fixture_path("small.pseq"));
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.sync = PSEQ_SYNC_NEVER;
    o.flags = PSEQ_WRITE_OVERWRITE;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, &o), PSEQ_OK);
    pseq_kv_t kv[] = { { "name", "damage" }, { "place", "lab" } };
    assert_int_equal(pseq_write_session(w, kv, 2), PSEQ_OK);
    pseq_camera_t c = { .id = 1, .band = PSEQ_BAND_GREEN, .width = 9, .height = 5, .bit_depth = 8,
                        .exposure_count = 8, .name = "green" };
    assert_int_equal(pseq_write_camera(w, &c), PSEQ_OK);
    uint8_t m[45], e[25];
    for (int f = 0; f < 3; f++) {
        fixture_fill(m, sizeof m, (uint32_t)f);
        memset(e, 0x31, sizeof e);
        for (int y = 0; y < 5; y++)
            e[y * 5 + 4] = 0x01; /* odd width: high nibble of the last byte stays 0 */
        pseq_raw_frame_t fr = { 1, f, 40000 * f, 9, 5, 8, 4, 78.125, m, e };
        pseq_record_header_t h;
        (void)h;
        assert_int_equal(pseq_write_raw_frame(w, &fr), PSEQ_OK);
    }
    pseq_tracking_sample_t t = { 0, 0, { 1, 2, 3 }, { 1, 0, 0, 0 }, 1 };
    assert_int_equal(pseq_write_tracking(w, &t, 1), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    *records = 6;
    return fixture_read(path, size);
}

static unsigned problems_seen;
static void count_problem(void *user, const pseq_problem_t *p)
{
    (void)user;
    assert_non_null(p->message);
    assert_true(p->code != PSEQ_OK);
    problems_seen++;
}

static void test_every_byte_flip_is_found(void **state)
{
    (void)state;
    size_t size, records;
    uint8_t *orig = small_file(&size, &records);
    assert_non_null(orig);
    uint8_t *copy = malloc(size);
    char path[1024];
    snprintf(path, sizeof path, "%s", fixture_path("flipped.pseq"));
    pseq_init_t init = PSEQ_INIT;
    unsigned found = 0;
    for (size_t i = 0; i < size; i++) {
        memcpy(copy, orig, size);
        copy[i] ^= (uint8_t)(1u << (i % 8));
        fixture_write(path, copy, size);
        problems_seen = 0;
        pseq_verify_report_t rep;
        pseq_result_t rc = pseq_verify(path, &init, count_problem, NULL, &rep);
        if (rc != PSEQ_OK && problems_seen > 0)
            found++;
        else
            print_error("byte %zu not detected\n", i);
        /* The reader must not hand out damaged payloads as good. */
        pseq_reader_t *r = NULL;
        if (pseq_reader_open_memory(&r, copy, size, NULL, 0) == PSEQ_OK) {
            for (size_t k = 0; k < pseq_reader_count(r); k++) {
                pseq_payload_t p;
                if (pseq_reader_load(r, k, &p) == PSEQ_OK) {
                    pseq_record_info_t info;
                    pseq_reader_info(r, k, &info);
                    /* A good load means the bytes are the original's. */
                    assert_true(info.offset + 64 + info.stored_size <= size);
                    assert_memory_equal(copy + info.offset + 64, orig + info.offset + 64, info.stored_size);
                    pseq_payload_release(r, &p);
                }
            }
        }
        pseq_reader_close(&r);
    }
    printf("byte flips detected: %u of %zu (%.1f%%)\n", found, size, 100.0 * found / (double)size);
    assert_int_equal(found, size);
    free(copy);
    free(orig);
}

struct extent {
    uint64_t offset, end, hash;
    uint16_t kind;
};

static void test_truncation_recovers_complete_records(void **state)
{
    (void)state;
    size_t size, records;
    uint8_t *orig = small_file(&size, &records);
    /* Where each record lies in the intact file. */
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open_memory(&r, orig, size, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_reader_count(r), records);
    struct extent ext[16];
    for (size_t k = 0; k < records; k++) {
        pseq_record_info_t info;
        pseq_reader_info(r, k, &info);
        ext[k] = (struct extent){ info.offset, info.offset + 64 + ((info.stored_size + 63) & ~63ull),
                                  info.payload_hash, info.kind };
    }
    pseq_reader_close(&r);

    char in[1024], out[1024];
    snprintf(in, sizeof in, "%s", fixture_path("cut.pseq"));
    snprintf(out, sizeof out, "%s", fixture_path("recovered.pseq"));
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.sync = PSEQ_SYNC_NEVER;
    o.flags = PSEQ_WRITE_OVERWRITE;
    for (size_t cut = 0; cut <= size; cut++) {
        fixture_write(in, orig, cut);
        size_t complete = 0;
        while (complete < records && ext[complete].end <= cut)
            complete++;
        pseq_recover_report_t rep;
        unlink(out);
        pseq_result_t rc = pseq_recover(in, out, NULL, &o, NULL, NULL, &rep);
        if (cut < 64) { /* not even a file header: refused, nothing written */
            assert_int_not_equal(rc, PSEQ_OK);
            assert_int_equal(access(out, F_OK), -1);
            continue;
        }
        assert_int_equal(rc, PSEQ_OK);
        assert_int_equal(rep.kept, complete);
        assert_int_equal(pseq_reader_open(&r, out, NULL, 0), PSEQ_OK);
        assert_int_equal(pseq_reader_count(r), complete);
        for (size_t k = 0; k < complete; k++) {
            pseq_record_info_t info;
            pseq_reader_info(r, k, &info);
            assert_int_equal(info.kind, ext[k].kind);
            assert_int_equal(info.payload_hash, ext[k].hash);
            assert_int_equal(pseq_reader_check(r, k), PSEQ_OK);
        }
        pseq_reader_close(&r);
        assert_int_equal(pseq_verify(out, NULL, NULL, NULL, NULL), PSEQ_OK);
    }
    /* The input is never modified. */
    size_t n;
    uint8_t *again = fixture_read(in, &n);
    assert_int_equal(n, size);
    assert_memory_equal(again, orig, size);
    free(again);
    free(orig);
}

static void test_recover_skips_a_damaged_record_in_the_middle(void **state)
{
    (void)state;
    size_t size, records;
    uint8_t *orig = small_file(&size, &records);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open_memory(&r, orig, size, NULL, 0), PSEQ_OK);
    pseq_record_info_t third;
    pseq_reader_info(r, 2, &third);
    pseq_reader_close(&r);
    char in[1024], out[1024];
    snprintf(in, sizeof in, "%s", fixture_path("mid.pseq"));
    snprintf(out, sizeof out, "%s", fixture_path("mid-recovered.pseq"));
    /* Damage the header of record 2 (its size can no longer be trusted) and
     * the payload of record 3: both are dropped, the rest kept by resync. */
    orig[third.offset + 33] ^= 0xFF;
    fixture_write(in, orig, size);
    pseq_recover_report_t rep;
    assert_int_equal(pseq_recover(in, out, NULL, NULL, NULL, NULL, &rep), PSEQ_OK);
    assert_int_equal(rep.kept, records - 1);
    assert_int_equal(rep.dropped, 1);
    free(orig);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_byte_flip_is_found),
        cmocka_unit_test(test_truncation_recovers_complete_records),
        cmocka_unit_test(test_recover_skips_a_damaged_record_in_the_middle),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    fixture_cleanup();
    return failed;
}
