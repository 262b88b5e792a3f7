#!/bin/sh
# CLI tests of pseq export exr (issue 3), checked with tools no one here
# wrote: exrheader, exrinfo (OpenEXR), iinfo, oiiotool and OpenImageIO's
# environment() lookups at known directions (Python), which prove the
# latlong orientation.
. "$top_srcdir/tests/cli/lib.sh"
fixture="$top_builddir/tests/export/make-fixture"
py="${PYTHON3_SYSTEM:-python3}"
check="$top_srcdir/tests/export/check_exr.py"
"$fixture" f.pseq --probes 4 --size 256x128 --volume --truth || exit 99

# numbered files: standard attributes and the probe's own
expect 0 "$PSEQ" export exr f.pseq -o 'probe.%04d.exr'
for k in 0100 0101 0102 0103; do [ -f probe.$k.exr ] || fail "probe.$k.exr missing"; done
ls | grep -q 'tmp-' && fail "temporary files left behind"
run exrheader probe.0102.exr
grep_out "envmap (type envmap): latitude-longitude map"
grep_out "compression (type compression): zip"
grep_out "pseq:frame (type int): 102"
grep_out "pseq:position (type v3d)"
grep_out "pseq:rigToWorld (type m33d)"
grep_out "worldToCamera (type m44f)"
grep_out "B, 16-bit floating-point"
$py "$check" attrs probe.0102.exr 0 102 || fail "attributes"
# pixels unchanged (half), and OpenImageIO's environment() sees the truth
# in every direction: within half a pixel's shift (OIIO reads EXR latlong
# pixel centres on the seam, 'oiio:sampleborder') of a smooth field
$py "$check" pixels probe.0102.exr 0 0.02 0.0005 || fail "pixels"
$py "$check" env probe.0102.exr 0 0.02 0.02 || fail "environment lookups"

# OpenEXR's own LatLongMap pixel centres (resampled): tighter still
expect 0 "$PSEQ" export exr f.pseq -o border.exr --frames 102 --sample-border
$py "$check" env border.exr 0 0.02 0.008 || fail "environment lookups with --sample-border"

# angular (Debevec) and mirror-ball images, checked by their own formulas
expect 0 "$PSEQ" export exr f.pseq -o angular.exr --frames 101 --mapping angular --size 128x128
run exrheader angular.exr; grep_out 'pseq:mapping (type string): "angular"'
grep -q "envmap" out && fail "an angular map must not carry envmap"
$py "$check" disc angular.exr angular 0.01 0.97 0.005 || fail "angular pixels"
expect 0 "$PSEQ" export exr f.pseq -o ball.exr --frames 101 --mapping mirror-ball
$py "$check" disc ball.exr mirror-ball 0.01 0.9 0.005 || fail "mirror-ball pixels"

# one multi-part file, float, another compression
expect 0 "$PSEQ" export exr f.pseq -o all.exr --multipart --float --compression piz
run exrinfo all.exr
grep_out "part 4: frame-103"
grep_out "compression: 'piz'"
grep_out "'R': float"
run iinfo all.exr; grep_out "4 subimages"
$py "$check" attrs all.exr 3 103 || fail "multipart attributes"
$py "$check" pixels all.exr 3 0.03 0.0005 || fail "multipart pixels (half probes as float)"

# the same probes converted by oiiotool from a float TIFF agree with ours
expect 0 "$PSEQ" export exr f.pseq -o one.exr --frames 101 --float --compression none
oiiotool one.exr -o one.tif >/dev/null 2>&1 || fail "oiiotool could not read our EXR"
oiiotool one.tif -d float -o back.exr >/dev/null 2>&1
run idiff -fail 0 one.exr back.exr; [ "$status" -eq 0 ] || fail "idiff: $(cat out)"

# selection
expect 0 "$PSEQ" export exr f.pseq -o 'sel.####.exr' --frames 101:102
[ -f sel.0101.exr ] && [ -f sel.0102.exr ] && [ ! -f sel.0100.exr ] || fail "--frames 101:102 chose the wrong probes"
expect 0 "$PSEQ" export exr f.pseq -o 'z.%d.exr' --z 0.015:
[ -f z.102.exr ] && [ -f z.103.exr ] && [ ! -f z.101.exr ] || fail "--z 0.015: chose the wrong probes"
expect 0 "$PSEQ" export exr f.pseq -o 'set.%d.exr' --frames 100,102:103
[ -f set.100.exr ] && [ ! -e set.101.exr ] && [ -f set.102.exr ] && [ -f set.103.exr ] || fail "--frames 100,102:103 chose the wrong probes"
expect 0 "$PSEQ" export exr f.pseq -o set.exr --multipart --frames 103,101
run exrinfo set.exr; grep_out " part 2: frame-103"; grep -q " part 3" out && fail "set.exr: more than two parts"
expect 0 "$PSEQ" export exr f.pseq -o 'truth.%d.exr' --ground-truth --float
$py "$check" pixels truth.101.exr 0 0.01 0.000001 || fail "ground-truth pixels"
expect 0 "$PSEQ" export exr f.pseq -o 'slice.%d.exr' --volume --frames 100
run exrheader slice.100.exr; grep_out "pseq:frame (type int): 100"

