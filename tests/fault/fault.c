/* fault.c — an LD_PRELOAD library for tests that makes a disk fill up or
 * fail under a command, so its writers' error paths run (issue 12, item 1).
 *
 * It watches files opened for writing whose name matches a pattern and
 * fails their writes, syncs or closes as a full or broken disk would:
 *
 *   PSEQ_FAULT_PATH   fnmatch(3) pattern; matched against the whole path as
 *                     given and against its last component (required)
 *   PSEQ_FAULT_AFTER  bytes the watched files may take in all before writes
 *                     fail (default 0); the write that crosses it is short
 *   PSEQ_FAULT_ON     write (default) | fsync | close: what fails — fsync
 *                     fails fsync/fdatasync, close closes and then reports
 *                     the error, as NFS does for a write-back that failed
 *   PSEQ_FAULT_ERRNO  ENOSPC (default) | EIO
 *   PSEQ_FAULT_LOG    a file to which one line is appended per injected
 *                     fault, so a test knows the fault really happened
 *
 * The project's code and the libraries it uses (OpenEXR, OpenVDB through
 * libstdc++, OpenImageIO, cairo, jansson) reach the disk through libc's
 * exported open/fopen/write/pwrite/fsync/close, which a preload replaces.
 * glibc's stdio calls its own write internally, not through the exported
 * symbol, so a watched fopen gets a fopencookie stream whose writes come
 * here; its fileno is the real descriptor, so fsync(fileno(f)) and
 * libstdc++'s filebuf (which writes to fileno directly) work too. */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE
#endif
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <fnmatch.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/uio.h>
#include <unistd.h>

#define MAX_FD 65536

enum fault_on { ON_WRITE, ON_FSYNC, ON_CLOSE };

static struct {
    int ready;
    const char *pattern;
    long long after;
    enum fault_on on;
    int error;
    const char *log;
    int (*openat)(int, const char *, int, ...);
    FILE *(*fopen)(const char *, const char *);
    ssize_t (*write)(int, const void *, size_t);
    ssize_t (*pwrite)(int, const void *, size_t, off_t);
    ssize_t (*writev)(int, const struct iovec *, int);
    int (*fsync)(int);
    int (*fdatasync)(int);
    int (*close)(int);
    int (*mkstemp)(char *);
} cfg;

static long long written;          /* bytes the watched files took */
static unsigned char watched[MAX_FD];

static void setup(void)
{
    if (cfg.ready)
        return;
    cfg.openat = (int (*)(int, const char *, int, ...))dlsym(RTLD_NEXT, "openat");
    cfg.fopen = (FILE * (*)(const char *, const char *)) dlsym(RTLD_NEXT, "fopen");
    cfg.write = (ssize_t (*)(int, const void *, size_t))dlsym(RTLD_NEXT, "write");
    cfg.pwrite = (ssize_t (*)(int, const void *, size_t, off_t))dlsym(RTLD_NEXT, "pwrite");
    cfg.writev = (ssize_t (*)(int, const struct iovec *, int))dlsym(RTLD_NEXT, "writev");
    cfg.fsync = (int (*)(int))dlsym(RTLD_NEXT, "fsync");
    cfg.fdatasync = (int (*)(int))dlsym(RTLD_NEXT, "fdatasync");
    cfg.close = (int (*)(int))dlsym(RTLD_NEXT, "close");
    cfg.mkstemp = (int (*)(char *))dlsym(RTLD_NEXT, "mkstemp");
    cfg.pattern = getenv("PSEQ_FAULT_PATH");
    const char *after = getenv("PSEQ_FAULT_AFTER");
    cfg.after = after ? atoll(after) : 0;
    const char *on = getenv("PSEQ_FAULT_ON");
    cfg.on = on && !strcmp(on, "fsync") ? ON_FSYNC : on && !strcmp(on, "close") ? ON_CLOSE : ON_WRITE;
    const char *e = getenv("PSEQ_FAULT_ERRNO");
    cfg.error = e && !strcmp(e, "EIO") ? EIO : ENOSPC;
    cfg.log = getenv("PSEQ_FAULT_LOG");
    cfg.ready = 1;
}

