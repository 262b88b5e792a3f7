/* pseq_temp.h — the temporary files a process is writing (a container's
 * "<path>.partial", an image's "<path>.tmp-<pid>"), so that a signal
 * handler can remove them, and the lock that tells a live container
 * temporary from one a killed writer left (README, "What is guaranteed").
 *
 * Every writer of libpseq and its exporters registers its temporary for as
 * long as it exists; a program that wants them gone on SIGINT/SIGTERM calls
 * pseq_temp_remove_all() from its handler (the pseq tool does:
 * tools/signals.c). Registering is cheap and never fails the write. */
#ifndef PSEQ_TEMP_H
#define PSEQ_TEMP_H

#include "pseq.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Remember `path` (copied; a file or an empty-at-the-end folder) until pseq_temp_forget. Returns a ticket >= 0,
 * or -1 when the table is full or the path too long (then only a signal
 * leaves the file behind). Thread-safe. */
PSEQ_EXPORT int pseq_temp_register(const char *path);

/* Forget a ticket: call it after the file was renamed into place or
 * removed, never before (a signal in between then finds nothing to remove,
 * rather than leaving the file). -1 is ignored. Thread-safe. */
PSEQ_EXPORT void pseq_temp_forget(int ticket);

/* unlink() every registered temporary, then rmdir() those that are
 * folders (a scratch folder, registered before the files in it).
 * Async-signal-safe (lock-free atomics, unlink and rmdir only): meant for
 * a signal handler that then ends the process (the entries it took are not
 * reused). */
PSEQ_EXPORT void pseq_temp_remove_all(void);

/* Take an exclusive open-file-description lock (fcntl F_OFD_SETLK) on the
 * whole of `fd`, the writer's temporary. The kernel drops it when the last
 * descriptor of that open file is closed — also when the process is killed —
 * so a temporary nobody holds is known to be stale. 0, or -1 with errno. */
PSEQ_EXPORT int pseq_temp_lock(int fd);

/* The state of an existing temporary `path`: PSEQ_TEMP_LIVE when a running
 * writer holds its lock, PSEQ_TEMP_STALE when nobody does (with `remove`,
 * it is then removed — while this call holds the lock, so that two callers
 * never both act on it), PSEQ_TEMP_ABSENT when there is no such file, -1
 * with errno on another error. */
enum { PSEQ_TEMP_ABSENT = 0, PSEQ_TEMP_LIVE = 1, PSEQ_TEMP_STALE = 2 };
PSEQ_EXPORT int pseq_temp_state(const char *path, int remove);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_TEMP_H */
