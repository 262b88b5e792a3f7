#!/bin/sh
# render-cli.sh — `pseq render`: a scene with every shape, material and
# camera kind renders to EXR and PNG; tiles and frame ranges assemble into
# bit-identical images; runs repeat exactly; bad input gets one line naming
# the scene file and key, exit 1 (2 for usage); a failed render never
# replaces a finished image.
set -u
: "${PSEQ:?}" "${top_builddir:?}"
MAKE_VOLUME="$top_builddir/tests/render/make-volume"
same() { "$top_builddir/tests/render/image-equal" "$1" "$2"; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/pseq-render-cli.XXXXXX") || exit 1
trap 'rm -rf "$tmp"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

"$MAKE_VOLUME" "$tmp/light.pseq" 16 64x32 half || { echo "make-volume failed"; exit 1; }
"$MAKE_VOLUME" --empty "$tmp/empty.pseq" || exit 1
cat > "$tmp/quad.obj" <<'EOF'
v -0.1 0 -0.1
v 0.1 0 -0.1
v 0.1 0 0.1
v -0.1 0 0.1
vn 0 1 0
f 1//1 2//1 3//1 4//1
EOF

# $1 file, $2 camera type, $3 extra light keys, $4 extra top-level keys
write_scene() {
  if [ "$2" = orthographic ]; then cam='"type": "orthographic", "height_m": 0.8'; else cam='"type": "perspective", "fov": 50'; fi
  cat > "$1" <<EOF
{
  "probeseq_render": 1,
  "camera": { $cam, "position": [0.7, 0.35, 0.0], "look_at": [0, -0.05, 0], "up": [0, 1, 0],
              "width": 40, "height": 30 },
  "light": { "file": "light.pseq", $3 },
  "backplate": "environment",
  "materials": {
    "white": { "type": "diffuse", "color": [0.7, 0.7, 0.7] },
    "chrome": { "type": "mirror", "color": [0.9, 0.9, 0.9] },
    "gold": { "type": "glossy", "color": [1.0, 0.8, 0.4], "roughness": 0.25 }
  },
  "objects": [
    { "type": "rectangle", "center": [0, -0.15, 0], "u": [0.3, 0, 0], "v": [0, 0, 0.35], "material": "white" },
    { "name": "ball", "type": "sphere", "center": [0, -0.05, -0.1], "radius": 0.08, "material": "chrome",
      "motion": [ { "frames": [0, 2], "path": [0.0, 0.1] } ] },
    { "type": "box", "center": [0.05, -0.1, 0.15], "size": [0.08, 0.1, 0.08], "rotate": [0, 1, 0, 30],
      "material": "gold" },
    { "type": "cylinder", "center": [-0.12, -0.15, 0.1], "axis": [0, 1, 0], "radius": 0.04, "height": 0.12,
      "material": "white" },
    { "type": "mesh", "file": "quad.obj", "translate": [0.1, -0.14, -0.2], "scale": 0.5, "material": "gold" }
  ],
  "render": { "samples": 4, "max_depth": 3, "seed": 7, "threads": 2, "frames": [0, 2] }$4
}
EOF
}

write_scene "$tmp/scene.json" perspective '"mode": "reprojected"' ""
cd "$tmp" || exit 1

# a whole animation: three frames, EXR + PNG each
"$PSEQ" render -q scene.json -o "$tmp/out.exr" || fail "render exited $?"
for f in 0000 0001 0002; do
  [ -s "$tmp/out.$f.exr" ] && [ -s "$tmp/out.$f.png" ] || fail "out.$f.exr/png missing"
done

# the same again: bit-identical
"$PSEQ" render -q scene.json -o "$tmp/again.exr" --threads 1 || fail "second render exited $?"
same "$tmp/out.0001.exr" "$tmp/again.0001.exr" || fail "runs with 2 and 1 threads differ"

# a frame range on its own gives that frame exactly
"$PSEQ" render -q scene.json -o "$tmp/one.exr" --frames 2-2 || fail "--frames exited $?"
same "$tmp/out.0002.exr" "$tmp/one.0002.exr" || fail "--frames 2-2 differs from the whole animation's frame 2"
[ -e "$tmp/one.0000.exr" ] && fail "--frames 2-2 wrote frame 0"

# bands on a render farm, then assembled: the same image
for i in 0 1 2 3; do
  "$PSEQ" render -q scene.json -o "$tmp/farm.exr" --frame 1 --tile $i/4 || fail "--tile $i/4 exited $?"
done
[ -e "$tmp/farm.0001.exr" ] && fail "a tile wrote the whole frame's name"
"$PSEQ" render -q scene.json -o "$tmp/farm.exr" --frames 1-1 --assemble 4 || fail "--assemble exited $?"
same "$tmp/out.0001.exr" "$tmp/farm.0001.exr" || fail "assembled bands differ from the whole render"
[ -s "$tmp/farm.0001.png" ] || fail "assemble wrote no PNG"

# each band says in its header what it was rendered with (read by exrheader,
# not by pseq), and --assemble joins only bands of one render (issue 12)
header=$(exrheader "$tmp/farm.0001.tile2-of-4.exr")
for want in 'pseq:seed (type string): "7"' 'pseq:samples (type string): "4"' 'pseq:maxDepth (type string): "3"' \
            'pseq:mode (type string): "reprojected"' 'pseq:frame (type string): "1"' \
            'pseq:imageSize (type string): "40x30"' 'pseq:tile (type string): "2/4"' 'pseq:scene (type string): "xxh3-64:' \
            'pseq:volume (type string): "xxh3-64:'; do
  case "$header" in *"$want"*) ;; *) fail "band header lacks $want";; esac
