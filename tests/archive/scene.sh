#!/bin/sh
# scene.sh — a render scene's light taken from an archive by id
# ("archive": DIR, "id": ID, spec/scene.md §2) renders exactly what the same
# container named as "file" renders (compared by OpenImageIO's idiff); an
# unknown id is one line naming it.
. "$top_srcdir/tests/cli/lib.sh"
. "$top_srcdir/tests/archive/lib.sh"
"$top_builddir/tests/render/make-volume" light.pseq 8 32x16 half || exit 99
"$PSEQ" archive init A > /dev/null || exit 99
"$PSEQ" archive add A light.pseq > /dev/null || exit 99
id=$(id_of light.pseq)
scene() {
  cat > "$1" <<JSON
{
  "probeseq_render": 1,
  "camera": { "type": "perspective", "fov": 50, "position": [0.7, 0.35, 0.0], "look_at": [0, -0.05, 0],
              "up": [0, 1, 0], "width": 24, "height": 16 },
  "light": { $2, "mode": "reprojected" },
  "materials": { "white": { "type": "diffuse", "color": [0.7, 0.7, 0.7] } },
  "objects": [ { "type": "sphere", "center": [0, 0, 0], "radius": 0.1, "material": "white" } ],
  "render": { "samples": 2, "max_depth": 2, "seed": 1, "threads": 1 }
}
JSON
}
scene by-file.json '"file": "light.pseq"'
scene by-id.json "\"archive\": \"A\", \"id\": \"$(echo "$id" | cut -c1-8)\""
expect 0 "$PSEQ" render by-file.json -o by-file.exr
# Under --enable-sanitizers, GCC 12's LeakSanitizer crashes walking the
# dynamic TLS of a render that opened the archive ("Tracer caught signal 11",
# as in tests/blender/probe-per-frame.sh): leak checking is off for it alone.
asan_saved=${ASAN_OPTIONS-}
ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0"; export ASAN_OPTIONS
expect 0 "$PSEQ" render by-id.json -o by-id.exr
ASAN_OPTIONS=$asan_saved
idiff -fail 0 -warn 0 by-file.exr by-id.exr > idiff.out 2>&1 || fail "the archived light renders differently: $(cat idiff.out)"
scene bad.json '"archive": "A", "id": "abcdef"'
expect 1 "$PSEQ" render bad.json -o bad.exr
grep_err "light.archive: ./A: no entry abcdef"
[ "$(wc -l < err)" -eq 1 ] || fail "an unknown id: $(cat err)"
scene both.json "\"archive\": \"A\", \"id\": \"$id\", \"file\": \"light.pseq\""
expect 1 "$PSEQ" render both.json -o both.exr
grep_err "give either file or archive and id"
finish
