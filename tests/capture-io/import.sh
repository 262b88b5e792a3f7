#!/bin/sh
# import.sh — `pseq import` from the command line: a real HDR latlong
# (tests/capture-io/data, from ../shared/data/hdri/studio.exr) as printf and
# glob sequences with tracking at another rate, a mirror ball with its view,
# and bad input: each a one-line error naming the file and the frame or line,
# exit status 1 (2 for usage), and no output left behind.
set -u
: "${PSEQ:?}" "${top_srcdir:?}"
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
export PSEQ_QUIET=1
fail=0
hdr="$top_srcdir/tests/capture-io/data/studio-256x128.exr"
for i in 0 1 2 3; do cp "$hdr" "$tmp/ll_000$i.exr"; done
# Tracking at 10 Hz over 0..0.5 s; the images come at 25 fps.
{
    echo "frame,time,x,y,z,qw,qx,qy,qz"
    for i in 0 1 2 3 4 5; do echo "$i,0.$i,0.$i,0,0,1,0,0,0"; done
} > "$tmp/track.csv"

# expect NAME STATUS WANT-STDERR: the last command's status and stderr (tmp paths made relative).
expect() {
    if [ "$status" -ne "$2" ]; then echo "$1: exit status $status, expected $2"; fail=1; fi
    got=$(sed "s|$tmp/||g" "$tmp/err")
    if [ "$got" != "$3" ]; then printf '%s: stderr\n  %s\nexpected\n  %s\n' "$1" "$got" "$3"; fail=1; fi
    if [ "$2" -ne 0 ] && { [ -e "$tmp/out.pseq" ] || [ -e "$tmp/out.pseq.partial" ]; }; then
        echo "$1: output left behind"; fail=1
    fi
}
imp() {
    "$PSEQ" import "$tmp/out.pseq" "$@" > "$tmp/stdout" 2> "$tmp/err"
    status=$?
}

# 1. printf sequence with tracking: four probes, poses at 0.00, 0.04, 0.08, 0.12 s.
imp "$tmp/ll_%04d.exr" --mapping latlong --tracking "$tmp/track.csv"
expect printf 0 ""
[ "$(sed "s|$tmp/||g" "$tmp/stdout")" = "out.pseq: 4 latlong probes (frames 0..3), poses from tracking" ] ||
    { echo "printf: summary: $(cat "$tmp/stdout")"; fail=1; }
"$PSEQ" verify "$tmp/out.pseq" > /dev/null || { echo "printf: verify failed"; fail=1; }
"$PSEQ" info "$tmp/out.pseq" | grep -q 'probes: 4 latlong 256x128 half' || { echo "printf: info"; "$PSEQ" info "$tmp/out.pseq"; fail=1; }
"$PSEQ" info --json "$tmp/out.pseq" > /dev/null || fail=1
rm -f "$tmp/out.pseq"

# 2. glob, numbered from 10, float pixels, at 10 fps starting at 0.1 s.
imp "$tmp/ll_*.exr" --mapping latlong --tracking "$tmp/track.csv" --first 10 --fps 10 --start-time 0.1 --pixel float
expect glob 0 ""
"$PSEQ" info "$tmp/out.pseq" | grep -q 'probes: 4 latlong 256x128 float' || { echo "glob: info"; fail=1; }
rm -f "$tmp/out.pseq"

# 3. A mirror ball with its view: calibration and camera records.
oiiotool "$hdr" --resize 96x48 --crop 48x48+24+0 --origin +0+0 --fullpixels -o "$tmp/ball_0000.exr" 2> /dev/null
imp "$tmp/ball_%04d.exr" --mapping mirror-ball --view perspective --distance 0.5 --sphere-radius 0.04 \
    --center 24,24 --radius 22 --rim-exclude 0.05
expect mirror-ball 0 ""
"$PSEQ" info "$tmp/out.pseq" > "$tmp/info"
grep -q 'sphere (24.00, 24.00) r 22.00 px, 0.0400 m, perspective' "$tmp/info" || { echo "mirror-ball: calibration"; cat "$tmp/info"; fail=1; }
grep -q 'probes: 1 sphere-view 48x48 half' "$tmp/info" || { echo "mirror-ball: probe"; fail=1; }
# The summary says what was stored, not only what was read.
[ "$(sed "s|$tmp/||g" "$tmp/stdout")" = "out.pseq: 1 mirror-ball images stored as sphere-view probes of camera 0 (frames 0..0)" ] ||
    { echo "mirror-ball: summary: $(cat "$tmp/stdout")"; fail=1; }
