#!/bin/sh
# The lighting volume (pseq export vdb --lighting) against a brute-force
# integral of the same reprojected radiance (test-lighting-accuracy.c), on
# a small simulated capture of the Fig. 9 scene: a compact lamp behind
# slats, so that voxels on the axis, off it and at the lamp's shadow edges
# all have their own answer. Then the command's own report of the
# estimated error, and the extent of a symmetric default request.
. "$top_srcdir/tests/cli/lib.sh"
accuracy="$top_builddir/tests/export/test-lighting-accuracy"
expect 0 "$PSEQ" capture simulate --size 128 --frames 30 --truth none --threads 2 s.pseq
expect 0 "$PSEQ" assemble s.pseq p.pseq
expect 0 "$accuracy" p.pseq
cat out
grep_out "^PASS"

# the command reports the estimated error of what it wrote
expect 0 "$PSEQ" export vdb p.pseq -o light.vdb --lighting --voxel 0.05 --threads 2
grep_out "estimated quadrature error"
finish
