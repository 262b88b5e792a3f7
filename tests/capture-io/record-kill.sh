#!/bin/sh
# record-kill.sh — crash safety of `pseq capture record` (README, flush
# policy): a real kill -9 at many moments while a paced stream is recorded
# must leave a .partial file from which `pseq recover` restores every frame
# the recorder had flushed (its --flush-log says how many), each identical to
# what was sent; a recovered file never holds a damaged or duplicated frame.
set -u
: "${PSEQ:?}" "${top_builddir:?}"
RAWTOOL="$top_builddir/tests/capture-io/rawtool"
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
ROUNDS=${PSEQ_KILL_ROUNDS:-16}
SEED=${PSEQ_KILL_SEED:-20070101}
# Kill delays 20..700 ms, from the seed (shown on failure).
awk -v n="$ROUNDS" -v s="$SEED" 'BEGIN { srand(s); for (i = 0; i < n; i++) printf "%.3f\n", 0.02 + rand() * 0.68 }' \
    > "$tmp/delays"
fail=0
checked=0
counts=
i=0
while read -r delay; do
    i=$((i + 1))
    # Small frames most rounds; every third round 640x512 frames, so kills land inside big writes.
    if [ $((i % 3)) -eq 0 ]; then size=640x512; pace=20000; frames=60; else size=96x64; pace=1500; frames=500; fi
    out="$tmp/k$i.pseq"
    log="$tmp/k$i.log"
    mkfifo "$tmp/fifo$i"
    "$RAWTOOL" gen --frames $frames --size $size --seed $i --pace-us $pace > "$tmp/fifo$i" &
    gen=$!
    PSEQ_QUIET=1 "$PSEQ" capture record "$out" --from "$tmp/fifo$i" --flush-log "$log" 2> "$tmp/err$i" &
    rec=$!
    # The random moment is counted from when the recorder has its output open
    # (loading the tool's shared libraries takes a while on a busy machine).
    n=0
    while [ ! -e "$out.partial" ] && [ $n -lt 1000 ] && kill -0 $rec 2>/dev/null; do sleep 0.01; n=$((n + 1)); done
    sleep "$delay"
    kill -9 $rec 2>/dev/null
    wait $rec 2>/dev/null
    status=$?
    kill $gen 2>/dev/null
    wait $gen 2>/dev/null
    # The last complete line of the log: frames flushed before the kill.
    flushed=$(grep '^flushed [0-9]* [0-9]*$' "$log" 2>/dev/null | tail -n 1 | cut -d' ' -f2)
    [ -n "$flushed" ] || flushed=0
    if [ $status -ne 137 ]; then
        # The stream ended before the kill: a finished file.
        if ! "$RAWTOOL" check "$out" --frames $frames --size $size --seed $i --all > /dev/null; then
            echo "round $i (seed $SEED, delay $delay): finished file is wrong"; fail=1
        fi
        continue
    fi
    if [ ! -e "$out.partial" ]; then
        # Killed before it created its output: fine if it had flushed nothing.
        [ "$flushed" -eq 0 ] || { echo "round $i (seed $SEED, delay $delay): no $out.partial"; fail=1; }
        continue
    fi
    if ! "$PSEQ" recover "$out.partial" "$tmp/r$i.pseq" > "$tmp/recover$i" 2>&1; then
        if [ "$flushed" -gt 0 ]; then
            echo "round $i (seed $SEED, delay $delay): recover failed after $flushed frames were flushed:"
            cat "$tmp/recover$i"; fail=1
        fi
        continue
    fi
    if ! "$RAWTOOL" check "$tmp/r$i.pseq" --frames $frames --size $size --seed $i --flushed "$flushed" > "$tmp/check$i"; then
        echo "round $i (seed $SEED, delay $delay): recovered file lacks flushed frames or holds wrong ones"; fail=1
        continue
    fi
    got=$(sed -n 's/^frames //p' "$tmp/check$i")
    [ "$got" -ge "$flushed" ] || { echo "round $i: $got frames < $flushed flushed"; fail=1; }
    checked=$((checked + 1))
    counts="$counts $flushed/$got"
    rm -f "$out.partial" "$tmp/r$i.pseq" "$tmp/fifo$i"
done < "$tmp/delays"
echo "$checked of $ROUNDS rounds killed mid-recording and recovered frame by frame"
echo "frames flushed/recovered per round:$counts"
[ $checked -ge $((ROUNDS / 2)) ] || { echo "too few rounds were killed mid-recording"; fail=1; }
exit $fail
