/* query.c — reading the catalog: ls/find with filters (each on an index,
 * spec/archive.md §3.2), one entry by id or prefix, its lineage, its session
 * keys and cameras, and the file an id resolves to. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "archive_internal.h"

const char archive_entry_columns[] =
    "files.id, sha256, xxh3_128, location, path, original_name, added, name, date, place, rig, operator, kind, "
    "made_by, axis, last_checked, last_result, size, records, cameras, frames, probes, time_first_us, "
    "time_last_us, probe_width, probe_height, volume_slices, volume_width, volume_height, path_length_m";
#define ENTRY_TEXT_COLUMNS 17

void archive_entry_from_row(sqlite3_stmt *st, pseq_archive_entry_t *e)
{
    const char **text[ENTRY_TEXT_COLUMNS] = { &e->id,   &e->sha256,       &e->xxh3_128,    &e->location,
                                              &e->path, &e->original_name, &e->added,      &e->name,
                                              &e->date, &e->place,        &e->rig,         &e->operator_name,
                                              &e->kind, &e->made_by,      &e->axis,        &e->last_checked,
                                              &e->last_result };
    for (int i = 0; i < ENTRY_TEXT_COLUMNS; i++)
        *text[i] = (const char *)sqlite3_column_text(st, i);
    int64_t *num[] = { &e->size,          &e->records,      &e->cameras,       &e->frames,
                       &e->probes,        &e->time_first_us, &e->time_last_us, &e->probe_width,
                       &e->probe_height,  &e->volume_slices, &e->volume_width, &e->volume_height };
    for (size_t i = 0; i < sizeof num / sizeof *num; i++)
        *num[i] = sqlite3_column_int64(st, ENTRY_TEXT_COLUMNS + (int)i);
    e->path_length_m = sqlite3_column_double(st, ENTRY_TEXT_COLUMNS + (int)(sizeof num / sizeof *num));
}

pseq_result_t archive_lookup_id(pseq_archive_t *a, const char *id, char full[PSEQ_ARCHIVE_ID_CHARS + 1])
{
    size_t n = strlen(id);
    int hex = n >= 6 && n <= PSEQ_ARCHIVE_ID_CHARS;
    for (size_t i = 0; hex && i < n; i++)
        hex = (id[i] >= '0' && id[i] <= '9') || (id[i] >= 'a' && id[i] <= 'f');
    if (!hex)
        return archive_report(a, PSEQ_ERR_INVALID_ARGUMENT, "'%s' is not an archive id (6 to %d hex digits)", id,
                              PSEQ_ARCHIVE_ID_CHARS);
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(a->db, "SELECT id FROM files WHERE id >= ?1 AND id < ?1 || 'g' ORDER BY id LIMIT 2", -1,
                           &st, NULL) != SQLITE_OK)
        return archive_sql_fail(a, "lookup");
    sqlite3_bind_text(st, 1, id, -1, SQLITE_TRANSIENT);
    int found = 0, rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW)
        if (found++ == 0)
            snprintf(full, PSEQ_ARCHIVE_ID_CHARS + 1, "%s", (const char *)sqlite3_column_text(st, 0));
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE)
        return archive_sql_fail(a, "lookup");
    if (!found)
        return archive_report(a, PSEQ_ERR_NOT_FOUND, "%s: no entry %s", a->dir, id);
    if (found > 1)
        return archive_report(a, PSEQ_ERR_INVALID_ARGUMENT, "%s: '%s' names more than one entry; give more digits",
                              a->dir, id);
    return PSEQ_OK;
}

/* The query's SQL, with its parameters in order. */
static pseq_result_t prepare_query(pseq_archive_t *a, const pseq_archive_query_t *q, const char *prefix,
                                   sqlite3_stmt **st)
{
    static const pseq_archive_query_t none = { 0 };
    if (!q)
        q = &none;
    char sql[4096], derived[PSEQ_ARCHIVE_ID_CHARS + 1] = "";
    if (q->derived_from) {
        pseq_result_t rc = archive_lookup_id(a, q->derived_from, derived);
        if (rc)
            return rc;
    }
    int n = snprintf(sql, sizeof sql, "%sSELECT %s FROM files WHERE 1", prefix, archive_entry_columns);
    const char *values[6];
    int count = 0;
#define FILTER(member, clause)                                                                                    \
    if (q->member) {                                                                                              \
        n += snprintf(sql + n, sizeof sql - (size_t)n, " AND " clause);                                            \
        values[count++] = q->member;                                                                              \
    }
    FILTER(place, "place = ?")
    FILTER(rig, "rig = ?")
    FILTER(kind, "kind = ?")
    FILTER(after, "day >= ?")
    FILTER(before, "day < ?")
#undef FILTER
    if (q->derived_from) {
        n += snprintf(sql + n, sizeof sql - (size_t)n,
                      " AND files.id IN (WITH RECURSIVE d(id) AS (SELECT child_id FROM lineage WHERE parent_id = ? "
                      "UNION SELECT l.child_id FROM lineage l JOIN d ON l.parent_id = d.id) SELECT id FROM d)");
        values[count++] = derived;
    }
    snprintf(sql + n, sizeof sql - (size_t)n, " ORDER BY day, files.id");
    if (sqlite3_prepare_v2(a->db, sql, -1, st, NULL) != SQLITE_OK)
        return archive_sql_fail(a, "query");
    for (int i = 0; i < count; i++)
        sqlite3_bind_text(*st, i + 1, values[i], -1, SQLITE_TRANSIENT);
    return PSEQ_OK;
}

