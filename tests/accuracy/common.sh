# common.sh — what the accuracy tests' scripts share (sourced): the
# environment `make check` sets, the fixture generator, a scratch folder
# removed on exit, and the failure flag each test ends with.
set -u
: "${PSEQ:?}" "${top_srcdir:?}" "${top_builddir:?}"
FIXTURE="$top_builddir/tests/accuracy/mirror-fixture"
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
export PSEQ_QUIET=1
fail=0