# an imported and assembled file holds two RGB probes of each frame: the
# assembled one (world directions, rigToWorld the identity) is written, with
# a note, and --unassembled writes the imported one (issue 11 §4)
for i in 0 1 2 3; do cp "$top_srcdir/tests/capture-io/data/studio-256x128.exr" "ll_000$i.exr"; done
{
    echo "frame,time,x,y,z,qw,qx,qy,qz"
    for i in 0 1 2 3 4 5; do echo "$i,0.$i,0.$i,0,0,0.70710678,0,0.70710678,0"; done
} > track.csv
expect 0 "$PSEQ" import imported.pseq 'll_%04d.exr' --mapping latlong --tracking track.csv
expect 0 "$PSEQ" assemble imported.pseq assembled.pseq
expect 0 "$PSEQ" export exr assembled.pseq -o 'as.%04d.exr' --frames 2 --camera rgb
grep_out "wrote the assembled probe of 1 frame that also has an imported or recorded probe; --unassembled"
expect 0 "$PSEQ" export exr assembled.pseq -o 'im.%04d.exr' --frames 2 --camera rgb --unassembled
expect 0 "$PSEQ" export exr assembled.pseq -o 'all.%04d.exr' --camera rgb
[ "$(ls all.*.exr | wc -l)" -eq 4 ] || fail "one file per frame expected: $(ls all.*.exr)"
rig() { $py -c "import OpenImageIO as o, sys; print(' '.join('%.3f' % abs(x) for x in o.ImageInput.open(sys.argv[1]).spec().getattribute('pseq:rigToWorld')))" "$1"; }
[ "$(rig as.0002.exr)" = "1.000 0.000 0.000 0.000 1.000 0.000 0.000 0.000 1.000" ] || fail "as.0002.exr is not the assembled probe: $(rig as.0002.exr)"
[ "$(rig im.0002.exr)" = "0.000 0.000 1.000 0.000 1.000 0.000 1.000 0.000 0.000" ] || fail "im.0002.exr is not the imported probe: $(rig im.0002.exr)"

# bad input: one line naming the problem, nothing written
expect 2 "$PSEQ" export exr f.pseq -o x.exr --mapping cubic; grep_err "unknown mapping 'cubic'"
expect 2 "$PSEQ" export exr f.pseq -o x.exr --frames 5:2; grep_err "the range 5:2 is empty"
expect 2 "$PSEQ" export exr f.pseq -o x.exr --frames 100,,102; grep_err "is not a range of frames"
expect 1 "$PSEQ" export exr f.pseq -o x.exr --frames 900:; expect_stderr_line "pseq export exr: f.pseq: no probe matches the chosen frames, positions and camera"
expect 2 "$PSEQ" export exr f.pseq -o many.exr; grep_err "need a pattern with one frame-number slot"
expect 2 "$PSEQ" export exr f.pseq -o 'bad.%s.exr' --frames 100; grep_err "not a usable output pattern"
expect 1 "$PSEQ" export exr f.pseq -o /nonexistent-dir/p.exr --frames 100; grep_err "/nonexistent-dir/p.exr"
[ "$(wc -l < err)" -eq 1 ] || fail "unwritable output: more than one line"
expect 1 "$PSEQ" export exr f.pseq -o 'probe.%04d.exr'; grep_err "probe.0100.exr: exists"
expect 0 "$PSEQ" export exr f.pseq -o 'probe.%04d.exr' --force
expect 1 "$PSEQ" export exr missing.pseq -o x.exr; expect_stderr_line "pseq export exr: missing.pseq: No such file or directory"
"$fixture" novol.pseq --probes 2 || exit 99
expect 1 "$PSEQ" export exr novol.pseq -o 'x.%d.exr' --volume; expect_stderr_line "pseq export exr: novol.pseq: holds no probe volume"
expect 2 "$PSEQ" export pdf f.pseq; grep_err "unknown format 'pdf'"
expect 0 "$PSEQ" export exr --help; grep_out "usage: pseq export exr"
ls x.* 2>/dev/null && fail "an output appeared after a failure"
finish
