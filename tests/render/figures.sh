#!/bin/sh
# figures.sh — `pseq fig9` and `pseq fig7` at small settings: the simulated
# sequence is made, the three renders compared, the sheets written. At these
# sizes only the order is checked (reprojected well below naive nearest,
# spatially varying light flickering less than one probe per frame); the
# paper-scale figures are in README.md (defaults of the commands).
set -u
: "${PSEQ:?}" "${top_srcdir:?}"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/pseq-figures.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
PSEQ_DATA_DIR="$top_srcdir/data"; export PSEQ_DATA_DIR
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

# The default scene's 1.5 cm lamp needs probes of 256x128 supersampled 8x8
# (a minute); a 5 cm lamp of the same power is resolved by small probes.
sed -e "s#\"hdri/studio.exr\"#\"$top_srcdir/data/hdri/studio.exr\"#" \
    -e 's#"emitter_size": \[0.015, 0.015\]#"emitter_size": [0.05, 0.05]#' \
    -e 's#"radiance": \[30000, 29000, 27000\]#"radiance": [2700, 2610, 2430]#' \
    "$top_srcdir/data/sim-scene.json" > "$tmp/scene.json"
grep -q '"emitter_size": \[0.05, 0.05\]' "$tmp/scene.json" || fail "could not make the test scene"
out=$("$PSEQ" fig9 -q --scene "$tmp/scene.json" --probes 64 --probe-size 96x48 --supersample 3 --size 48x36 \
      --samples 64 --keep "$tmp" -o "$tmp/fig9.png") || fail "fig9 exited $?"
echo "$out"
near=$(echo "$out" | awk '$1 == "nearest" { print $2 }')
rep=$(echo "$out" | awk '$1 == "reprojected" { print $2 }')
[ -n "$near" ] && [ -n "$rep" ] || fail "fig9 printed no figures"
awk -v n="$near" -v r="$rep" 'BEGIN { exit !(r > 0 && r < 0.75 * n) }' || fail "reprojected $rep not below 3/4 of nearest $near"
for f in fig9.png fig9-truth.exr fig9-nearest.exr fig9-reprojected.exr sequence.pseq volume.pseq; do
  [ -s "$tmp/$f" ] || fail "fig9 did not write $f"
done
"$PSEQ" verify -q "$tmp/volume.pseq" || fail "the volume fig9 made does not verify"

out=$("$PSEQ" fig7 -q --scene "$tmp/scene.json" --volume "$tmp/volume.pseq" --frames 8 --size 32x24 --samples 16 \
      -o "$tmp/fig7.png") ||
  fail "fig7 exited $?"
echo "$out"
one=$(echo "$out" | awk '/one probe per frame/ { print $(NF-6) }')
var=$(echo "$out" | awk '/spatially varying/ { print $(NF-6) }')
[ -n "$one" ] && [ -n "$var" ] || fail "fig7 printed no figures"
awk -v a="$one" -v b="$var" 'BEGIN { exit !(b < a / 2) }' || fail "spatially varying flicker $var not below half of one probe's $one"
[ -s "$tmp/fig7.png" ] && [ -s "$tmp/fig7-frames.png" ] || fail "fig7 did not write its images"

# bad input
"$PSEQ" fig9 --volume "$tmp/nothere.pseq" -o "$tmp/x.png" 2>"$tmp/err" && fail "a missing volume succeeded"
grep -q "nothere.pseq" "$tmp/err" || fail "the error does not name the missing file: $(cat "$tmp/err")"
"$PSEQ" fig9 --size 0x4 2>/dev/null; [ $? -eq 2 ] || fail "--size 0x4 is not a usage error"

[ "$fails" -eq 0 ] || { echo "$fails failure(s)"; exit 1; }
echo "figures: all checks passed"