static int matches(const char *path)
{
    if (!cfg.pattern || !path)
        return 0;
    const char *base = strrchr(path, '/');
    return fnmatch(cfg.pattern, path, 0) == 0 || (base && fnmatch(cfg.pattern, base + 1, 0) == 0);
}

static int is_watched(int fd)
{
    return fd >= 0 && fd < MAX_FD && __atomic_load_n(&watched[fd], __ATOMIC_RELAXED);
}

static void watch(int fd, const char *path, int flags)
{
    if (fd >= 0 && fd < MAX_FD)
        __atomic_store_n(&watched[fd], (flags & O_ACCMODE) != O_RDONLY && matches(path), __ATOMIC_RELAXED);
}

/* One line in the log, written with the real write (never watched). */
static void note(const char *what, int fd)
{
    if (!cfg.log)
        return;
    int lfd = cfg.openat(AT_FDCWD, cfg.log, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0666);
    if (lfd < 0)
        return;
    char line[128];
    int n = snprintf(line, sizeof line, "fault: %s on fd %d after %lld bytes: %s\n", what, fd, written,
                     strerror(cfg.error));
    if (cfg.write(lfd, line, (size_t)n) < 0) { /* nothing to do: the log is best effort */
    }
    cfg.close(lfd);
}

/* How much of an n-byte write a watched file may take: n, less, or -1
 * (errno set) once the disk is "full". */
static ssize_t allowance(int fd, size_t n)
{
    if (cfg.on != ON_WRITE || !is_watched(fd))
        return (ssize_t)n;
    long long before = __atomic_fetch_add(&written, 0, __ATOMIC_RELAXED);
    long long room = cfg.after - before;
    if (room <= 0 && n > 0) {
        note("write", fd);
        errno = cfg.error;
        return -1;
    }
    return (ssize_t)((long long)n < room ? (long long)n : room);
}

static void count(int fd, ssize_t got)
{
    if (got > 0 && is_watched(fd))
        __atomic_fetch_add(&written, (long long)got, __ATOMIC_RELAXED);
}

/* open's mode argument is there only when it creates a file. */
static int takes_mode(int flags)
{
    return (flags & O_CREAT) || (flags & __O_TMPFILE) == __O_TMPFILE;
}

int openat(int dir, const char *path, int flags, ...)
{
    va_list ap;
    va_start(ap, flags);
    mode_t mode = takes_mode(flags) ? va_arg(ap, mode_t) : 0;
    va_end(ap);
    setup();
    int fd = cfg.openat(dir, path, flags, mode);
    watch(fd, path, flags);
    return fd;
}

int open(const char *path, int flags, ...)
{
    va_list ap;
    va_start(ap, flags);
    mode_t mode = takes_mode(flags) ? va_arg(ap, mode_t) : 0;
    va_end(ap);
    return openat(AT_FDCWD, path, flags, mode);
}
int open64(const char *path, int flags, ...) __attribute__((alias("open")));

int openat64(int dir, const char *path, int flags, ...) __attribute__((alias("openat")));

/* The _FORTIFY_SOURCE entry points of open. */
int __open_2(const char *path, int flags);
int __open64_2(const char *path, int flags);
int __open_2(const char *path, int flags)
{
    return open(path, flags);
}
int __open64_2(const char *path, int flags) __attribute__((alias("__open_2")));

int creat(const char *path, mode_t mode)
{
    return open(path, O_CREAT | O_WRONLY | O_TRUNC, mode);
}
int creat64(const char *path, mode_t mode) __attribute__((alias("creat")));

int mkstemp(char *template)
{
    setup();
    int fd = cfg.mkstemp(template);
    watch(fd, template, O_RDWR);
    return fd;
}
int mkstemp64(char *template) __attribute__((alias("mkstemp")));

ssize_t write(int fd, const void *buf, size_t n)
{
    setup();
    ssize_t room = allowance(fd, n);
    if (room < 0)
        return -1;
    ssize_t got = cfg.write(fd, buf, (size_t)room);
    count(fd, got);
    return got;
}

