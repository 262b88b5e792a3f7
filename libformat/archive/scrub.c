/* scrub.c — `pseq archive scrub`: re-read every file, check each record
 * (pseq_verify: headers, payload hashes, layouts), each record's hash
 * against the one catalogued at add, and the file's SHA-256; record when it
 * was checked and what was found. Damage is reported, never repaired. A run
 * notes the last id it finished, so an interrupted run resumes there
 * (spec/archive.md §5). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "archive_internal.h"
#include "libformat/util/utc_time.h"

typedef struct scrub {
    pseq_archive_t *a;
    const pseq_archive_scrub_options_t *o;
    pseq_archive_scrub_report_t *rep;
    const char *id, *path;
    uint64_t bytes_before, bytes_total;
    double started;
    sqlite3_stmt *finding;
    uint64_t findings;
    char now[32];
} scrub_t;

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void found(scrub_t *s, uint64_t offset, const char *kind, const char *problem)
{
    s->findings++;
    pseq_archive_damage_t d = { s->id, s->path, offset, kind ? kind : "file", problem };
    if (s->o->damage)
        s->o->damage(s->o->user, &d);
    sqlite3_stmt *st = s->finding;
    sqlite3_bind_text(st, 1, s->id, -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 2, s->now, -1, SQLITE_TRANSIENT);
    if (offset != UINT64_MAX)
        sqlite3_bind_int64(st, 3, (sqlite3_int64)offset);
    if (kind)
        sqlite3_bind_text(st, 4, kind, -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st, 5, problem, -1, SQLITE_TRANSIENT);
    sqlite3_step(st);
    sqlite3_reset(st);
    sqlite3_clear_bindings(st);
}

static void verify_problem(void *user, const pseq_problem_t *p)
{
    scrub_t *s = user;
    found(s, p->offset, p->kind ? pseq_kind_name(p->kind) : NULL, p->message);
}

static void digest_progress(void *user, uint64_t bytes)
{
    scrub_t *s = user;
    if (s->o->progress)
        s->o->progress(s->o->user, s->bytes_before + bytes, s->bytes_total, now_s() - s->started);
}

/* The records of the file against those catalogued when it was added. */
static void compare_records(scrub_t *s)
{
    pseq_reader_t *r = NULL;
    if (pseq_reader_open(&r, s->path, NULL, 0)) {
        pseq_reader_close(&r); /* pseq_verify has said why */
        return;
    }
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(s->a->db, "SELECT ordinal, offset, kind, xxh3 FROM records WHERE file_id = ?1 ORDER BY ordinal",
                           -1, &st, NULL) == SQLITE_OK) {
        sqlite3_bind_text(st, 1, s->id, -1, SQLITE_TRANSIENT);
        size_t seen = 0;
        while (sqlite3_step(st) == SQLITE_ROW) {
            size_t i = (size_t)sqlite3_column_int64(st, 0);
            uint64_t offset = (uint64_t)sqlite3_column_int64(st, 1);
            const char *kind = pseq_kind_name((uint16_t)sqlite3_column_int(st, 2));
            const char *want = (const char *)sqlite3_column_text(st, 3);
            pseq_record_info_t info;
            char hash[17], problem[256];
            seen++;
            if (pseq_reader_info(r, i, &info) || info.offset != offset) {
                snprintf(problem, sizeof problem, "record %zu is no longer at this offset", i);
                found(s, offset, kind, problem);
                continue;
            }
            snprintf(hash, sizeof hash, "%016llx", (unsigned long long)info.payload_hash);
            if (strcmp(hash, want)) {
                snprintf(problem, sizeof problem, "payload hash %s, catalogued %s", hash, want);
                found(s, offset, kind, problem);
            }
        }
        if (seen != pseq_reader_count(r)) {
            char problem[128];
            snprintf(problem, sizeof problem, "%zu records, catalogued %zu", pseq_reader_count(r), seen);
            found(s, UINT64_MAX, NULL, problem);
        }
    }
    sqlite3_finalize(st);
    pseq_reader_close(&r);
}

