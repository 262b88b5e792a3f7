#!/bin/sh
# scrub.sh — pseq archive scrub finds a flipped byte, names the record (found
# by walking the record headers of spec/format.md §3 in Python) and the
# recover command, repairs nothing, and records what it found; an
# interrupted scrub resumes where it stopped; rebuild recreates the catalog
# from the files alone and keeps the old one.
. "$top_srcdir/tests/cli/lib.sh"
. "$top_srcdir/tests/archive/lib.sh"
make_sessions lineage
make_probes 2 p2.pseq p3.pseq
"$PSEQ" archive init A > /dev/null || exit 99
"$PSEQ" archive add A sim.pseq asm.pseq conv.pseq p2.pseq p3.pseq > /dev/null || exit 99
expect 0 "$PSEQ" archive scrub A
grep_out "scrub: 5 file(s), .* 0 damaged (0 record(s)), 0 missing"

# Flip one byte in the middle of the largest record of the archived asm.pseq.
asm=$(id_of asm.pseq)
victim="A/files/undated/asm-$asm.pseq"
chmod u+w "$victim"
where=$("$PY" - "$victim" <<'PY'
import struct, sys
names = {1: "session", 2: "camera", 3: "calibration", 4: "raw-frame", 5: "exposure-stack", 6: "tracking",
         7: "probe", 8: "volume", 9: "provenance", 10: "gap", 11: "volume-coded", 255: "index"}
data = bytearray(open(sys.argv[1], "rb").read())
at, best = 64, None
while at + 64 <= len(data) - 64 and data[at:at + 4] == b"PREC":
    kind, = struct.unpack_from("<H", data, at + 4)
    stored, = struct.unpack_from("<Q", data, at + 32)
    if kind != 255 and (best is None or stored > best[2]):
        best = (at, kind, stored)
    at += 64 + (stored + 63) // 64 * 64
at, kind, stored = best
data[at + 64 + stored // 2] ^= 0x10
open(sys.argv[1], "r+b").write(data)
print(names[kind], at)
PY
)
kind=${where% *} offset=${where#* }
damaged=$(sha "$victim")
expect 1 "$PSEQ" archive scrub A
grep_out "^$asm $victim: $kind record at offset $offset: "
grep_out "recover what is left: pseq recover $victim $asm-recovered.pseq"
grep_out "SHA-256 $damaged, catalogued $(sha asm.pseq)"
grep_out "scrub: 5 file(s), .* 1 damaged (1 record(s)), 0 missing"
expect_stderr_line "pseq archive: 1 damaged and 0 missing file(s)"
[ "$(sha "$victim")" = "$damaged" ] || fail "scrub changed a damaged file"
expect 0 "$PSEQ" archive show A "$asm"
grep_out "last scrub    .*: damaged: "
grep_out "scrub .*: $kind record at offset $offset: "
# The command it names works, and keeps every other record.
run "$PSEQ" recover "$victim" "$asm-recovered.pseq"
[ -f "$asm-recovered.pseq" ] || fail "the named recover command made nothing: $(cat err)"
"$PSEQ" verify -q "$asm-recovered.pseq" || fail "the recovered file does not verify"
cp asm.pseq "$victim" # undamaged again

# An interrupted scrub resumes after the last file it finished.
"$PSEQ" archive scrub A --max-rate 0.4 > /dev/null 2>&1 &
pid=$!
"$PY" - <<'PY' || fail "the slow scrub never finished a file"
import sqlite3, time
for _ in range(300):
    db = sqlite3.connect("file:A/catalog.sqlite?mode=ro", uri=True)
    row = db.execute("SELECT last_id FROM scrub_runs WHERE finished IS NULL ORDER BY run DESC LIMIT 1").fetchone()
    db.close()
    if row and row[0]:
        raise SystemExit(0)
    time.sleep(0.02)
raise SystemExit(1)
PY
kill -9 "$pid"
wait "$pid" 2>/dev/null
left=$("$PY" -c '
import sqlite3
db = sqlite3.connect("file:A/catalog.sqlite?mode=ro", uri=True)
last, = db.execute("SELECT last_id FROM scrub_runs WHERE finished IS NULL ORDER BY run DESC LIMIT 1").fetchone()
print(db.execute("SELECT count(*) FROM files WHERE id > ?", (last,)).fetchone()[0])')
[ "$left" -lt 5 ] || fail "the killed scrub had done nothing"
expect 0 "$PSEQ" archive scrub A --resume
grep_out "scrub (resumed): $left file(s)"
expect 0 "$PSEQ" archive scrub A --resume # nothing unfinished: a whole new run
grep_out "^scrub: 5 file(s)"

# rebuild: the same entries from the files alone; the old catalog kept.
"$PSEQ" archive ls A > before
"$PY" -c 'import sqlite3; db=sqlite3.connect("A/catalog.sqlite"); db.execute("PRAGMA wal_checkpoint"); db.close()'
old=$(sha A/catalog.sqlite)
expect 0 "$PSEQ" archive rebuild A
grep_out "A: catalog rebuilt from 5 file(s) (0 skipped); the previous one is kept as A/catalog.sqlite.old-"
kept=$(ls A/catalog.sqlite.old-* | grep -v -- '-wal$\|-shm$')
[ "$(sha "$kept")" = "$old" ] || fail "the previous catalog was not kept as it was"
"$PSEQ" archive ls A > after
diff before after >&2 || fail "rebuild lists other entries"
rm -f A/catalog.sqlite A/catalog.sqlite-wal A/catalog.sqlite-shm
expect 0 "$PSEQ" archive rebuild A
expect 0 "$PSEQ" archive show A "$(id_of conv.pseq)"
grep_out "made from 1: $asm asm.pseq, pseq convert (matched by digest)"
"$PY" "$check_catalog" A "$(sha sim.pseq)" "$(sha asm.pseq)" "$(sha conv.pseq)" "$(sha p2.pseq)" \
  "$(sha p3.pseq)" || fail "catalog check after rebuild"
finish
