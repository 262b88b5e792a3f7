#!/bin/sh
# concurrent.sh — 8 pseq archive adds and a scrub at once (SQLite
# transactions and busy timeouts); then the catalog is checked
# independently (check_catalog.py: SQLite's checks, hashlib digests).
. "$top_srcdir/tests/cli/lib.sh"
. "$top_srcdir/tests/archive/lib.sh"
make_probes 2 p1.pseq p2.pseq p3.pseq p4.pseq p5.pseq p6.pseq p7.pseq p8.pseq
"$PSEQ" archive init A > /dev/null || exit 99
"$PSEQ" archive add A p1.pseq > /dev/null || exit 99 # something for the scrub from the start
pids=""
for i in 2 3 4 5 6 7 8; do
  "$PSEQ" archive add A "p$i.pseq" > "add$i.out" 2> "add$i.err" &
  pids="$pids $!"
done
"$PSEQ" archive scrub A > scrub.out 2> scrub.err &
scrub=$!
"$PSEQ" archive add A p1.pseq > add1.out 2> add1.err & # a duplicate, racing too
pids="$pids $!"
for p in $pids; do wait "$p" || fail "an add failed: $(cat add*.err)"; done
wait "$scrub" || fail "the scrub failed: $(cat scrub.err)"
grep -q "0 damaged (0 record(s)), 0 missing" scrub.out || fail "scrub: $(cat scrub.out)"
grep -q "already in the archive as $(id_of p1.pseq)" add1.err || fail "the racing duplicate: $(cat add1.err)"
digests=""
for i in 1 2 3 4 5 6 7 8; do digests="$digests $(sha "p$i.pseq")"; done
# shellcheck disable=SC2086
"$PY" "$check_catalog" A $digests || fail "catalog check"
[ "$("$PSEQ" archive ls A | wc -l)" -eq 8 ] || fail "ls does not list 8 entries"
[ -z "$(ls A/tmp)" ] || fail "temporary files left: $(ls A/tmp)"
finish