static pseq_result_t scrub_file(scrub_t *s, const char *sha256, uint64_t size)
{
    pseq_archive_t *a = s->a;
    s->findings = 0;
    pseq_utc_now(s->now);
    /* Findings are written as they come, each its own commit (they are rare);
     * the file is read outside any transaction, so adds go on meanwhile. */
    pseq_result_t rc = PSEQ_OK;
    sqlite3_stmt *del = NULL;
    if (sqlite3_prepare_v2(a->db, "DELETE FROM scrub_findings WHERE file_id = ?1", -1, &del, NULL) == SQLITE_OK) {
        sqlite3_bind_text(del, 1, s->id, -1, SQLITE_TRANSIENT);
        sqlite3_step(del);
    }
    sqlite3_finalize(del);
    struct stat st;
    char result[128];
    if (stat(s->path, &st)) {
        s->rep->missing++;
        found(s, UINT64_MAX, NULL, "the file is missing");
        snprintf(result, sizeof result, "missing");
    } else {
        char got[65], xxh3[33];
        uint64_t bytes = 0;
        pseq_result_t d = archive_digest_file(a, s->path, -1, s->o->max_rate_mb_s, got, xxh3, &bytes,
                                              digest_progress, s);
        pseq_verify_report_t vr;
        pseq_verify(s->path, NULL, verify_problem, s, &vr);
        compare_records(s);
        char problem[256];
        if (d)
            found(s, UINT64_MAX, NULL, a->message);
        else if (strcmp(got, sha256)) {
            snprintf(problem, sizeof problem, "SHA-256 %s, catalogued %s", got, sha256);
            found(s, UINT64_MAX, NULL, problem);
        }
        if (bytes != size) {
            snprintf(problem, sizeof problem, "%llu bytes, catalogued %llu", (unsigned long long)bytes,
                     (unsigned long long)size);
            found(s, UINT64_MAX, NULL, problem);
        }
        s->rep->bytes += bytes;
        s->rep->damaged_records += vr.bad_records;
        if (s->findings)
            s->rep->damaged_files++;
        snprintf(result, sizeof result, s->findings ? "damaged: %llu finding(s)" : "ok",
                 (unsigned long long)s->findings);
    }
    s->rep->files++;
    if ((rc = archive_exec(a, "BEGIN IMMEDIATE")))
        return rc;
    sqlite3_stmt *up = NULL;
    if (sqlite3_prepare_v2(a->db, "UPDATE files SET last_checked = ?2, last_result = ?3 WHERE id = ?1", -1, &up,
                           NULL) == SQLITE_OK) {
        sqlite3_bind_text(up, 1, s->id, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(up, 2, s->now, -1, SQLITE_TRANSIENT);
        sqlite3_bind_text(up, 3, result, -1, SQLITE_TRANSIENT);
        sqlite3_step(up);
    }
    sqlite3_finalize(up);
    return PSEQ_OK; /* the caller notes the run's position and commits */
}

/* The run to continue (resume) or a new one; *after is the last id done. */
static pseq_result_t start_run(pseq_archive_t *a, int resume, sqlite3_int64 *run, char *after, size_t size,
                               int *resumed)
{
    *after = 0;
    *resumed = 0;
    sqlite3_stmt *st = NULL;
    if (resume &&
        sqlite3_prepare_v2(a->db, "SELECT run, last_id FROM scrub_runs WHERE finished IS NULL ORDER BY run DESC LIMIT 1",
                           -1, &st, NULL) == SQLITE_OK &&
        sqlite3_step(st) == SQLITE_ROW) {
        *run = sqlite3_column_int64(st, 0);
        snprintf(after, size, "%s", (const char *)sqlite3_column_text(st, 1));
        *resumed = 1;
        sqlite3_finalize(st);
        return PSEQ_OK;
    }
    sqlite3_finalize(st);
    char now[32];
    pseq_utc_now(now);
    if (sqlite3_prepare_v2(a->db, "INSERT INTO scrub_runs (started) VALUES (?1)", -1, &st, NULL) != SQLITE_OK)
        return archive_sql_fail(a, "scrub run");
    sqlite3_bind_text(st, 1, now, -1, SQLITE_TRANSIENT);
    int rc = sqlite3_step(st);
    sqlite3_finalize(st);
    if (rc != SQLITE_DONE)
        return archive_sql_fail(a, "scrub run");
    *run = sqlite3_last_insert_rowid(a->db);
    return PSEQ_OK;
}

static pseq_result_t total_after(pseq_archive_t *a, const char *after, uint64_t *bytes)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(a->db, "SELECT coalesce(sum(size), 0) FROM files WHERE id > ?1", -1, &st, NULL) != SQLITE_OK)
        return archive_sql_fail(a, "scrub");
    sqlite3_bind_text(st, 1, after, -1, SQLITE_TRANSIENT);
    *bytes = sqlite3_step(st) == SQLITE_ROW ? (uint64_t)sqlite3_column_int64(st, 0) : 0;
    sqlite3_finalize(st);
    return PSEQ_OK;
}

