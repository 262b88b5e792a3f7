# tests/util.mk: tests of libformat/util/ — the one parallel-for and
# processor count, and the one module loader.
check_PROGRAMS += tests/util/test-parallel
tests_util_test_parallel_SOURCES = tests/util/test-parallel.c
tests_util_test_parallel_CFLAGS = $(TESTCFLAGS)
tests_util_test_parallel_LDADD = $(UTIL_LIBS) $(TESTLIBS)
tests_util_test_parallel_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/util/test-parallel

check_PROGRAMS += tests/util/test-module-load
tests_util_test_module_load_SOURCES = tests/util/test-module-load.c
tests_util_test_module_load_CFLAGS = $(TESTCFLAGS)
tests_util_test_module_load_LDADD = $(UTIL_LIBS) $(TESTLIBS)
tests_util_test_module_load_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/util/test-module-load

TESTS += tests/util/cpu-count.sh tests/util/module-dirs.sh
EXTRA_DIST += tests/util/cpu-count.sh tests/util/module-dirs.sh
