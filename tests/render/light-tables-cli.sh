#!/bin/sh
# light-tables-cli.sh — `pseq convert --light-tables` (spec/format.md §6.11):
# OUT holds IN's records and the light's set-up, verifies, and renders the
# bit-identical image of IN (the render that builds the tables); IN is not
# modified; a volume changed after the tables were stored gets them rebuilt
# with a note, never used; `pseq assemble --light-tables` stores them at
# assembly and a re-assembly drops them with the old volume; mixing with other conversions, a scene of another
# volume and an unwritable OUT are one-line errors.
set -u
: "${PSEQ:?}" "${top_builddir:?}"
MAKE_VOLUME="$top_builddir/tests/render/make-volume"
same() { "$top_builddir/tests/render/image-equal" "$1" "$2"; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/pseq-light-tables-cli.XXXXXX") || exit 1
trap 'chmod -R u+w "$tmp"; rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

"$MAKE_VOLUME" "$tmp/light.pseq" 16 64x32 half || { echo "make-volume failed"; exit 1; }
"$MAKE_VOLUME" "$tmp/other.pseq" 12 64x32 half || { echo "make-volume failed"; exit 1; }
# $1 file, $2 the light's container
write_scene() {
  cat > "$1" <<JSON
{
  "probeseq_render": 1,
  "camera": { "type": "perspective", "fov": 50, "position": [0.7, 0.35, 0.0], "look_at": [0, -0.05, 0],
              "up": [0, 1, 0], "width": 40, "height": 30 },
  "light": { "file": "$2", "mode": "reprojected" },
  "materials": { "white": { "type": "diffuse", "color": [0.7, 0.7, 0.7] },
                 "gold": { "type": "glossy", "color": [1.0, 0.8, 0.4], "roughness": 0.25 } },
  "objects": [
    { "type": "rectangle", "center": [0, -0.15, 0], "u": [0.3, 0, 0], "v": [0, 0, 0.35], "material": "white" },
    { "type": "sphere", "center": [0, -0.05, -0.1], "radius": 0.08, "material": "gold" } ],
  "render": { "samples": 4, "max_depth": 3, "seed": 7, "threads": 2, "frames": [0, 1] }
}
JSON
}
cd "$tmp" || exit 1
write_scene scene.json light.pseq
write_scene lit.json lit.pseq
write_scene other.json other.pseq
cp light.pseq light.orig

"$PSEQ" convert -q light.pseq lit.pseq --light-tables=scene.json || fail "convert --light-tables=SCENE exited $?"
cmp -s light.pseq light.orig || fail "convert modified IN"
"$PSEQ" verify lit.pseq > /dev/null || fail "the stored tables do not verify"
"$PSEQ" info lit.pseq | grep -q "light-tables  *1" || fail "info lists no light-tables record"

# the stored set-up renders what building it renders, bit for bit, silently
"$PSEQ" render -q scene.json -o built.exr || fail "render of IN exited $?"
"$PSEQ" render lit.json -o mapped.exr > /dev/null 2> mapped.err || fail "render of OUT exited $?"
grep -q "light tables" mapped.err && fail "a render of fresh tables warned: $(cat mapped.err)"
for f in 0000 0001; do
  same "built.$f.exr" "mapped.$f.exr" || fail "frame $f: stored tables render another image"
done

# the default light (no scene) is the scene's: the same record again
"$PSEQ" convert -q light.pseq plain.pseq --light-tables || fail "convert --light-tables exited $?"
"$PSEQ" render -q lit.json -o plain.exr 2> /dev/null || fail "render exited $?"

# re-adding replaces the record, never duplicates it
"$PSEQ" convert -q lit.pseq again.pseq --light-tables=lit.json || fail "second convert exited $?"
"$PSEQ" info again.pseq | grep -q "light-tables  *1" || fail "re-adding the tables left two records"

# the volume changed after the tables were stored: rebuilt, with a note
"$PSEQ" convert -q lit.pseq small.pseq --size 32x16 || fail "convert --size exited $?"
write_scene small.json small.pseq
"$PSEQ" render small.json -o small.exr > /dev/null 2> small.err || fail "render of a changed volume exited $?"
grep -q "light tables stored with its volume are for another volume" small.err ||
  fail "stale tables were not reported: $(cat small.err)"

# at assembly: OUT complete with its light tables; re-assembling replaces them with the volume
"$top_builddir/tests/assemble/make-synth" cap.pseq --size 32 --frames 4 || fail "make-synth failed"
"$PSEQ" assemble -q cap.pseq asm.pseq --light-tables 2> /dev/null || fail "assemble --light-tables exited $?"
"$PSEQ" verify asm.pseq > /dev/null || fail "assembled tables do not verify"
"$PSEQ" info asm.pseq | grep -q "light-tables  *1" || fail "assemble --light-tables stored no light-tables record"
"$PSEQ" assemble -q asm.pseq 2> /dev/null || fail "re-assembly exited $?"
"$PSEQ" info asm.pseq | grep -q "^  light-tables " && fail "re-assembly kept the old volume's light tables"

# errors: one line, the right exit code, no output
"$PSEQ" convert light.pseq x.pseq --light-tables --size 8x8 2> err.txt; st=$?
[ $st -eq 2 ] || fail "--light-tables with --size exited $st, not 2"
"$PSEQ" convert light.pseq x.pseq --light-tables=other.json 2> err.txt; st=$?
[ $st -eq 1 ] && [ "$(wc -l < err.txt)" -eq 1 ] && grep -q "other.json: its light's volume is not" err.txt ||
  fail "a scene of another volume: exit $st, '$(cat err.txt)'"
[ -e x.pseq ] || [ -e x.pseq.partial ] && fail "a failed convert left x.pseq"
mkdir ro && chmod a-w ro
if [ ! -w ro ]; then
  "$PSEQ" convert light.pseq ro/x.pseq --light-tables 2> err.txt; st=$?
  [ $st -eq 1 ] && [ "$(wc -l < err.txt)" -eq 1 ] && grep -q "ro/x.pseq" err.txt ||
    fail "unwritable OUT: exit $st, '$(cat err.txt)'"
fi

[ $fails -eq 0 ] && echo "light-tables-cli: all passed"
exit $((fails != 0))
