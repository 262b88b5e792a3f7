#!/bin/sh
# tests/assemble/sim.sh — pseq assemble against the capture simulator's
# ground truth (spec/simulator.md §4):
#  - Eq. 3 after shading correction, pixel by pixel against the per-camera
#    truth of a noise-free sensor along the whole Fig. 9 path: every
#    unsaturated pixel within the quantization bound of Fig. 5 (half a DN of
#    its readout), over a radiance span of at least 10^7:1;
#  - the world-frame volume against the latlong truth (both area-downsampled
#    4×: texels beside small bright sources differ by the cameras' finite
#    resolution, which the truth does not have), for the Fig. 9 scene and
#    for its environment alone: median relative error ≤ 1.5 %, solid-angle
#    weighted L1 error ≤ 12 %, total energy within 3 %; the same volume
#    turned by 3° must fail that check;
#  - the environment seen by a rig that rolls ±20° with a jittery tracker,
#    rolling shutter and sensor noise, 30 frames: median ≤ 2 %, L1 ≤ 20 %,
#    energy within 6 % (the truth has only 2×2 rays per texel here).
set -u
: "${PSEQ:?}" "${top_builddir:?}" "${top_srcdir:?}"
CHECK="$top_builddir/tests/assemble/check-sim"
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
fail=0
bad() { printf 'FAIL: %s\n' "$*"; fail=1; }

simulate() { # NAME OPTIONS...
    name=$1; shift
    "$PSEQ" capture simulate -q --force --size 128 --truth-size 128x64 "$@" "$tmp/$name.pseq" ||
        { bad "$name: simulate failed"; return 1; }
    "$PSEQ" assemble -q --no-sync --size 128x64 --pixel float "$tmp/$name.pseq" "$tmp/$name-out.pseq" ||
        { bad "$name: assemble failed"; return 1; }
    "$PSEQ" verify -q "$tmp/$name-out.pseq" || bad "$name: the output does not verify"
}

if simulate sensor --frames 4 --truth sensor --no-noise; then
    "$CHECK" sensor "$tmp/sensor-out.pseq" 0 1e7 || bad "sensor: Eq. 3 beyond the quantization bound or span < 10^7"
fi
if simulate fig9 --supersample 4 --frames 3 --length 0.01 --no-noise; then
    "$CHECK" volume "$tmp/fig9-out.pseq" 0.015 0.12 0.03 4 || bad "fig9: volume"
    if "$CHECK" volume "$tmp/fig9-out.pseq" 0.015 0.12 0.03 4 3 > "$tmp/turned.txt"; then
        bad "fig9: a volume turned by 3° passed: $(head -1 "$tmp/turned.txt")"
    fi
fi
if simulate env --supersample 4 --scene "$top_srcdir/tests/assemble/env-only.json" --frames 2 --length 0.01 --no-noise
then
    "$CHECK" volume "$tmp/env-out.pseq" 0.015 0.12 0.03 4 || bad "environment: volume"
fi
if simulate rolling --scene "$top_srcdir/tests/assemble/env-only.json" --frames 30 --length 0.3 --roll-deg 20 \
    --jitter-mm 0.2 --jitter-deg 0.02; then
    "$CHECK" volume "$tmp/rolling-out.pseq" 0.02 0.20 0.06 4 || bad "rolling and jitter: volume"
fi
exit $fail
