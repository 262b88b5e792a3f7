/* rebuild.c — `pseq archive rebuild`: a new catalog from the files of the
 * layout alone (spec/archive.md §2: files/<day>/<stem>-<id>.pseq). The
 * previous catalog, if any, is renamed aside and kept, never overwritten. */
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "archive_internal.h"
#include "libformat/util/utc_time.h"

/* files/<day>/<stem>-<id>.pseq → the original name "<stem>.pseq". */
static int original_name_of(const char *file, char *out, size_t size)
{
    size_t n = strlen(file);
    if (n < PSEQ_ARCHIVE_ID_CHARS + 7 || strcmp(file + n - 5, ".pseq") ||
        file[n - 5 - PSEQ_ARCHIVE_ID_CHARS - 1] != '-')
        return -1;
    snprintf(out, size, "%.*s.pseq", (int)(n - 5 - PSEQ_ARCHIVE_ID_CHARS - 1), file);
    return 0;
}

static pseq_result_t add_file(pseq_archive_t *a, const char *day, const char *file,
                              pseq_archive_rebuild_report_t *rep)
{
    char relative[4096], path[4096], original[1024], sha256[65], xxh3[33], added[32];
    snprintf(relative, sizeof relative, "%s/%s/%s", ARCHIVE_FILES, day, file);
    archive_path(a, relative, path, sizeof path);
    struct stat st;
    if (original_name_of(file, original, sizeof original) || stat(path, &st) || !S_ISREG(st.st_mode)) {
        rep->skipped++;
        return PSEQ_OK;
    }
    uint64_t bytes = 0;
    pseq_result_t rc = archive_digest_file(a, path, -1, 0, sha256, xxh3, &bytes, NULL, NULL);
    if (rc)
        return rc;
    pseq_utc_format(st.st_mtime, added);
    if ((rc = archive_exec(a, "SAVEPOINT one_file")))
        return rc;
    rc = archive_catalogue(a, relative, original, added, sha256, xxh3, bytes);
    if (rc) { /* a file that cannot be read is left out, and counted */
        archive_exec(a, "ROLLBACK TO one_file");
        rep->skipped++;
    } else {
        rep->files++;
    }
    return archive_exec(a, "RELEASE one_file");
}

static pseq_result_t walk_layout(pseq_archive_t *a, pseq_archive_rebuild_report_t *rep)
{
    char root[4096];
    archive_path(a, ARCHIVE_FILES, root, sizeof root);
    DIR *top = opendir(root);
    if (!top)
        return archive_report(a, PSEQ_ERR_IO, "%s: %s", root, strerror(errno));
    pseq_result_t rc = PSEQ_OK;
    for (struct dirent *d; !rc && (d = readdir(top));) {
        if (d->d_name[0] == '.')
            continue;
        char sub[4096 + 256];
        snprintf(sub, sizeof sub, "%s/%s", root, d->d_name);
        DIR *day = opendir(sub);
        if (!day)
            continue;
        for (struct dirent *f; !rc && (f = readdir(day));)
            if (f->d_name[0] != '.')
                rc = add_file(a, d->d_name, f->d_name, rep);
        closedir(day);
    }
    closedir(top);
    return rc;
}

/* Rename "<catalog><suffix>" aside with its WAL and shared-memory files. */
static pseq_result_t keep_old(pseq_archive_t *a, const char *catalog, char *kept, size_t size)
{
    char stamp[32];
    if (strlen(catalog) + 40 > size)
        return archive_report(a, PSEQ_ERR_INVALID_ARGUMENT, "%s: path too long", catalog);
    pseq_utc_now(stamp);
    snprintf(kept, size, "%s.old-%s", catalog, stamp);
    if (rename(catalog, kept))
        return archive_report(a, PSEQ_ERR_IO, "%s: cannot keep it aside: %s", catalog, strerror(errno));
    static const char *const extra[] = { "-wal", "-shm" };
    for (int i = 0; i < 2; i++) {
        char from[4200], to[4200];
        snprintf(from, sizeof from, "%s%s", catalog, extra[i]);
        snprintf(to, sizeof to, "%s%s", kept, extra[i]);
        rename(from, to);
    }
    return PSEQ_OK;
}

pseq_result_t pseq_archive_rebuild(pseq_archive_t **out, const char *dir, pseq_archive_rebuild_report_t *rep)
{
    memset(rep, 0, sizeof *rep);
    pseq_archive_t *a = *out = archive_new(dir);
    if (!a)
        return PSEQ_ERR_OUT_OF_MEMORY;
    char catalog[4000], fresh[4200];
    archive_path(a, ARCHIVE_CATALOG, catalog, sizeof catalog);
    snprintf(fresh, sizeof fresh, "%s.rebuild-%ld", catalog, (long)getpid());
    unlink(fresh);
    pseq_result_t rc = archive_open_catalog(a, fresh, 1, 1);
    if (!rc && !(rc = archive_exec(a, "BEGIN IMMEDIATE"))) {
        rc = walk_layout(a, rep);
        rc = rc ? rc : archive_exec(a, "COMMIT");
    }
    sqlite3_close(a->db); /* the last connection: its WAL is checkpointed and removed */
    a->db = NULL;
    if (rc) {
        unlink(fresh);
        return rc;
    }
    struct stat st;
    if (stat(catalog, &st) == 0 && (rc = keep_old(a, catalog, rep->kept_old, sizeof rep->kept_old))) {
        unlink(fresh);
        return rc;
    }
    if (rename(fresh, catalog))
        return archive_report(a, PSEQ_ERR_IO, "%s: %s", catalog, strerror(errno));
    return archive_open_catalog(a, catalog, 0, 1);
}
