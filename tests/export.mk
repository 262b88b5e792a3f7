# tests/export.mk: tests of export and conversion (libpseq-export, pseq
# export, pseq convert). The fixture writer builds containers whose content
# is known in closed form (tests/export/fixture.h).
EXPORT_TEST_LIBS = $(EXPORT_LIBS) $(TESTLIBS) $(PTHREAD_LIBS)

check_PROGRAMS += tests/export/make-fixture
tests_export_make_fixture_SOURCES = tests/export/make-fixture.c tests/export/fixture.c tests/export/fixture.h
tests_export_make_fixture_CFLAGS = $(TESTCFLAGS)
tests_export_make_fixture_LDADD = $(TESTLIBS)
tests_export_make_fixture_LDFLAGS = $(TESTLDFLAGS)

EXPORT_TEST_COMMON = tests/export/fixture.c tests/export/fixture.h

check_PROGRAMS += tests/export/test-stream
tests_export_test_stream_SOURCES = tests/export/test-stream.c $(EXPORT_TEST_COMMON)
tests_export_test_stream_CFLAGS = $(TESTCFLAGS)
tests_export_test_stream_LDADD = $(TESTLIBS)
tests_export_test_stream_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/export/test-stream

check_PROGRAMS += tests/export/test-z-resample
tests_export_test_z_resample_SOURCES = tests/export/test-z-resample.c
tests_export_test_z_resample_CFLAGS = $(TESTCFLAGS)
tests_export_test_z_resample_LDADD = $(EXPORT_TEST_LIBS)
tests_export_test_z_resample_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/export/test-z-resample

check_PROGRAMS += tests/export/test-sh
tests_export_test_sh_SOURCES = tests/export/test-sh.c
tests_export_test_sh_CFLAGS = $(TESTCFLAGS)
tests_export_test_sh_LDADD = $(RENDER_LIBS) $(EXPORT_TEST_LIBS)
tests_export_test_sh_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/export/test-sh

check_PROGRAMS += tests/export/test-convert
tests_export_test_convert_SOURCES = tests/export/test-convert.c $(EXPORT_TEST_COMMON)
tests_export_test_convert_CFLAGS = $(TESTCFLAGS)
tests_export_test_convert_LDADD = $(EXPORT_TEST_LIBS)
tests_export_test_convert_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/export/test-convert

# CLI tests, checked with external tools (OpenEXR, OpenImageIO, OpenVDB).
TESTS += tests/export/export-exr.sh tests/export/export-vdb.sh tests/export/convert.sh tests/export/deps.sh
EXTRA_DIST += tests/export/export-exr.sh tests/export/check_exr.py tests/export/export-vdb.sh tests/export/check_vdb.py \
	tests/export/convert.sh tests/export/fixture.py tests/export/deps.sh

check_PROGRAMS += tests/export/test-codec
tests_export_test_codec_SOURCES = tests/export/test-codec.c $(EXPORT_TEST_COMMON)
tests_export_test_codec_CFLAGS = $(TESTCFLAGS)
tests_export_test_codec_LDADD = $(EXPORT_TEST_LIBS)
tests_export_test_codec_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/export/test-codec

# Benchmarks (make bench): EXR export against oiiotool, convert's streaming
# throughput against a plain copy, convert's peak memory against length.
EXPORT_BENCH_COMMON = tests/export/bench_util.c tests/export/bench_util.h $(EXPORT_TEST_COMMON)
BENCHMARKS += tests/bench/bench-export-exr
EXTRA_PROGRAMS += tests/bench/bench-export-exr
tests_bench_bench_export_exr_SOURCES = tests/bench/bench-export-exr.c $(EXPORT_BENCH_COMMON)
tests_bench_bench_export_exr_CFLAGS = $(AM_CFLAGS)
tests_bench_bench_export_exr_LDADD = libpseq.la -lm
tests_bench_bench_export_exr_LDFLAGS = $(AM_LDFLAGS) -static
BENCHMARKS += tests/bench/bench-convert
EXTRA_PROGRAMS += tests/bench/bench-convert
tests_bench_bench_convert_SOURCES = tests/bench/bench-convert.c $(EXPORT_BENCH_COMMON)
tests_bench_bench_convert_CFLAGS = $(AM_CFLAGS)
tests_bench_bench_convert_LDADD = libpseq.la -lm
tests_bench_bench_convert_LDFLAGS = $(AM_LDFLAGS) -static
# bench-codec prints the rate-distortion table (issue 3); it is also built
# for make check, where rate-distortion.sh runs it at small settings.
BENCHMARKS += tests/bench/bench-codec
check_PROGRAMS += tests/bench/bench-codec
TESTS += tests/export/rate-distortion.sh
EXTRA_DIST += tests/export/rate-distortion.sh
tests_bench_bench_codec_SOURCES = tests/bench/bench-codec.c $(EXPORT_BENCH_COMMON)
tests_bench_bench_codec_CFLAGS = $(AM_CFLAGS)
tests_bench_bench_codec_LDADD = $(RENDER_LIBS) libpseq.la $(PTHREAD_LIBS) -lm
tests_bench_bench_codec_LDFLAGS = $(AM_LDFLAGS) -static

# make bench-export: only this area's benchmarks, in one run.
EXPORT_BENCHMARKS = tests/bench/bench-export-exr tests/bench/bench-convert tests/bench/bench-codec
bench-export: $(EXPORT_BENCHMARKS) pseq$(EXEEXT)
	@for b in $(EXPORT_BENCHMARKS); do echo "== $$b"; ./$$b || exit 1; done
.PHONY: bench-export

# Fuzz target: the wavelet block decoder; replay-wavelet.sh replays its corpus.
FUZZ_TARGETS += tests/fuzz/fuzz-wavelet
check_PROGRAMS += tests/fuzz/fuzz-wavelet
tests_fuzz_fuzz_wavelet_SOURCES = tests/fuzz/fuzz-wavelet.c $(FUZZ_DRIVER)
tests_fuzz_fuzz_wavelet_CFLAGS = $(FUZZCFLAGS) $(ZSTD_CFLAGS)
tests_fuzz_fuzz_wavelet_LDADD = $(EXPORT_TEST_LIBS) -lm
tests_fuzz_fuzz_wavelet_LDFLAGS = $(FUZZLDFLAGS)
TESTS += tests/fuzz/replay-wavelet.sh
EXTRA_DIST += tests/fuzz/replay-wavelet.sh tests/fuzz/corpus/wavelet

# The lighting volume against a brute-force integral of the same radiance,
# on a simulated capture with a compact lamp (lighting-accuracy.sh).
check_PROGRAMS += tests/export/test-lighting-accuracy
tests_export_test_lighting_accuracy_SOURCES = tests/export/test-lighting-accuracy.c
tests_export_test_lighting_accuracy_CFLAGS = $(TESTCFLAGS)
tests_export_test_lighting_accuracy_LDADD = $(RENDER_LIBS) $(TESTLIBS) $(PTHREAD_LIBS)
tests_export_test_lighting_accuracy_LDFLAGS = $(TESTLDFLAGS)
TESTS += tests/export/lighting-accuracy.sh
EXTRA_DIST += tests/export/lighting-accuracy.sh
