/* test-golden.c — the golden corpus (tests/files, after xz's tests/files):
 * every good-* file opens, reads and verifies clean; every bad-* file fails
 * with exactly the codes listed in tests/files/expected.txt. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "pseq.h"
#include "pseq_records.h"

static char files[1024];

/* Open, then load and type-check every record; the first failure. */
static pseq_result_t read_all(const char *path)
{
    pseq_reader_t *r = NULL;
    pseq_result_t rc = pseq_reader_open(&r, path, NULL, 0);
    for (size_t i = 0; !rc && i < pseq_reader_count(r); i++) {
        pseq_record_info_t info;
        pseq_reader_info(r, i, &info);
        pseq_payload_t p;
        rc = pseq_reader_load(r, i, &p);
        if (!rc)
            rc = pseq_parse_any(info.kind, &p, NULL);
        pseq_payload_release(r, &p);
    }
    pseq_reader_close(&r);
    return rc;
}

static void test_corpus(void **state)
{
    (void)state;
    char path[2048];
    snprintf(path, sizeof path, "%s/expected.txt", files);
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    char line[512];
    int checked = 0, bad = 0;
    while (fgets(line, sizeof line, f)) {
        char name[256];
        int want_read, want_verify;
        if (line[0] == '#' || sscanf(line, "%255s %d %d", name, &want_read, &want_verify) != 3)
            continue;
        snprintf(path, sizeof path, "%s/%s", files, name);
        pseq_result_t got_read = read_all(path);
        pseq_result_t got_verify = pseq_verify(path, NULL, NULL, NULL, NULL);
        if (got_read != want_read || got_verify != want_verify) {
            print_error("%s: read %d (want %d), verify %d (want %d)\n", name, got_read, want_read, got_verify,
                        want_verify);
            bad++;
        }
        assert_true(strncmp(name, "good-", 5) != 0 || (want_read == 0 && want_verify == 0));
        assert_true(strncmp(name, "bad-", 4) != 0 || want_read != 0 || want_verify != 0);
        checked++;
    }
    fclose(f);
    printf("golden files checked: %d\n", checked);
    assert_true(checked >= 15);
    assert_int_equal(bad, 0);
}

int main(void)
{
    const char *top = getenv("top_srcdir");
    snprintf(files, sizeof files, "%s/tests/files", top ? top : ".");
    const struct CMUnitTest tests[] = { cmocka_unit_test(test_corpus) };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
