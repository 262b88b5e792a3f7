#!/bin/sh
# python.sh — tools/python/probeseq/archive.py, run by /usr/bin/python3:
# the same entries, filters, lineage and paths as the pseq command, ids
# that are the files' SHA-256 by hashlib, and a newer catalog refused.
. "$top_srcdir/tests/cli/lib.sh"
. "$top_srcdir/tests/archive/lib.sh"
make_sessions
"$PSEQ" archive init A > /dev/null || exit 99
"$PSEQ" archive add A sim.pseq asm.pseq conv.pseq lund.pseq kiruna.pseq > /dev/null || exit 99
"$PSEQ" archive find A --json > all.json || exit 99
"$PSEQ" archive find A --derived-from "$(id_of sim.pseq)" --json > derived.json || exit 99
. "$top_srcdir/tests/python/env.sh"
"$PY" - <<'PY' || fail "probeseq.archive"
import hashlib, json, shutil, sqlite3
from probeseq import archive

def sha(name):
    return hashlib.sha256(open(name, "rb").read()).hexdigest()

rows = archive.entries("A")
assert [r["id"] for r in rows] == [r["id"] for r in json.load(open("all.json"))], rows
assert sorted(r["sha256"] for r in rows) == sorted(sha(f) for f in
       ("sim.pseq", "asm.pseq", "conv.pseq", "lund.pseq", "kiruna.pseq"))
assert [r["id"] for r in archive.entries("A", place="Lund")] == [sha("lund.pseq")[:12]]
assert [r["id"] for r in archive.entries("A", after="2025-01-01")] == [sha("kiruna.pseq")[:12]]
assert [r["id"] for r in archive.entries("A", kind="raw")] == [sha("sim.pseq")[:12]]
derived = archive.entries("A", derived_from=sha("sim.pseq")[:8])
assert [r["id"] for r in derived] == [r["id"] for r in json.load(open("derived.json"))]
assert sorted(r["id"] for r in derived) == sorted([sha("asm.pseq")[:12], sha("conv.pseq")[:12]])
e = archive.entry("A", sha("lund.pseq")[:6])
assert e["session"]["place"] == "Lund" and e["session"]["date"] == "2024-05-01", e
assert e["provenance"][-1]["tool"] == "pseq import"
up = [(l["depth"], l["id"], l["matched_by"]) for l in archive.lineage("A", sha("conv.pseq")[:12]) if l["id"]]
assert up == [(-1, sha("asm.pseq")[:12], "digest"), (-2, sha("sim.pseq")[:12], "digest")], up
assert sha(archive.path("A", sha("asm.pseq")[:12])) == sha("asm.pseq")
try:
    archive.entry("A", "abcdef")
    raise SystemExit("an unknown id was found")
except KeyError:
    pass
shutil.copytree("A", "N")
db = sqlite3.connect("N/catalog.sqlite"); db.execute("PRAGMA user_version = 2"); db.commit(); db.close()
try:
    archive.entries("N")
    raise SystemExit("a newer catalog was read")
except archive.ArchiveError as err:
    assert "newer" in str(err), err
PY
finish
