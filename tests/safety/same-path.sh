#!/bin/sh
# same-path.sh — every command that reads an input and writes an output
# refuses an output that is its input (issue 12 item 2), however the two are
# spelled: the same string, ./X, a symbolic link, a hard link — and an
# output whose temporary OUT.partial is the input. Each refusal is one line
# with a non-zero exit (even with --force), and the input keeps its bytes.
. "$top_srcdir/tests/cli/lib.sh"
fixture="$top_builddir/tests/export/make-fixture"
"$fixture" vol.pseq --probes 4 --size 32x16 --volume || exit 99
"$top_builddir/tests/assemble/make-synth" raw.pseq --size 32 --frames 3 || exit 99

# refused IN CMD... : CMD (whose output is some spelling of IN) is refused
# with one line, exit non-zero, and IN unchanged.
refused() {
  in=$1; shift
  before=$(cksum < "$in")
  run "$@"
  [ "$status" -ne 0 ] || fail "'$*' exited 0"
  [ "$(wc -l < err)" -eq 1 ] || fail "'$*': stderr is not one line: $(cat err)"
  grep -q "the same file\|is the input" err || fail "'$*': stderr does not say why: $(cat err)"
  [ "$(cksum < "$in")" = "$before" ] || fail "'$*' changed its input $in"
}

# each IN: four spellings of the same file as the output
spellings() {
  rm -f link hard "link$2" "hard$2"
  ln -s "$1" "link$2"
  ln "$1" "hard$2"
  echo "$1 ./$1 link$2 hard$2"
}

for out in $(spellings vol.pseq .pseq); do
  refused vol.pseq "$PSEQ" recover --force vol.pseq "$out"
  refused vol.pseq "$PSEQ" convert -f vol.pseq "$out"
  refused vol.pseq "$PSEQ" calibrate sphere --force vol.pseq "$out"
  refused vol.pseq "$PSEQ" export vdb -f vol.pseq -o "$out"
  refused vol.pseq "$PSEQ" export exr -f vol.pseq --volume --z 0:0 -o "$out"
  refused vol.pseq "$PSEQ" capture record --force "$out" --from vol.pseq
  refused vol.pseq "$PSEQ" capture record --force "$out" --from - --calibration vol.pseq < /dev/null
done
for out in $(spellings raw.pseq .pseq); do
  refused raw.pseq "$PSEQ" assemble --force raw.pseq "$out"
  refused raw.pseq "$PSEQ" assemble --force raw.pseq raw2.pseq --png "$out"
  refused raw.pseq "$PSEQ" calibrate dark-flat --force --dark raw.pseq vol.pseq "$out"
done

# a numbered EXR output: one of its files is the input
cp vol.pseq probe.0101.exr
refused probe.0101.exr "$PSEQ" export exr -f probe.0101.exr --volume -o 'probe.%04d.exr'

# import: an image or the tracking file as OUT
cp vol.pseq img.exr
printf 'frame,time,x,y,z,qw,qx,qy,qz\n0,0,0,0,0,1,0,0,0\n' > track.csv
for out in $(spellings img.exr .exr); do
  refused img.exr "$PSEQ" import --force "$out" img.exr --mapping latlong
done
for out in $(spellings track.csv .csv); do
  refused track.csv "$PSEQ" import --force "$out" img.exr --mapping latlong --tracking track.csv
done

# render: the scene's light container (named like an output) and the scene file
cp vol.pseq light.exr
. "$top_srcdir/tests/safety/scene.sh"
write_scene scene.json light.exr 8x6 4
for out in $(spellings light.exr .exr); do
  refused light.exr "$PSEQ" render scene.json -o "$out"
done
cp scene.json scene.png
refused scene.png "$PSEQ" render scene.png -o scene.exr

# the figures: the volume or the scene as an output
cp vol.pseq fig.png
for out in $(spellings fig.png .png); do
  refused fig.png "$PSEQ" fig9 --volume fig.png -o "$out"
  refused fig.png "$PSEQ" fig7 --volume fig.png -o "$out"
done
cp "$top_srcdir/data/sim-scene.json" sim.json
for out in $(spellings sim.json .json); do
  refused sim.json "$PSEQ" capture simulate --force --scene sim.json "$out"
done

# recover X.partial X: X's temporary would be the input
cp vol.pseq kept.pseq.partial
refused kept.pseq.partial "$PSEQ" recover --force kept.pseq.partial kept.pseq
grep_err "kept.pseq.partial is the input"
[ -e kept.pseq ] && fail "recover wrote an output from its own temporary"

# and a different file still works
expect 0 "$PSEQ" recover vol.pseq other.pseq
finish
