#!/bin/sh
# pseq capture simulate: a small run gives a clean container with the
# records spec/simulator.md lists; the same seed gives the same records
# whatever the threads; bad input gets one line naming the problem, a
# non-zero exit, and no output file.
set -u
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
PSEQ_DATA_DIR="$top_srcdir/data"; export PSEQ_DATA_DIR
small="--size 32 --frames 3 --supersample 1 --truth-size 32x16 -q"

"$PSEQ" capture simulate --help | grep -q 'usage: pseq capture simulate' || fail "--help"
"$PSEQ" capture --help | grep -q 'simulate' || fail "capture --help lists simulate"

"$PSEQ" capture simulate $small --threads 1 --truth both --stacks "$tmp/a.pseq" || fail "simulate exited $?"
"$PSEQ" verify "$tmp/a.pseq" > /dev/null || fail "verify"
"$PSEQ" info "$tmp/a.pseq" > "$tmp/info" || fail "info"
for want in 'raw-frame  *9 ' 'calibration  *3 ' 'camera  *3 ' 'exposure-stack  *9 ' 'tracking  *3 ' \
            'probe  *12 ' 'provenance  *1 ' 'ground truth: 12 records'; do
    grep -q "$want" "$tmp/info" || fail "info lacks '$want'"
done

# The same seed on 2 threads: the same records (the provenance names the
# command, so it may differ; nothing else).
"$PSEQ" capture simulate $small --threads 2 --truth both --stacks "$tmp/b.pseq" || fail "simulate on 2 threads"
records() { "$PYTHON3_SYSTEM" "$top_srcdir/tests/capture/records.py" "$@"; }
records "$tmp/a.pseq" > "$tmp/a.rec" && records "$tmp/b.pseq" > "$tmp/b.rec" || fail "listing records"
[ "$(wc -l < "$tmp/a.rec")" = $((1 + 3 + 3 + 3 * (1 + 3 + 3 + 4))) ] || fail "record count"
cmp -s "$tmp/a.rec" "$tmp/b.rec" || fail "records differ between 1 and 2 threads"

# A different seed: different raw frames (kind 4).
"$PSEQ" capture simulate $small --seed 7 "$tmp/c.pseq" || fail "seed 7"
records "$tmp/a.pseq" 4 > "$tmp/a.raw" && records "$tmp/c.pseq" 4 > "$tmp/c.raw" || fail "listing raw frames"
cmp -s "$tmp/a.raw" "$tmp/c.raw" && fail "seed 7 gave the same raw frames"

# --stream: the raw frames as the camera hosts' stream; recorded, they are the
# same records as the simulator writes itself (uncompressed, to compare
# payloads). The side file gets the rest: calibration, tracking, truth.
raw="--size 32 --frames 3 --supersample 1 -q --no-compress"
"$PSEQ" capture simulate $raw --stream "$tmp/side.pseq" > "$tmp/stream.bin" || fail "--stream exited $?"
"$PSEQ" capture record "$tmp/rec.pseq" --from "$tmp/stream.bin" --calibration "$tmp/side.pseq" --no-compress \
    > /dev/null 2>&1 || fail "recording the stream"
"$PSEQ" capture simulate $raw "$tmp/direct.pseq" || fail "simulate --no-compress"
records "$tmp/rec.pseq" 4 > "$tmp/rec.raw" && records "$tmp/direct.pseq" 4 > "$tmp/direct.raw" || fail "listing"
[ "$(wc -l < "$tmp/rec.raw")" = 9 ] || fail "recorded $(wc -l < "$tmp/rec.raw") raw frames, wanted 9"
cmp -s "$tmp/rec.raw" "$tmp/direct.raw" || fail "streamed raw frames differ from the simulator's own"
records "$tmp/side.pseq" 4 | grep -q . && fail "the side file holds raw frames"
records "$tmp/side.pseq" 3 | wc -l | grep -q '^3$' || fail "the side file lacks the calibration"
# Through a pipe, paced at the capture's 25.9 fps: 3 frames take at least 2 frame times.
t0=$(date +%s%N)
"$PSEQ" capture simulate $raw --stream --pace | "$PSEQ" capture record "$tmp/piped.pseq" > /dev/null 2>&1 || fail "pipe"
t1=$(date +%s%N)
[ $(( (t1 - t0) / 1000000 )) -ge 77 ] || fail "--pace: 3 frames in $(( (t1 - t0) / 1000000 )) ms"
"$PSEQ" verify "$tmp/piped.pseq" > /dev/null || fail "verify the piped recording"

