#!/bin/sh
# render-lightfield.sh — `pseq render --mode lightfield` (spec/environment3d.md):
# a probe set of one pass renders exactly what environment1D's reprojected
# mode renders from the same probes as a volume; two passes render; a
# container without a probe set, and an unknown mode, get one line and exit
# 1 (2 for usage).
set -u
: "${PSEQ:?}" "${top_builddir:?}"
MAKE_VOLUME="$top_builddir/tests/render/make-volume"
same() { "$top_builddir/tests/render/image-equal" "$1" "$2"; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/pseq-render-lightfield.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

"$MAKE_VOLUME" --passes 1 set "$tmp/one-set.pseq" 16 &&
    "$MAKE_VOLUME" --passes 1 volume "$tmp/one-1d.pseq" 16 &&
    "$MAKE_VOLUME" --passes 2 set "$tmp/two-set.pseq" 16 || { echo "make-volume failed"; exit 1; }
scene() { # $1 file, $2 light file, $3 mode
  cat > "$1" <<EOF2
{
  "probeseq_render": 1,
  "camera": { "type": "perspective", "fov": 50, "position": [0.5, 0.2, 0.0], "look_at": [0, -0.05, 0], "up": [0, 1, 0],
              "width": 24, "height": 16 },
  "light": { "file": "$2", "mode": "$3" },
  "backplate": "environment",
  "materials": { "white": { "type": "diffuse", "color": [0.7, 0.7, 0.7] },
                 "chrome": { "type": "mirror", "color": [0.9, 0.9, 0.9] } },
  "objects": [
    { "type": "rectangle", "center": [0, -0.15, 0], "u": [0.3, 0, 0], "v": [0, 0, 0.35], "material": "white" },
    { "type": "sphere", "center": [0, -0.05, -0.1], "radius": 0.08, "material": "chrome" }
  ],
  "render": { "samples": 4, "max_depth": 3, "seed": 7, "threads": 2 }
}
EOF2
}
cd "$tmp" || exit 1
scene lf.json one-set.pseq lightfield
scene rep.json one-1d.pseq reprojected
"$PSEQ" render -q lf.json -o lf.exr || fail "lightfield render exited $?"
"$PSEQ" render -q rep.json -o rep.exr || fail "reprojected render exited $?"
same lf.exr rep.exr || fail "one pass: lightfield differs from reprojected"

scene two.json two-set.pseq lightfield
"$PSEQ" render -q two.json -o two.exr || fail "two passes: render exited $?"
[ -s two.exr ] && [ -s two.png ] || fail "two passes: no image"

# the 1D volume has no probe set; the probe set no volume
"$PSEQ" render -q rep.json --mode lightfield -o x.exr 2> err; st=$?
[ $st -eq 1 ] && [ "$(wc -l < err)" -eq 1 ] && grep -q 'one-1d.pseq: has no probe set' err ||
    fail "lightfield on a volume: exit $st, $(cat err)"
"$PSEQ" render -q lf.json --mode reprojected -o x.exr 2> err; st=$?
[ $st -eq 1 ] && grep -q 'has no probe volume' err || fail "reprojected on a probe set: exit $st, $(cat err)"
[ ! -e x.exr ] || fail "a failed render wrote x.exr"
"$PSEQ" render -q lf.json --mode bogus 2> err; st=$?
[ $st -eq 2 ] && grep -q 'lightfield' err || fail "--mode bogus: exit $st, $(cat err)"
exit $fails
