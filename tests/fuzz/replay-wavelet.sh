#!/bin/sh
# Replay the wavelet decoder fuzz target's corpus (make check).
exec "$top_builddir/tests/fuzz/fuzz-wavelet" -runs=0 "$top_srcdir/tests/fuzz/corpus/wavelet"