pseq_result_t pseq_archive_scrub(pseq_archive_t *a, const pseq_archive_scrub_options_t *o,
                                 pseq_archive_scrub_report_t *rep)
{
    memset(rep, 0, sizeof *rep);
    a->message[0] = 0;
    sqlite3_int64 run = 0;
    char last[PSEQ_ARCHIVE_ID_CHARS + 1];
    scrub_t s = { .a = a, .o = o, .rep = rep, .started = now_s() };
    pseq_result_t rc = start_run(a, o->resume, &run, last, sizeof last, &rep->resumed);
    if (!rc)
        rc = total_after(a, last, &s.bytes_total);
    sqlite3_stmt *next = NULL, *mark = NULL;
    if (!rc && (sqlite3_prepare_v2(a->db, "SELECT id, path, sha256, size FROM files WHERE id > ?1 ORDER BY id LIMIT 1",
                                   -1, &next, NULL) != SQLITE_OK ||
                sqlite3_prepare_v2(a->db,
                                   "INSERT INTO scrub_findings (file_id, checked, offset, kind, problem) VALUES "
                                   "(?1, ?2, ?3, ?4, ?5)",
                                   -1, &s.finding, NULL) != SQLITE_OK ||
                sqlite3_prepare_v2(a->db, "UPDATE scrub_runs SET last_id = ?2 WHERE run = ?1", -1, &mark, NULL) !=
                    SQLITE_OK))
        rc = archive_sql_fail(a, "scrub");
    while (!rc) {
        sqlite3_bind_text(next, 1, last, -1, SQLITE_TRANSIENT);
        int step = sqlite3_step(next);
        if (step == SQLITE_DONE)
            break;
        if (step != SQLITE_ROW) {
            rc = archive_sql_fail(a, "scrub");
            break;
        }
        char id[PSEQ_ARCHIVE_ID_CHARS + 1], path[4096], sha256[65];
        snprintf(id, sizeof id, "%s", (const char *)sqlite3_column_text(next, 0));
        archive_path(a, (const char *)sqlite3_column_text(next, 1), path, sizeof path);
        snprintf(sha256, sizeof sha256, "%s", (const char *)sqlite3_column_text(next, 2));
        uint64_t size = (uint64_t)sqlite3_column_int64(next, 3);
        sqlite3_reset(next);
        s.id = id;
        s.path = path;
        if ((rc = scrub_file(&s, sha256, size)))
            break;
        sqlite3_bind_int64(mark, 1, run);
        sqlite3_bind_text(mark, 2, id, -1, SQLITE_TRANSIENT);
        sqlite3_step(mark);
        sqlite3_reset(mark);
        if ((rc = archive_exec(a, "COMMIT")))
            break;
        s.bytes_before += size;
        snprintf(last, sizeof last, "%s", id);
    }
    if (rc && sqlite3_get_autocommit(a->db) == 0)
        sqlite3_exec(a->db, "ROLLBACK", NULL, NULL, NULL);
    sqlite3_finalize(next), sqlite3_finalize(mark), sqlite3_finalize(s.finding);
    if (!rc) {
        char sql[128], now[32];
        pseq_utc_now(now);
        snprintf(sql, sizeof sql, "UPDATE scrub_runs SET finished = '%s' WHERE run = %lld", now, (long long)run);
        rc = archive_exec(a, sql);
    }
    if (!rc && rep->damaged_files + rep->missing)
        rc = archive_report(a, PSEQ_ERR_CHECKSUM, "%llu damaged and %llu missing file(s)",
                            (unsigned long long)rep->damaged_files, (unsigned long long)rep->missing);
    return rc;
}
