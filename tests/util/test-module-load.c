/* test-module-load.c — the one module loader (libformat/util/module_load.h)
 * against the two real modules of the build: a table of another size or
 * version is refused with one line naming the module's path, a missing
 * table likewise; PSEQ_MODULE_DIR's list is searched in order, then the
 * build tree, then the install folder; the message lists what was tried. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "libformat/export/vdb_module.h"
#include "libformat/imageio/oiio_module.h"
#include "libformat/util/module_load.h"

static char imageio[4096], exportdir[4096];

static pseq_module_spec_t oiio_spec(void)
{
    pseq_module_spec_t s = { PSEQ_OIIO_MODULE_NAME, PSEQ_OIIO_MODULE_SYMBOL, sizeof(pseq_oiio_ops_t),
                             PSEQ_OIIO_MODULE_VERSION, "no/such/folder", "/nonexistent-install" };
    return s;
}

static void dirs(const char *list)
{
    assert_int_equal(setenv("PSEQ_MODULE_DIR", list, 1), 0);
}

static void test_list_in_order(void **state)
{
    (void)state;
    char list[9000];
    snprintf(list, sizeof list, "/nonexistent-a::%s:%s:", exportdir, imageio);
    dirs(list);
    char why[1024] = "";
    pseq_module_spec_t s = oiio_spec();
    const pseq_oiio_ops_t *t = pseq_module_load(&s, why, sizeof why);
    assert_non_null(t);
    assert_int_equal(t->size, sizeof(pseq_oiio_ops_t));
    assert_int_equal(t->version, PSEQ_OIIO_MODULE_VERSION);
    assert_non_null(t->read);
    assert_non_null(t->encode);
    pseq_module_spec_t v = { PSEQ_VDB_MODULE_NAME, PSEQ_VDB_MODULE_SYMBOL, sizeof(pseq_vdb_ops_t),
                             PSEQ_VDB_MODULE_VERSION, "no/such/folder", "/nonexistent-install" };
    const pseq_vdb_ops_t *vt = pseq_module_load(&v, why, sizeof why);
    assert_non_null(vt);
    assert_non_null(vt->open);
}

static void expect_refused(pseq_module_spec_t s, const char *problem)
{
    dirs(imageio);
    char why[1024] = "", want[10000];
    assert_null(pseq_module_load(&s, why, sizeof why));
    snprintf(want, sizeof want, "the module pseq-oiio.so could not be loaded (looked in %s, /nonexistent-install): %s/pseq-oiio.so: %s",
             imageio, imageio, problem);
    assert_string_equal(why, want);
}

static void test_other_version_refused(void **state)
{
    (void)state;
    pseq_module_spec_t s = oiio_spec();
    s.version++;
    char problem[200];
    snprintf(problem, sizeof problem, "built for another version (table of %zu bytes, version %u; expected %zu, %u)",
             sizeof(pseq_oiio_ops_t), PSEQ_OIIO_MODULE_VERSION, sizeof(pseq_oiio_ops_t), s.version);
    expect_refused(s, problem);
}

static void test_other_size_refused(void **state)
{
    (void)state;
    pseq_module_spec_t s = oiio_spec();
    s.size += sizeof(void *);
    char problem[200];
    snprintf(problem, sizeof problem, "built for another version (table of %zu bytes, version %u; expected %zu, %u)",
             sizeof(pseq_oiio_ops_t), PSEQ_OIIO_MODULE_VERSION, s.size, PSEQ_OIIO_MODULE_VERSION);
    expect_refused(s, problem);
}

static void test_no_table_refused(void **state)
{
    (void)state;
    pseq_module_spec_t s = oiio_spec();
    s.symbol = "pseq_oiio_read_attributes"; /* the old entry point's name: no longer exported */
    expect_refused(s, "no pseq_oiio_read_attributes (built for another version)");
}

static void test_not_found(void **state)
{
    (void)state;
    dirs("/nonexistent-a:/nonexistent-b");
    pseq_module_spec_t s = oiio_spec();
    s.name = "pseq-none.so";
    char why[1024] = "";
    assert_null(pseq_module_load(&s, why, sizeof why));
    assert_string_equal(why, "the module pseq-none.so could not be loaded (looked in /nonexistent-a, /nonexistent-b, "
                             "/nonexistent-install): not found");
}

/* This program lives two folders below the build tree's top. */
static void test_build_tree(void **state)
{
    (void)state;
    assert_int_equal(unsetenv("PSEQ_MODULE_DIR"), 0);
    char why[1024] = "";
    pseq_module_spec_t s = oiio_spec();
    s.build_dir = "libformat/imageio/.libs";
    assert_non_null(pseq_module_load(&s, why, sizeof why));
    pseq_module_spec_t v = { PSEQ_VDB_MODULE_NAME, PSEQ_VDB_MODULE_SYMBOL, sizeof(pseq_vdb_ops_t),
                             PSEQ_VDB_MODULE_VERSION, "libformat/export/.libs", "/nonexistent-install" };
    assert_non_null(pseq_module_load(&v, why, sizeof why));
}

int main(void)
{
    const char *top = getenv("top_builddir");
    if (!top) {
        fprintf(stderr, "test-module-load: top_builddir is not set (run by make check)\n");
        return 77;
    }
    snprintf(imageio, sizeof imageio, "%s/libformat/imageio/.libs", top);
    snprintf(exportdir, sizeof exportdir, "%s/libformat/export/.libs", top);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_list_in_order),     cmocka_unit_test(test_other_version_refused),
        cmocka_unit_test(test_other_size_refused), cmocka_unit_test(test_no_table_refused),
        cmocka_unit_test(test_not_found),         cmocka_unit_test(test_build_tree),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
