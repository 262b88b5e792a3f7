# lib.sh — what the pseq track shell tests share (sourced): a temporary
# folder removed on exit, fail, the data folder, and the Python that has
# the probeseq package (tests/python/env.sh); value, below, pooled,
# reported_within_2x, true_ends and track_errors, on the figures the tests
# read.
set -u
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
PSEQ_DATA_DIR="$top_srcdir/data"; export PSEQ_DATA_DIR
. "$top_srcdir/tests/python/env.sh"
py=${PYTHON3_SYSTEM:-/usr/bin/python3}
# value KEY LINE: KEY's value in a line of key=value figures (track_errors.py)
value() { echo "$2" | tr ' ' '\n' | sed -n "s/^$1=//p"; }
below() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a < b) }'; }
# pooled FILE: the lightfield error of sim-lookup's lines pooled as
# sqrt(mean of squares) over four points
pooled() { awk '{ s += $3 * $3; n++ } END { if (n != 4) exit 1; printf "%.4f", sqrt(s / n) }' "$1"; }
# reported_within_2x NAME LINE: the reported uncertainty of a track_errors.py
# line agrees with its errors within 2× either way (spec/tracking.md §4.6):
# real / reported, position and orientation.
reported_within_2x() {
    for pair in "$(value pos_rms_mm "$2") $(value reported_pos_mm "$2")" \
        "$(value rot_rms_deg "$2") $(value reported_rot_deg "$2")"; do
        set -- "$1" $pair
        r=$(awk -v a="$2" -v b="$3" 'BEGIN { print a / b }')
        echo "$1: real / reported $r"
        below 0.5 "$r" && below "$r" 2 || fail "$1: error $2 against reported $3: not within 2× (spec/tracking.md §4.6)"
    done
}
# true_ends FILE: "--start P --end Q", the first and last positions of
# FILE's own (the simulator's true) tracking, as pseq track takes them
true_ends() {
    "$py" - "$1" <<'PY'
import sys
import probeseq
t = probeseq.open(sys.argv[1]).tracking
print("--start %.6f,%.6f,%.6f --end %.6f,%.6f,%.6f" % (*t["position"][0], *t["position"][-1]))
PY
}
# track_errors NAME TRUTH ESTIMATE MAX_POS_MM MAX_ROT_DEG: ESTIMATE's poses
# against TRUTH's (track_errors.py, its figures in $line), RMS within the
# bounds, and the reported uncertainty within 2× of the errors.
track_errors() {
    line=$("$py" "$top_srcdir/tests/track/track_errors.py" "$2" "$3") || fail "$1: comparing"
    echo "$1: $line"
    below "$(value pos_rms_mm "$line")" "$4" || fail "$1: position error $(value pos_rms_mm "$line") mm RMS (at most $4)"
    below "$(value rot_rms_deg "$line")" "$5" || fail "$1: orientation error $(value rot_rms_deg "$line")° RMS (at most $5)"
    reported_within_2x "$1" "$line"
}
