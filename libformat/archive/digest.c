/* digest.c — whole-file digests of the archive: SHA-256 (fixity, as BagIt
 * and OCFL keep; OpenSSL's libcrypto) and XXH3-128 (the digest provenance
 * records name their inputs by, spec/format.md §6.1; libxxhash), computed
 * in one pass, optionally copying the bytes as they go and holding a rate. */
#include <errno.h>
#include <fcntl.h>
#include <openssl/evp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>
#include <xxhash.h>

#include "archive_internal.h"

#define CHUNK_BYTES (4u << 20)

struct archive_digest {
    EVP_MD_CTX *sha;
    XXH3_state_t *xxh;
};

archive_digest_t *archive_digest_new(void)
{
    archive_digest_t *d = calloc(1, sizeof *d);
    if (!d)
        return NULL;
    d->sha = EVP_MD_CTX_new();
    d->xxh = XXH3_createState();
    if (!d->sha || !d->xxh || EVP_DigestInit_ex(d->sha, EVP_sha256(), NULL) != 1 ||
        XXH3_128bits_reset(d->xxh) != XXH_OK) {
        archive_digest_free(d);
        return NULL;
    }
    return d;
}

void archive_digest_update(archive_digest_t *d, const void *data, size_t size)
{
    EVP_DigestUpdate(d->sha, data, size);
    XXH3_128bits_update(d->xxh, data, size);
}

static void hex(const unsigned char *bytes, size_t n, char *out)
{
    for (size_t i = 0; i < n; i++)
        sprintf(out + 2 * i, "%02x", bytes[i]);
}

int archive_digest_finish(archive_digest_t *d, char sha256[65], char xxh3_128[33])
{
    unsigned char md[EVP_MAX_MD_SIZE];
    unsigned int n = 0;
    int ok = EVP_DigestFinal_ex(d->sha, md, &n) == 1 && n == 32;
    if (ok) {
        hex(md, 32, sha256);
        XXH128_canonical_t c;
        XXH128_canonicalFromHash(&c, XXH3_128bits_digest(d->xxh));
        hex(c.digest, 16, xxh3_128);
    }
    archive_digest_free(d);
    return ok ? 0 : -1;
}

void archive_digest_free(archive_digest_t *d)
{
    if (!d)
        return;
    EVP_MD_CTX_free(d->sha);
    XXH3_freeState(d->xxh);
    free(d);
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int write_all(int fd, const unsigned char *p, size_t n)
{
    while (n) {
        ssize_t k = write(fd, p, n);
        if (k < 0 && errno == EINTR)
            continue;
        if (k <= 0)
            return -1;
        p += k;
        n -= (size_t)k;
    }
    return 0;
}

pseq_result_t archive_digest_file(pseq_archive_t *a, const char *path, int copy_fd, double max_rate_mb_s,
                                  char sha256[65], char xxh3_128[33], uint64_t *bytes,
                                  void (*progress)(void *user, uint64_t bytes), void *user)
{
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return archive_report(a, PSEQ_ERR_IO, "%s: %s", path, strerror(errno));
    posix_fadvise(fd, 0, 0, POSIX_FADV_SEQUENTIAL);
    unsigned char *buf = malloc(CHUNK_BYTES);
    archive_digest_t *d = archive_digest_new();
    pseq_result_t rc = PSEQ_OK;
    if (!buf || !d)
        rc = archive_report(a, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory", path);
    uint64_t total = 0;
    double start = now_s();
    while (!rc) {
        ssize_t n = read(fd, buf, CHUNK_BYTES);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0) {
            rc = archive_report(a, PSEQ_ERR_IO, "%s: read: %s", path, strerror(errno));
            break;
        }
        if (n == 0)
            break;
        archive_digest_update(d, buf, (size_t)n);
        if (copy_fd >= 0 && write_all(copy_fd, buf, (size_t)n))
            rc = archive_report(a, PSEQ_ERR_IO, "%s: writing its copy: %s", path, strerror(errno));
        total += (uint64_t)n;
        if (progress)
            progress(user, total);
        if (max_rate_mb_s > 0) { /* sleep until the bytes so far fit the rate */
            double due = start + (double)total / (max_rate_mb_s * 1e6), wait = due - now_s();
            if (wait > 0) {
                struct timespec ts = { (time_t)wait, (long)((wait - (double)(time_t)wait) * 1e9) };
                nanosleep(&ts, NULL);
            }
        }
    }
    close(fd);
    free(buf);
    if (!rc && archive_digest_finish(d, sha256, xxh3_128))
        rc = archive_report(a, PSEQ_ERR_IO, "%s: SHA-256 failed", path);
    else if (rc)
        archive_digest_free(d);
    if (bytes)
        *bytes = total;
    return rc;
}
