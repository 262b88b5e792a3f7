#!/bin/sh
# Replay the reader fuzz target's corpus and the golden files (make check).
exec "$top_builddir/tests/fuzz/fuzz-reader" -runs=0 "$top_srcdir/tests/fuzz/corpus/reader" "$top_srcdir/tests/files"
