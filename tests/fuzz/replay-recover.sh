#!/bin/sh
# Replay the recover fuzz target's corpus and the golden files (make check).
exec "$top_builddir/tests/fuzz/fuzz-recover" -runs=0 "$top_srcdir/tests/fuzz/corpus/recover" "$top_srcdir/tests/files"
