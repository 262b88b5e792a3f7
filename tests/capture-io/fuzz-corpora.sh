#!/bin/sh
# fuzz-corpora.sh — replay the seed corpora of the capture I/O fuzz targets
# (tests/fuzz/corpus/NAME/) through their targets: a crash or a sanitizer
# report fails the test. Built with --enable-fuzzing the targets are libFuzzer
# binaries, which run each file named once.
set -e
for name in tracking-csv raw-stream; do
    bin="$top_builddir/tests/fuzz/fuzz-$name"
    dir="$top_srcdir/tests/fuzz/corpus/$name"
    [ -x "$bin" ] || { echo "missing $bin"; exit 1; }
    set -- "$dir"/*
    [ -e "$1" ] || { echo "empty corpus $dir"; exit 1; }
    "$bin" "$@"
done
