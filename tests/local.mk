# tests/: unit tests (cmocka), CLI tests (sh), golden files, fuzz targets and
# benchmarks. Each area keeps its own fragment.
TESTCFLAGS = $(AM_CFLAGS) $(CMOCKA_CFLAGS)
TESTLIBS = libpseq.la $(CMOCKA_LIBS) -lm
TESTLDFLAGS = $(AM_LDFLAGS) -static

# Benchmarks: built and run by `make bench`, never by `make check`. An area
# adds `BENCHMARKS += tests/bench/bench-x` and `EXTRA_PROGRAMS += ...`.
BENCHMARKS =
EXTRA_PROGRAMS =
bench: $(BENCHMARKS) pseq$(EXEEXT)
	@for b in $(BENCHMARKS); do echo "== $$b"; ./$$b || exit 1; done
.PHONY: bench

# Fuzz targets: tests/fuzz/fuzz-NAME.c defines LLVMFuzzerTestOneInput. With
# --enable-fuzzing each is linked with libFuzzer (run: tests/fuzz/run-fuzzers);
# otherwise with tests/fuzz/replay.c and `make check` replays its corpus in
# tests/fuzz/corpus/NAME/ (and the crash files in tests/files/). An area adds
# its target to FUZZ_TARGETS and writes the _SOURCES/_LDADD lines.
FUZZ_TARGETS =
if FUZZING
FUZZCFLAGS = $(AM_CFLAGS) -fsanitize=fuzzer,address,undefined
FUZZLDFLAGS = $(AM_LDFLAGS) -static -fsanitize=fuzzer,address,undefined
FUZZ_DRIVER =
else
FUZZCFLAGS = $(AM_CFLAGS)
FUZZLDFLAGS = $(AM_LDFLAGS) -static
FUZZ_DRIVER = tests/fuzz/replay.c
endif
EXTRA_DIST += tests/fuzz/replay.c tests/lsan.supp

include tests/format.mk
include tests/geometry.mk
include tests/capture.mk
include tests/capture-io.mk
include tests/track.mk
include tests/assemble.mk
include tests/render.mk
include tests/export.mk
include tests/fault.mk
include tests/accuracy.mk
include tests/safety.mk
include tests/python.mk
include tests/layout.mk
include tests/archive.mk
include tests/farm.mk
include tests/blender.mk
include tests/util.mk

# Each library folder builds and tests on its own: `make check-libformat`
# (libpseq, util, imageio, export), `check-capture`, `check-render`,
# `check-tools` build that folder's libraries, the pseq tool the shell
# tests drive, and that folder's test programs (and `extra`, programs of
# another folder its tests run), then run only its tests.
FOLDER_CHECK = progs=$$extra; tests=; \
	for p in $(check_PROGRAMS); do for d in $$dirs; do case $$p in $$d/*) progs="$$progs $$p";; esac; done; done; \
	for t in $(TESTS); do for d in $$dirs; do case $$t in $$d/*) tests="$$tests $$t";; esac; done; done; \
	$(MAKE) $(AM_MAKEFLAGS) $$libs pseq$(EXEEXT) $$progs && \
	$(MAKE) $(AM_MAKEFLAGS) check-TESTS TESTS="$$tests" check_PROGRAMS="$$progs" check_LTLIBRARIES= check_SCRIPTS=
check-libformat:
	@dirs="tests/format tests/geometry tests/export tests/fuzz tests/layout tests/util"; \
	extra=tests/bench/bench-codec; \
	libs="libpseq.la libpseq-util.la libpseq-imageio.la libpseq-export.la"; $(FOLDER_CHECK)
check-capture:
	@dirs="tests/capture tests/capture-io tests/assemble tests/accuracy tests/track"; libs="libpseq-capture.la libpseq-track.la"; $(FOLDER_CHECK)
check-render:
	@dirs="tests/render"; libs=libpseq-render.la; $(FOLDER_CHECK)
check-tools:
	@dirs="tests/cli tests/safety tests/fault tests/python"; libs=; $(FOLDER_CHECK)
.PHONY: check-libformat check-capture check-render check-tools
