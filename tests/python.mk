# tests/python.mk: the Python package (tools/python/probeseq) run by Debian's
# /usr/bin/python3 from the build tree (tests/python/common.sh sets the paths).
check_PROGRAMS += tests/python/abi-layout tests/python/env1d-points tests/python/env3d-points
tests_python_env3d_points_SOURCES = tests/python/env3d-points.c
tests_python_env3d_points_CFLAGS = $(TESTCFLAGS)
tests_python_env3d_points_LDADD = $(RENDER_TEST_LIBS)
tests_python_env3d_points_LDFLAGS = $(TESTLDFLAGS)
tests_python_abi_layout_SOURCES = tests/python/abi-layout.c
tests_python_abi_layout_CFLAGS = $(TESTCFLAGS)
tests_python_env1d_points_SOURCES = tests/python/env1d-points.c
tests_python_env1d_points_CFLAGS = $(TESTCFLAGS)
tests_python_env1d_points_LDADD = $(RENDER_TEST_LIBS)
tests_python_env1d_points_LDFLAGS = $(TESTLDFLAGS)

PYTHON_TESTS = tests/python/abi.sh tests/python/records.sh tests/python/zero-copy.sh tests/python/lookups.sh tests/python/lightfield.sh \
	tests/python/roundtrip.sh tests/python/golden.sh tests/python/install.sh
TESTS += $(PYTHON_TESTS)
EXTRA_DIST += $(PYTHON_TESTS) tests/python/common.sh tests/python/env.sh tests/python/records.py tests/python/zero_copy.py \
	tests/python/lookups.py tests/python/lightfield.py tests/python/roundtrip.py tests/python/golden.py

# make bench: 10^6 vectorised lookups from Python against the same in C.
BENCHMARKS += tests/bench/bench-python
EXTRA_PROGRAMS += tests/bench/bench-python
tests_bench_bench_python_SOURCES = tests/bench/bench-python.c tests/render/synth.c tests/export/bench_util.c
tests_bench_bench_python_CFLAGS = $(TESTCFLAGS) -I$(top_srcdir)/tests/render \
	-DPSEQ_SRCDIR='"$(abs_top_srcdir)"' -DPSEQ_BUILDDIR='"$(abs_top_builddir)"' -DPYTHON3='"$(PYTHON3_SYSTEM)"'
tests_bench_bench_python_LDADD = $(RENDER_TEST_LIBS)
tests_bench_bench_python_LDFLAGS = $(TESTLDFLAGS)
EXTRA_DIST += tests/bench/bench_python.py

# tests/python/install.sh asks where things install.
print-python-dirs:
	@echo "probeseqdir='$(probeseqdir)' libdir='$(libdir)' pkglibdir='$(pkglibdir)' includedir='$(includedir)' prefix='$(prefix)'"
.PHONY: print-python-dirs