# Resampled out of camera 0's image, a probe is no longer that camera's
# (spec/format.md §6.7): converted or exported into latlong it names no
# camera, so `--camera rgb` picks it; as it is, it stays camera 0's.
"$PSEQ" export exr "$tmp/out.pseq" -o "$tmp/x.exr" --camera rgb 2> /dev/null &&
    { echo "mirror-ball: export --camera rgb chose camera 0's own view"; fail=1; }
"$PSEQ" convert "$tmp/out.pseq" "$tmp/ll.pseq" --mapping latlong > /dev/null || { echo "mirror-ball: convert"; fail=1; }
"$PSEQ" verify "$tmp/ll.pseq" > /dev/null || { echo "mirror-ball: converted file does not verify"; fail=1; }
"$PSEQ" export exr "$tmp/ll.pseq" -o "$tmp/rgb.exr" --camera rgb 2> /dev/null && [ -f "$tmp/rgb.exr" ] ||
    { echo "mirror-ball: export --camera rgb did not pick the converted probe"; fail=1; }
"$PSEQ" export exr "$tmp/out.pseq" -o "$tmp/ll.exr" --camera 0 --mapping latlong 2> /dev/null || fail=1
"$PSEQ" export exr "$tmp/out.pseq" -o "$tmp/own.exr" --camera 0 2> /dev/null || fail=1
exrheader "$tmp/ll.exr" | grep -q 'pseq:camera' && { echo "mirror-ball: latlong export names camera 0"; fail=1; }
exrheader "$tmp/own.exr" | grep -q 'pseq:camera (type int): 0' || { echo "mirror-ball: own view lost its camera"; fail=1; }
rm -f "$tmp/out.pseq" "$tmp/ll.pseq" "$tmp/rgb.exr" "$tmp/ll.exr" "$tmp/own.exr"

# 4. Bad images.
oiiotool "$hdr" --resize 128x64 -o "$tmp/ll_0002.exr" 2> /dev/null
imp "$tmp/ll_%04d.exr" --mapping latlong
expect wrong-size 1 "pseq import: ll_0002.exr: frame 2: wrong size 128x64; the sequence's images are 256x128 (ll_0000.exr); nothing written to out.pseq"
cp "$hdr" "$tmp/ll_0002.exr"
imp "$tmp/ball_0000.exr" --mapping latlong
expect not-latlong 1 "pseq import: ball_0000.exr: wrong size for a latlong image: 48x48 (width must be twice the height); nothing written to out.pseq"
imp "$tmp/ball_0000.exr" --mapping mirror-ball --center 30,24 --radius 22
expect ball-outside 1 "pseq import: ball_0000.exr: the sphere (centre 30,24, radius 22 px) does not lie inside the 48x48 image; nothing written to out.pseq"
echo "not an image" > "$tmp/junk_0000.exr"
imp "$tmp/junk_%04d.exr" --mapping latlong
[ $status -eq 1 ] && grep -q "^pseq import: .*junk_0000.exr" "$tmp/err" && [ ! -e "$tmp/out.pseq" ] ||
    { echo "junk image: exit $status: $(cat "$tmp/err")"; fail=1; }
imp "$tmp/none_%04d.exr" --mapping latlong
expect no-images 1 "pseq import: none_%04d.exr: no image numbered 0 to 99999"
imp "$tmp/none_*.exr" --mapping angular
expect no-glob 1 "pseq import: none_*.exr: no file matches"

