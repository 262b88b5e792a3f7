#!/bin/sh
# Every record kind read by the Python package compared with `pseq info
# --json` of the same file (the C tool's own reading): the golden good-*
# files, a fixture with a zstd-compressed volume, and a wavelet-coded volume
# in two blocks against `pseq convert --volume-codec none`'s decoding of it, and a
# sphere-view probe with the sphere view of its calibration.
. "$top_srcdir/tests/python/common.sh"
fixture="$top_builddir/tests/export/make-fixture"
"$fixture" zstd.pseq --probes 5 --size 16x8 --volume --volume-codec zstd >/dev/null || exit 99
"$fixture" plain.pseq --probes 6 --size 32x16 --volume >/dev/null || exit 99
expect 0 "$PSEQ" convert plain.pseq coded.pseq --volume-codec wavelet --codec-block 4 # two blocks: 4 + 2 slices
expect 0 "$PSEQ" convert coded.pseq decoded.pseq --volume-codec none
# a sphere-view probe (a mirror ball imported with its view) and its calibration
oiiotool "$top_srcdir/tests/capture-io/data/studio-256x128.exr" --resize 96x48 --crop 48x48+24+0 --origin +0+0 \
  --fullpixels -o ball_0000.exr 2>/dev/null || exit 99
expect 0 "$PSEQ" import ball.pseq ball_%04d.exr --mapping mirror-ball --view perspective --distance 0.5 \
  --sphere-radius 0.04 --center 24,24 --radius 22 --rim-exclude 0.05
set --
for f in "$files"/good-*.pseq zstd.pseq coded.pseq ball.pseq; do
  json="$(basename "$f").json"
  "$PSEQ" info --json "$f" > "$json" || fail "pseq info $f"
  set -- "$@" "$f" "$json"
done
$py "$here/records.py" "$@" || fail "records differ from pseq info"
$py "$here/records.py" --coded coded.pseq decoded.pseq || fail "wavelet-coded volume"
finish
