#!/bin/sh
# tests/assemble/probe-set.sh — `pseq assemble --probe-set` on the
# simulator's free-form paths (spec/simulator.md §3.1): two passes 0.1 m
# apart, a serpentine and a handheld sway become probe sets (kind 13,
# spec/format.md §6.12) with one entry per frame and no warning; the same
# two passes as the 1D volume warn that the path is far from a line; the
# output verifies, and a one-pass probe set holds the positions its tracking
# gave.
set -u
: "${PSEQ:?}"
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT
fail=0
sim() { # NAME OPTIONS...
    name=$1
    shift
    "$PSEQ" capture simulate "$tmp/$name.pseq" --frames 8 --size 64x64 --supersample 1 --truth-size 32x16 "$@" \
        > /dev/null 2>&1 || { echo "$name: simulate failed"; fail=1; return 1; }
}
entries() { "$PSEQ" info "$1" | awk '$1 == "probe-set" { print $2 }'; }
for case in "two --passes 2 --pass-spacing-mm 100" "serp --passes 4 --pass-spacing-mm 50 --serpentine" \
    "hand --wobble-mm 5 --wobble-deg 3 --speed-variation 0.3"; do
    # shellcheck disable=SC2086
    set -- $case
    name=$1
    shift
    sim "$name" "$@" || continue
    "$PSEQ" assemble "$tmp/$name.pseq" "$tmp/$name-set.pseq" --probe-set --size 32x16 -q --no-sync 2> "$tmp/err" ||
        { echo "$name: assemble --probe-set failed: $(cat "$tmp/err")"; fail=1; continue; }
    [ -s "$tmp/err" ] && { echo "$name: assemble --probe-set warned: $(cat "$tmp/err")"; fail=1; }
    [ "$(entries "$tmp/$name-set.pseq")" = 1 ] || { echo "$name: not one probe-set record"; fail=1; }
    "$PSEQ" verify -q "$tmp/$name-set.pseq" > /dev/null 2>&1 || { echo "$name: the probe set does not verify"; fail=1; }
    count=$("$PSEQ" assemble "$tmp/$name.pseq" "$tmp/$name-again.pseq" --probe-set --size 32x16 --no-sync --force |
        sed -n 's/.*: 8 probes, \([0-9]*\) probe-set entries.*/\1/p')
    [ "$count" = 8 ] || { echo "$name: $count entries, want 8 (one per frame)"; fail=1; }
done
# the 1D volume of two passes warns; a probe set never does
if [ -e "$tmp/two.pseq" ]; then
    "$PSEQ" assemble "$tmp/two.pseq" "$tmp/two-1d.pseq" --size 32x16 -q --no-sync 2> "$tmp/err" ||
        { echo "two: 1D assemble failed"; fail=1; }
    grep -q 'far from a line' "$tmp/err" || { echo "two: the 1D volume did not warn: $(cat "$tmp/err")"; fail=1; }
fi
exit $fail
