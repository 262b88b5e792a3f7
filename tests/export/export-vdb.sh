#!/bin/sh
# CLI tests of pseq export vdb (issue 3), checked with vdb_print (OpenVDB)
# and Debian's pyopenvdb: grid names, classes, vector types, transforms,
# metadata and values against the fixture's closed form.
. "$top_srcdir/tests/cli/lib.sh"
fixture="$top_builddir/tests/export/make-fixture"
py="${PYTHON3_SYSTEM:-/usr/bin/python3}"
check="$top_srcdir/tests/export/check_vdb.py"
"$fixture" f.pseq --probes 6 --size 32x16 --volume --no-probes || exit 99

# the probe volume over (u, v, z)
expect 0 "$PSEQ" export vdb f.pseq -o probe.vdb
ls | grep -q 'tmp-' && fail "temporary files left behind"
run vdb_print -l -m probe.vdb
grep_out "Name: radiance"
grep_out "Type: Tree_vec3s_5_4_3"
grep_out "Dimensions of active voxels:   32 x 16 x 6"
grep_out "class: unknown"
grep_out "pseq:mapping: latlong"
grep_out "pseq:spacing_m: 0.01"
$py "$check" probe probe.vdb 32 16 6 0 0.01 1e-6 || fail "probe volume"
# cropped and resampled along the axis (the field is linear in z: exact)
expect 0 "$PSEQ" export vdb f.pseq -o fine.vdb --z 0.01:0.04 --spacing 0.0025
$py "$check" probe fine.vdb 32 16 13 0.01 0.0025 1e-6 || fail "resampled probe volume"
expect 0 "$PSEQ" export vdb f.pseq -o half.vdb --half
run vdb_print -l -m half.vdb; grep_out "is_saved_as_half_float: true"
$py "$check" probe half.vdb 32 16 6 0 0.01 1e-3 || fail "half probe volume"

# the world lighting volume, on the fixture whose light is the same at
# every position: grids, classes, transform, metadata and the closed-form
# SH coefficients and irradiance (check_vdb.py lighting)
"$fixture" c.pseq --probes 11 --spacing 0.05 --constant-z --volume --no-probes || exit 99
expect 0 "$PSEQ" export vdb c.pseq -o light.vdb --lighting --voxel 0.05 --radius 0.1 --threads 2
ls | grep -q 'tmp-' && fail "temporary files left behind"
run vdb_print -l -m light.vdb
for g in color sh_0 sh_4 sh_8; do grep_out "Name: $g\$"; done
grep_out "vector_type: invariant"
grep_out "pseq:lookup: reprojected environment1D"
$py "$check" lighting light.vdb 0.05 0.1 0.002 || fail "lighting volume"
# and on the fixture whose light grows along the path: on the axis, the
# light of the voxel's own position (to the viewpoint offset's 0.5%; one
# probe's shift along the path would be 2%)
"$fixture" g.pseq --probes 11 --spacing 0.05 --volume --no-probes || exit 99
expect 0 "$PSEQ" export vdb g.pseq -o grow.vdb --lighting --voxel 0.05 --radius 0.1 --threads 2
$py "$check" lighting-axis grow.vdb 0.01 || fail "lighting volume along the path"

# bad input
"$fixture" novol.pseq --probes 2 || exit 99
expect 1 "$PSEQ" export vdb novol.pseq -o x.vdb; expect_stderr_line "pseq export vdb: novol.pseq: holds no probe volume (run pseq assemble first)"
expect 1 "$PSEQ" export vdb f.pseq -o x.vdb --frames 900:; grep_err "keep no slice"
expect 2 "$PSEQ" export vdb f.pseq -o x.vdb --z 3:1; grep_err "is empty"
expect 2 "$PSEQ" export vdb f.pseq -o x.vdb --lighting --spacing 0.1; grep_err "are for the probe volume"
expect 1 "$PSEQ" export vdb f.pseq -o probe.vdb; grep_err "probe.vdb exists"
expect 0 "$PSEQ" export vdb f.pseq -o probe.vdb -f
expect 1 "$PSEQ" export vdb f.pseq -o /nonexistent-dir/x.vdb; grep_err "/nonexistent-dir/x.vdb"
[ "$(wc -l < err)" -eq 1 ] || fail "unwritable output: more than one line"
expect 0 "$PSEQ" export vdb --help; grep_out "usage: pseq export vdb"
ls x.* 2>/dev/null && fail "an output appeared after a failure"
finish
