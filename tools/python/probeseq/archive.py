"""probeseq.archive — read-only queries of a `pseq archive` catalog.

The catalog is SQLite (spec/archive.md §3); this module reads it with the
standard library's sqlite3 module, opened read-only, and returns rows as
dicts. Adding, scrubbing and exporting stay with the `pseq archive` command,
which keeps the files and the catalog consistent.

    from probeseq import archive
    for e in archive.entries("/data/archive", place="Lund", after="2024-01-01"):
        print(e["id"], e["date"], archive.path("/data/archive", e["id"]))
"""

import os
import sqlite3

SCHEMA = 1
APPLICATION_ID = 0x70736571  # "pseq"

__all__ = ["ArchiveError", "SCHEMA", "connect", "entries", "entry", "lineage", "path"]


class ArchiveError(Exception):
    """The folder is not an archive this module can read."""


def connect(folder):
    """A read-only connection to the folder's catalog, its schema checked."""
    catalog = os.path.join(folder, "catalog.sqlite")
    if not os.path.isfile(catalog):
        raise ArchiveError("%s: not an archive (no catalog.sqlite)" % folder)
    try:
        db = sqlite3.connect("file:%s?mode=ro" % catalog, uri=True)
        app = db.execute("PRAGMA application_id").fetchone()[0]
        version = db.execute("PRAGMA user_version").fetchone()[0]
    except sqlite3.DatabaseError as e:
        raise ArchiveError("%s: not a readable SQLite catalog (%s)" % (catalog, e)) from None
    if app != APPLICATION_ID or version == 0:
        db.close()
        raise ArchiveError("%s: an SQLite database but not a probeseq catalog" % catalog)
    if version > SCHEMA:
        db.close()
        raise ArchiveError("%s: catalog schema %d is newer than this module reads (%d)" % (catalog, version, SCHEMA))
    db.row_factory = sqlite3.Row
    return db


def _rows(cursor):
    return [dict(r) for r in cursor]


def _full_id(db, folder, entry_id):
    rows = db.execute("SELECT id FROM files WHERE id >= ? AND id < ? || 'g' ORDER BY id LIMIT 2",
                      (entry_id, entry_id)).fetchall()
    if len(entry_id) < 6 or not rows:
        raise KeyError("%s: no entry %s" % (folder, entry_id))
    if len(rows) > 1:
        raise KeyError("%s: '%s' names more than one entry" % (folder, entry_id))
    return rows[0][0]


def entries(folder, place=None, after=None, before=None, rig=None, kind=None, derived_from=None):
    """Entries matching every filter given, oldest session day first, as
    `pseq archive find` selects them: place and rig exact, after/before on
    the session's day (after <= day < before), kind raw/probes/volume,
    derived_from an id whose descendants are wanted."""
    with connect(folder) as db:
        sql, args = "SELECT * FROM files WHERE 1", []
        for column, op, value in (("place", "=", place), ("rig", "=", rig), ("kind", "=", kind),
                                  ("day", ">=", after), ("day", "<", before)):
            if value is not None:
                sql += " AND %s %s ?" % (column, op)
                args.append(value)
        if derived_from is not None:
            sql += (" AND id IN (WITH RECURSIVE d(id) AS (SELECT child_id FROM lineage WHERE parent_id = ? "
                    "UNION SELECT l.child_id FROM lineage l JOIN d ON l.parent_id = d.id) SELECT id FROM d)")
            args.append(_full_id(db, folder, derived_from))
        return _rows(db.execute(sql + " ORDER BY day, id", args))


def entry(folder, entry_id):
    """One entry (id or a unique prefix of 6+ hex digits) with its session
    keys (a dict, in order), cameras, provenance and scrub findings."""
    with connect(folder) as db:
        fid = _full_id(db, folder, entry_id)
        e = dict(db.execute("SELECT * FROM files WHERE id = ?", (fid,)).fetchone())
        e["session"] = {r["key"]: r["value"] for r in
                        db.execute("SELECT key, value FROM session_keys WHERE file_id = ? ORDER BY ordinal", (fid,))}
        e["cameras"] = _rows(db.execute("SELECT camera, band, width, height, bit_depth, name FROM cameras "
                                        "WHERE file_id = ? ORDER BY camera", (fid,)))
        e["provenance"] = _rows(db.execute("SELECT ordinal, tool, command, inputs, input_digests, time "
                                           "FROM provenance WHERE file_id = ? ORDER BY ordinal", (fid,)))
        e["findings"] = _rows(db.execute("SELECT checked, offset, kind, problem FROM scrub_findings "
                                         "WHERE file_id = ? ORDER BY rowid", (fid,)))
        return e


def lineage(folder, entry_id):
    """Ancestors (depth -1, -2, ...) then descendants (1, 2, ...), each a dict
    with depth, id (None for an input not in the archive), input_name, tool
    and matched_by ("digest" or "name"), as `pseq archive show` lists them."""
    with connect(folder) as db:
        fid = _full_id(db, folder, entry_id)
        out = []

        def walk(of, up, depth):
            near, far = ("parent_id", "child_id") if up else ("child_id", "parent_id")
            for r in db.execute("SELECT %s AS id, input_name, tool, matched_by FROM lineage WHERE %s = ? "
                                "ORDER BY rowid" % (near, far), (of,)).fetchall():
                out.append(dict(r, depth=-depth if up else depth))
                if r["id"] is not None and depth < 64:
                    walk(r["id"], up, depth + 1)

        walk(fid, True, 1)
        walk(fid, False, 1)
        return out


def path(folder, entry_id):
    """The file of an entry (under the archive folder)."""
    with connect(folder) as db:
        fid = _full_id(db, folder, entry_id)
        relative = db.execute("SELECT path FROM files WHERE id = ?", (fid,)).fetchone()[0]
        return os.path.join(folder, relative)
