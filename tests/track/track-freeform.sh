#!/bin/sh
# pseq track end to end on a free-form path (issue 18): a handheld-like
# session (spec/simulator.md §3.1, --wobble-mm/--wobble-deg) of the four
# lamps scene, its tracking replaced by `pseq track`, assembled as a probe
# set (pseq assemble --probe-set) from the estimated and from the true
# tracking, and looked up with environment3D (the lightfield mode) by
# tests/accuracy/sim-lookup against the scene's own radiance field
# pseq_scene_radiance (which neither the tracker nor the lookups read). The
# truth of the poses is the simulator's tracking record; the two known
# points are its first and last positions. Measured figures in
# spec/tracking.md §7; thresholds about 2× them.
. "$top_srcdir/tests/track/lib.sh"
if ! grep -q '^#define HAVE_CERES 1' "$top_builddir/config.h"; then
    echo "pseq track: built without Ceres Solver (tests/track/track.sh tests the refusal)"
    exit 77
fi
scene="$top_srcdir/tests/track/lamps-scene.json"

"$PSEQ" capture simulate "$tmp/s.pseq" --scene "$scene" --frames 40 --wobble-mm 10 --wobble-deg 1 --size 128 \
    --supersample 1 --truth-size 16x8 --threads 2 -q || fail "simulate"
ends=$(true_ends "$tmp/s.pseq") || fail "reading the true end points"
"$PSEQ" track -q $ends "$tmp/s.pseq" "$tmp/t.pseq" || fail "track"
track_errors wobble "$tmp/s.pseq" "$tmp/t.pseq" 16 1.7
pos=$(value pos_rms_mm "$line")
below "$pos" "$(awk -v n="$(value naive_pos_rms_mm "$line")" 'BEGIN { print n / 2 }')" ||
    fail "$pos mm is not half what the end points alone give"

# Probe sets (and the 1D volumes sim-lookup also reads) from both
# trackings; environment3D at points on and beside the path.
points="0,0,-0.2 0.02,0,0 -0.02,0.01,0.15 0,0,0.25"
for v in s t; do
    "$PSEQ" assemble -q --threads 2 --no-sync --size 192x96 --pixel float "$tmp/$v.pseq" "$tmp/1d-$v.pseq" 2> /dev/null &&
        "$PSEQ" assemble -q --threads 2 --no-sync --size 192x96 --pixel float --probe-set "$tmp/$v.pseq" \
            "$tmp/set-$v.pseq" || fail "assemble $v"
    "$top_builddir/tests/accuracy/sim-lookup" "$scene" "$tmp/1d-$v.pseq" "$tmp/set-$v.pseq" $points > "$tmp/l-$v" ||
        fail "sim-lookup $v"
done
lt=$(pooled "$tmp/l-s") && le=$(pooled "$tmp/l-t") || fail "lookups missing"
echo "wobble lightfield: relative RMSE against the scene's radiance, pooled over 4 points: true poses $lt, estimated $le"
below "$le" "$(awk -v t="$lt" 'BEGIN { print 1.25 * t }')" || fail "lightfield error $le with estimated poses, over 1.25 × $lt"
exit 0