done
# $1 what is wrong, $2 text the one line must hold; bands bad.0001.tileI-of-4.exr
expect_refused() {
  out=$("$PSEQ" render -q scene.json -o "$tmp/bad.exr" --frame 1 --assemble 4 2>&1 >/dev/null); st=$?
  [ "$st" -eq 1 ] || fail "assembling $1: exit $st, expected 1 ($out)"
  case "$out" in *"$2"*) ;; *) fail "assembling $1: message '$out' lacks '$2'";; esac
  [ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] || fail "assembling $1: more than one line: $out"
  # neither the image nor a temporary of it
  ls "$tmp" | grep -q '^bad\.0001\.\(exr\|png\)' && fail "assembling $1 left files: $(ls "$tmp" | grep '^bad\.0001\.[ep]')"
}
good_bands() { for i in 0 1 2 3; do cp "$tmp/farm.0001.tile$i-of-4.exr" "$tmp/bad.0001.tile$i-of-4.exr"; done; }
good_bands
"$PSEQ" render -q scene.json -o "$tmp/bad.exr" --frame 1 --tile 2/4 --seed 8 || fail "--tile 2/4 --seed 8 exited $?"
expect_refused "a band of another seed" "bad.0001.tile2-of-4.exr: pseq:seed is 8, but $tmp/bad.0001.tile0-of-4.exr has 7"
good_bands
"$PSEQ" render -q scene.json -o "$tmp/bad.exr" --frame 1 --tile 3/4 --samples 5 || fail "--tile 3/4 --samples 5 exited $?"
expect_refused "a band of another sample count" "bad.0001.tile3-of-4.exr: pseq:samples is 5, but"
good_bands
{ cat scene.json; echo; } > edited.json
"$PSEQ" render -q edited.json -o "$tmp/bad.exr" --frame 1 --tile 1/4 || fail "edited.json --tile 1/4 exited $?"
expect_refused "a band of another scene file" "bad.0001.tile1-of-4.exr: pseq:scene is xxh3-64:"
good_bands
cp "$tmp/farm.0001.tile0-of-4.exr" "$tmp/bad.0001.tile1-of-4.exr"
expect_refused "band 0 in band 1's place" "bad.0001.tile1-of-4.exr: pseq:tile is 0/4, but this assembly expects 1/4"
good_bands
oiiotool "$tmp/farm.0001.tile3-of-4.exr" --eraseattrib "pseq:.*" -o "$tmp/bad.0001.tile3-of-4.exr" ||
  fail "oiiotool could not strip the band's attributes"
expect_refused "a band without the metadata" "bad.0001.tile3-of-4.exr: no pseq:seed in its header"
good_bands
"$PSEQ" render -q scene.json -o "$tmp/bad.exr" --frame 1 --assemble 4 || fail "matching copied bands: exit $?"
same "$tmp/out.0001.exr" "$tmp/bad.0001.exr" || fail "the copied matching bands differ from the whole render"