static pseq_result_t each_entry(pseq_archive_t *a, sqlite3_stmt *st, pseq_archive_entry_fn fn, void *user)
{
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
        pseq_archive_entry_t e;
        archive_entry_from_row(st, &e);
        if (fn(user, &e))
            break;
    }
    pseq_result_t out = rc == SQLITE_ROW || rc == SQLITE_DONE ? PSEQ_OK : archive_sql_fail(a, "query");
    sqlite3_finalize(st);
    return out;
}

pseq_result_t pseq_archive_find(pseq_archive_t *a, const pseq_archive_query_t *q, pseq_archive_entry_fn fn,
                                void *user)
{
    sqlite3_stmt *st = NULL;
    pseq_result_t rc = prepare_query(a, q, "", &st);
    return rc ? rc : each_entry(a, st, fn, user);
}

pseq_result_t pseq_archive_explain(pseq_archive_t *a, const pseq_archive_query_t *q, pseq_archive_line_fn fn,
                                   void *user)
{
    sqlite3_stmt *st = NULL;
    pseq_result_t rc = prepare_query(a, q, "EXPLAIN QUERY PLAN ", &st);
    if (rc)
        return rc;
    int s;
    while ((s = sqlite3_step(st)) == SQLITE_ROW)
        fn(user, (const char *)sqlite3_column_text(st, 3));
    sqlite3_finalize(st);
    return s == SQLITE_DONE ? PSEQ_OK : archive_sql_fail(a, "explain");
}

pseq_result_t pseq_archive_get(pseq_archive_t *a, const char *id, pseq_archive_entry_fn fn, void *user)
{
    char full[PSEQ_ARCHIVE_ID_CHARS + 1], sql[1024];
    pseq_result_t rc = archive_lookup_id(a, id, full);
    if (rc)
        return rc;
    snprintf(sql, sizeof sql, "SELECT %s FROM files WHERE id = ?1", archive_entry_columns);
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(a->db, sql, -1, &st, NULL) != SQLITE_OK)
        return archive_sql_fail(a, "query");
    sqlite3_bind_text(st, 1, full, -1, SQLITE_TRANSIENT);
    return each_entry(a, st, fn, user);
}

