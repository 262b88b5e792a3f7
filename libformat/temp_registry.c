/* temp_registry.c — the table of temporary files being written, and their
 * locks (pseq_temp.h).
 *
 * Why the handler unlinks, instead of setting a flag for the work to notice:
 * the work runs in places that never look at a flag — zstd, OpenEXR's and
 * OpenVDB's writers, worker threads of assembly and rendering — so a flag
 * would be seen late or never, and a second signal would have to kill the
 * process anyway. unlink() is async-signal-safe, and a file that is unlinked
 * while still open is simply gone once the process exits. So the table is
 * made for a handler that may run at any instruction of any thread: fixed
 * slots (no allocation), each with an atomic state; a path is copied into a
 * slot it owns (CLAIMED) before the slot becomes visible (READY), and the
 * handler takes a READY slot for itself (REMOVING) before reading its path,
 * so it never reads a path half written or reused. */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE /* F_OFD_SETLK */
#endif
#include <errno.h>
#include <fcntl.h>
#include <stdatomic.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "pseq_temp.h"

#define SLOTS 64
#define PATH_BYTES 4096

enum { FREE, CLAIMED, READY, REMOVING };

static struct {
    atomic_int state;
    char path[PATH_BYTES];
} slots[SLOTS];

int pseq_temp_register(const char *path)
{
    size_t n = path ? strlen(path) : 0;
    if (n == 0 || n >= PATH_BYTES)
        return -1;
    for (int i = 0; i < SLOTS; i++) {
        int expected = FREE;
        if (atomic_compare_exchange_strong(&slots[i].state, &expected, CLAIMED)) {
            memcpy(slots[i].path, path, n + 1);
            atomic_store(&slots[i].state, READY);
            return i;
        }
    }
    return -1;
}

void pseq_temp_forget(int ticket)
{
    if (ticket < 0 || ticket >= SLOTS)
        return;
    /* A handler on another thread may own it now (REMOVING): leave it to
     * that handler, which ends the process. */
    int expected = READY;
    atomic_compare_exchange_strong(&slots[ticket].state, &expected, FREE);
}

void pseq_temp_remove_all(void)
{
    /* Files first, then the (scratch) folders they were in. */
    char folder[SLOTS] = { 0 };
    for (int i = 0; i < SLOTS; i++) {
        int expected = READY;
        if (atomic_compare_exchange_strong(&slots[i].state, &expected, REMOVING) && unlink(slots[i].path) != 0)
            folder[i] = errno == EISDIR;
    }
    for (int i = 0; i < SLOTS; i++)
        if (folder[i])
            rmdir(slots[i].path);
}

static int lock(int fd, short type)
{
    struct flock fl;
    memset(&fl, 0, sizeof fl);
    fl.l_type = type;
    fl.l_whence = SEEK_SET; /* l_start 0, l_len 0: the whole file, however long it grows */
    return fcntl(fd, F_OFD_SETLK, &fl);
}

int pseq_temp_lock(int fd)
{
    return lock(fd, F_WRLCK);
}

int pseq_temp_state(const char *path, int remove)
{
    /* A write lock needs a descriptor open for writing; a read lock
     * conflicts with the writer's just as well where that is not allowed. */
    short type = F_WRLCK;
    int fd = open(path, O_RDWR | O_CLOEXEC | O_NOCTTY);
    if (fd < 0 && (errno == EACCES || errno == EROFS)) {
        type = F_RDLCK;
        fd = open(path, O_RDONLY | O_CLOEXEC | O_NOCTTY);
    }
    if (fd < 0)
        return errno == ENOENT ? PSEQ_TEMP_ABSENT : -1;
    int state = PSEQ_TEMP_STALE;
    if (lock(fd, type) != 0) {
        state = errno == EAGAIN || errno == EACCES ? PSEQ_TEMP_LIVE : -1;
    } else if (remove) {
        /* Still the file we locked (not one a new writer made since)? */
        struct stat held, named;
        if (fstat(fd, &held) != 0 || stat(path, &named) != 0 || held.st_dev != named.st_dev ||
            held.st_ino != named.st_ino || unlink(path) != 0)
            state = -1;
    }
    int saved = errno;
    close(fd);
    errno = saved;
    return state;
}
