# common.sh — sourced by the Python package's tests: the CLI tests' helpers
# (a temporary folder, fail/expect/finish), Debian's python3, and the paths
# that make `import probeseq` use the source tree's package over the build
# tree's libraries.
. "$top_srcdir/tests/cli/lib.sh"
py="${PYTHON3_SYSTEM:-/usr/bin/python3}"
here="$top_srcdir/tests/python"
. "$top_srcdir/tests/python/env.sh"
