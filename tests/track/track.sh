#!/bin/sh
# pseq track on simulated sessions (spec/tracking.md §7). The truth is the
# simulator's own tracking record of each frame (spec/simulator.md §3), which
# pseq track never reads (it replaces it); tests/track/track_errors.py
# compares frame by frame and also prints what the two end points alone give
# (constant speed between them, no turn), which every estimate must beat by a
# wide margin. Thresholds: the figures measured when this was written
# (README, "Tracking from the probe images") with a margin of about 2×.
. "$top_srcdir/tests/track/lib.sh"
ends="--start 0,0,-0.35 --end 0,0,0.35"
sim="--frames 40 --supersample 1 --roll-deg 5 --speed-variation 0.5 --threads 2 -q --truth-size 64x32"

"$PSEQ" track --help | grep -q 'usage: pseq track' || fail "--help"
if ! grep -q '^#define HAVE_CERES 1' "$top_builddir/config.h"; then
    "$PSEQ" capture simulate --size 32 --frames 3 --supersample 1 -q "$tmp/n.pseq" || fail "simulate"
    "$PSEQ" track $ends "$tmp/n.pseq" "$tmp/n-t.pseq" 2> "$tmp/err" && fail "track without Ceres succeeded"
    grep -q 'libceres-dev' "$tmp/err" || fail "without Ceres the message names libceres-dev: $(cat "$tmp/err")"
    echo "pseq track: built without Ceres Solver, only its refusal tested"
    exit 0
fi

# value KEY LINE: the number after KEY= in LINE
# below A B: A < B (floating point)

check() { # NAME TRUTH ESTIMATE MAX_POS_MM MAX_ROT_DEG: track_errors, and better than the end points alone
    track_errors "$@"
    pos=$(value pos_rms_mm "$line"); rot=$(value rot_rms_deg "$line")
    npos=$(value naive_pos_rms_mm "$line"); nrot=$(value naive_rot_rms_deg "$line")
    below "$pos" "$(awk -v n="$npos" 'BEGIN { print n / 2 }')" || fail "$1: $pos mm is not half the end points' $npos mm"
    below "$rot" "$(awk -v n="$nrot" 'BEGIN { print n / 3 }')" || fail "$1: $rot° is not a third of the end points' $nrot°"
}

# 1. The paper's Fig. 9 scene: one lamp (behind a grating, seen in two
# frames of three) and the studio's soft boxes; the heading prior supplies
# what a single lamp cannot (spec/tracking.md §4.2). Measured: 6.7 mm, 0.22°.
"$PSEQ" capture simulate $sim --size 256 "$tmp/fig9.pseq" || fail "simulate fig9"
sum_before=$(cksum < "$tmp/fig9.pseq")
"$PSEQ" track $ends --along-axis 1 "$tmp/fig9.pseq" "$tmp/fig9-t.pseq" > "$tmp/out" || fail "track fig9"
grep -q 'frames tracked from' "$tmp/out" || fail "summary: $(cat "$tmp/out")"
[ "$(cksum < "$tmp/fig9.pseq")" = "$sum_before" ] || fail "the input changed"
"$PSEQ" verify "$tmp/fig9-t.pseq" > /dev/null || fail "verify the output"
"$PSEQ" info "$tmp/fig9-t.pseq" > "$tmp/info" || fail "info"
grep -q 'tracking-uncertainty  *1 ' "$tmp/info" || fail "info lists no tracking-uncertainty record"
grep -q 'tracking uncertainty: 40 samples' "$tmp/info" || fail "info does not show the uncertainty"
"$py" - "$tmp/fig9-t.pseq" <<'PY' || fail "the Python package's view of the uncertainty"
import sys
import probeseq
c = probeseq.open(sys.argv[1])
u, t = c.tracking_uncertainty, c.tracking
assert len(u) == len(t) == 40, (len(u), len(t))
assert (u["frame"] == t["frame"]).all() and (u["time_us"] == t["time_us"]).all()
assert (u["position_cov"][:, [0, 3, 5]] >= 0).all() and (u["sightings"] >= 2).all()
PY
check fig9 "$tmp/fig9.pseq" "$tmp/fig9-t.pseq" 14 0.5

# The render error of volumes built from the estimated and from the true
# poses: `pseq fig9 --volume` renders the scene's objects lit by each and
# grades both against the ground truth (the scene's own radiance). Measured:
# 0.493 (estimated) against 0.399 (true), 60x30 pixels, 256 samples.
for v in fig9 fig9-t; do
    "$PSEQ" assemble -q --threads 2 --no-probes --size 128x64 "$tmp/$v.pseq" "$tmp/vol-$v.pseq" || fail "assemble $v"
    "$PSEQ" fig9 -q --volume "$tmp/vol-$v.pseq" --size 60x30 --samples 256 --threads 2 -o "$tmp/r-$v.png" > /dev/null ||
        fail "fig9 $v"