/* Walk the lineage one way: ancestors (up) or descendants, depth first. */
static pseq_result_t lineage_walk(pseq_archive_t *a, const char *id, int up, int depth, pseq_archive_lineage_fn fn,
                                  void *user)
{
    if (depth > 64) /* a cycle cannot arise from digests; names might make one */
        return PSEQ_OK;
    char sql[2048];
    snprintf(sql, sizeof sql,
             "SELECT %s, lineage.tool, lineage.input_name, lineage.matched_by FROM lineage LEFT JOIN files ON "
             "files.id = lineage.%s WHERE lineage.%s = ?1 ORDER BY lineage.rowid",
             archive_entry_columns, up ? "parent_id" : "child_id", up ? "child_id" : "parent_id");
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(a->db, sql, -1, &st, NULL) != SQLITE_OK)
        return archive_sql_fail(a, "lineage");
    sqlite3_bind_text(st, 1, id, -1, SQLITE_TRANSIENT);
    int rc;
    pseq_result_t out = PSEQ_OK;
    while (!out && (rc = sqlite3_step(st)) == SQLITE_ROW) {
        pseq_archive_entry_t e;
        archive_entry_from_row(st, &e);
        int base = ENTRY_TEXT_COLUMNS + 13;
        const char *tool = (const char *)sqlite3_column_text(st, base);
        const char *name = (const char *)sqlite3_column_text(st, base + 1);
        char how[256];
        snprintf(how, sizeof how, "%s (matched by %s)", tool ? tool : "?",
                 sqlite3_column_text(st, base + 2) ? (const char *)sqlite3_column_text(st, base + 2) : "?");
        fn(user, up ? -depth : depth, how, name, e.id ? &e : NULL);
        if (e.id) {
            char next[PSEQ_ARCHIVE_ID_CHARS + 1];
            snprintf(next, sizeof next, "%s", e.id);
            out = lineage_walk(a, next, up, depth + 1, fn, user);
        }
    }
    sqlite3_finalize(st);
    return out;
}

pseq_result_t pseq_archive_lineage(pseq_archive_t *a, const char *id, pseq_archive_lineage_fn fn, void *user)
{
    char full[PSEQ_ARCHIVE_ID_CHARS + 1];
    pseq_result_t rc = archive_lookup_id(a, id, full);
    if (!rc)
        rc = lineage_walk(a, full, 1, 1, fn, user);
    if (!rc)
        rc = lineage_walk(a, full, 0, 1, fn, user);
    return rc;
}

pseq_result_t pseq_archive_details(pseq_archive_t *a, const char *id, pseq_archive_line_fn fn, void *user)
{
    char full[PSEQ_ARCHIVE_ID_CHARS + 1];
    pseq_result_t rc = archive_lookup_id(a, id, full);
    if (rc)
        return rc;
    static const char *const queries[] = {
        "SELECT 'session ' || key || '=' || value FROM session_keys WHERE file_id = ?1 ORDER BY ordinal",
        "SELECT printf('camera %d %s: %dx%d, %d bits, band %d', camera, name, width, height, bit_depth, band) "
        "FROM cameras WHERE file_id = ?1 ORDER BY camera",
        "SELECT printf('provenance %d: %s, %s', ordinal, coalesce(tool, '?'), coalesce(command, '')) "
        "FROM provenance WHERE file_id = ?1 ORDER BY ordinal",
        "SELECT printf('scrub %s: %s record at offset %s: %s', checked, coalesce(kind, 'file'), "
        "coalesce(offset, '-'), problem) FROM scrub_findings WHERE file_id = ?1 ORDER BY rowid",
    };
    for (size_t q = 0; q < sizeof queries / sizeof *queries; q++) {
        sqlite3_stmt *st = NULL;
        if (sqlite3_prepare_v2(a->db, queries[q], -1, &st, NULL) != SQLITE_OK)
            return archive_sql_fail(a, "details");
        sqlite3_bind_text(st, 1, full, -1, SQLITE_TRANSIENT);
        int s;
        while ((s = sqlite3_step(st)) == SQLITE_ROW)
            fn(user, (const char *)sqlite3_column_text(st, 0));
        sqlite3_finalize(st);
        if (s != SQLITE_DONE)
            return archive_sql_fail(a, "details");
    }
    return PSEQ_OK;
}

typedef struct resolved {
    pseq_archive_t *a;
    char *path;
} resolved_t;

static int take_path(void *user, const pseq_archive_entry_t *e)
{
    resolved_t *r = user;
    size_t n = strlen(r->a->dir) + strlen(e->path) + 2;
    if ((r->path = malloc(n)))
        snprintf(r->path, n, "%s/%s", r->a->dir, e->path);
    return 1;
}

pseq_result_t pseq_archive_resolve(pseq_archive_t *a, const char *id, char **path)
{
    resolved_t r = { a, NULL };
    *path = NULL;
    pseq_result_t rc = pseq_archive_get(a, id, take_path, &r);
    if (!rc && !r.path)
        return archive_report(a, PSEQ_ERR_OUT_OF_MEMORY, "out of memory");
    *path = r.path;
    return rc;
}
