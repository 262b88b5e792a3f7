/* file_digest.c — the digest a provenance record names its inputs by
 * (spec/format.md §6.1, key input_digests): XXH3-128 of the whole file,
 * through libxxhash, as "xxh3-128:" and 32 lower-case hex digits of its
 * canonical (big-endian) form. The archive matches it (spec/archive.md). */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <xxhash.h>

#include "internal.h"

#define DIGEST_CHUNK_BYTES (4u << 20)

pseq_result_t pseq_file_digest(const char *path, char text[PSEQ_FILE_DIGEST_SIZE])
{
    if (!path || !text)
        return PSEQ_ERR_INVALID_ARGUMENT;
    text[0] = 0;
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return PSEQ_ERR_IO;
    posix_fadvise(fd, 0, 0, POSIX_FADV_SEQUENTIAL);
    unsigned char *buf = malloc(DIGEST_CHUNK_BYTES);
    XXH3_state_t *state = XXH3_createState();
    pseq_result_t rc = buf && state && XXH3_128bits_reset(state) == XXH_OK ? PSEQ_OK : PSEQ_ERR_OUT_OF_MEMORY;
    for (ssize_t n; !rc && (n = read(fd, buf, DIGEST_CHUNK_BYTES)) != 0;) {
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0)
            rc = PSEQ_ERR_IO;
        else
            XXH3_128bits_update(state, buf, (size_t)n);
    }
    if (!rc) {
        XXH128_canonical_t c;
        XXH128_canonicalFromHash(&c, XXH3_128bits_digest(state));
        int k = snprintf(text, PSEQ_FILE_DIGEST_SIZE, "xxh3-128:");
        for (int i = 0; i < 16; i++)
            k += snprintf(text + k, PSEQ_FILE_DIGEST_SIZE - (size_t)k, "%02x", c.digest[i]);
    }
    XXH3_freeState(state);
    free(buf);
    close(fd);
    return rc;
}

pseq_result_t pseq_input_digests(const char *const *paths, size_t count, char **text)
{
    if (!text || (!paths && count))
        return PSEQ_ERR_INVALID_ARGUMENT;
    *text = NULL;
    size_t size = 1;
    for (size_t i = 0; i < count; i++)
        size += PSEQ_FILE_DIGEST_SIZE + strlen(paths[i]) + 2;
    char *out = malloc(size);
    if (!out)
        return PSEQ_ERR_OUT_OF_MEMORY;
    size_t used = 0;
    out[0] = 0;
    for (size_t i = 0; i < count; i++) {
        char digest[PSEQ_FILE_DIGEST_SIZE];
        pseq_result_t rc = pseq_file_digest(paths[i], digest);
        if (rc) {
            free(out);
            return rc;
        }
        used += (size_t)snprintf(out + used, size - used, "%s%s %s", used ? "\n" : "", digest, paths[i]);
    }
    *text = out;
    return PSEQ_OK;
}
