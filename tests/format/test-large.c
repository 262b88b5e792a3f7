/* test-large.c — a file larger than 4 GiB (spec/format.md §1: 64-bit offsets
 * everywhere). The writer's sparse mode leaves holes for zero blocks, so the
 * 4.5 GiB take almost no disk; the payload is streamed, so no memory either. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <cmocka.h>

#include "fixtures.h"
#include "pseq.h"

#define BIG (4608ull << 20) /* 4.5 GiB */

static void test_file_over_4_gib(void **state)
{
    (void)state;
    char path[1024];
    snprintf(path, sizeof path, "%s", fixture_path("large.pseq"));
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.codec = PSEQ_CODEC_NONE;
    o.sync = PSEQ_SYNC_NEVER;
    o.flags = PSEQ_WRITE_SPARSE;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, &o), PSEQ_OK);
    pseq_kv_t kv = { "name", "before" };
    assert_int_equal(pseq_write_session(w, &kv, 1), PSEQ_OK);
    pseq_record_header_t h = PSEQ_RECORD_HEADER(PSEQ_KIND_EXPOSURE_STACK + 200); /* opaque kind */
    assert_int_equal(pseq_writer_begin(w, &h), PSEQ_OK);
    static uint8_t zeros[1 << 20];
    for (uint64_t at = 0; at < BIG; at += sizeof zeros)
        assert_int_equal(pseq_writer_put(w, zeros, sizeof zeros), PSEQ_OK);
    assert_int_equal(pseq_writer_end(w), PSEQ_OK);
    kv.value = "after";
    assert_int_equal(pseq_write_session(w, &kv, 1), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);

    struct stat st;
    assert_int_equal(stat(path, &st), 0);
    assert_true((uint64_t)st.st_size > BIG);
    printf("file size %llu bytes, %llu bytes on disk\n", (unsigned long long)st.st_size,
           (unsigned long long)st.st_blocks * 512);

    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_reader_count(r), 3);
    pseq_record_info_t info;
    assert_int_equal(pseq_reader_info(r, 2, &info), PSEQ_OK);
    assert_true(info.offset > (4ull << 30));
    pseq_kv_list_t list;
    assert_int_equal(pseq_read_kv(r, 2, &list), PSEQ_OK);
    assert_string_equal(pseq_kv_get(&list, "name"), "after");
    pseq_kv_list_free(r, &list);
    const void *data;
    size_t size;
    assert_int_equal(pseq_reader_map(r, 1, &data, &size), PSEQ_OK);
    assert_int_equal(size, BIG);
    assert_int_equal(((const uint8_t *)data)[BIG - 1], 0);
    assert_int_equal(pseq_reader_check(r, 1), PSEQ_OK);
    pseq_reader_close(&r);
    assert_int_equal(pseq_verify(path, NULL, NULL, NULL, NULL), PSEQ_OK);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_file_over_4_gib),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    fixture_cleanup();
    return failed;
}
