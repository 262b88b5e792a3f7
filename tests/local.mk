# tests/: unit tests (cmocka), CLI tests (sh), golden files, fuzz targets and
# benchmarks. Each area keeps its own fragment.
TEST_CFLAGS = $(AM_CFLAGS) $(CMOCKA_CFLAGS) $(ZSTD_CFLAGS) $(XXHASH_CFLAGS)
TEST_LIBS = libpseq.la $(CMOCKA_LIBS) $(ZSTD_LIBS) $(XXHASH_LIBS) -lm

include tests/format.mk
include tests/capture.mk
include tests/assemble.mk
include tests/render.mk
include tests/export.mk
