/* bagit.c — `pseq archive export --bagit`: a BagIt 1.0 bag (RFC 8493) of
 * archive entries, so another site checks its copy with `sha256sum -c
 * manifest-sha256.txt` from inside the bag. Each file is re-checked against
 * its catalogued SHA-256 while it is copied; the bag is built under a
 * temporary name and renamed into place only when complete. */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "archive_internal.h"
#include "libformat/util/utc_time.h"

typedef struct bag {
    pseq_archive_t *a;
    char root[4096];
    FILE *manifest, *info;
    uint64_t bytes, files;
    pseq_result_t rc;
} bag_t;

static int copy_entry(void *user, const pseq_archive_entry_t *e)
{
    bag_t *b = user;
    pseq_archive_t *a = b->a;
    const char *slash = strrchr(e->path, '/');
    const char *name = slash ? slash + 1 : e->path;
    char src[4096], dst[8192], got[65], xxh3[33];
    archive_path(a, e->path, src, sizeof src);
    snprintf(dst, sizeof dst, "%s/data/%s", b->root, name);
    int fd = open(dst, O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) {
        b->rc = archive_report(a, PSEQ_ERR_IO, "%s: %s", dst, strerror(errno));
        return 1;
    }
    uint64_t bytes = 0;
    b->rc = archive_digest_file(a, src, fd, 0, got, xxh3, &bytes, NULL, NULL);
    if (!b->rc && fsync(fd))
        b->rc = archive_report(a, PSEQ_ERR_IO, "%s: fsync: %s", dst, strerror(errno));
    close(fd);
    if (!b->rc && strcmp(got, e->sha256))
        b->rc = archive_report(a, PSEQ_ERR_CHECKSUM,
                               "%s: SHA-256 %s is not the catalogued %s: the file changed since it was added "
                               "(pseq archive scrub names the damage); not exported",
                               src, got, e->sha256);
    if (b->rc)
        return 1;
    fprintf(b->manifest, "%s  data/%s\n", e->sha256, name);
    fprintf(b->info, "Pseq-Entry: %s data/%s\n", e->id, name);
    b->bytes += bytes;
    b->files++;
    return 0;
}

/* Session keys of an entry as bag-info lines. */
static void session_lines(pseq_archive_t *a, const char *id, FILE *info)
{
    sqlite3_stmt *st = NULL;
    if (sqlite3_prepare_v2(a->db, "SELECT key, value FROM session_keys WHERE file_id = ?1 ORDER BY ordinal", -1, &st,
                           NULL) != SQLITE_OK)
        return;
    sqlite3_bind_text(st, 1, id, -1, SQLITE_TRANSIENT);
    while (sqlite3_step(st) == SQLITE_ROW) {
        /* bag-info values are one line: fold any newline to a space */
        fprintf(info, "Pseq-Session: %s %s=", id, (const char *)sqlite3_column_text(st, 0));
        for (const char *v = (const char *)sqlite3_column_text(st, 1); *v; v++)
            fputc(*v == '\n' || *v == '\r' ? ' ' : *v, info);
        fputc('\n', info);
    }
    sqlite3_finalize(st);
}

static pseq_result_t write_text(pseq_archive_t *a, const char *path, const char *text)
{
    FILE *f = fopen(path, "wx");
    if (!f || fputs(text, f) == EOF || fclose(f))
        return archive_report(a, PSEQ_ERR_IO, "%s: %s", path, strerror(errno));
    return PSEQ_OK;
}

static pseq_result_t tag_manifest(pseq_archive_t *a, const char *root)
{
    static const char *const tags[] = { "bagit.txt", "bag-info.txt", "manifest-sha256.txt" };
    char path[8192], sha[65], xxh3[33], text[1024];
    size_t n = 0;
    for (size_t i = 0; i < 3; i++) {
        snprintf(path, sizeof path, "%s/%s", root, tags[i]);
        pseq_result_t rc = archive_digest_file(a, path, -1, 0, sha, xxh3, NULL, NULL, NULL);
        if (rc)
            return rc;
        n += (size_t)snprintf(text + n, sizeof text - n, "%s  %s\n", sha, tags[i]);
    }
    snprintf(path, sizeof path, "%s/tagmanifest-sha256.txt", root);
    return write_text(a, path, text);
}

