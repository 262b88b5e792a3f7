#!/bin/sh
# Every record kind read by the Python package compared with `pseq info
# --json` of the same file (the C tool's own reading): the golden good-*
# files, a fixture with a zstd-compressed volume, and a wavelet-coded volume
# against `pseq convert --volume-codec none`'s decoding of it.
. "$top_srcdir/tests/python/common.sh"
fixture="$top_builddir/tests/export/make-fixture"
"$fixture" zstd.pseq --probes 5 --size 16x8 --volume --volume-codec zstd >/dev/null || exit 99
"$fixture" plain.pseq --probes 6 --size 32x16 --volume >/dev/null || exit 99
expect 0 "$PSEQ" convert plain.pseq coded.pseq --volume-codec wavelet
expect 0 "$PSEQ" convert coded.pseq decoded.pseq --volume-codec none
set --
for f in "$files"/good-*.pseq zstd.pseq coded.pseq; do
  json="$(basename "$f").json"
  "$PSEQ" info --json "$f" > "$json" || fail "pseq info $f"
  set -- "$@" "$f" "$json"
done
$py "$here/records.py" "$@" || fail "records differ from pseq info"
$py "$here/records.py" --coded coded.pseq decoded.pseq || fail "wavelet-coded volume"
finish
