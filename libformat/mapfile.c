/* mapfile.c — mapping a whole container read-only, for the reader, verify
 * and recover. */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "internal.h"

pseq_result_t map_file(const char *path, const uint8_t **map, uint64_t *size, char *msg)
{
    *map = NULL;
    *size = 0;
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return report(msg, PSEQ_ERR_IO, "%s", strerror(errno));
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int e = errno;
        close(fd);
        return report(msg, PSEQ_ERR_IO, "%s", strerror(e));
    }
    if (!S_ISREG(st.st_mode)) {
        close(fd);
        return report(msg, PSEQ_ERR_IO, "not a regular file");
    }
    if (st.st_size > 0) {
        void *m = mmap(NULL, (size_t)st.st_size, PROT_READ, MAP_SHARED, fd, 0);
        if (m == MAP_FAILED) {
            int e = errno;
            close(fd);
            return report(msg, PSEQ_ERR_IO, "mmap: %s", strerror(e));
        }
        *map = m;
    }
    *size = (uint64_t)st.st_size;
    close(fd);
    return PSEQ_OK;
}

void unmap_file(const uint8_t *map, uint64_t size)
{
    if (map)
        munmap((void *)map, (size_t)size);
}
