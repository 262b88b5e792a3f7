#!/bin/sh
# The lighting volume (pseq export vdb --lighting) against a brute-force
# integral of the same reprojected radiance (test-lighting-accuracy.c), on
# a small simulated capture of the Fig. 9 scene: a compact lamp behind
# slats, so that voxels on the axis, off it and at the lamp's shadow edges
# each have their own answer; the extent of a symmetric default request;
# and the command's own report of the estimated error.
. "$top_srcdir/tests/cli/lib.sh"
accuracy="$top_builddir/tests/export/test-lighting-accuracy"
expect 0 "$PSEQ" capture simulate --size 192 --frames 30 --truth none --threads 2 s.pseq
expect 0 "$PSEQ" assemble s.pseq p.pseq
expect 0 "$accuracy" p.pseq
cat out
grep_out "^PASS"

expect 0 "$PSEQ" export vdb p.pseq -o light.vdb --lighting --voxel 0.1 --threads 2
grep_out "^light.vdb: [0-9]* voxels; estimated quadrature error of color [0-9.]*% at most"
expect 2 "$PSEQ" export vdb p.pseq -o probe.vdb --tolerance 0.01; grep_err "are for --lighting"
finish
