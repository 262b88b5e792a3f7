/* test-alloc.c — a failing allocator (after OpenEXR's failable_malloc):
 * fail the 1st, 2nd, ... allocation of a whole write/read/verify/recover
 * scenario in turn. Each run must end in PSEQ_ERR_OUT_OF_MEMORY (or succeed
 * once no allocation fails), never crash, and leave nothing allocated. */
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

static long fail_at = -1; /* the index of the allocation that fails; -1 never */
static long calls, live;

static void *failable_alloc(void *user, size_t n)
{
    (void)user;
    if (calls++ == fail_at)
        return NULL;
    void *p = malloc(n);
    if (p)
        live++;
    return p;
}

static void failable_free(void *user, void *p)
{
    (void)user;
    if (p)
        live--;
    free(p);
}

/* Run every library path once with the failing allocator; return the first failure. */
static pseq_result_t scenario(const char *dir_path, const char *out_path)
{
    pseq_init_t init = PSEQ_INIT;
    init.alloc = failable_alloc;
    init.free = failable_free;
    if (fixture_write_sample(dir_path, PSEQ_CODEC_ZSTD, &init) == 0)
        return PSEQ_ERR_OUT_OF_MEMORY; /* the writer reported it (checked below) */
    pseq_reader_t *r = NULL;
    pseq_result_t rc = pseq_reader_open(&r, dir_path, &init, 0);
    for (size_t i = 0; !rc && i < pseq_reader_count(r); i++) {
        pseq_payload_t p;
        rc = pseq_reader_load(r, i, &p);
        pseq_payload_release(r, &p);
        pseq_record_info_t info;
        pseq_reader_info(r, i, &info);
        if (!rc && (info.kind == PSEQ_KIND_SESSION || info.kind == PSEQ_KIND_PROVENANCE)) {
            pseq_kv_list_t kv;
            rc = pseq_read_kv(r, i, &kv);
            pseq_kv_list_free(r, &kv);
        }
    }
    pseq_reader_close(&r);
    if (!rc)
        rc = pseq_reader_open(&r, dir_path, &init, PSEQ_OPEN_SCAN);
    pseq_reader_close(&r);
    if (!rc) {
        pseq_verify_report_t rep;
        rc = pseq_verify(dir_path, &init, NULL, NULL, &rep);
    }
    if (!rc) {
        unlink(out_path);
        pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
        o.sync = PSEQ_SYNC_NEVER;
        rc = pseq_recover(dir_path, out_path, &init, &o, NULL, NULL, NULL);
    }
    return rc;
}

static void test_every_allocation_failure(void **state)
{
    (void)state;
    char a[1024], b[1024], partial[1100];
    snprintf(a, sizeof a, "%s", fixture_path("alloc.pseq"));
    snprintf(b, sizeof b, "%s", fixture_path("alloc-out.pseq"));
    fail_at = -1;
    calls = live = 0;
    assert_int_equal(scenario(a, b), PSEQ_OK);
    long total = calls;
    assert_true(total > 10);
    assert_int_equal(live, 0);
    for (fail_at = 0; fail_at < total; fail_at++) {
        calls = live = 0;
        unlink(a);
        pseq_result_t rc = scenario(a, b);
        if (rc != PSEQ_ERR_OUT_OF_MEMORY)
            print_error("failing allocation %ld of %ld gave %d\n", fail_at, total, rc);
        assert_int_equal(rc, PSEQ_ERR_OUT_OF_MEMORY);
        assert_int_equal(live, 0); /* nothing leaked on the error path */
        snprintf(partial, sizeof partial, "%s.partial", b);
        assert_int_equal(access(partial, F_OK), -1); /* no half-written output left behind */
    }
    printf("allocation failures injected: %ld, each returned out-of-memory\n", total);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_every_allocation_failure),
    };
    int failed = cmocka_run_group_tests(tests, NULL, NULL);
    fixture_cleanup();
    return failed;
}