# Bad input: one line, exit status, no output left.
expect() { # status, pattern, output, command...
    st=$1; pat=$2; out=$3; shift 3
    "$@" > "$tmp/o" 2> "$tmp/e"; got=$?
    [ "$got" = "$st" ] || fail "$* exited $got, wanted $st"
    [ "$(grep -c '^pseq' "$tmp/e")" = 1 ] || fail "$*: stderr '$(cat "$tmp/e")'"
    grep -q "^pseq capture simulate: .*$pat" "$tmp/e" || fail "$*: stderr '$(head -n 1 "$tmp/e")'"
    [ -e "$out" ] && fail "$*: left $out"
    [ -e "$out.partial" ] && fail "$*: left $out.partial"
    return 0
}
expect 2 "unknown option '--bogus'" "$tmp/x.pseq" "$PSEQ" capture simulate --bogus "$tmp/x.pseq"
expect 2 "--frames: 'abc' is not a whole number" "$tmp/x.pseq" "$PSEQ" capture simulate --frames abc "$tmp/x.pseq"
expect 2 "--supersample: '0' is not a whole number from 1 to 16" "$tmp/x.pseq" "$PSEQ" capture simulate --supersample 0 "$tmp/x.pseq"
expect 2 "--view: 'fisheye'" "$tmp/x.pseq" "$PSEQ" capture simulate --view fisheye "$tmp/x.pseq"
expect 2 "no OUT file given" "$tmp/x.pseq" "$PSEQ" capture simulate --frames 2
expect 2 "--pace goes with --stream" "$tmp/x.pseq" "$PSEQ" capture simulate --pace "$tmp/x.pseq"
expect 2 "at most .* frames per second" "$tmp/x.pseq" "$PSEQ" capture simulate $small --fps 500 "$tmp/x.pseq"
expect 1 "$tmp/none.json: No such file" "$tmp/x.pseq" "$PSEQ" capture simulate --scene "$tmp/none.json" "$tmp/x.pseq"
cat > "$tmp/noexr.json" <<'J'
{"probeseq_scene": 1, "environment": {"file": "missing.exr"}, "path": {"start": [0,0,0], "end": [0,0,1]}}
J
expect 1 "$tmp/noexr.json: environment.file: $tmp/missing.exr" "$tmp/x.pseq" "$PSEQ" capture simulate --scene "$tmp/noexr.json" "$tmp/x.pseq"
echo '{"probeseq_scene": 1, "environment": {"color": [1,1,1]}, "path": {"start": [0,0,0], "end": [0,0,1]}, "objects": [{"type": "rect"}]}' > "$tmp/bad.json"
expect 1 "$tmp/bad.json: objects\[0\].center: missing" "$tmp/x.pseq" "$PSEQ" capture simulate --scene "$tmp/bad.json" "$tmp/x.pseq"
expect 1 "$tmp/none-rig.json" "$tmp/x.pseq" "$PSEQ" capture simulate --rig "$tmp/none-rig.json" "$tmp/x.pseq"
# An existing output is not replaced (without --force) and stays as it was.
cp "$tmp/c.pseq" "$tmp/keep.pseq"
"$PSEQ" capture simulate $small "$tmp/c.pseq" 2> "$tmp/e" && fail "replaced an existing file"
grep -q "^pseq capture simulate: $tmp/c.pseq exists (not overwriting it)" "$tmp/e" || fail "exists: '$(cat "$tmp/e")'"
cmp -s "$tmp/c.pseq" "$tmp/keep.pseq" || fail "the existing file changed"
"$PSEQ" capture simulate $small --force "$tmp/c.pseq" || fail "--force"
exit 0
