#!/bin/sh
# demo.sh — the main job of probeseq, end to end, in a folder of its own
# (default ./demo): what `./setup.sh demo` runs. Each step is a pseq command
# you can run on your own data; the images it writes are listed at the end.
#
#   plan → simulate a capture session → assemble a probe volume → render
#   objects lit by it (reprojected, naive nearest, one probe) → export to
#   OpenEXR and OpenVDB, convert → the paper's Fig. 9 with its errors
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
pseq="$here/pseq"
out=${1:-demo}
mkdir -p "$out"
cd "$out"
step() { printf '\n== %s\n$ pseq %s\n' "$1" "$2"; shift 2; "$pseq" "$@"; }

step "The sensor: Eq. 1, the frame rate, dynamic range and Fig. 5" \
  "plan --plot fig5" plan --plot fig5

step "A capture session through the paper's Fig. 9 scene: 3 cameras, a mirror sphere, 60 frames" \
  "capture simulate --force session.pseq" capture simulate --force session.pseq

step "Shading correction, HDR assembly, channel alignment, mapping, tracking: a probe volume" \
  "assemble --force --png volume.png session.pseq probes.pseq" \
  assemble --force --png volume.png session.pseq probes.pseq

step "What the container holds" "info probes.pseq" info probes.pseq
step "Every checksum and structural rule" "verify probes.pseq" verify probes.pseq

# Objects along the capture path, lit by the volume just assembled. (The
# chrome ball stands apart: next to a diffuse object it would focus the
# projector onto it, a caustic that path tracing renders as speckle.)
cat > scene.json <<'EOF'
{
  "probeseq_render": 1,
  "camera": { "type": "perspective", "position": [0.3, 0.06, -0.36], "look_at": [0.0, -0.06, 0.02],
              "up": [0, 1, 0], "fov": 45, "width": 320, "height": 200 },
  "light": { "file": "probes.pseq", "mode": "reprojected" },
  "backplate": "environment",
  "materials": {
    "white": { "type": "diffuse", "color": [0.75, 0.75, 0.75] },
    "chrome": { "type": "mirror", "color": [0.9, 0.9, 0.9] },
    "gold": { "type": "glossy", "color": [1.0, 0.78, 0.35], "roughness": 0.2 }
  },
  "objects": [
    { "type": "sphere", "center": [0.0, -0.05, -0.2], "radius": 0.05, "material": "white" },
    { "type": "cylinder", "center": [0.0, -0.1, -0.06], "radius": 0.04, "height": 0.1, "material": "white" },
    { "type": "box", "center": [0.0, -0.05, 0.07], "size": [0.08, 0.08, 0.08], "rotate": [0, 1, 0, 30],
      "material": "gold" },
    { "type": "sphere", "center": [0.0, -0.05, 0.26], "radius": 0.05, "material": "chrome" }
  ],
  "render": { "samples": 128, "max_depth": 4, "seed": 1 }
}
EOF
step "Objects lit by spatially varying light (environment1D, reprojected)" \
  "render scene.json -o render-reprojected.exr" render scene.json -o render-reprojected.exr
step "The same lit by the naive nearest probe" \
  "render scene.json --mode nearest -o render-nearest.exr" render scene.json --mode nearest -o render-nearest.exr
step "And by one probe for everything (traditional IBL)" \
  "render scene.json --mode single -o render-single.exr" render scene.json --mode single -o render-single.exr

mkdir -p exr
step "Every probe as an OpenEXR latlong environment map (envmap attribute, pose attributes)" \
  "export exr --force probes.pseq -o exr/probe.%04d.exr" export exr --force probes.pseq -o exr/probe.%04d.exr
step "The probe volume as OpenVDB grids over (u, v, z)" \
  "export vdb --force probes.pseq -o volume.vdb" export vdb --force probes.pseq -o volume.vdb
step "A world-space lighting volume around the path for Houdini and Blender (irradiance, L2 SH)" \
  "export vdb --force --lighting probes.pseq -o lighting.vdb" export vdb --force --lighting probes.pseq -o lighting.vdb
step "An archive copy: half the angular size, the volume wavelet-coded within 1% error" \
  "convert --force --size 148x74 --volume-codec wavelet probes.pseq small.pseq" \
  convert --force --size 148x74 --volume-codec wavelet probes.pseq small.pseq

step "Fig. 9: the scene rendered directly, by nearest and by reprojected lookups, with errors" \
  "fig9 -o fig9.png" fig9 -o fig9.png

printf '\n== Images in %s\n' "$(pwd)"
ls -1 ./*.png
printf '(and exr/: %s OpenEXR probes; volume.vdb, lighting.vdb; small.pseq)\n' "$(ls exr | wc -l)"
