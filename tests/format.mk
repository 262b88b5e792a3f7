# tests/format.mk: tests of the container library (libformat/, spec/format.md).
FORMAT_TEST_COMMON = tests/format/fixtures.c tests/format/fixtures.h

check_PROGRAMS += tests/format/test-records
tests_format_test_records_SOURCES = tests/format/test-records.c $(FORMAT_TEST_COMMON)
tests_format_test_records_CFLAGS = $(TESTCFLAGS)
tests_format_test_records_LDADD = $(TESTLIBS)
tests_format_test_records_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/format/test-records

check_PROGRAMS += tests/format/test-damage
tests_format_test_damage_SOURCES = tests/format/test-damage.c $(FORMAT_TEST_COMMON)
tests_format_test_damage_CFLAGS = $(TESTCFLAGS)
tests_format_test_damage_LDADD = $(TESTLIBS)
tests_format_test_damage_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/format/test-damage

check_PROGRAMS += tests/format/test-hostile
tests_format_test_hostile_SOURCES = tests/format/test-hostile.c $(FORMAT_TEST_COMMON)
tests_format_test_hostile_CFLAGS = $(TESTCFLAGS) $(XXHASH_CFLAGS)
tests_format_test_hostile_LDADD = $(TESTLIBS) $(XXHASH_LIBS)
tests_format_test_hostile_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/format/test-hostile

check_PROGRAMS += tests/format/test-alloc
tests_format_test_alloc_SOURCES = tests/format/test-alloc.c $(FORMAT_TEST_COMMON)
tests_format_test_alloc_CFLAGS = $(TESTCFLAGS)
tests_format_test_alloc_LDADD = $(TESTLIBS)
tests_format_test_alloc_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/format/test-alloc

check_PROGRAMS += tests/format/test-large
tests_format_test_large_SOURCES = tests/format/test-large.c $(FORMAT_TEST_COMMON)
tests_format_test_large_CFLAGS = $(TESTCFLAGS)
tests_format_test_large_LDADD = $(TESTLIBS)
tests_format_test_large_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/format/test-large
