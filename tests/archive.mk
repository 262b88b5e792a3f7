# tests/archive.mk: tests of the archive (libformat/archive/, spec/archive.md).
TESTS += \
	tests/archive/basic.sh
EXTRA_DIST += tests/archive/lib.sh tests/archive/check_catalog.py
