# tests/archive.mk: tests of the archive (libformat/archive/, spec/archive.md).
TESTS += \
	tests/archive/basic.sh \
	tests/archive/scrub.sh \
	tests/archive/bagit.sh \
	tests/archive/concurrent.sh \
	tests/archive/kill.sh \
	tests/archive/scene.sh \
	tests/archive/python.sh
EXTRA_DIST += tests/archive/lib.sh tests/archive/check_catalog.py tools/python/probeseq/archive.py

# Benchmark (make bench): add and scrub against sha256sum and cat, find over
# 100,000 synthetic sessions.
BENCHMARKS += tests/bench/bench-archive
dist_noinst_SCRIPTS += tests/bench/bench-archive