# every mode and an orthographic camera render
for mode in single nearest reprojected depth; do
  "$PSEQ" render -q scene.json -o "$tmp/m-$mode.exr" --mode $mode --frame 0 --size 16x12 || fail "--mode $mode"
done
write_scene "$tmp/ortho.json" orthographic '"mode": "single", "near_object": "ball"' ""
"$PSEQ" render -q ortho.json -o "$tmp/ortho.exr" --frame 1 || fail "orthographic, single near_object"
[ -s "$tmp/ortho.0001.png" ] || fail "ortho PNG missing"

# --- bad input: one line naming the scene file and the key, exit 1 ---
expect_error() { # $1 scene, $2 expected exit, $3 text the message must hold
  out=$("$PSEQ" render "$1" -o "$tmp/bad.exr" 2>&1 >/dev/null); st=$?
  [ "$st" -eq "$2" ] || fail "$1: exit $st, expected $2 ($out)"
  case "$out" in *"$3"*) ;; *) fail "$1: message '$out' lacks '$3'";; esac
  [ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] || fail "$1: more than one line: $out"
}
sed 's/"radius": 0.08/"radiuss": 0.08/' scene.json > typo.json
expect_error typo.json 1 "typo.json: objects[1].radiuss: unknown key"
sed 's/light.pseq/nothere.pseq/' scene.json > missing.json
expect_error missing.json 1 "missing.json: light.file: "
expect_error missing.json 1 "nothere.pseq"
sed 's/light.pseq/empty.pseq/' scene.json > novolume.json
expect_error novolume.json 1 "novolume.json: light.file: "
expect_error novolume.json 1 "no probe volume"
sed 's/"width": 40/"width": 0/' scene.json > zero.json
expect_error zero.json 1 "zero.json: camera.width"
sed 's/"mode": "reprojected"/"mode": "fancy"/' scene.json > mode.json
expect_error mode.json 1 "mode.json: light.mode"
sed 's/quad.obj/none.obj/' scene.json > nomesh.json
expect_error nomesh.json 1 "nomesh.json: objects[4].file"
sed 's/"material": "chrome"/"material": "steel"/' scene.json > nomat.json
expect_error nomat.json 1 "nomat.json: objects[1].material: no material named 'steel'"
expect_error "$tmp/does-not-exist.json" 1 "does-not-exist.json"
# a long line before any face is reported as such, not as "no faces" (issue 12)
{ printf '# %05000d\n' 0; cat quad.obj; } > long.obj
sed 's/quad.obj/long.obj/' scene.json > longline.json
expect_error longline.json 1 "long.obj:1: line longer than 4095 bytes"
"$PSEQ" render scene.json --tile 5/4 -o x.exr 2>/dev/null; [ $? -eq 2 ] || fail "--tile 5/4 is not a usage error"
"$PSEQ" render --help | grep -q "usage: pseq render" || fail "--help"

# a failed render never replaces a finished image, and leaves no temporary files
cp "$tmp/out.0000.exr" "$tmp/keep.exr"
"$PSEQ" render typo.json -o "$tmp/out.exr" 2>/dev/null
cmp -s "$tmp/out.0000.exr" "$tmp/keep.exr" || fail "a failing render touched the finished image"
ls "$tmp" | grep -q "tmp-" && fail "temporary files left behind: $(ls "$tmp" | grep tmp-)"
# ... nor does one stopped half-way (SIGTERM, then SIGKILL, during a long render)
for sig in TERM KILL; do
  "$PSEQ" render -q scene.json -o "$tmp/out.exr" --frame 0 --size 400x300 --samples 4096 --threads 1 2>/dev/null &
  pid=$!
  sleep 1
  kill -$sig $pid 2>/dev/null || fail "the long render ended within a second: nothing was stopped ($sig)"
  wait $pid 2>/dev/null
  cmp -s "$tmp/out.0000.exr" "$tmp/keep.exr" || fail "a render stopped by SIG$sig replaced the finished image"
  [ -e "$tmp/out.0000.png" ] || fail "a render stopped by SIG$sig removed the finished PNG"
done
ls "$tmp" | grep -q "tmp-" && fail "a stopped render left temporary files: $(ls "$tmp" | grep tmp-)"

[ "$fails" -eq 0 ] || { echo "$fails failure(s)"; exit 1; }
echo "render-cli: all checks passed"
