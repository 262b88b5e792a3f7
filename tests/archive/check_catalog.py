#!/usr/bin/python3
"""check_catalog.py DIR [SHA256 ...] — an independent check of an archive:
SQLite's integrity and foreign-key checks pass; every catalogued file exists
with its catalogued size and SHA-256 (hashlib, not the code under test);
its record rows are as many as the container's records per `pseq info
--json`; every file in files/ is catalogued (or, with --allow-orphans, at
least complete); and the catalog holds exactly the given digests when any
are given. Prints one line per problem and exits 1 if there is any."""
import hashlib, json, os, sqlite3, subprocess, sys

args = sys.argv[1:]
allow_orphans = "--allow-orphans" in args
args = [a for a in args if a != "--allow-orphans"]
root, want = args[0], set(args[1:])
pseq = os.environ["PSEQ"]
problems = []
db = sqlite3.connect("file:%s/catalog.sqlite?mode=ro" % root, uri=True)
if db.execute("PRAGMA integrity_check").fetchone()[0] != "ok":
    problems.append("integrity_check failed")
if db.execute("PRAGMA foreign_key_check").fetchall():
    problems.append("foreign_key_check failed")
seen, catalogued = set(), set()
for fid, path, size, sha in db.execute("SELECT id, path, size, sha256 FROM files"):
    full = os.path.join(root, path)
    catalogued.add(os.path.normpath(full))
    if not os.path.isfile(full):
        problems.append("%s: %s is missing" % (fid, path))
        continue
    h = hashlib.sha256()
    with open(full, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    if os.path.getsize(full) != size or h.hexdigest() != sha or sha[:12] != fid:
        problems.append("%s: %s is not what the catalog says" % (fid, path))
    info = json.loads(subprocess.run([pseq, "info", "--json", full], capture_output=True, check=True).stdout)
    rows = db.execute("SELECT count(*) FROM records WHERE file_id = ?", (fid,)).fetchone()[0]
    if rows != info["records"]:
        problems.append("%s: %d record rows, the file has %d records" % (fid, rows, info["records"]))
    seen.add(sha)
for day in os.listdir(os.path.join(root, "files")):
    for name in os.listdir(os.path.join(root, "files", day)):
        full = os.path.normpath(os.path.join(root, "files", day, name))
        if full in catalogued:
            continue
        # a kill between placing a file and the commit: complete, not catalogued
        ok = subprocess.run([pseq, "verify", "-q", full]).returncode == 0
        if not (allow_orphans and ok):
            problems.append("%s: in the layout but not catalogued" % full)
if want and seen != want:
    problems.append("catalogued %d digests, expected %d" % (len(seen), len(want)))
for p in problems:
    print("check_catalog: " + p)
sys.exit(1 if problems else 0)
