# tests/capture-io.mk: tests of the capture I/O part of capture/ (tracking
# CSV and poses, the raw stream, the recorder, the importers).
# Programs that link libpseq-capture (C++ inside) link with the C++ driver.
CAPTURE_TEST_LIBS = $(CAPTURE_LIBS) $(TESTLIBS)

check_PROGRAMS += tests/capture-io/test-tracking
TESTS += tests/capture-io/test-tracking
tests_capture_io_test_tracking_SOURCES = tests/capture-io/test-tracking.c
tests_capture_io_test_tracking_CFLAGS = $(TESTCFLAGS)
tests_capture_io_test_tracking_LDADD = $(CAPTURE_TEST_LIBS)
tests_capture_io_test_tracking_LDFLAGS = $(TESTLDFLAGS)
nodist_EXTRA_tests_capture_io_test_tracking_SOURCES = tools/link-as-cxx.cc

# Fuzz targets; tests/capture-io/fuzz-corpora.sh replays their corpora.
FUZZ_TARGETS += tests/fuzz/fuzz-tracking-csv
check_PROGRAMS += tests/fuzz/fuzz-tracking-csv
tests_fuzz_fuzz_tracking_csv_SOURCES = tests/fuzz/fuzz-tracking-csv.c $(FUZZ_DRIVER)
tests_fuzz_fuzz_tracking_csv_CFLAGS = $(FUZZCFLAGS)
tests_fuzz_fuzz_tracking_csv_LDADD = $(CAPTURE_TEST_LIBS)
tests_fuzz_fuzz_tracking_csv_LDFLAGS = $(FUZZLDFLAGS)
nodist_EXTRA_tests_fuzz_fuzz_tracking_csv_SOURCES = tools/link-as-cxx.cc

TESTS += tests/capture-io/fuzz-corpora.sh
EXTRA_DIST += tests/capture-io/fuzz-corpora.sh tests/fuzz/corpus/tracking-csv

check_PROGRAMS += tests/capture-io/test-raw-stream
TESTS += tests/capture-io/test-raw-stream
tests_capture_io_test_raw_stream_SOURCES = tests/capture-io/test-raw-stream.c
tests_capture_io_test_raw_stream_CFLAGS = $(TESTCFLAGS)
tests_capture_io_test_raw_stream_LDADD = $(CAPTURE_TEST_LIBS)
tests_capture_io_test_raw_stream_LDFLAGS = $(TESTLDFLAGS)
nodist_EXTRA_tests_capture_io_test_raw_stream_SOURCES = tools/link-as-cxx.cc

FUZZ_TARGETS += tests/fuzz/fuzz-raw-stream
check_PROGRAMS += tests/fuzz/fuzz-raw-stream
tests_fuzz_fuzz_raw_stream_SOURCES = tests/fuzz/fuzz-raw-stream.c $(FUZZ_DRIVER)
tests_fuzz_fuzz_raw_stream_CFLAGS = $(FUZZCFLAGS)
tests_fuzz_fuzz_raw_stream_LDADD = $(CAPTURE_TEST_LIBS)
tests_fuzz_fuzz_raw_stream_LDFLAGS = $(FUZZLDFLAGS)
nodist_EXTRA_tests_fuzz_fuzz_raw_stream_SOURCES = tools/link-as-cxx.cc
EXTRA_DIST += tests/fuzz/corpus/raw-stream

# The recorder's CLI tests: rawtool writes streams with chosen faults and
# checks containers against them.
check_PROGRAMS += tests/capture-io/rawtool
tests_capture_io_rawtool_SOURCES = tests/capture-io/rawtool.c
tests_capture_io_rawtool_CFLAGS = $(TESTCFLAGS)
tests_capture_io_rawtool_LDADD = $(CAPTURE_TEST_LIBS)
tests_capture_io_rawtool_LDFLAGS = $(TESTLDFLAGS)
nodist_EXTRA_tests_capture_io_rawtool_SOURCES = tools/link-as-cxx.cc
TESTS += tests/capture-io/record-kill.sh
EXTRA_DIST += tests/capture-io/record-kill.sh
TESTS += tests/capture-io/record.sh
EXTRA_DIST += tests/capture-io/record.sh

# Benchmark (make bench): sustained ingest of the recorder against real time.
BENCHMARKS += tests/bench/bench-record
EXTRA_PROGRAMS += tests/bench/bench-record
tests_bench_bench_record_SOURCES = tests/bench/bench-record.c
tests_bench_bench_record_CFLAGS = $(TESTCFLAGS) $(ZSTD_CFLAGS) -O2 -DPSEQ_SRCDIR='"$(abs_top_srcdir)"'
tests_bench_bench_record_LDADD = $(CAPTURE_TEST_LIBS) $(ZSTD_LIBS)
tests_bench_bench_record_LDFLAGS = $(TESTLDFLAGS)
nodist_EXTRA_tests_bench_bench_record_SOURCES = tools/link-as-cxx.cc
EXTRA_DIST += tests/capture-io/data/studio-256x128.exr
CLEANFILES += tests/bench/bench-record

check_PROGRAMS += tests/capture-io/test-import
TESTS += tests/capture-io/test-import
tests_capture_io_test_import_SOURCES = tests/capture-io/test-import.c tests/capture-io/import_fixture.c \
	tests/capture-io/import_fixture.h
tests_capture_io_test_import_CFLAGS = $(TESTCFLAGS)
tests_capture_io_test_import_LDADD = $(CAPTURE_TEST_LIBS)
tests_capture_io_test_import_LDFLAGS = $(TESTLDFLAGS)
nodist_EXTRA_tests_capture_io_test_import_SOURCES = tools/link-as-cxx.cc
TESTS += tests/capture-io/import.sh
EXTRA_DIST += tests/capture-io/import.sh