# 5. Bad tracking: garbage, missing columns, gaps, time going back, images beyond it.
csv() { { echo "frame,time,x,y,z,qw,qx,qy,qz"; cat; } > "$tmp/bad.csv"; }
printf '0,0,0,0,0,1,0,0,0\n1,0.1,0,zz,0,1,0,0,0\n' | csv
imp "$tmp/ll_%04d.exr" --mapping latlong --tracking "$tmp/bad.csv"
expect csv-garbage 1 "pseq import: bad.csv:3: column y: 'zz' is not a number"
printf '0,0,0,0,0,1,0,0\n' | csv
imp "$tmp/ll_%04d.exr" --mapping latlong --tracking "$tmp/bad.csv"
expect csv-columns 1 "pseq import: bad.csv:2: 8 columns, expected 9"
printf 'frame,time,x,y\n0,0,0,0\n' > "$tmp/bad.csv"
imp "$tmp/ll_%04d.exr" --mapping latlong --tracking "$tmp/bad.csv"
expect csv-header 1 "pseq import: bad.csv:1: the header must be frame,time,x,y,z,qw,qx,qy,qz[,quality] (found 4 columns)"
printf '0,0,0,0,0,1,0,0,0\n1,0.1,0,0,0,1,0,0,0\n2,0.2,0,0,0,1,0,0,0\n5,0.5,0,0,0,1,0,0,0\n6,0.6,0,0,0,1,0,0,0\n' | csv
imp "$tmp/ll_%04d.exr" --mapping latlong --tracking "$tmp/bad.csv"
expect csv-gap 1 "pseq import: bad.csv:5: tracking gap: frame 5 at 0.500000 s follows frame 2 at 0.200000 s (steps of up to 1 frame and 0.250000 s are not gaps)"
imp "$tmp/ll_%04d.exr" --mapping latlong --tracking "$tmp/bad.csv" --allow-gaps --fps 10 --start-time 0.1
expect in-gap 1 "pseq import: ll_0002.exr: frame 2 at 0.300000 s: no pose: time 0.300000 s lies in a tracking gap between frame 2 at 0.200000 s and frame 5 at 0.500000 s; nothing written to out.pseq"
printf '0,0,0,0,0,1,0,0,0\n1,0.1,0,0,0,1,0,0,0\n2,0.05,0,0,0,1,0,0,0\n' | csv
imp "$tmp/ll_%04d.exr" --mapping latlong --tracking "$tmp/bad.csv"
expect csv-time 1 "pseq import: bad.csv:4: time 0.050000 s of frame 2 is not after 0.100000 s (line 3): time must increase"
# issue 12 item 5: each value finite, but the step between them overflows,
# so interpolated poses would be -inf
printf '0,0,1e308,0,0,1,0,0,0\n1,0.1,-1e308,0,0,1,0,0,0\n' | csv
imp "$tmp/ll_%04d.exr" --mapping latlong --tracking "$tmp/bad.csv"
expect csv-overflow 1 "pseq import: bad.csv:3: column x: -1e+308 is too far from 1e+308 (line 2) to interpolate between them"
imp "$tmp/ll_%04d.exr" --mapping latlong --tracking "$tmp/track.csv" --fps 5
expect beyond-tracking 1 "pseq import: ll_0003.exr: frame 3 at 0.600000 s: no pose: time 0.600000 s is after the tracked range (last sample: frame 5 at 0.500000 s); nothing written to out.pseq"

# 6. Nothing is lost: an existing output stays; usage errors.
cp "$hdr" "$tmp/out.pseq"
"$PSEQ" import "$tmp/out.pseq" "$tmp/ll_%04d.exr" --mapping latlong > /dev/null 2> "$tmp/err"
status=$?
[ $status -eq 1 ] && cmp -s "$hdr" "$tmp/out.pseq" && grep -q 'exists (not overwriting it)' "$tmp/err" ||
    { echo "exists: $status $(cat "$tmp/err")"; fail=1; }
rm -f "$tmp/out.pseq"
imp "$tmp/ll_%04d.exr"
expect no-mapping 2 "pseq import: --mapping is needed (latlong, angular or mirror-ball)
try 'pseq import --help'"
imp "$tmp/ll_%d_%d.exr" --mapping latlong
expect bad-pattern 1 "pseq import: ll_%d_%d.exr: a sequence pattern takes one %d conversion (e.g. %04d), and %% for a percent sign"
imp "$tmp/ball_0000.exr" --mapping mirror-ball --view perspective
expect no-distance 2 "pseq import: --view perspective needs --distance, larger than the sphere's radius (0.05 m)
try 'pseq import --help'"
"$PSEQ" import --help | grep -q 'SLERP' || { echo "help"; fail=1; }

# 8. An 8-bit sRGB PNG (issue 12): one warning that it is low dynamic range,
# and its code 128 stored as linear radiance, the sRGB curve computed here.
py="${PYTHON3_SYSTEM:-/usr/bin/python3}"
"$py" -c "
import OpenImageIO as oiio, numpy as np
o = oiio.ImageOutput.create('$tmp/ldr.png'); o.open('$tmp/ldr.png', oiio.ImageSpec(64, 32, 3, 'uint8'))
o.write_image(np.full((32, 64, 3), 128, dtype=np.uint8)); o.close()" || exit 99
imp "$tmp/ldr.png" --mapping latlong
expect png-ldr 0 "pseq import: warning: ldr.png: 8-bit integer pixels: low dynamic range, highlights clipped at the top code, sRGB decoded to linear; a light probe wants an HDR image (EXR, .hdr)"
"$PSEQ" export exr "$tmp/out.pseq" -o "$tmp/ldr.exr" --float 2> /dev/null || { echo "png-ldr: export failed"; fail=1; }
"$py" -c "
import OpenImageIO as oiio
v = oiio.ImageBuf('$tmp/ldr.exr').getpixel(5, 5)[0]
want = ((128 / 255 + 0.055) / 1.055) ** 2.4
exit(0 if abs(v - want) < 1e-3 else 1)" || { echo "png-ldr: 128 is not sRGB-decoded"; fail=1; }
rm -f "$tmp/out.pseq"
exit $fail
