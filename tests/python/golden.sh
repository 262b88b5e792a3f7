#!/bin/sh
# The golden corpus through the package: every file of tests/files/expected.txt
# read in full (open, then every record as its typed object) raises
# ProbeseqError with exactly the listed read code, and verify() reports the
# listed verify code; nothing crashes. Also a missing file and a directory.
. "$top_srcdir/tests/python/common.sh"
$py "$here/golden.py" "$files" || fail "golden corpus"
finish
