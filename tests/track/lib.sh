# lib.sh — what the pseq track shell tests share (sourced): a temporary
# folder removed on exit, fail, the data folder, and the Python that has
# the probeseq package (tests/python/env.sh).
set -u
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
PSEQ_DATA_DIR="$top_srcdir/data"; export PSEQ_DATA_DIR
. "$top_srcdir/tests/python/env.sh"
py=${PYTHON3_SYSTEM:-/usr/bin/python3}
