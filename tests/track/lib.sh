# lib.sh — what the pseq track shell tests share (sourced): a temporary
# folder removed on exit, fail, the data folder, and the Python that has
# the probeseq package (tests/python/env.sh); value, below and pooled,
# the figures the tests read.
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
