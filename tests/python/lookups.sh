#!/bin/sh
# Vectorised lookups from Python (one call into pseq_environment1d_batch)
# equal, bit for bit, the C API's pseq_environment1d called once per point
# by tests/python/env1d-points, in every mode, on float and half volumes.
. "$top_srcdir/tests/python/common.sh"
$py "$here/lookups.py" "$top_builddir/tests/python/env1d-points" || fail "lookups"
finish
