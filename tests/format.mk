# tests/format.mk: tests of the container library (libformat/, spec/format.md).
FORMAT_TEST_COMMON = tests/format/fixtures.c tests/format/fixtures.h

check_PROGRAMS += tests/format/test-records
tests_format_test_records_SOURCES = tests/format/test-records.c $(FORMAT_TEST_COMMON)
tests_format_test_records_CFLAGS = $(TESTCFLAGS)
tests_format_test_records_LDADD = $(TESTLIBS)
tests_format_test_records_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/format/test-records
