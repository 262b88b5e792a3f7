#!/bin/sh
# sim-lightfield.sh — environment3D against the simulator's ground truth
# (issue 18): `pseq capture simulate` images tests/files/lightfield-lamp.json
# (a small lamp 0.3 m above the plane of the path) along two passes 0.1 m
# apart (--passes 2, spec/simulator.md §3.1); `pseq assemble` makes the 1D
# volume and the probe set; tests/accuracy/sim-lookup compares both lookups
# with the scene's radiance field pseq_scene_radiance (which no lookup
# reads) at five points on, between and beside the passes. The pooled
# lightfield error must be within SIM_LF_MAX_RATIO of 1D reprojected's: the
# issue's target of 1/3 at the default 256 px (measured 0.281; 0.223 at
# 512 px, the rig's own resolution). At 128 px the probes' resolution sets a
# floor under both methods (0.46 there: spec/environment3d.md §7), and the
# limit is 0.6.
# SIM_LF_SIZE (mirror-ball pixels, default 256) sets the capture resolution,
# as ENV3D_SIZE in env3d.sh (the volumes are 1.5 by 0.75 times it).
# shellcheck source=common.sh
. "${top_srcdir:?}/tests/accuracy/common.sh"
SCENE="$top_srcdir/tests/files/lightfield-lamp.json"
SIZE=${SIM_LF_SIZE:-256}
if [ "$SIZE" -ge 256 ]; then MAX_RATIO=${SIM_LF_MAX_RATIO:-0.333}; else MAX_RATIO=${SIM_LF_MAX_RATIO:-0.6}; fi
assembly=$((SIZE * 3 / 2))x$((SIZE * 3 / 4))
"$PSEQ" capture simulate "$tmp/sim.pseq" --scene "$SCENE" --frames 122 --passes 2 --pass-spacing-mm 100 \
    --size "${SIZE}x$SIZE" --supersample 2 --truth-size 16x8 --no-noise > /dev/null 2>&1 &&
    "$PSEQ" assemble "$tmp/sim.pseq" "$tmp/1d.pseq" --size "$assembly" --pixel float -q --no-sync 2> /dev/null &&
    "$PSEQ" assemble "$tmp/sim.pseq" "$tmp/set.pseq" --size "$assembly" --pixel float -q --no-sync --probe-set ||
    { echo "the simulation or assembly failed"; exit 1; }
"$top_builddir/tests/accuracy/sim-lookup" "$SCENE" "$tmp/1d.pseq" "$tmp/set.pseq" \
    0.0,0.0,0.05 0.025,0.0,-0.05 0.05,0.0,0.0 0.075,0.0,0.05 0.1,0.0,-0.05 > "$tmp/out" ||
    { echo "sim-lookup failed"; exit 1; }
cat "$tmp/out"
awk -v max="$MAX_RATIO" '
    { lf += $3 * $3; rep += $5 * $5; near += $7 * $7; n++ }
    END {
        if (n != 5) { print "points missing"; exit 1 }
        lf = sqrt(lf / n); rep = sqrt(rep / n); near = sqrt(near / n); r = lf / rep
        printf "simulated two passes, pooled over %d points: lightfield %.4f, 1D reprojected %.4f, nearest %.4f: ratio %.3f (issue target 0.333, test limit %s)\n", n, lf, rep, near, r, max
        exit !(r <= max)
    }' "$tmp/out" || { echo "lightfield not within $MAX_RATIO of 1D reprojected"; fail=1; }
exit $fail
