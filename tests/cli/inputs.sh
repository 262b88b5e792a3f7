# inputs.sh — small inputs every command that writes can take (sourced by
# CLI tests, in their folder): vol.pseq (a volume with probes, frames
# 100..105), sim.pseq (a short simulated capture), light.pseq and
# scene.json (a render scene lit by it), stream.raw (a raw camera stream)
# and probe.exr (a latlong probe image). Exits 99 if one cannot be made.
PSEQ_DATA_DIR="$top_srcdir/data"; export PSEQ_DATA_DIR
PSEQ_QUIET=1; export PSEQ_QUIET
T="$top_builddir/tests"

"$T/export/make-fixture" vol.pseq --probes 6 --size 32x16 --volume || exit 99
"$PSEQ" capture simulate -q --size 32 --frames 3 --supersample 1 --truth-size 32x16 --truth none sim.pseq || exit 99
"$T/render/make-volume" light.pseq 8 32x16 half || exit 99
"$T/capture-io/rawtool" gen --frames 6 > stream.raw || exit 99
"$PSEQ" export exr vol.pseq -o probe.exr --frames 100 > /dev/null 2>&1 || exit 99
cat > scene.json <<'EOF'
{
  "probeseq_render": 1,
  "camera": { "type": "perspective", "fov": 50, "position": [0.7, 0.35, 0.0], "look_at": [0, -0.05, 0],
              "up": [0, 1, 0], "width": 24, "height": 16 },
  "light": { "file": "light.pseq", "mode": "reprojected" },
  "materials": { "white": { "type": "diffuse", "color": [0.7, 0.7, 0.7] } },
  "objects": [ { "type": "sphere", "center": [0, 0, 0], "radius": 0.1, "material": "white" } ],
  "render": { "samples": 2, "max_depth": 2, "seed": 1, "threads": 1 }
}
EOF
