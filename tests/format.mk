# tests/format.mk: tests of the container library (libformat/, spec/format.md).
FORMAT_TEST_COMMON = tests/format/fixtures.c tests/format/fixtures.h

check_PROGRAMS += tests/format/test-records
tests_format_test_records_SOURCES = tests/format/test-records.c $(FORMAT_TEST_COMMON)
tests_format_test_records_CFLAGS = $(TESTCFLAGS)
tests_format_test_records_LDADD = $(TESTLIBS) $(XXHASH_LIBS)
tests_format_test_records_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/format/test-records

check_PROGRAMS += tests/format/test-light-tables
tests_format_test_light_tables_SOURCES = tests/format/test-light-tables.c $(FORMAT_TEST_COMMON)
tests_format_test_light_tables_CFLAGS = $(TESTCFLAGS)
tests_format_test_light_tables_LDADD = $(TESTLIBS)
tests_format_test_light_tables_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/format/test-light-tables
check_PROGRAMS += tests/format/test-encoded
tests_format_test_encoded_SOURCES = tests/format/test-encoded.c $(FORMAT_TEST_COMMON)
tests_format_test_encoded_CFLAGS = $(TESTCFLAGS)
tests_format_test_encoded_LDADD = $(TESTLIBS)
tests_format_test_encoded_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/format/test-encoded
check_PROGRAMS += tests/format/test-probe-set
tests_format_test_probe_set_SOURCES = tests/format/test-probe-set.c $(FORMAT_TEST_COMMON)
tests_format_test_probe_set_CFLAGS = $(TESTCFLAGS)
tests_format_test_probe_set_LDADD = $(TESTLIBS)
tests_format_test_probe_set_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/format/test-probe-set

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

check_PROGRAMS += tests/format/test-verify-sphere-view
tests_format_test_verify_sphere_view_SOURCES = tests/format/test-verify-sphere-view.c $(FORMAT_TEST_COMMON)
tests_format_test_verify_sphere_view_CFLAGS = $(TESTCFLAGS)
tests_format_test_verify_sphere_view_LDADD = $(TESTLIBS)
tests_format_test_verify_sphere_view_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/format/test-verify-sphere-view

# The golden corpus: tests/files/*.pseq, regenerated on demand by `make golden`.
check_PROGRAMS += tests/format/test-golden
tests_format_test_golden_SOURCES = tests/format/test-golden.c
tests_format_test_golden_CFLAGS = $(TESTCFLAGS)
tests_format_test_golden_LDADD = $(TESTLIBS)
tests_format_test_golden_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/format/test-golden

EXTRA_PROGRAMS += tests/format/make-golden
tests_format_make_golden_SOURCES = tests/format/make-golden.c $(FORMAT_TEST_COMMON)
tests_format_make_golden_CFLAGS = $(TESTCFLAGS) $(XXHASH_CFLAGS)
tests_format_make_golden_LDADD = $(TESTLIBS) $(XXHASH_LIBS)
tests_format_make_golden_LDFLAGS = $(TESTLDFLAGS)
golden: tests/format/make-golden$(EXEEXT)
	tests/format/make-golden $(srcdir)/tests/files
.PHONY: golden

# Fuzz targets of the reader and of recovery (tests/local.mk explains the build).
FUZZ_TARGETS += tests/fuzz/fuzz-reader tests/fuzz/fuzz-recover
check_PROGRAMS += tests/fuzz/fuzz-reader tests/fuzz/fuzz-recover
tests_fuzz_fuzz_reader_SOURCES = tests/fuzz/fuzz-reader.c $(FUZZ_DRIVER)
tests_fuzz_fuzz_reader_CPPFLAGS = $(AM_CPPFLAGS)
tests_fuzz_fuzz_reader_CFLAGS = $(FUZZCFLAGS)
tests_fuzz_fuzz_reader_LDADD = libpseq.la -lm
tests_fuzz_fuzz_reader_LDFLAGS = $(FUZZLDFLAGS)
tests_fuzz_fuzz_recover_SOURCES = tests/fuzz/fuzz-recover.c $(FUZZ_DRIVER)
tests_fuzz_fuzz_recover_CFLAGS = $(FUZZCFLAGS)
tests_fuzz_fuzz_recover_LDADD = libpseq.la -lm
tests_fuzz_fuzz_recover_LDFLAGS = $(FUZZLDFLAGS)
TESTS += tests/fuzz/replay-reader.sh tests/fuzz/replay-recover.sh
EXTRA_DIST += tests/fuzz/replay-reader.sh tests/fuzz/replay-recover.sh tests/fuzz/run-fuzzers \
	tests/fuzz/corpus/reader tests/fuzz/corpus/recover
EXTRA_DIST += tests/files

# Benchmark (make bench): container throughput against a plain copy.
BENCHMARKS += tests/bench/bench-format
EXTRA_PROGRAMS += tests/bench/bench-format
tests_bench_bench_format_SOURCES = tests/bench/bench-format.c
tests_bench_bench_format_CFLAGS = $(AM_CFLAGS) $(ZSTD_CFLAGS)
tests_bench_bench_format_LDADD = libpseq.la $(ZSTD_LIBS) -lm
tests_bench_bench_format_LDFLAGS = $(AM_LDFLAGS) -static

# CLI tests of info, verify, recover.
TESTS += tests/cli/format.sh tests/cli/info-damaged.sh tests/cli/info-damaged-kv.sh tests/cli/outputs.sh
EXTRA_DIST += tests/cli/lib.sh tests/cli/format.sh tests/cli/info-damaged.sh tests/cli/info-damaged-kv.sh tests/cli/outputs.sh tests/cli/inputs.sh tests/cli/expected/info-every-kind.txt

# Every command's option parsing (getopt_long, tools/cli_options.c).
TESTS += tests/cli/options.sh
EXTRA_DIST += tests/cli/options.sh

check_PROGRAMS += tests/format/test-tracking-uncertainty
tests_format_test_tracking_uncertainty_SOURCES = tests/format/test-tracking-uncertainty.c $(FORMAT_TEST_COMMON)
tests_format_test_tracking_uncertainty_CFLAGS = $(TESTCFLAGS)
tests_format_test_tracking_uncertainty_LDADD = $(TESTLIBS)
tests_format_test_tracking_uncertainty_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/format/test-tracking-uncertainty