done
line=$("$py" "$top_srcdir/tests/track/render_diff.py" "$tmp/r-fig9-reprojected.exr" "$tmp/r-fig9-t-reprojected.exr" \
       "$tmp/r-fig9-truth.exr") || fail "comparing renders"
echo "fig9 render: $line"
t=$(value true_vs_truth "$line"); e=$(value est_vs_truth "$line")
below "$e" "$(awk -v t="$t" 'BEGIN { print 1.5 * t }')" || fail "render error $e with estimated poses, over 1.5 × $t (true poses)"

# 2. Four lamps around the path, no heading prior: position and orientation
# from the lamps' parallax alone. Measured: 5.4 mm, 0.53°.
"$PSEQ" capture simulate $sim --size 128 --scene "$top_srcdir/tests/track/lamps-scene.json" "$tmp/lamps.pseq" ||
    fail "simulate lamps"
"$PSEQ" track $ends "$tmp/lamps.pseq" "$tmp/lamps-t.pseq" > /dev/null || fail "track lamps"
check lamps "$tmp/lamps.pseq" "$tmp/lamps-t.pseq" 11 1.1

# Scale from the path's length alone: the world is then the first frame's rig
# frame placed at --start, which the simulator's first frame is (level,
# looking along the path). Measured: 7.3 mm, 0.48°.
"$PSEQ" track -q --length 0.7 --start 0,0,-0.35 "$tmp/lamps.pseq" "$tmp/lamps-l.pseq" || fail "track lamps --length"
check lamps-length "$tmp/lamps.pseq" "$tmp/lamps-l.pseq" 15 1.1

# The sphere's check of the scale (spec/tracking.md §5.1): printed, the
# poses those of the given scale. The mirror's parallax alone leaves the
# scale undetermined here (measured: ±2.9 m on 0.7 m, the fit at its bound).
"$PSEQ" track $ends --sphere-scale "$tmp/lamps.pseq" "$tmp/lamps-s.pseq" > "$tmp/out" || fail "track --sphere-scale"
cat "$tmp/out"
grep -q 'sphere check: the mirror.s parallax fits' "$tmp/out" || fail "--sphere-scale: $(cat "$tmp/out")"
line=$("$py" "$top_srcdir/tests/track/track_errors.py" "$tmp/lamps-t.pseq" "$tmp/lamps-s.pseq") || fail "comparing"
below "$(value pos_max_mm "$line")" 0.001 || fail "--sphere-scale changed the poses: $line"
"$PSEQ" track $ends --sphere-radius-mm 25 "$tmp/lamps.pseq" "$tmp/x.pseq" 2> /dev/null &&
    fail "--sphere-radius-mm without --sphere-scale accepted"

# 3. Refusals: one line, a non-zero exit, no output.
"$PSEQ" track "$tmp/fig9.pseq" "$tmp/x.pseq" 2> "$tmp/err" && fail "no scale accepted"
grep -q 'scale' "$tmp/err" || fail "no scale: $(cat "$tmp/err")"
"$PSEQ" track --sphere-scale "$tmp/fig9.pseq" "$tmp/x.pseq" 2> /dev/null && fail "the sphere alone taken as the scale"
"$PSEQ" track $ends "$tmp/fig9.pseq" "$tmp/fig9.pseq" 2> /dev/null && fail "OUT = IN accepted"
"$PSEQ" track $ends "$tmp/fig9.pseq" "$tmp/fig9-t.pseq" 2> /dev/null && fail "an existing OUT replaced without --force"
"$PSEQ" track $ends --start 0,0 "$tmp/fig9.pseq" "$tmp/x.pseq" 2> /dev/null && fail "a bad vector accepted"
"$PSEQ" track --start 0,0,0 --end 0,0,0 "$tmp/fig9.pseq" "$tmp/x.pseq" 2> "$tmp/err" && fail "equal end points accepted"
"$PSEQ" track $ends --threshold 1e9 "$tmp/fig9.pseq" "$tmp/x.pseq" 2> "$tmp/err" && fail "no landmarks accepted"
grep -q 'no landmark seen in two frames' "$tmp/err" || fail "no landmarks: $(cat "$tmp/err")"
[ -e "$tmp/x.pseq" ] && fail "a refused run left an output"
[ "$(cksum < "$tmp/fig9.pseq")" = "$sum_before" ] || fail "the input changed"
exit 0
