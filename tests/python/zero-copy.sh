#!/bin/sh
# The probe volume is a read-only numpy view of the mapped file: opening it
# allocates nothing of its size (tracemalloc, and the resident set before
# its pages are read), its .base is the mmap, it cannot be made writable,
# and its values are the ones written.
. "$top_srcdir/tests/python/common.sh"
$py "$here/zero_copy.py" write big.pseq || exit 99
$py "$here/zero_copy.py" check big.pseq || fail "zero-copy volume"
finish
