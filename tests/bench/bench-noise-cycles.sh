#!/bin/sh
# bench-noise-cycles.sh — issue 14's noise figure measured for both renderers
# in one run: bench-noise's diffuse sphere under the demo volume's single
# probe, rendered by `pseq render`'s path tracer and by Blender's Cycles
# (tests/blender/noise_sphere.py) under the same latlong exported with
# `pseq export exr --volume --float`, each at SAMPLES samples per pixel,
# relative RMS against the same exact quadrature (bench-noise's reference).
# Each renderer runs SEEDS seeds (median printed); a converged Cycles render
# (CONVERGED samples) shows Cycles' own bias against that reference (mesh
# facets, its texture lookup), which its figure includes.
# Usage: tests/bench/bench-noise-cycles.sh [SAMPLES [CONVERGED [SEEDS [DEMO_VOLUME]]]]
# (default 64 1024 5 demo/probes.pseq; `./setup.sh demo` makes it), from the
# build folder. Exit 77 without Blender.
set -eu
spp=${1:-64}
conv=${2:-1024}
top=$(pwd)
src=$(cd "$(dirname "$0")/../.." && pwd)
seeds=${3:-5}
vol=${4:-$src/demo/probes.pseq}
PSEQ=${PSEQ:-$top/pseq}
BLENDER=${BLENDER:-blender}
command -v "$BLENDER" > /dev/null 2>&1 || { echo "bench-noise-cycles: no blender (setup.sh installs it)"; exit 77; }
[ -r "$vol" ] || { echo "bench-noise-cycles: no $vol (run ./setup.sh demo)" >&2; exit 1; }
[ -x "$top/tests/bench/bench-noise" ] || make tests/bench/bench-noise > /dev/null
work=$(mktemp -d "${TMPDIR:-/tmp}/bench-noise-cycles-XXXXXX")
trap 'rm -rf "$work"' EXIT
# the single mode's probe: slice count/2 of the volume (bench-noise's light_open)
count=$("$PSEQ" info "$vol" | sed -n 's/^volume: \([0-9]*\) probes.*/\1/p')
[ -n "$count" ] || { echo "bench-noise-cycles: $vol has no volume" >&2; exit 1; }
slice=$(printf '%04d' $((count / 2)))
"$PSEQ" export exr --volume --float "$vol" -o "$work/slice.%04d.exr" --frames $((count / 2)) > /dev/null
[ -f "$work/slice.$slice.exr" ] || { echo "bench-noise-cycles: export wrote no slice.$slice.exr" >&2; exit 1; }
cycles() { # OUT SAMPLES SEEDS
  start=$(date +%s.%N)
  BLENDER_USER_SCRIPTS="$work/scripts" BLENDER_USER_CONFIG="$work/config" \
    "$BLENDER" -b --factory-startup --python "$src/tests/blender/noise_sphere.py" -- --tools "$src/tools/blender" \
    --world "$work/slice.$slice.exr" --out "$work/$1" --samples "$2" --seeds "$3" > "$work/$1.log" 2>&1 \
    || { cat "$work/$1.log"; exit 1; }
  grep -q "Error\|Traceback" "$work/$1.log" && { cat "$work/$1.log"; exit 1; }
  printf 'Cycles %s samples, %s seed(s): %s s wall clock with start-up (render %s)\n' "$2" "$3" \
    "$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')" \
    "$(sed -n 's/.*| Time:\([0-9:.]*\) .*Finished.*/\1/p' "$work/$1.log" | tr '\n' ' ')"
}
cycles "cycles-$spp" "$spp" "$seeds"
cycles "cycles-$conv" "$conv" 1
cd "$work"
set --
for s in $(seq 1 "$seeds"); do set -- "$@" --cycles "cycles-$spp.$s.exr"; done
"$top/tests/bench/bench-noise" --sphere --seeds "$seeds" "$@" --converged "cycles-$conv.1.exr" "$spp" 16 "$vol"
