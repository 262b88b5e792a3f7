#!/bin/sh
# lights.sh — spatially varying light in Cycles without OSL: `pseq export
# lights` and the add-on's point lights + far-field world, against `pseq
# render` (reprojected environment1D) of the same scene.
#  1. Cycles' point light, as the add-on sets it from a radiant intensity I,
#     lights a patch at distance d with I/d² (closed form, a hand-written
#     lights file).
#  2. The exported source of the synthetic volume (tests/render/synth.h: a
#     sphere of radius 1 cm and radiance 20000 at (0.25, 0.35, 0.2)) is where
#     the field puts it, with intensity π r² L.
#  3. A diffuse ball on a floor: relative RMSE and time of Cycles with the
#     lights and far field, of the same with the add-on's far-field bake
#     (tools/blender/probeseq_blender/bake.py: the far field's irradiance
#     and the sources' tint per vertex, from environment1D), and of `pseq
#     render --mode single` (one probe, traditional IBL), all against the
#     reprojected render.
#  4. A far field that changes along the path (no sources): one world
#     against the bake.
#  5. The bake's errors.
set -u
. "$top_srcdir/tests/blender/common.sh"
cd "$tmp" || exit 1

# 1. a source of intensity 1 one metre above a floor of albedo 0.8: L = 0.8/π
cat > unit.json <<'JSON'
{ "probeseq_lights": 1, "up": "y", "axis": { "origin": [0, 0, 0], "direction": [0, 0, 1] },
  "slices": [ { "frame": 0, "z": 0, "position": [0, 0, 0] } ],
  "sources": [ { "position": [0, 1, 0], "radius_m": 0.0, "intensity": [1, 0.5, 0.25] } ] }
JSON
cat > floor.json <<'JSON'
{ "probeseq_render": 1,
  "camera": { "type": "orthographic", "position": [0, 0.5, 0], "look_at": [0, 0, 0], "up": [0, 0, -1],
              "height_m": 0.02, "width": 4, "height": 4 },
  "light": { "file": "none.pseq" }, "materials": { "white": { "type": "diffuse", "color": [0.8, 0.8, 0.8] } },
  "objects": [ { "type": "rectangle", "center": [0, 0, 0], "u": [0.1, 0, 0], "v": [0, 0, 0.1], "material": "white" } ] }
JSON
blender_render unit floor.json --samples 16 --lights unit.json || fail "blender (unit source)"
"$py" - unit.0000.exr <<'PY' || fail "a point light of intensity I does not give I/d²"
import math, sys
import numpy as np, OpenImageIO as oiio
px = np.asarray(oiio.ImageInput.open(sys.argv[1]).read_image("float"), dtype=float)[..., :3].mean(axis=(0, 1))
want = 0.8 / math.pi * np.array([1, 0.5, 0.25])
print("unit source: radiance", np.round(px, 4), "closed form", np.round(want, 4))
sys.exit(0 if np.all(np.abs(px / want - 1) < 0.03) else 1)
PY

# 2. the synthetic volume's spot
"$top_builddir/tests/render/make-volume" v.pseq 48 256x128 half spot > /dev/null || { echo "FAIL: make-volume"; exit 1; }
"$PSEQ" export lights v.pseq -o lights.json --world far.exr || fail "export lights"
"$py" - lights.json <<'PY' || fail "the exported source is not the field's spot"
import json, math, sys
s = json.load(open(sys.argv[1]))["sources"]
print("sources:", json.dumps(s))
want = 20000 * math.pi * 0.01 ** 2
ok = len(s) == 1 and math.dist(s[0]["position"], (0.25, 0.35, 0.2)) < 0.01 \
    and all(abs(c / want - 1) < 0.1 for c in s[0]["intensity"])
print(f"intensity closed form {want:.3f} (pi r^2 L)")
sys.exit(0 if ok else 1)
PY

# 3. the scene
cat > scene.json <<'JSON'
{
  "probeseq_render": 1,
  "camera": { "type": "perspective", "position": [0.35, 0.0, -0.3], "look_at": [0, -0.2, 0.05], "up": [0, 1, 0],
              "fov": 55, "width": 48, "height": 36 },
  "light": { "file": "v.pseq", "mode": "reprojected" },
  "materials": { "white": { "type": "diffuse", "color": [0.8, 0.8, 0.8] } },
  "objects": [
    { "name": "ball", "type": "sphere", "center": [0, -0.2, 0.05], "radius": 0.08, "material": "white" },
    { "type": "rectangle", "center": [0, -0.28, 0.05], "u": [0.3, 0, 0], "v": [0, 0, 0.35], "material": "white" }
  ],
  "render": { "samples": 256, "max_depth": 1, "seed": 1 }
}
JSON
sed 's/"reprojected"/"single", "near_object": "ball"/' scene.json > single.json
t0=$(date +%s.%N)
"$PSEQ" render scene.json -o ref.exr > /dev/null || { echo "FAIL: pseq render"; exit 1; }
t1=$(date +%s.%N)
"$PSEQ" render single.json -o single.exr > /dev/null || { echo "FAIL: pseq render --mode single"; exit 1; }
t2=$(date +%s.%N)
blender_render cycles scene.json --samples 64 --lights lights.json || fail "blender (lights)"
t3=$(date +%s.%N)
(. "$top_srcdir/tests/python/env.sh" && blender_render baked scene.json --samples 64 --lights lights.json \
  --bake v.pseq --subdivide 64) || fail "blender (lights + bake)"
