#!/bin/sh
# numpy → container → numpy through the package's writer, read back by the
# package and checked by the C tools (pseq verify, pseq info --json); an
# existing output is refused, and a write that fails half way leaves nothing.
. "$top_srcdir/tests/python/common.sh"
$py "$here/roundtrip.py" write rt.pseq || fail "writing"
expect 0 "$PSEQ" verify rt.pseq
"$PSEQ" info --json rt.pseq > rt.json || fail "pseq info"
$py "$here/roundtrip.py" check rt.pseq rt.json || fail "reading back"
ls | grep -q partial && fail "a .partial file was left behind"
finish
