#!/bin/sh
# record.sh — `pseq capture record`: a round trip through a pipe and from a
# file, every kind of irregular frame recorded as a gap, and bad input: each
# with its exact one-line messages, exit status and what ends up in the file.
set -u
: "${PSEQ:?}" "${top_builddir:?}"
RAWTOOL="$top_builddir/tests/capture-io/rawtool"
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
export PSEQ_QUIET=1
fail=0

# expect NAME STATUS: compare $tmp/err and the gap lines of $tmp/out.pseq with $tmp/want-err, $tmp/want-gaps.
expect() {
    name=$1 want_status=$2
    if [ "$status" -ne "$want_status" ]; then
        echo "$name: exit status $status, expected $want_status"; cat "$tmp/err"; fail=1
    fi
    sed "s|$tmp/||g" "$tmp/err" > "$tmp/err.rel"
    if ! cmp -s "$tmp/err.rel" "$tmp/want-err"; then
        echo "$name: stderr differs:"; diff "$tmp/want-err" "$tmp/err.rel"; fail=1
    fi
    if [ -e "$tmp/want-gaps" ]; then
        "$RAWTOOL" check "$tmp/out.pseq" --frames 12 | grep '^gap' > "$tmp/gaps"
        if ! cmp -s "$tmp/gaps" "$tmp/want-gaps"; then
            echo "$name: gap records differ:"; diff "$tmp/want-gaps" "$tmp/gaps"; fail=1
        fi
        "$PSEQ" verify "$tmp/out.pseq" > /dev/null || { echo "$name: pseq verify failed"; fail=1; }
        rm -f "$tmp/want-gaps"
    fi
    [ ! -e "$tmp/out.pseq.partial" ] || { echo "$name: a .partial file was left behind"; fail=1; }
}

# run NAME STATUS RAWTOOL-FAULTS...: a 12-frame, 3-camera stream through a pipe.
run() {
    name=$1 want_status=$2
    shift 2
    rm -f "$tmp/out.pseq"
    "$RAWTOOL" gen --frames 12 "$@" | "$PSEQ" capture record "$tmp/out.pseq" > "$tmp/stdout" 2> "$tmp/err"
    status=$?
    expect "$name" "$want_status"
}

# 1. Round trip through a pipe: every frame, bit for bit, and the camera records.
"$RAWTOOL" gen --frames 40 --size 160x120 | "$PSEQ" capture record "$tmp/pipe.pseq" --session place=lab > "$tmp/stdout" 2> "$tmp/err"
status=$?
[ $status -eq 0 ] && [ ! -s "$tmp/err" ] || { echo "pipe: exit $status"; cat "$tmp/err"; fail=1; }
echo "$tmp/pipe.pseq: 120 frames from 3 cameras (frames 0..39, 40 complete sets), 0 gap records, 3463680 stream bytes" > "$tmp/want"
cmp -s "$tmp/stdout" "$tmp/want" || { echo "pipe: summary differs"; diff "$tmp/want" "$tmp/stdout"; fail=1; }
"$RAWTOOL" check "$tmp/pipe.pseq" --frames 40 --size 160x120 --all > "$tmp/check" || fail=1
printf 'camera 0 red 160x120 N=8\ncamera 1 green 160x120 N=8\ncamera 2 blue 160x120 N=8\nframes 120\n' > "$tmp/want"
cmp -s "$tmp/check" "$tmp/want" || { echo "pipe: contents differ"; diff "$tmp/want" "$tmp/check"; fail=1; }
"$PSEQ" verify "$tmp/pipe.pseq" > /dev/null || fail=1
"$PSEQ" info "$tmp/pipe.pseq" | grep -q 'place *lab' || { echo "pipe: session key missing"; fail=1; }

# 2. The same from a file, 8-bit exponents, one camera, frames from 1000.
"$RAWTOOL" gen --frames 5 --cameras 1 --bits 8 --first 1000 > "$tmp/stream.raw"
"$PSEQ" capture record "$tmp/file.pseq" --from "$tmp/stream.raw" --level 3 > /dev/null 2> "$tmp/err" || { cat "$tmp/err"; fail=1; }
"$RAWTOOL" check "$tmp/file.pseq" --frames 5 --cameras 1 --bits 8 --first 1000 --all > /dev/null || fail=1

# 2b. Frames compressed on 1 thread and on 4: every record in stream order.
# The clean stream's frames are frame-major, cameras in id order (as sent),
# each camera's record before its first frame;
# a stream with every kind of fault gives the same records, in the same
# order, the same messages and exit status on both. (160x120 frames are
# compressed where they were read, 97x61 ones copied first: record_pipeline.h.)
"$RAWTOOL" gen --frames 40 --size 160x120 > "$tmp/clean.raw"
{ f=0; while [ $f -lt 40 ]; do for c in 0 1 2; do [ $f -gt 0 ] || echo "camera $c"; echo "frame $f camera $c"; done; f=$((f + 1)); done; } > "$tmp/want-order"
"$RAWTOOL" gen --frames 30 --size 97x61 --drop 1:5 --dup 2:3 --late 0:9 --garbage 1:11 --corrupt 2:14 --cut 0:17 \
    --wrong-size 2:20 --unknown 7:22 --drop 0:25 --end-inside 1:29 > "$tmp/faults.raw"
