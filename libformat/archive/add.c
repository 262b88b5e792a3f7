/* add.c — `pseq archive add`: a container goes into the layout and the
 * catalog so that a kill at any moment loses nothing. The bytes are copied
 * (or hard-linked) to a temporary name while their digests are computed,
 * fsynced, verified record by record (pseq_verify), renamed to their place
 * in the layout, and catalogued in one transaction; a move unlinks its
 * source only after the commit (spec/archive.md §4). */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "archive_internal.h"
#include "pseq_records.h"
#include "libformat/util/utc_time.h"

/* The first problem pseq_verify found, to name the damaged record. */
typedef struct first_problem {
    int seen;
    uint64_t offset;
    uint16_t kind;
    char message[512];
} first_problem_t;

static void keep_first(void *user, const pseq_problem_t *p)
{
    first_problem_t *f = user;
    if (f->seen++)
        return;
    f->offset = p->offset;
    f->kind = p->kind;
    snprintf(f->message, sizeof f->message, "%s", p->message);
}

/* Temporary files of adds that were killed: their process is gone. */
static void remove_stale_temporaries(const pseq_archive_t *a)
{
    char dir[4096];
    if (archive_path(a, ARCHIVE_TMP, dir, sizeof dir))
        return;
    DIR *d = opendir(dir);
    if (!d)
        return;
    for (struct dirent *e; (e = readdir(d));) {
        long pid = 0;
        if (sscanf(e->d_name, "add-%ld-", &pid) != 1 || pid <= 0 || kill((pid_t)pid, 0) == 0 || errno != ESRCH)
            continue;
        char path[4096 + 256];
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        unlink(path);
    }
    closedir(d);
}

/* The folder `path` is in ("." for a bare name). */
static void folder_of(const char *path, char *dir, size_t size)
{
    snprintf(dir, size, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash)
        *slash = 0;
    else
        snprintf(dir, size, ".");
}

static int sync_folder_of(const char *path)
{
    char dir[4096];
    folder_of(path, dir, sizeof dir);
    int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0)
        return -1;
    int rc = fsync(fd);
    close(fd);
    return rc;
}

/* The session's date (spec/format.md §6.1 key "date"), for the layout. */
static void session_date(const char *path, char *date, size_t size)
{
    *date = 0;
    pseq_reader_t *r = NULL;
    size_t i;
    if (!pseq_reader_open(&r, path, NULL, 0) &&
        !pseq_reader_find(r, PSEQ_KIND_SESSION, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i)) {
        pseq_kv_list_t kv = { 0 };
        if (!pseq_read_kv(r, i, &kv) && pseq_kv_get(&kv, "date"))
            snprintf(date, size, "%s", pseq_kv_get(&kv, "date"));
        pseq_kv_list_free(r, &kv);
    }
    pseq_reader_close(&r);
}

/* Bring the file's bytes to `tmp`, with their digests. */
static pseq_result_t stage(pseq_archive_t *a, const char *file, const char *tmp, int mode, char sha256[65],
                           char xxh3[33], uint64_t *bytes)
{
    if (mode == PSEQ_ARCHIVE_LINK) {
        if (link(file, tmp))
            return archive_report(a, PSEQ_ERR_IO,
                                  errno == EXDEV ? "%s: on another file system than the archive %s; --link needs the "
                                                   "same one (use --copy or --move)"
                                                 : "%s: cannot hard-link it into %s: %s",
                                  file, a->dir, strerror(errno));
        return archive_digest_file(a, tmp, -1, 0, sha256, xxh3, bytes, NULL, NULL);
    }
    int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0444);
    if (fd < 0)
        return archive_report(a, PSEQ_ERR_IO, "%s: %s", tmp, strerror(errno));
    pseq_result_t rc = archive_digest_file(a, file, fd, 0, sha256, xxh3, bytes, NULL, NULL);
    if (!rc && fsync(fd))
        rc = archive_report(a, PSEQ_ERR_IO, "%s: fsync: %s", tmp, strerror(errno));
    if (close(fd) && !rc)
        rc = archive_report(a, PSEQ_ERR_IO, "%s: close: %s", tmp, strerror(errno));
    return rc;
}

/* A damaged container is refused, naming its first damaged record. */
static pseq_result_t check_container(pseq_archive_t *a, const char *file, const char *staged)
{
    first_problem_t first = { 0 };
    pseq_verify_report_t rep;
    pseq_result_t rc = pseq_verify(staged, NULL, keep_first, &first, &rep);
    if (!rc)
        return PSEQ_OK;
    const char *kind = first.kind ? pseq_kind_name(first.kind) : NULL;
    return archive_report(a, rc,
                          "%s: damaged, not added: %s record at offset %llu: %s (%llu problem(s); 'pseq verify %s' "
                          "lists them)",
                          file, kind ? kind : "a", (unsigned long long)first.offset,
                          first.seen ? first.message : pseq_strerror(rc), (unsigned long long)rep.problems, file);
}

