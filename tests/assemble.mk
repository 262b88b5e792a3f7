# tests/assemble.mk: tests of assembly and calibration (capture/assemble*,
# hdr, path, rig_cube, world_map, calibrate*; tools/cmd_assemble.c,
# cmd_calibrate.c). Unit tests use synthetic captures from
# tests/assemble/synth.c; end-to-end tests use the capture simulator.
ASSEMBLE_TEST_COMMON = tests/assemble/synth.c tests/assemble/synth.h
ASSEMBLE_TEST_LIBS = $(CAPTURE_LIBS) $(TESTLIBS) $(PTHREAD_LIBS)

check_PROGRAMS += tests/assemble/test-hdr
TESTS += tests/assemble/test-hdr
tests_assemble_test_hdr_SOURCES = tests/assemble/test-hdr.c $(ASSEMBLE_TEST_COMMON)
tests_assemble_test_hdr_CFLAGS = $(TESTCFLAGS)
tests_assemble_test_hdr_LDADD = $(ASSEMBLE_TEST_LIBS)
tests_assemble_test_hdr_LDFLAGS = $(TESTLDFLAGS)
nodist_EXTRA_tests_assemble_test_hdr_SOURCES = tools/link-as-cxx.cc

# Writes synthetic containers for the CLI tests.
check_PROGRAMS += tests/assemble/make-synth
tests_assemble_make_synth_SOURCES = tests/assemble/make-synth.c $(ASSEMBLE_TEST_COMMON)
tests_assemble_make_synth_CFLAGS = $(TESTCFLAGS)
tests_assemble_make_synth_LDADD = $(ASSEMBLE_TEST_LIBS)
tests_assemble_make_synth_LDFLAGS = $(TESTLDFLAGS)
nodist_EXTRA_tests_assemble_make_synth_SOURCES = tools/link-as-cxx.cc

check_PROGRAMS += tests/assemble/test-assemble
TESTS += tests/assemble/test-assemble
tests_assemble_test_assemble_SOURCES = tests/assemble/test-assemble.c tests/assemble/check.c tests/assemble/check.h \
	$(ASSEMBLE_TEST_COMMON)
tests_assemble_test_assemble_CFLAGS = $(TESTCFLAGS)
tests_assemble_test_assemble_LDADD = $(ASSEMBLE_TEST_LIBS)
tests_assemble_test_assemble_LDFLAGS = $(TESTLDFLAGS)
nodist_EXTRA_tests_assemble_test_assemble_SOURCES = tools/link-as-cxx.cc

# Benchmark (make bench): frames per second against real time and memcpy.
BENCHMARKS += tests/bench/bench-assemble
EXTRA_PROGRAMS += tests/bench/bench-assemble
tests_bench_bench_assemble_SOURCES = tests/bench/bench-assemble.c $(ASSEMBLE_TEST_COMMON)
tests_bench_bench_assemble_CFLAGS = $(TESTCFLAGS) -I$(top_srcdir)/tests/assemble
tests_bench_bench_assemble_LDADD = $(ASSEMBLE_TEST_LIBS)
tests_bench_bench_assemble_LDFLAGS = $(TESTLDFLAGS)
nodist_EXTRA_tests_bench_bench_assemble_SOURCES = tools/link-as-cxx.cc

check_PROGRAMS += tests/assemble/test-half
TESTS += tests/assemble/test-half
tests_assemble_test_half_SOURCES = tests/assemble/test-half.c
tests_assemble_test_half_CFLAGS = $(TESTCFLAGS)
tests_assemble_test_half_LDADD = $(TESTLIBS)
tests_assemble_test_half_LDFLAGS = $(TESTLDFLAGS)

# Compares an assembled simulator container with the simulator's truth.
check_PROGRAMS += tests/assemble/check-sim
tests_assemble_check_sim_SOURCES = tests/assemble/check-sim.c
tests_assemble_check_sim_CFLAGS = $(TESTCFLAGS)
tests_assemble_check_sim_LDADD = $(ASSEMBLE_TEST_LIBS)
tests_assemble_check_sim_LDFLAGS = $(TESTLDFLAGS)
nodist_EXTRA_tests_assemble_check_sim_SOURCES = tools/link-as-cxx.cc

# CLI tests: bad input and a good run on synthetic captures; the simulator's
# ground truth against assembly.
TESTS += tests/assemble/cli.sh tests/assemble/sim.sh tests/assemble/calibrate.sh tests/assemble/probe-set.sh
EXTRA_DIST += tests/assemble/cli.sh tests/assemble/sim.sh tests/assemble/calibrate.sh tests/assemble/env-only.json tests/assemble/probe-set.sh

# Copies a container with spoiled calibration (the estimators' tests).
check_PROGRAMS += tests/assemble/perturb-calib
tests_assemble_perturb_calib_SOURCES = tests/assemble/perturb-calib.c
tests_assemble_perturb_calib_CFLAGS = $(TESTCFLAGS)
tests_assemble_perturb_calib_LDADD = $(TESTLIBS)
tests_assemble_perturb_calib_LDFLAGS = $(TESTLDFLAGS)

# Compares estimated calibration with the simulator's truth.
check_PROGRAMS += tests/assemble/check-calib
tests_assemble_check_calib_SOURCES = tests/assemble/check-calib.c
tests_assemble_check_calib_CFLAGS = $(TESTCFLAGS)
tests_assemble_check_calib_LDADD = $(TESTLIBS)
tests_assemble_check_calib_LDFLAGS = $(TESTLDFLAGS)

# Writes a checkered environment (the calibration tests' target).
check_PROGRAMS += tests/assemble/make-checker
tests_assemble_make_checker_SOURCES = tests/assemble/make-checker.c
tests_assemble_make_checker_CFLAGS = $(TESTCFLAGS)
tests_assemble_make_checker_LDADD = $(ASSEMBLE_TEST_LIBS)
tests_assemble_make_checker_LDFLAGS = $(TESTLDFLAGS)
nodist_EXTRA_tests_assemble_make_checker_SOURCES = tools/link-as-cxx.cc