for t in 1 4; do
    "$PSEQ" capture record "$tmp/t$t.pseq" --from "$tmp/clean.raw" --threads $t > /dev/null 2>&1 || { echo "threads $t: clean stream failed"; fail=1; }
    "$RAWTOOL" check "$tmp/t$t.pseq" --frames 40 --size 160x120 --all --list | sed -n 's/^\(camera [0-9]*\).*/\1/; /^camera\|^frame [0-9]* camera/p' > "$tmp/order$t"
    cmp -s "$tmp/order$t" "$tmp/want-order" || { echo "threads $t: records not in stream order"; diff "$tmp/want-order" "$tmp/order$t" | head -5; fail=1; }
    "$PSEQ" capture record "$tmp/f$t.pseq" --from "$tmp/faults.raw" --threads $t > /dev/null 2> "$tmp/ferr$t"
    echo "exit $?" >> "$tmp/ferr$t"
    "$RAWTOOL" check "$tmp/f$t.pseq" --frames 30 --size 97x61 --list > "$tmp/flist$t" || { echo "threads $t: faulty stream's frames differ"; fail=1; }
    "$PSEQ" verify "$tmp/f$t.pseq" > /dev/null || { echo "threads $t: pseq verify failed"; fail=1; }
done
grep -q '^gap' "$tmp/flist1" && grep -q '^frame' "$tmp/flist1" || { echo "threads: no gaps or frames listed"; fail=1; }
cmp -s "$tmp/flist1" "$tmp/flist4" || { echo "threads 1 and 4: records differ"; diff "$tmp/flist1" "$tmp/flist4" | head -5; fail=1; }
cmp -s "$tmp/ferr1" "$tmp/ferr4" || { echo "threads 1 and 4: messages differ"; diff "$tmp/ferr1" "$tmp/ferr4"; fail=1; }

# 3. Irregular but intact streams: warnings, gaps, exit 0.
printf 'pseq capture record: stdin: warning: camera 1: frame 5 dropped\n' > "$tmp/want-err"
printf 'gap camera 1 dropped frame 5 count 1\n' > "$tmp/want-gaps"
run dropped 0 --drop 1:5
printf 'pseq capture record: stdin: warning: frame 3 camera 2: duplicate; the copy is not stored\n' > "$tmp/want-err"
printf 'gap camera 2 duplicate frame 3 count 1\n' > "$tmp/want-gaps"
run duplicate 0 --dup 2:3
cat > "$tmp/want-err" <<'END'
pseq capture record: stdin: warning: camera 0: frame 4 dropped
pseq capture record: stdin: warning: frame 4 camera 0: out of order (after frame 5); stored
END
printf 'gap camera 0 dropped frame 4 count 1\ngap camera 0 out-of-order frame 4 count 1\n' > "$tmp/want-gaps"
run late 0 --late 0:4
"$RAWTOOL" check "$tmp/out.pseq" --frames 12 --all > /dev/null || { echo "late: the late frame is not stored"; fail=1; }

