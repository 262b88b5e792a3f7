/* archive_internal.h — what the files of libpseq-archive share: the handle,
 * the one message reporter, SQL helpers and the file digests. Never installed. */
#ifndef PSEQ_ARCHIVE_INTERNAL_H
#define PSEQ_ARCHIVE_INTERNAL_H

#include <sqlite3.h>
#include <stdint.h>

#include "pseq_archive.h"

#define ARCHIVE_CATALOG "catalog.sqlite"
#define ARCHIVE_FILES "files" /* the layout's root, spec/archive.md §2 */
#define ARCHIVE_TMP "tmp"     /* files being added */
/* How long a writer waits for another's transaction (8 concurrent adds of
 * large files each hold the write lock only for their inserts). */
#define ARCHIVE_BUSY_TIMEOUT_MS 120000

struct pseq_archive {
    sqlite3 *db;
    char *dir;
    char message[1024];
};

/* Format the message, return `code` (the library's one error voice). */
pseq_result_t archive_report(pseq_archive_t *a, pseq_result_t code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* The same for a failed SQLite call: "catalog.sqlite: <what>: <sqlite message>". */
pseq_result_t archive_sql_fail(pseq_archive_t *a, const char *what);

/* A new handle for `dir` (no database yet); NULL when out of memory. */
pseq_archive_t *archive_new(const char *dir);
/* Open the catalog file `path` with the project's settings and check its
 * schema (catalog.c). `create`: a new catalog. */
pseq_result_t archive_open_catalog(pseq_archive_t *a, const char *path, int create, int writable);
/* "<dir>/<relative>" into out; -1 when too long. */
int archive_path(const pseq_archive_t *a, const char *relative, char *out, size_t size);

/* Run SQL without results; PSEQ_OK or the failure reported. */
pseq_result_t archive_exec(pseq_archive_t *a, const char *sql);

/* Whole-file digests, computed in one pass (digest.c). Text forms are
 * lower-case hex: sha256 64 digits, xxh3_128 32. */
typedef struct archive_digest archive_digest_t;
archive_digest_t *archive_digest_new(void);
void archive_digest_update(archive_digest_t *d, const void *data, size_t size);
/* Finish into the text forms and free the state. */
int archive_digest_finish(archive_digest_t *d, char sha256[65], char xxh3_128[33]);
void archive_digest_free(archive_digest_t *d);
/* Read `path` whole through the digests, at most `max_rate_mb_s` (0: no
 * limit), optionally copying every byte to `copy_fd` (-1: none). progress may be NULL. */
pseq_result_t archive_digest_file(pseq_archive_t *a, const char *path, int copy_fd, double max_rate_mb_s,
                                  char sha256[65], char xxh3_128[33], uint64_t *bytes,
                                  void (*progress)(void *user, uint64_t bytes), void *user);

/* Catalogue the container at `relative` (already in the layout), whose
 * digests are known, inside the caller's transaction (describe.c).
 * `original_name` and `added` as they go in the catalog. */
pseq_result_t archive_catalogue(pseq_archive_t *a, const char *relative, const char *original_name,
                                const char *added, const char *sha256, const char *xxh3_128, uint64_t size);

/* The day of a session date ("2026-03-01T10:00Z" → "2026-03-01"), or ""
 * when it is not an ISO 8601 date ("simulated"). */
void archive_session_day(const char *date, char day[11]);
/* Where a container with this session date, original name and digest lives
 * in the layout (spec/archive.md §2): "files/<date>/<stem>-<id>.pseq". */
int archive_layout_path(const char *date, const char *original_name, const char *sha256, char *out, size_t size);

/* The entry columns in pseq_archive_entry_t order, and their reading from a
 * statement whose first columns are those (query.c). */
extern const char archive_entry_columns[];
void archive_entry_from_row(sqlite3_stmt *st, pseq_archive_entry_t *e);
/* Resolve an id or unique prefix to the full id (query.c). */
pseq_result_t archive_lookup_id(pseq_archive_t *a, const char *id, char full[PSEQ_ARCHIVE_ID_CHARS + 1]);

#endif /* PSEQ_ARCHIVE_INTERNAL_H */
