#!/bin/sh
# tests/assemble/cli.sh — pseq assemble from the command line: a good run
# (summary, verify, re-assembly in place, help), and bad input — no
# tracking, a camera without calibration, a missing raw frame, mismatched
# sizes, frames beyond the tracking — each a one-line error naming the file
# and the frame, exit status 1, no output, and an input left byte for byte
# as it was. Synthetic captures come from tests/assemble/make-synth.
set -u
: "${PSEQ:?}" "${top_builddir:?}"
MAKE_SYNTH="$top_builddir/tests/assemble/make-synth"
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
fail=0
say() { printf '%s\n' "$*"; }
bad() { say "FAIL: $*"; fail=1; }

# expect_error NAME 'message part' SYNTH_OPTIONS...
expect_error() {
    name=$1; want=$2; shift 2
    "$MAKE_SYNTH" "$tmp/$name.pseq" --size 32 --frames 3 "$@" || { bad "$name: make-synth failed"; return; }
    before=$(cksum < "$tmp/$name.pseq")
    # In place (no OUT): the input must survive unchanged.
    "$PSEQ" assemble "$tmp/$name.pseq" > "$tmp/$name.out" 2> "$tmp/$name.err"
    rc=$?
    [ "$rc" -eq 1 ] || bad "$name: exit status $rc, expected 1"
    [ "$(wc -l < "$tmp/$name.err")" -eq 1 ] || bad "$name: stderr is not one line: $(cat "$tmp/$name.err")"
    grep -q "^pseq assemble: $tmp/$name.pseq: .*$want" "$tmp/$name.err" ||
        bad "$name: stderr '$(cat "$tmp/$name.err")' lacks '$want'"
    [ "$(cksum < "$tmp/$name.pseq")" = "$before" ] || bad "$name: the input changed"
    [ ! -e "$tmp/$name.pseq.partial" ] || bad "$name: a .partial was left behind"
    # With OUT: nothing may appear.
    "$PSEQ" assemble "$tmp/$name.pseq" "$tmp/$name-out.pseq" 2> /dev/null
    [ ! -e "$tmp/$name-out.pseq" ] && [ ! -e "$tmp/$name-out.pseq.partial" ] || bad "$name: an output appeared"
    say "ok: $name: $(cat "$tmp/$name.err")"
}

expect_error no-tracking 'frame 0: the file has no tracking records' --no-tracking
expect_error no-calibration 'frame 0: the green camera (id 2) has no calibration for it' --no-calibration-for 2
expect_error missing-frame 'frame 1: no raw frame from the blue camera (id 3)' --skip-raw 3
expect_error mismatched-size 'frame 0: red camera: frames are 32x32, its calibration 34x34' --calibration-grow 2
expect_error beyond-tracking 'frame 2: no tracking for it: time' --frames 3 --tracking-frames 1

# A good run: summary on stdout, a clean file, probes and a volume, a PNG.
"$MAKE_SYNTH" "$tmp/good.pseq" --size 48 --frames 5 || exit 1
if "$PSEQ" assemble --png "$tmp/good.png" "$tmp/good.pseq" "$tmp/good-out.pseq" > "$tmp/good.out" 2> "$tmp/good.err"
then
    head -c 8 "$tmp/good.png" | od -An -c | grep -q 'P   N   G' || bad "good: no PNG preview"
    grep -q '5 probes, 5 volume slices, latlong' "$tmp/good.out" || bad "good: summary: $(cat "$tmp/good.out")"
    grep -q 'deviation from the axis: RMS' "$tmp/good.out" || bad "good: no axis report"
    "$PSEQ" verify -q "$tmp/good-out.pseq" || bad "good: pseq verify fails"
    "$PSEQ" info "$tmp/good-out.pseq" | grep -q 'volume  *1' || bad "good: no volume in pseq info"
else
    bad "good: exit status $?: $(cat "$tmp/good.err")"
fi
# OUT exists: refused without --force.
"$PSEQ" assemble "$tmp/good.pseq" "$tmp/good-out.pseq" 2> "$tmp/exists.err" && bad "exists: replaced OUT without --force"
grep -q 'exists' "$tmp/exists.err" || bad "exists: $(cat "$tmp/exists.err")"
# In place twice: the second replaces the first one's probes and volume.
cp "$tmp/good.pseq" "$tmp/twice.pseq"
"$PSEQ" assemble -q "$tmp/twice.pseq" && "$PSEQ" assemble -q --mapping octahedral "$tmp/twice.pseq" ||
    bad "twice: assembly failed"
"$PSEQ" info "$tmp/twice.pseq" > "$tmp/twice.info"
grep -q 'probe  *5 ' "$tmp/twice.info" || bad "twice: probes not replaced: $(grep probe "$tmp/twice.info")"
grep -q 'volume  *1 ' "$tmp/twice.info" || bad "twice: volumes not replaced"
# A poor 1D path is reported.
"$MAKE_SYNTH" "$tmp/wiggle.pseq" --size 32 --frames 6 --lateral 0.2 || exit 1
"$PSEQ" assemble "$tmp/wiggle.pseq" "$tmp/wiggle-out.pseq" > /dev/null 2> "$tmp/wiggle.err" || bad "wiggle: failed"
grep -q 'warning: .*far from a line' "$tmp/wiggle.err" || bad "wiggle: no warning: $(cat "$tmp/wiggle.err")"
# Usage errors exit 2; --help works.
"$PSEQ" assemble 2> /dev/null; [ $? -eq 2 ] || bad "no arguments: not exit status 2"
"$PSEQ" assemble --mapping cube "$tmp/good.pseq" 2> /dev/null; [ $? -eq 2 ] || bad "bad mapping: not exit status 2"
"$PSEQ" assemble --help | grep -q '^usage: pseq assemble' || bad "--help"
exit $fail