/* Take away what this run created (its temporary bag), after a failure. */
static void remove_bag(const char *root)
{
    char data[8192], p[8448];
    static const char *const tags[] = { "bagit.txt", "bag-info.txt", "manifest-sha256.txt", "tagmanifest-sha256.txt" };
    for (size_t i = 0; i < 4; i++) {
        snprintf(p, sizeof p, "%s/%s", root, tags[i]);
        unlink(p);
    }
    snprintf(data, sizeof data, "%s/data", root);
    DIR *d = opendir(data);
    if (d) {
        for (struct dirent *e; (e = readdir(d));)
            if (e->d_name[0] != '.') {
                snprintf(p, sizeof p, "%s/%s", data, e->d_name);
                unlink(p);
            }
        closedir(d);
    }
    rmdir(data);
    rmdir(root);
}

pseq_result_t pseq_archive_export_bagit(pseq_archive_t *a, const char *const *ids, size_t count, const char *out)
{
    a->message[0] = 0;
    struct stat st;
    if (lstat(out, &st) == 0)
        return archive_report(a, PSEQ_ERR_EXISTS, "%s: already exists; a bag is written only to a new folder", out);
    bag_t b = { .a = a };
    char data[8192], path[8192];
    snprintf(b.root, sizeof b.root, "%s.partial-%ld", out, (long)getpid());
    snprintf(data, sizeof data, "%s/data", b.root);
    if (mkdir(b.root, 0777) || mkdir(data, 0777)) {
        pseq_result_t rc = archive_report(a, PSEQ_ERR_IO, "%s: %s", b.root, strerror(errno));
        rmdir(b.root);
        return rc;
    }
    snprintf(path, sizeof path, "%s/manifest-sha256.txt", b.root);
    b.manifest = fopen(path, "wx");
    b.info = tmpfile();
    if (!b.manifest || !b.info)
        b.rc = archive_report(a, PSEQ_ERR_IO, "%s: %s", b.root, strerror(errno));
    for (size_t i = 0; !b.rc && i < count; i++) {
        char full[PSEQ_ARCHIVE_ID_CHARS + 1];
        if ((b.rc = archive_lookup_id(a, ids[i], full)))
            break;
        pseq_result_t rc = pseq_archive_get(a, full, copy_entry, &b);
        if (!b.rc && rc)
            b.rc = rc;
        if (!b.rc)
            session_lines(a, full, b.info);
    }
    if (b.manifest && fclose(b.manifest) && !b.rc)
        b.rc = archive_report(a, PSEQ_ERR_IO, "%s/manifest-sha256.txt: %s", b.root, strerror(errno));
    if (!b.rc) {
        char day[32], head[512];
        pseq_utc_now(day);
        day[10] = 0;
        snprintf(head, sizeof head,
                 "Bagging-Date: %s\nPayload-Oxum: %llu.%llu\nBag-Software-Agent: %s\n"
                 "External-Description: probeseq containers exported from the archive %s\n",
                 day, (unsigned long long)b.bytes, (unsigned long long)b.files, pseq_version_string(), a->dir);
        snprintf(path, sizeof path, "%s/bag-info.txt", b.root);
        FILE *f = fopen(path, "wx");
        int ok = f && fputs(head, f) != EOF;
        rewind(b.info);
        for (int c; ok && (c = fgetc(b.info)) != EOF;)
            ok = fputc(c, f) != EOF;
        if ((f && fclose(f)) || !ok)
            b.rc = archive_report(a, PSEQ_ERR_IO, "%s: %s", path, strerror(errno));
    }
    if (b.info)
        fclose(b.info);
    if (!b.rc) {
        snprintf(path, sizeof path, "%s/bagit.txt", b.root);
        b.rc = write_text(a, path, "BagIt-Version: 1.0\nTag-File-Character-Encoding: UTF-8\n");
    }
    if (!b.rc)
        b.rc = tag_manifest(a, b.root);
    if (!b.rc && rename(b.root, out))
        b.rc = archive_report(a, PSEQ_ERR_IO, "%s: %s", out, strerror(errno));
    if (b.rc)
        remove_bag(b.root);
    return b.rc;
}
