#!/bin/sh
# probeseq.env3d over a probe set (one call into pseq_environment3d_batch)
# equals, bit for bit, the C API's pseq_environment3d called once per point
# by tests/python/env3d-points; the set reads as a mapped ProbeSet; a bad
# record raises.
. "$top_srcdir/tests/python/common.sh"
$py "$here/lightfield.py" "$top_builddir/tests/python/env3d-points" || fail "lightfield"
finish
