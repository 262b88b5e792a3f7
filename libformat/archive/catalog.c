/* catalog.c — the archive's SQLite catalog: creating it, opening it with the
 * project's settings (WAL, busy timeout, foreign keys), checking its schema
 * version before anything is written, and migrating older schemas.
 * Schema: spec/archive.md §3. */
#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "archive_internal.h"

/* migrations[v] takes a catalog from schema v to v + 1; the schema is the
 * result of running all of them on an empty database. Append only. */
static const char *const migrations[PSEQ_ARCHIVE_SCHEMA] = {
    /* 0 → 1 */
    "CREATE TABLE files ("
    " id TEXT PRIMARY KEY, sha256 TEXT NOT NULL UNIQUE, xxh3_128 TEXT NOT NULL,"
    " location TEXT NOT NULL DEFAULT 'local', path TEXT NOT NULL, original_name TEXT NOT NULL,"
    " added TEXT NOT NULL, name TEXT, date TEXT, day TEXT, place TEXT, rig TEXT, operator TEXT,"
    " kind TEXT NOT NULL, made_by TEXT, axis TEXT, last_checked TEXT, last_result TEXT,"
    " size INTEGER NOT NULL, records INTEGER NOT NULL, cameras INTEGER NOT NULL, frames INTEGER NOT NULL,"
    " probes INTEGER NOT NULL, time_first_us INTEGER NOT NULL, time_last_us INTEGER NOT NULL,"
    " probe_width INTEGER NOT NULL, probe_height INTEGER NOT NULL, volume_slices INTEGER NOT NULL,"
    " volume_width INTEGER NOT NULL, volume_height INTEGER NOT NULL, path_length_m REAL NOT NULL,"
    " UNIQUE (location, path));"
    "CREATE INDEX files_place ON files (place, day);"
    "CREATE INDEX files_rig ON files (rig, day);"
    "CREATE INDEX files_day ON files (day);"
    "CREATE INDEX files_kind ON files (kind, day);"
    "CREATE INDEX files_xxh3 ON files (xxh3_128);"
    "CREATE INDEX files_original_name ON files (original_name);"
    "CREATE TABLE session_keys (file_id TEXT NOT NULL REFERENCES files (id) ON DELETE CASCADE,"
    " ordinal INTEGER NOT NULL, key TEXT NOT NULL, value TEXT NOT NULL, PRIMARY KEY (file_id, ordinal));"
    "CREATE TABLE cameras (file_id TEXT NOT NULL REFERENCES files (id) ON DELETE CASCADE,"
    " camera INTEGER NOT NULL, band INTEGER NOT NULL, width INTEGER NOT NULL, height INTEGER NOT NULL,"
    " bit_depth INTEGER NOT NULL, name TEXT NOT NULL, PRIMARY KEY (file_id, camera));"
    "CREATE TABLE records (file_id TEXT NOT NULL REFERENCES files (id) ON DELETE CASCADE,"
    " ordinal INTEGER NOT NULL, offset INTEGER NOT NULL, kind INTEGER NOT NULL, camera INTEGER,"
    " frame INTEGER, stored_size INTEGER NOT NULL, xxh3 TEXT NOT NULL, PRIMARY KEY (file_id, ordinal));"
    "CREATE TABLE provenance (file_id TEXT NOT NULL REFERENCES files (id) ON DELETE CASCADE,"
    " ordinal INTEGER NOT NULL, tool TEXT, command TEXT, inputs TEXT, input_digests TEXT, time TEXT,"
    " PRIMARY KEY (file_id, ordinal));"
    "CREATE TABLE lineage (child_id TEXT NOT NULL REFERENCES files (id) ON DELETE CASCADE,"
    " parent_id TEXT REFERENCES files (id) ON DELETE SET NULL, input_name TEXT NOT NULL,"
    " input_digest TEXT, tool TEXT, matched_by TEXT);"
    "CREATE INDEX lineage_child ON lineage (child_id);"
    "CREATE INDEX lineage_parent ON lineage (parent_id);"
    "CREATE INDEX lineage_unmatched_digest ON lineage (input_digest) WHERE parent_id IS NULL;"
    "CREATE INDEX lineage_unmatched_name ON lineage (input_name) WHERE parent_id IS NULL;"
    "CREATE TABLE scrub_runs (run INTEGER PRIMARY KEY, started TEXT NOT NULL, finished TEXT,"
    " last_id TEXT NOT NULL DEFAULT '');"
    "CREATE TABLE scrub_findings (file_id TEXT NOT NULL REFERENCES files (id) ON DELETE CASCADE,"
    " checked TEXT NOT NULL, offset INTEGER, kind TEXT, problem TEXT NOT NULL);"
    "CREATE INDEX scrub_findings_file ON scrub_findings (file_id);",
};