ssize_t pwrite(int fd, const void *buf, size_t n, off_t offset)
{
    setup();
    ssize_t room = allowance(fd, n);
    if (room < 0)
        return -1;
    ssize_t got = cfg.pwrite(fd, buf, (size_t)room, offset);
    count(fd, got);
    return got;
}
ssize_t pwrite64(int fd, const void *buf, size_t n, off_t offset) __attribute__((alias("pwrite")));

ssize_t writev(int fd, const struct iovec *iov, int count_)
{
    setup();
    if (!is_watched(fd) || cfg.on != ON_WRITE)
        return cfg.writev(fd, iov, count_);
    /* Watched: as a sequence of writes, short at the first that is. */
    ssize_t total = 0;
    for (int i = 0; i < count_; i++) {
        ssize_t got = write(fd, iov[i].iov_base, iov[i].iov_len);
        if (got < 0)
            return total ? total : -1;
        total += got;
        if ((size_t)got < iov[i].iov_len)
            break;
    }
    return total;
}

/* fsync and fdatasync: the fault, or the real call. */
static int sync_or_fail(int fd, const char *what, int (*real)(int))
{
    if (cfg.on == ON_FSYNC && is_watched(fd)) {
        note(what, fd);
        errno = cfg.error;
        return -1;
    }
    return real(fd);
}

int fsync(int fd)
{
    setup();
    return sync_or_fail(fd, "fsync", cfg.fsync);
}

int fdatasync(int fd)
{
    setup();
    return sync_or_fail(fd, "fdatasync", cfg.fdatasync);
}

int close(int fd)
{
    setup();
    int fail = cfg.on == ON_CLOSE && is_watched(fd);
    if (fd >= 0 && fd < MAX_FD)
        __atomic_store_n(&watched[fd], 0, __ATOMIC_RELAXED);
    int rc = cfg.close(fd);
    if (fail && rc == 0) {
        note("close", fd);
        errno = cfg.error;
        return -1;
    }
    return rc;
}

/* A watched stream: stdio over the real descriptor through this file's write. */
static ssize_t cookie_read(void *c, char *buf, size_t n)
{
    return read((int)(intptr_t)c, buf, n);
}
static ssize_t cookie_write(void *c, const char *buf, size_t n)
{
    /* As glibc's file streams do: retry short writes until one fails. A
     * cookie stream takes anything short of n as an error, errno kept. */
    size_t done = 0;
    while (done < n) {
        ssize_t got = write((int)(intptr_t)c, buf + done, n - done);
        if (got <= 0)
            break;
        done += (size_t)got;
    }
    return (ssize_t)done;
}
static int cookie_seek(void *c, off64_t *offset, int whence)
{
    off_t at = lseek((int)(intptr_t)c, (off_t)*offset, whence);
    if (at < 0)
        return -1;
    *offset = at;
    return 0;
}
static int cookie_close(void *c)
{
    return close((int)(intptr_t)c);
}

FILE *fopen(const char *path, const char *mode)
{
    setup();
    int writes = strpbrk(mode, "wa+") != NULL;
    if (!writes || !matches(path))
        return cfg.fopen(path, mode);
    int flags = strchr(mode, '+') ? O_RDWR : O_WRONLY;
    flags |= O_CREAT | O_CLOEXEC;
    if (mode[0] == 'w')
        flags |= O_TRUNC;
    if (mode[0] == 'a')
        flags |= O_APPEND;
    if (strchr(mode, 'x'))
        flags |= O_EXCL;
    if (mode[0] == 'r')
        flags &= ~O_CREAT;
    int fd = open(path, flags, 0666);
    if (fd < 0)
        return NULL;
    cookie_io_functions_t io = { cookie_read, cookie_write, cookie_seek, cookie_close };
    FILE *f = fopencookie((void *)(intptr_t)fd, mode, io);
    if (!f) {
        cfg.close(fd);
        return NULL;
    }
    f->_fileno = fd; /* so fileno(), fsync(fileno(f)) and libstdc++'s filebuf see the real file */
    return f;
}
FILE *fopen64(const char *path, const char *mode) __attribute__((alias("fopen")));
