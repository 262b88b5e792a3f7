#!/bin/sh
# basic.sh — pseq archive init, add (--copy, --move, --link), ls, find with
# each filter, show with its lineage, duplicates found by hash, a damaged
# container refused naming its record, and a corrupt or newer catalog each
# refused in one line and left as it was. Truth: coreutils' sha256sum for the
# ids and digests, the lineage known from how the fixtures were made, and
# check_catalog.py (hashlib, SQLite's own checks).
. "$top_srcdir/tests/cli/lib.sh"
. "$top_srcdir/tests/archive/lib.sh"
make_sessions
sim=$(id_of sim.pseq) asm=$(id_of asm.pseq) conv=$(id_of conv.pseq)
lund=$(id_of lund.pseq) kiruna=$(id_of kiruna.pseq)

expect 0 "$PSEQ" archive init A
[ -f A/catalog.sqlite ] || fail "init made no catalog"
expect 1 "$PSEQ" archive init A
expect_stderr_line "pseq archive: A: already an archive (it has catalog.sqlite)"

# The child before its parents: its lineage is linked when they arrive.
expect 0 "$PSEQ" archive add A conv.pseq
expect 0 "$PSEQ" archive add A sim.pseq asm.pseq lund.pseq --copy
grep_out "$sim  files/undated/sim-$sim.pseq"
grep_out "$lund  files/2024-05-01/lund-$lund.pseq"
[ -f sim.pseq ] || fail "--copy removed its source"
cmp -s sim.pseq "A/files/undated/sim-$sim.pseq" || fail "the copy differs from its source"

# Adding the same bytes again, under any name, is found by the hash.
cp sim.pseq again.pseq
expect 0 "$PSEQ" archive add A again.pseq
expect_stderr_line "pseq archive: again.pseq: already in the archive as $sim (same SHA-256); not added again"

# --move: the source goes only once the entry is in.
cp kiruna.pseq moved.pseq
expect 0 "$PSEQ" archive add A moved.pseq --move
[ -e moved.pseq ] && fail "--move left its source"
cmp -s kiruna.pseq "A/files/2025-02-11/moved-$kiruna.pseq" || fail "--move did not keep the bytes"

# --link: a hard link on the same file system...
"$PSEQ" import linked.pseq probe.exr --mapping latlong --session place=Link --session date=2023-01-01 > /dev/null || exit 99
linked=$(id_of linked.pseq)
expect 0 "$PSEQ" archive add A linked.pseq --link
[ "$(stat -c %i linked.pseq)" = "$(stat -c %i "A/files/2023-01-01/linked-$linked.pseq")" ] || fail "--link did not hard-link"
# ...and refused across file systems, where there is another one to try.
if [ -d /dev/shm ] && [ -w /dev/shm ] && [ "$(stat -c %d /dev/shm)" != "$(stat -c %d .)" ]; then
  other=$(mktemp -d /dev/shm/pseq-archive-XXXXXX)
  "$PSEQ" import "$other/far.pseq" probe.exr --mapping latlong --session place=Far > /dev/null || exit 99
  expect 1 "$PSEQ" archive add A "$other/far.pseq" --link
  expect_stderr_line "pseq archive: $other/far.pseq: on another file system than the archive A; --link needs the same one (use --copy or --move)"
  [ -f "$other/far.pseq" ] || fail "a refused --link touched its source"
  rm -rf "$other"
else
  echo "note: no second file system here; --link across file systems not tested" >&2
fi
expect 2 "$PSEQ" archive add A sim.pseq --link --move

# ls and find: each filter, and the lineage.
expect 0 "$PSEQ" archive ls A
[ "$(wc -l < out)" -eq 6 ] || fail "ls lists $(wc -l < out) entries, expected 6"
ids() { "$PSEQ" archive find A "$@" | cut -c1-12 | sort | tr '\n' ' '; }
sorted() { printf '%s\n' "$@" | sort | tr '\n' ' '; }
[ "$(ids --place Lund)" = "$(sorted "$lund")" ] || fail "--place Lund: $(ids --place Lund)"
[ "$(ids --after 2025-01-01)" = "$(sorted "$kiruna")" ] || fail "--after: $(ids --after 2025-01-01)"
[ "$(ids --before 2025-01-01 --rig handheld)" = "$(sorted "$lund")" ] || fail "--before --rig"
[ "$(ids --kind volume)" = "$(sorted "$asm" "$conv")" ] || fail "--kind volume: $(ids --kind volume)"
[ "$(ids --kind raw)" = "$(sorted "$sim")" ] || fail "--kind raw: $(ids --kind raw)"
[ "$(ids --derived-from "$sim")" = "$(sorted "$asm" "$conv")" ] || fail "--derived-from: $(ids --derived-from "$sim")"
[ "$(ids --derived-from "$asm")" = "$(sorted "$conv")" ] || fail "--derived-from asm"
expect 0 "$PSEQ" archive find A --place Lund --json
"$PY" -c 'import json; j=json.load(open("out")); assert len(j)==1 and j[0]["place"]=="Lund" and j[0]["date"]=="2024-05-01" and j[0]["kind"]=="probes" and j[0]["probes"]==1 and j[0]["probe_width"]==32, j' \
  || fail "find --json"