# 4. Damaged or refused data: one line each naming the stream and the frame, exit 1, the rest kept.
printf 'pseq capture record: stdin: stream offset 88768: 100 bytes skipped (not a frame: garbage or lost sync)\n' > "$tmp/want-err"
: > "$tmp/want-gaps"
run garbage 1 --garbage 1:6
"$RAWTOOL" check "$tmp/out.pseq" --frames 12 --all > /dev/null || { echo "garbage: frames lost"; fail=1; }
printf 'pseq capture record: stdin: frame 7 camera 2 (stream offset 107456): payload checksum mismatch (frame cut short or corrupt)\n' > "$tmp/want-err"
printf 'gap camera 2 truncated frame 7 count 1\n' > "$tmp/want-gaps"
run corrupt 1 --corrupt 2:7
printf 'pseq capture record: stdin: frame 8 camera 0 (stream offset 112128): payload checksum mismatch (frame cut short or corrupt)\n' > "$tmp/want-err"
printf 'gap camera 0 truncated frame 8 count 1\n' > "$tmp/want-gaps"
run cut-short 1 --cut 0:8
cat > "$tmp/want-err" <<'END'
pseq capture record: stdin: frame 9 camera 1 (stream offset 130816): truncated: the stream ends after 2272 of its 4608 data bytes
pseq capture record: stdin: warning: camera 2: frame 9 dropped at the end of the stream
END
printf 'gap camera 1 truncated frame 9 count 1\ngap camera 2 dropped frame 9 count 1\n' > "$tmp/want-gaps"
run truncated 1 --end-inside 1:9
"$RAWTOOL" check "$tmp/out.pseq" --frames 9 --all > /dev/null || { echo "truncated: frames before the end lost"; fail=1; }
printf "pseq capture record: stdin: frame 2 camera 2: wrong size: 32x48, 8 exposures in 4-bit exponents, but the camera's record says 64x48, 8 in 4 bits; frame not stored\n" > "$tmp/want-err"
printf 'gap camera 2 dropped frame 2 count 1\n' > "$tmp/want-gaps"
run wrong-size 1 --wrong-size 2:2
cat > "$tmp/want-err" <<'END'
pseq capture record: stdin: frame 3 camera 7: unknown camera id (the stream's cameras: 0 1 2; name them with --cameras); its frames are not stored
pseq capture record: stdin: camera 7: 3 frames not stored (unknown camera id)
END
printf 'gap camera 7 dropped frame 3 count 2\ngap camera 7 dropped frame 6 count 1\n' > "$tmp/want-gaps"
run unknown-camera 1 --unknown 7:3 --unknown 7:4 --unknown 7:6

# 5. An expected camera that never sends.
rm -f "$tmp/out.pseq"
"$RAWTOOL" gen --frames 12 | "$PSEQ" capture record "$tmp/out.pseq" --cameras 0,1,2,3 > /dev/null 2> "$tmp/err"
status=$?
printf 'pseq capture record: stdin: camera 3 sent no frames\n' > "$tmp/want-err"
printf 'gap camera 3 dropped frame 0 count 12\n' > "$tmp/want-gaps"
expect silent-camera 1

# 6. Nothing is lost: an existing output is never replaced without --force.
cp "$tmp/pipe.pseq" "$tmp/keep.pseq"
"$RAWTOOL" gen --frames 3 | "$PSEQ" capture record "$tmp/pipe.pseq" > /dev/null 2> "$tmp/err"
status=$?
printf 'pseq capture record: pipe.pseq exists (not overwriting it)\n' > "$tmp/want-err"
expect exists 1
cmp -s "$tmp/pipe.pseq" "$tmp/keep.pseq" || { echo "exists: the existing file changed"; fail=1; }
"$RAWTOOL" gen --frames 3 | "$PSEQ" capture record "$tmp/pipe.pseq" --force > /dev/null 2>&1 || fail=1
"$RAWTOOL" check "$tmp/pipe.pseq" --frames 3 --all > /dev/null || { echo "--force: not replaced"; fail=1; }

# 7. An empty stream and garbage only: nothing written.
rm -f "$tmp/out.pseq"
"$PSEQ" capture record "$tmp/out.pseq" < /dev/null > /dev/null 2> "$tmp/err"
status=$?
cat > "$tmp/want-err" <<'END'
pseq capture record: stdin: no frames received
pseq capture record: stdin: no frames received; nothing written to out.pseq
END
expect empty 1
[ ! -e "$tmp/out.pseq" ] || { echo "empty: output written"; fail=1; }
head -c 5000 "$tmp/stream.raw" | tail -c 3000 > "$tmp/junk.raw"
"$PSEQ" capture record "$tmp/out.pseq" --from "$tmp/junk.raw" > /dev/null 2> "$tmp/err"
status=$?
cat > "$tmp/want-err" <<'END'
pseq capture record: junk.raw: stream offset 0: 3000 bytes skipped (not a frame: garbage or lost sync)
pseq capture record: junk.raw: no frames received
pseq capture record: junk.raw: no frames received; nothing written to out.pseq
END
expect garbage-only 1
[ ! -e "$tmp/out.pseq" ] || { echo "garbage-only: output written"; fail=1; }

# 8. Usage and unreadable inputs.
"$PSEQ" capture record "$tmp/out.pseq" --from "$tmp/none.raw" > /dev/null 2> "$tmp/err"
status=$?
printf 'pseq capture record: none.raw: No such file or directory\n' > "$tmp/want-err"
expect missing-input 1
"$PSEQ" capture record "$tmp/out.pseq" --cameras 1,x > /dev/null 2> "$tmp/err"
status=$?
printf "pseq capture record: --cameras: '1,x' is not a list of camera ids like 0,1,2\ntry 'pseq capture record --help'\n" > "$tmp/want-err"
expect bad-cameras 2
"$PSEQ" capture record "$tmp/out.pseq" --calibration "$tmp/stream.raw" < "$tmp/stream.raw" > /dev/null 2> "$tmp/err"
status=$?
[ $status -eq 1 ] && grep -q '^pseq capture record: .*stream.raw: ' "$tmp/err" && [ ! -e "$tmp/out.pseq" ] ||
    { echo "bad calibration file: exit $status"; cat "$tmp/err"; fail=1; }
"$PSEQ" capture record --help | grep -q 'flushed after every complete frame set' || { echo "help: no flush policy"; fail=1; }
exit $fail