pseq_result_t archive_report(pseq_archive_t *a, pseq_result_t code, const char *fmt, ...)
{
    if (a) {
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(a->message, sizeof a->message, fmt, ap);
        va_end(ap);
    }
    return code;
}

pseq_result_t archive_sql_fail(pseq_archive_t *a, const char *what)
{
    int code = sqlite3_errcode(a->db);
    pseq_result_t rc = code == SQLITE_CORRUPT || code == SQLITE_NOTADB ? PSEQ_ERR_CORRUPT
                       : code == SQLITE_NOMEM                          ? PSEQ_ERR_OUT_OF_MEMORY
                                                                       : PSEQ_ERR_IO;
    return archive_report(a, rc, "%s/%s: %s: %s", a->dir, ARCHIVE_CATALOG, what, sqlite3_errmsg(a->db));
}

pseq_result_t archive_exec(pseq_archive_t *a, const char *sql)
{
    return sqlite3_exec(a->db, sql, NULL, NULL, NULL) == SQLITE_OK ? PSEQ_OK : archive_sql_fail(a, "SQL");
}

int archive_path(const pseq_archive_t *a, const char *relative, char *out, size_t size)
{
    int n = snprintf(out, size, "%s/%s", a->dir, relative);
    return n < 0 || (size_t)n >= size ? -1 : 0;
}

pseq_archive_t *archive_new(const char *dir)
{
    pseq_archive_t *a = calloc(1, sizeof *a);
    if (a && !(a->dir = strdup(dir))) {
        free(a);
        return NULL;
    }
    return a;
}

static pseq_result_t pragma_int(pseq_archive_t *a, const char *sql, int *value)
{
    sqlite3_stmt *st = NULL;
    int rc = sqlite3_prepare_v2(a->db, sql, -1, &st, NULL);
    if (rc == SQLITE_OK)
        rc = sqlite3_step(st);
    if (rc != SQLITE_ROW) {
        sqlite3_finalize(st);
        return archive_report(a, PSEQ_ERR_CORRUPT, "%s/%s: not a readable SQLite catalog (%s)", a->dir,
                              ARCHIVE_CATALOG, sqlite3_errmsg(a->db));
    }
    *value = sqlite3_column_int(st, 0);
    sqlite3_finalize(st);
    return PSEQ_OK;
}

/* Bring the schema from `from` to PSEQ_ARCHIVE_SCHEMA in one transaction. */
static pseq_result_t migrate(pseq_archive_t *a, int from)
{
    pseq_result_t rc = archive_exec(a, "BEGIN IMMEDIATE");
    for (int v = from; !rc && v < PSEQ_ARCHIVE_SCHEMA; v++)
        rc = archive_exec(a, migrations[v]);
    char set[96];
    snprintf(set, sizeof set, "PRAGMA application_id = %d; PRAGMA user_version = %d", PSEQ_ARCHIVE_APPLICATION_ID,
             PSEQ_ARCHIVE_SCHEMA);
    if (!rc)
        rc = archive_exec(a, set);
    if (!rc)
        rc = archive_exec(a, "COMMIT");
    if (rc)
        sqlite3_exec(a->db, "ROLLBACK", NULL, NULL, NULL);
    return rc;
}