expect 0 "$PSEQ" archive find A --place Lund --after 2024 --explain
grep_out "USING INDEX files_place"

# show: the entry, and its lineage both ways, matched by the inputs' digests.
expect 0 "$PSEQ" archive show A "$(echo "$conv" | cut -c1-7)"
grep_out "^id            $conv"
grep_out "sha256        $(sha conv.pseq)"
grep_out "made from 1: $asm asm.pseq, pseq convert (matched by digest)"
grep_out "made from 2: $sim sim.pseq, pseq assemble (matched by digest)"
grep_out "probes        3 of 16x8"
expect 0 "$PSEQ" archive show A "$sim" --json
"$PY" -c '
import json, sys
j = json.load(open("out"))
got = [(l["depth"], l["id"]) for l in j["lineage"] if l["id"]]
assert got == [(1, sys.argv[1]), (2, sys.argv[2])], got
assert j["frames"] == 3 and j["cameras"] == 3 and abs(j["path_length_m"] - 0.7) < 0.05, j
' "$asm" "$conv" || fail "show --json lineage of the raw session"
expect 1 "$PSEQ" archive show A 000000
expect_stderr_line "pseq archive: A: no entry 000000"

# A damaged container is refused, naming the record; it is left as it was.
cp asm.pseq bad.pseq
"$PY" -c 'import sys; f=open("bad.pseq","r+b"); f.seek(130); b=f.read(1); f.seek(130); f.write(bytes([b[0]^0x40]))'
before=$(sha bad.pseq)
expect 1 "$PSEQ" archive add A bad.pseq
grep_err "bad.pseq: damaged, not added: session record at offset 64"
[ "$(wc -l < err)" -eq 1 ] || fail "damage is not one line: $(cat err)"
[ "$(sha bad.pseq)" = "$before" ] || fail "add modified a damaged input"
"$PSEQ" archive ls A | grep -q "$(id_of bad.pseq)" && fail "a damaged container was catalogued"
"$PY" "$check_catalog" A "$(sha sim.pseq)" "$(sha asm.pseq)" "$(sha conv.pseq)" "$(sha lund.pseq)" \
  "$(sha kiruna.pseq)" "$(sha linked.pseq)" || fail "catalog check"

# A corrupt catalog and one of a newer schema: one line, never written to.
cp -r A C
"$PY" -c 'f=open("C/catalog.sqlite","r+b"); f.write(b"this is not SQL!")'
before=$(sha C/catalog.sqlite)
expect 1 "$PSEQ" archive ls C
grep_err "C/catalog.sqlite"
[ "$(wc -l < err)" -eq 1 ] || fail "a corrupt catalog gives more than one line: $(cat err)"
expect 1 "$PSEQ" archive add C lund.pseq
[ "$(wc -l < err)" -eq 1 ] || fail "add to a corrupt catalog: $(cat err)"
[ "$(sha C/catalog.sqlite)" = "$before" ] || fail "a corrupt catalog was written to"
cp -r A N
"$PY" -c 'import sqlite3; db=sqlite3.connect("N/catalog.sqlite"); db.execute("PRAGMA user_version = 99"); db.commit(); db.close()'
before=$(sha N/catalog.sqlite)
for cmd in ls scrub; do
  expect 1 "$PSEQ" archive $cmd N
  expect_stderr_line "pseq archive: N/catalog.sqlite: catalog schema 99 is newer than this pseq reads (1); use a newer pseq"
done
expect 1 "$PSEQ" archive add N bad.pseq
[ "$(sha N/catalog.sqlite)" = "$before" ] || fail "a newer catalog was written to"
expect 1 "$PSEQ" archive ls nowhere
expect_stderr_line "pseq archive: nowhere: not an archive (catalog.sqlite: No such file or directory; 'pseq archive init' makes one)"
finish
