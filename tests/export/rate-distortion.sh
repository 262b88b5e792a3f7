#!/bin/sh
# The rate-distortion table of issue 3 (tests/bench/bench-codec) at small
# settings: a 20-probe 64x32 simulated Fig. 9 sequence, renders 80x60 at 8
# spp. Checks what the codec promises (its error target holds for the
# slices), that rendered error follows the slices' error, and that the rates
# rise as the error allowed rises. The full table: make bench, or
# ./tests/bench/bench-codec from the build folder.
. "$top_srcdir/tests/cli/lib.sh"
bench="$top_builddir/tests/bench/bench-codec"
run "$bench" 80x60 8 --probes 20 --probe-size 64x32 --supersample 2
[ "$status" -eq 0 ] || { cat err >&2; fail "bench-codec exited $status"; finish; }
grep -q "skipped" out && { cat out; exit 77; }
cat out
grep -q "^(the reference: [0-9]* non-finite" out || fail "no reference line"
# setting | bytes ratio slice render, the setting's name taking several words
awk '
  function bad(msg) { print "FAIL: " msg ": " $0 > "/dev/stderr"; failed = 1 }
  / bytes +ratio / { table = 1; next }
  !table || /^ratio:/ { next }
  {
    render = $NF; slice = $(NF - 1); ratio = $(NF - 2); rows++
    if (ratio < 0.99) bad("ratio below 1")
  }
  /^half floats/ { if (slice > 1e-3 || render > 1e-3) bad("half floats") }
  /^wavelet, error/ {
    target = $3; sub("%", "", target); target /= 100
    if (slice > target * 1.01) bad("slice error over the codec target")
    if (render > 1.5 * slice + 1e-3) bad("render error far above the slice error")
    if (ratio <= last) bad("ratio not rising with the allowed error")
    last = ratio
  }
  /^adaptive 1%/ { if (slice > 0.0101) bad("adaptive slices over their tolerance") }
  END { if (rows != 9) { print "FAIL: " rows " rows, expected 9" > "/dev/stderr"; failed = 1 } exit failed }
' out || fail "table checks"
finish
