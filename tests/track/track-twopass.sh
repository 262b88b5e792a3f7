#!/bin/sh
# pseq track on a two-pass serpentine (issue 18; spec/simulator.md §3.1:
# --passes 2 --pass-spacing-mm 100 --serpentine) of the four lamps scene,
# the true first and last positions as the known points. The rig's half
# turn at the pass change moves every lamp across the image, so the
# association (§3) starts new landmarks there and, after the merge (§3.2),
# at most one landmark is seen both before and after it: the sightings do
# not tie the two passes together. pseq track must say so (§4.7) — a
# non-zero exit, one line naming the session and the frame, no output —
# instead of writing poses 410 mm RMS wrong with a reported 1.2 mm (what it
# did before the check). A single pass of the same scene still tracks
# (tests/track/track.sh, track-freeform.sh).
. "$top_srcdir/tests/track/lib.sh"
if ! grep -q '^#define HAVE_CERES 1' "$top_builddir/config.h"; then
    echo "pseq track: built without Ceres Solver (tests/track/track.sh tests the refusal)"
    exit 77
fi
scene="$top_srcdir/tests/track/lamps-scene.json"

"$PSEQ" capture simulate "$tmp/s.pseq" --scene "$scene" --frames 40 --passes 2 --pass-spacing-mm 100 --serpentine \
    --size 128 --supersample 1 --truth-size 16x8 --threads 2 -q || fail "simulate"
ends=$("$py" - "$tmp/s.pseq" <<'PY'
import sys
import probeseq
t = probeseq.open(sys.argv[1]).tracking
print("--start %.6f,%.6f,%.6f --end %.6f,%.6f,%.6f" % (*t["position"][0], *t["position"][-1]))
PY
) || fail "reading the true end points"
cp "$tmp/s.pseq" "$tmp/before.pseq"
if "$PSEQ" track -q $ends "$tmp/s.pseq" "$tmp/t.pseq" 2> "$tmp/err"; then
    fail "pseq track tracked a two-pass session whose passes no landmark ties together"
fi
cat "$tmp/err"
[ "$(wc -l < "$tmp/err")" -eq 1 ] || fail "not one line of error"
grep -q "s.pseq: .* seen both up to frame 19 and after it" "$tmp/err" || fail "the error does not name the pass change (frame 19)"
[ ! -e "$tmp/t.pseq" ] && [ ! -e "$tmp/t.pseq.partial" ] || fail "an output was written"
cmp -s "$tmp/s.pseq" "$tmp/before.pseq" || fail "the input was modified"
exit 0