pseq_result_t archive_open_catalog(pseq_archive_t *a, const char *path, int create, int writable)
{
    int flags = (writable || create ? SQLITE_OPEN_READWRITE : SQLITE_OPEN_READONLY) |
                (create ? SQLITE_OPEN_CREATE : 0) | SQLITE_OPEN_NOMUTEX;
    if (sqlite3_open_v2(path, &a->db, flags, NULL) != SQLITE_OK)
        return archive_report(a, a->db ? PSEQ_ERR_IO : PSEQ_ERR_OUT_OF_MEMORY, "%s: %s", path,
                              a->db ? sqlite3_errmsg(a->db) : "out of memory");
    sqlite3_busy_timeout(a->db, ARCHIVE_BUSY_TIMEOUT_MS);
    /* Read the identity and version first: a damaged or newer catalog is
     * refused before any statement could write to it. */
    int app = 0, version = 0;
    pseq_result_t rc = pragma_int(a, "PRAGMA application_id", &app);
    if (!rc)
        rc = pragma_int(a, "PRAGMA user_version", &version);
    if (rc)
        return rc;
    if (!create && (app != PSEQ_ARCHIVE_APPLICATION_ID || version == 0))
        return archive_report(a, PSEQ_ERR_CORRUPT, "%s: an SQLite database but not a probeseq catalog", path);
    if (version > PSEQ_ARCHIVE_SCHEMA)
        return archive_report(a, PSEQ_ERR_VERSION,
                              "%s: catalog schema %d is newer than this pseq reads (%d); use a newer pseq", path,
                              version, PSEQ_ARCHIVE_SCHEMA);
    /* WAL: readers never block the writer; synchronous FULL so a commit
     * survives power loss before a --move unlinks its source. */
    if (writable || create) {
        if ((rc = archive_exec(a, "PRAGMA journal_mode = WAL")) || (rc = archive_exec(a, "PRAGMA synchronous = FULL")))
            return rc;
    }
    if ((rc = archive_exec(a, "PRAGMA foreign_keys = ON")))
        return rc;
    if (version < PSEQ_ARCHIVE_SCHEMA) {
        if (!writable && !create)
            return archive_report(a, PSEQ_ERR_VERSION, "%s: catalog schema %d needs migrating to %d (open it writable)",
                                  path, version, PSEQ_ARCHIVE_SCHEMA);
        return migrate(a, version);
    }
    return PSEQ_OK;
}

static pseq_result_t make_dir(pseq_archive_t *a, const char *path)
{
    if (mkdir(path, 0777) && errno != EEXIST)
        return archive_report(a, PSEQ_ERR_IO, "%s: cannot create the folder: %s", path, strerror(errno));
    return PSEQ_OK;
}

pseq_result_t pseq_archive_init(pseq_archive_t **out, const char *dir)
{
    pseq_archive_t *a = *out = archive_new(dir);
    if (!a)
        return PSEQ_ERR_OUT_OF_MEMORY;
    char path[4096];
    pseq_result_t rc = make_dir(a, dir);
    if (rc)
        return rc;
    if (archive_path(a, ARCHIVE_CATALOG, path, sizeof path))
        return archive_report(a, PSEQ_ERR_INVALID_ARGUMENT, "%s: path too long", dir);
    if (access(path, F_OK) == 0)
        return archive_report(a, PSEQ_ERR_EXISTS, "%s: already an archive (it has %s)", dir, ARCHIVE_CATALOG);
    char files[4096], tmp[4096];
    archive_path(a, ARCHIVE_FILES, files, sizeof files);
    archive_path(a, ARCHIVE_TMP, tmp, sizeof tmp);
    if ((rc = make_dir(a, files)) || (rc = make_dir(a, tmp)))
        return rc;
    return archive_open_catalog(a, path, 1, 1);
}

pseq_result_t pseq_archive_open(pseq_archive_t **out, const char *dir, int writable)
{
    pseq_archive_t *a = *out = archive_new(dir);
    if (!a)
        return PSEQ_ERR_OUT_OF_MEMORY;
    char path[4096];
    if (archive_path(a, ARCHIVE_CATALOG, path, sizeof path))
        return archive_report(a, PSEQ_ERR_INVALID_ARGUMENT, "%s: path too long", dir);
    struct stat st;
    if (stat(path, &st))
        return archive_report(a, errno == ENOENT ? PSEQ_ERR_NOT_FOUND : PSEQ_ERR_IO,
                              "%s: not an archive (%s: %s; 'pseq archive init' makes one)", dir, ARCHIVE_CATALOG,
                              strerror(errno));
    return archive_open_catalog(a, path, 0, writable);
}

void pseq_archive_close(pseq_archive_t **a)
{
    if (!a || !*a)
        return;
    sqlite3_close((*a)->db);
    free((*a)->dir);
    free(*a);
    *a = NULL;
}

const char *pseq_archive_message(const pseq_archive_t *a)
{
    return a ? a->message : "out of memory";
}