t4=$(date +%s.%N)
bake_s=$(sed -n 's/^blender_scene.py: bake \([0-9.]*\) s$/\1/p' baked.log)
set -- $(rmse cycles.0000.exr ref.exr) $(rmse single.exr ref.exr) $(rmse baked.0000.exr ref.exr)
echo "against pseq render (reprojected, 256 spp, $(seconds "$t0" "$t1") s):"
echo "  Cycles, point lights + far field, 64 spp ($(seconds "$t2" "$t3") s with start-up): relative RMSE $1, mean ratio $2"
echo "  Cycles, the same + far-field bake (5331 vertices, 256 directions), 64 spp ($(seconds "$t3" "$t4") s with" \
  "start-up, bake ${bake_s:-?} s): relative RMSE $7, mean ratio $8"
echo "  pseq render --mode single (one probe), 256 spp ($(seconds "$t1" "$t2") s): relative RMSE $4, mean ratio $5"
below "$1" 0.35 || fail "lights: relative RMSE $1 is not below 0.35"
below "$1" "$(awk -v a="$4" 'BEGIN { print 0.6 * a }')" || fail "lights ($1) are not much better than one probe ($4)"
below "$7" 0.12 || fail "lights + bake: relative RMSE $7 is not below 0.12"
below "$7" "$(awk -v a="$1" 'BEGIN { print 0.5 * a }')" || fail "the bake ($7) does not halve the error of lights alone ($1)"

# 4. the far field's own variation along the path: a volume (written with
#    the probeseq package, 33 slices over 1.2 m) whose sky brightens from
#    0.3 to 2.3 along the axis, no compact source. One world (the slices'
#    mean) cannot follow it; the bake's per-vertex irradiance does.
(. "$top_srcdir/tests/python/env.sh" && "$py" - <<'PY') || fail "writing the ramp volume"
import numpy as np, probeseq
z = np.linspace(-0.6, 0.6, 33)
b = 0.3 + 2.0 * (z - z[0]) / (z[-1] - z[0])
pixels = (b[:, None, None, None] * np.array([1.0, 0.8, 0.6]) * np.ones((33, 32, 64, 3))).astype(np.float32)
with probeseq.create("ramp.pseq", sync=False) as w:
    w.volume(pixels, z, axis_origin=(0, 0, 0), axis_direction=(0, 0, 1),
             sphere=probeseq.SphereView((16, 16), 15, 0.025, "orthographic", 0, 0.02))
PY
sed 's/"v.pseq"/"ramp.pseq"/' scene.json > ramp.json
"$PSEQ" export lights ramp.pseq -o ramp-lights.json --world ramp-far.exr > /dev/null || fail "export lights (ramp)"
"$PSEQ" render ramp.json -o ramp-ref.exr > /dev/null || fail "pseq render (ramp)"
blender_render ramp-world ramp.json --samples 64 --lights ramp-lights.json || fail "blender (ramp, world)"
(. "$top_srcdir/tests/python/env.sh" && blender_render ramp-baked ramp.json --samples 64 --lights ramp-lights.json \
  --bake ramp.pseq --subdivide 64) || fail "blender (ramp, bake)"
set -- $(rmse ramp-world.0000.exr ramp-ref.exr) $(rmse ramp-baked.0000.exr ramp-ref.exr)
echo "a sky brightening along the path, against pseq render (reprojected, 256 spp):"
echo "  Cycles, far field as one world, 64 spp: relative RMSE $1, mean ratio $2"
echo "  Cycles, far-field bake, 64 spp: relative RMSE $4, mean ratio $5"
below "$4" 0.05 || fail "ramp + bake: relative RMSE $4 is not below 0.05"
below "$4" "$(awk -v a="$1" 'BEGIN { print 0.25 * a }')" || fail "the bake ($4) is not 4x better than one world ($1)"

# 5. the bake on a file that is not a probe container, and on an object
#    without a material: one line naming it, the operator cancelled, the
#    scene as it was (no attribute, the world still lighting diffuse surfaces)
printf 'not a container' > bad.pseq
cat > bad_bake.py <<'PY'
import os, sys
import bpy
bpy.ops.preferences.addon_install(filepath=sys.argv[-1], overwrite=True)
bpy.ops.preferences.addon_enable(module="probeseq_blender")
bpy.ops.mesh.primitive_plane_add()
plane = bpy.context.active_object
bpy.context.scene.world = bpy.data.worlds.new("w")


def bake(path, what):
    try:
        r = bpy.ops.import_scene.probeseq_far_field_bake(filepath=os.path.abspath(path))
    except RuntimeError as e:  # the operator's ERROR report, raised in background mode
        print(f"bad_bake: {what}: error:", str(e).strip().splitlines()[-1])
        r = {"CANCELLED"}
    untouched = ("probeseq_far_irradiance" not in plane.data.color_attributes
                 and bpy.context.scene.world.cycles_visibility.diffuse)
    print(f"bad_bake: {what}:", r, "untouched" if untouched else "CHANGED")


bake("v.pseq", "no material")
material = bpy.data.materials.new("m")
material.use_nodes = True  # a Principled BSDF
plane.data.materials.append(material)
bake("bad.pseq", "bad file")
PY
(. "$top_srcdir/tests/python/env.sh" && "$BLENDER" -b --factory-startup --python bad_bake.py -- "$tmp/probeseq_blender.zip") \
  > bad.log 2>&1
grep '^bad_bake' bad.log
grep -q "^bad_bake: bad file: error: .*bad.pseq" bad.log && grep -q "^bad_bake: bad file: {'CANCELLED'} untouched" bad.log ||
  fail "a bad volume file: no one-line error naming it, or the scene was changed"
grep -q "^bad_bake: no material: error: .*'Plane' has no material" bad.log &&
  grep -q "^bad_bake: no material: {'CANCELLED'} untouched" bad.log ||
  fail "an object without a material: no one-line error naming it, or the scene was changed"
[ "$fails" = 0 ] || { echo "$fails failure(s)"; exit 1; }
echo "lights: ok"