static pseq_result_t find_duplicate(pseq_archive_t *a, const char *sha256, char *id, int *found)
{
    sqlite3_stmt *st = NULL;
    *found = 0;
    if (sqlite3_prepare_v2(a->db, "SELECT id, path FROM files WHERE sha256 = ?1", -1, &st, NULL) != SQLITE_OK)
        return archive_sql_fail(a, "duplicate check");
    sqlite3_bind_text(st, 1, sha256, -1, SQLITE_TRANSIENT);
    int rc = sqlite3_step(st);
    if (rc == SQLITE_ROW) {
        *found = 1;
        snprintf(id, PSEQ_ARCHIVE_ID_CHARS + 1, "%s", (const char *)sqlite3_column_text(st, 0));
    }
    sqlite3_finalize(st);
    return rc == SQLITE_ROW || rc == SQLITE_DONE ? PSEQ_OK : archive_sql_fail(a, "duplicate check");
}

static pseq_result_t make_folder_of(pseq_archive_t *a, const char *path)
{
    char dir[4096];
    folder_of(path, dir, sizeof dir);
    if (mkdir(dir, 0777) && errno != EEXIST)
        return archive_report(a, PSEQ_ERR_IO, "%s: cannot create the folder: %s", dir, strerror(errno));
    return PSEQ_OK;
}

/* Place the staged file and catalogue it, in one transaction. */
static pseq_result_t commit(pseq_archive_t *a, const char *file, const char *tmp, const char *sha256,
                            const char *xxh3, uint64_t bytes, pseq_archive_added_t *added)
{
    char date[64], final[4096], relative[4096], now[32];
    session_date(tmp, date, sizeof date);
    if (archive_layout_path(date, file, sha256, relative, sizeof relative) ||
        archive_path(a, relative, final, sizeof final))
        return archive_report(a, PSEQ_ERR_INVALID_ARGUMENT, "%s: path too long", file);
    pseq_result_t rc = make_folder_of(a, final);
    if (rc || (rc = archive_exec(a, "BEGIN IMMEDIATE")))
        return rc;
    int found = 0;
    rc = find_duplicate(a, sha256, added->id, &found);
    if (!rc && found) {
        added->duplicate = 1;
        return archive_exec(a, "ROLLBACK");
    }
    /* The file is in place before the commit that names it: a kill between
     * the two leaves a complete file the catalog does not know (added again,
     * or by rebuild), never a catalog entry without its file. */
    int placed = 0;
    if (!rc) {
        if (rename(tmp, final))
            rc = archive_report(a, PSEQ_ERR_IO, "%s: %s", final, strerror(errno));
        else if ((placed = 1, sync_folder_of(final)))
            rc = archive_report(a, PSEQ_ERR_IO, "%s: fsync of its folder: %s", final, strerror(errno));
    }
    const char *slash = strrchr(file, '/');
    pseq_utc_now(now);
    if (!rc)
        rc = archive_catalogue(a, relative, slash ? slash + 1 : file, now, sha256, xxh3, bytes);
    if (!rc)
        rc = archive_exec(a, "COMMIT");
    if (rc) {
        sqlite3_exec(a->db, "ROLLBACK", NULL, NULL, NULL);
        if (placed)
            unlink(final);
        return rc;
    }
    snprintf(added->id, sizeof added->id, "%.*s", PSEQ_ARCHIVE_ID_CHARS, sha256);
    snprintf(added->path, sizeof added->path, "%s", relative);
    return PSEQ_OK;
}

pseq_result_t pseq_archive_add(pseq_archive_t *a, const char *file, int mode, pseq_archive_added_t *added)
{
    memset(added, 0, sizeof *added);
    a->message[0] = 0;
    struct stat st;
    if (stat(file, &st))
        return archive_report(a, PSEQ_ERR_IO, "%s: %s", file, strerror(errno));
    if (!S_ISREG(st.st_mode))
        return archive_report(a, PSEQ_ERR_INVALID_ARGUMENT, "%s: not a regular file", file);
    char tmpdir[4096], tmp[4096 + 64];
    if (archive_path(a, ARCHIVE_TMP, tmpdir, sizeof tmpdir) || access(tmpdir, W_OK))
        return archive_report(a, PSEQ_ERR_IO, "%s/%s: cannot write there: %s", a->dir, ARCHIVE_TMP, strerror(errno));
    remove_stale_temporaries(a);
    static unsigned serial;
    snprintf(tmp, sizeof tmp, "%s/add-%ld-%u.pseq", tmpdir, (long)getpid(), serial++);
    char sha256[65], xxh3[33];
    pseq_result_t rc = stage(a, file, tmp, mode, sha256, xxh3, &added->bytes);
    if (!rc)
        rc = check_container(a, file, tmp);
    if (!rc)
        rc = commit(a, file, tmp, sha256, xxh3, added->bytes, added);
    unlink(tmp); /* gone already when placed */
    if (!rc && !added->duplicate && mode == PSEQ_ARCHIVE_MOVE && unlink(file))
        return archive_report(a, PSEQ_ERR_IO, "%s: added as %s, but could not remove the source: %s", file,
                              added->id, strerror(errno));
    return rc;
}
