#!/bin/sh
# demo.sh — the main job of probeseq, end to end, in a folder of its own
# (default ./demo): what `./setup.sh demo` runs. Each step is a pseq command
# you can run on your own data.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
pseq="$here/pseq"
out=${1:-demo}
mkdir -p "$out"
step() { printf '\n== %s\n$ %s\n' "$1" "$2"; }

step "A sample container with one record of every kind" "cp tests/files/good-every-kind.pseq $out/sample.pseq"
cp "$here/tests/files/good-every-kind.pseq" "$out/sample.pseq"

step "What it holds" "pseq info $out/sample.pseq"
"$pseq" info "$out/sample.pseq"

step "Every checksum and structural rule" "pseq verify $out/sample.pseq"
"$pseq" verify "$out/sample.pseq"
