#!/bin/sh
# pseq track on two passes 0.1 m apart (issue 18; spec/simulator.md §3.1) of
# the four lamps scene, the simulator's tracking removed and compared after
# (tests/track/track_errors.py):
# - a serpentine (--serpentine): the rig makes a half turn at the pass
#   change, which moves every lamp across the image in one frame; the
#   association bridges it with one rotation (spec/tracking.md §3.3), the
#   priors stop there, and the positions start from the lamps (§4.4).
#   Anchored by the path's length and its start (`--length`), it must track
#   to about twice the figures of spec/tracking.md §7, report uncertainty
#   within 0.5–2× of its real error, and give probe sets whose environment3D
#   lookups (tests/accuracy/sim-lookup, against the scene's radiance field)
#   are as good as those from the true poses. Anchored by its two ends,
#   0.1 m apart, it must warn that the heading rests on that short chord and
#   not claim more than it knows (reported at least a third of the error).
# - a raster (no --serpentine): the rig starts the second pass over, 0.7 m
#   back, between two frames; the lamps jump across the image and start new
#   landmarks. Each side is solved alone and the lamps matched by their
#   solved places (§3.4): with its ends (0.71 m apart) as the known points it
#   must track as the serpentine does. Before §3.4 it was refused, and
#   before that tracked 230 mm wrong with a reported 16 mm.
. "$top_srcdir/tests/track/lib.sh"
if ! grep -q '^#define HAVE_CERES 1' "$top_builddir/config.h"; then
    echo "pseq track: built without Ceres Solver (tests/track/track.sh tests the refusal)"
    exit 77
fi
scene="$top_srcdir/tests/track/lamps-scene.json"
simulate() {
    "$PSEQ" capture simulate "$tmp/$1.pseq" --scene "$scene" --frames 40 --passes 2 --pass-spacing-mm 100 $2 \
        --size 128 --supersample 1 --truth-size 16x8 --threads 2 -q || fail "simulate $1"
}
simulate serp --serpentine
simulate raster ""

# The anchors from the truth: the first and last positions, and the length
# of the path (the sum of its steps, the half turn's sideways step included).
anchors=$("$py" - "$tmp/serp.pseq" <<'PY'
import sys
import numpy as np
import probeseq
p = np.asarray(probeseq.open(sys.argv[1]).tracking["position"])
print("--start %.6f,%.6f,%.6f --length %.6f" % (*p[0], np.linalg.norm(np.diff(p, axis=0), axis=1).sum()))
print("--start %.6f,%.6f,%.6f --end %.6f,%.6f,%.6f" % (*p[0], *p[-1]))
PY
) || fail "reading the true anchors"
by_length=$(echo "$anchors" | sed -n 1p); by_ends=$(echo "$anchors" | sed -n 2p)

"$PSEQ" track $by_length "$tmp/serp.pseq" "$tmp/t.pseq" > "$tmp/out" || fail "track --length"
cat "$tmp/out"
grep -q "1 turn bridged" "$tmp/out" || fail "the pass change was not bridged as a turn"
track_errors "serpentine, --length" "$tmp/serp.pseq" "$tmp/t.pseq" 18 1.2

"$PSEQ" track -q $by_ends "$tmp/serp.pseq" "$tmp/e.pseq" 2> "$tmp/err" || fail "track --start --end"
cat "$tmp/err"
grep -q "serp.pseq: the known points are 0.1 m apart on a 1.[0-9]* m path" "$tmp/err" || fail "no warning of the short chord"
line=$("$py" "$top_srcdir/tests/track/track_errors.py" "$tmp/serp.pseq" "$tmp/e.pseq") || fail "comparing"
echo "serpentine, --start --end: $line"
for pair in "$(value pos_rms_mm "$line") $(value reported_pos_mm "$line")" \
    "$(value rot_rms_deg "$line") $(value reported_rot_deg "$line")"; do
    set -- $pair
    below "$1" "$(awk -v b="$2" 'BEGIN { print 3 * b }')" || fail "error $1 against reported $2: claims over 3× too much"
done

# Probe sets from both trackings; environment3D on, between and beside
# the passes.
points="0,0,-0.2 0.05,0,0 0.1,0.01,0.15 0.05,0,0.25"
"$PSEQ" assemble -q --threads 2 --no-sync --size 192x96 --pixel float "$tmp/serp.pseq" "$tmp/1d-s.pseq" 2> /dev/null &&
    "$PSEQ" assemble -q --threads 2 --no-sync --size 192x96 --pixel float --probe-set "$tmp/serp.pseq" \
        "$tmp/set-s.pseq" &&
    "$PSEQ" assemble -q --threads 2 --no-sync --size 192x96 --pixel float --probe-set "$tmp/t.pseq" \
        "$tmp/set-t.pseq" || fail "assemble"
for v in s t; do
    "$top_builddir/tests/accuracy/sim-lookup" "$scene" "$tmp/1d-s.pseq" "$tmp/set-$v.pseq" $points > "$tmp/l-$v" ||
        fail "sim-lookup $v"
done
lt=$(pooled "$tmp/l-s") && le=$(pooled "$tmp/l-t") || fail "lookups missing"
echo "serpentine lightfield: relative RMSE against the scene's radiance, pooled over 4 points: true poses $lt, estimated $le"
below "$le" "$(awk -v t="$lt" 'BEGIN { print 1.25 * t }')" || fail "lightfield error $le with estimated poses, over 1.25 × $lt"

ends=$(true_ends "$tmp/raster.pseq") || fail "reading the raster's end points"
"$PSEQ" track $ends "$tmp/raster.pseq" "$tmp/r.pseq" > "$tmp/out" 2> "$tmp/err" || { cat "$tmp/err"; fail "track the raster"; }
cat "$tmp/out" "$tmp/err"
grep -q "1 jump bridged" "$tmp/out" || fail "the raster's jump was not bridged"
[ ! -s "$tmp/err" ] || fail "pseq track warned on the raster"
track_errors raster "$tmp/raster.pseq" "$tmp/r.pseq" 15 1.1
exit 0
