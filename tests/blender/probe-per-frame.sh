#!/bin/sh
# probe-per-frame.sh — the add-on's probe per frame (Fig. 7) against
# `pseq render --mode single` with light.near_object: a diffuse ball moving
# along the path of a simulated capture (the Fig. 9 stripe projector, whose
# light has a strong direction), three frames, each lit by the probe nearest
# the ball. Cycles renders the world the add-on builds from the exported
# latlongs; every frame must match pseq's render within noise, and the
# Mapping turn the add-on uses (+90° about Z) must beat 0° and 180° by far.
set -u
. "$top_srcdir/tests/blender/common.sh"
cd "$tmp" || exit 1
"$PSEQ" capture simulate --frames 24 --size 128 s.pseq > /dev/null 2>&1 && "$PSEQ" assemble --size 64x32 s.pseq p.pseq > /dev/null \
  || { echo "FAIL: fixture"; exit 1; }
mkdir probes
"$PSEQ" export exr --volume p.pseq -o 'probes/probe.%04d.exr' > /dev/null || { echo "FAIL: export exr"; exit 1; }
"$PSEQ" export lights p.pseq -o lights.json > /dev/null || { echo "FAIL: export lights"; exit 1; }
cat > scene.json <<'JSON'
{
  "probeseq_render": 1,
  "camera": { "type": "perspective", "position": [0.45, 0.12, 0.0], "look_at": [0, -0.02, 0], "up": [0, 1, 0],
              "fov": 50, "width": 48, "height": 32 },
  "light": { "file": "p.pseq", "mode": "single", "near_object": "ball" },
  "materials": { "white": { "type": "diffuse", "color": [0.8, 0.8, 0.8] } },
  "objects": [
    { "name": "ball", "type": "sphere", "center": [0, 0, 0], "radius": 0.07, "material": "white",
      "motion": [ { "frames": [0, 2], "translate": [[0, 0, -0.25], [0, 0, 0.25]] } ] },
    { "type": "rectangle", "center": [0, -0.08, 0], "u": [0.25, 0, 0], "v": [0, 0, 0.45], "material": "white" }
  ],
  "render": { "samples": 512, "max_depth": 1, "seed": 1, "frames": [0, 2] }
}
JSON
start=$(date +%s.%N)
# Under --enable-sanitizers, GCC 12's LeakSanitizer crashes walking this
# render's dynamic TLS once glibc has resized the DTV ("Tracer caught signal
# 11", DTLS at a bogus address; with use_tls=0 it reports only glib's and
# _dl_resize_dtv's TLS blocks): leak checking is off for this one command.
ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
  "$PSEQ" render scene.json -o ref.exr > /dev/null || { echo "FAIL: pseq render"; exit 1; }
mid=$(date +%s.%N)
blender_render turn90 scene.json --samples 64 --probe-per-frame lights.json 'probes/probe.%04d.exr' ball || fail "blender (+90°)"
end=$(date +%s.%N)
grep "probes over" turn90.log
# the wrong turns, on the frame whose light differs most between them
for deg in 0 180; do
  blender_render "turn$deg" scene.json --samples 64 --frames 1 1 --probe-per-frame lights.json \
    'probes/probe.%04d.exr' ball --mapping-deg "$deg" || fail "blender ($deg°)"
done
echo "pseq render 512 spp: $(seconds "$start" "$mid") s; Cycles 64 spp (3 frames, with start-up): $(seconds "$mid" "$end") s"
echo "frame  relative RMSE (mean ratio) of Cycles vs pseq render --mode single, Mapping +90°"
for f in 0000 0001 0002; do
  set -- $(rmse "turn90.$f.exr" "ref.$f.exr")
  echo "$f   $1 ($2)"
  below "$1" 0.15 || fail "frame $f: +90° error $1 is not below 0.15"
  [ $f = 0001 ] && good=$1
done
set -- $(rmse turn0.0001.exr ref.0001.exr) $(rmse turn180.0001.exr ref.0001.exr)
echo "0001   wrong turns: 0° $1 ($2), 180° $4 ($5)"
below "$(awk -v a="$good" 'BEGIN { print 2 * a }')" "$1" && below "$(awk -v a="$good" 'BEGIN { print 2 * a }')" "$4" \
  || fail "frame 1: +90° ($good) does not beat 0° ($1) and 180° ($4) by 2x"
[ "$fails" = 0 ] || { echo "$fails failure(s)"; exit 1; }
echo "probe-per-frame: ok"
