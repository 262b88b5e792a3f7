/* pseq_output.h — an output file that appears only when complete: written
 * under a temporary name beside its destination (PATH.tmp-PID, or
 * PATH.tmp-PID.EXT where a library picks the format by the extension) and
 * renamed into place only when every write, the flush, the fsync and the
 * close succeeded (then the folder is synced too); removed otherwise. One
 * copy for every writer of the project
 * that is not the container's (libformat/writer.c keeps its .partial, locked
 * and registered the same way).
 * Not installed. Messages are one line, "PATH: reason" (strerror). */
#ifndef PSEQ_OUTPUT_H
#define PSEQ_OUTPUT_H

#include <stddef.h>
#include <stdio.h>

#include "pseq.h"


typedef struct pseq_output {
    char path[4096];  /* the destination */
    char tmp[4200];   /* where it is written until committed */
    FILE *file;       /* pseq_output_open's stream on tmp, or NULL */
    int error;        /* errno of the first failed pseq_output_write, or 0 */
    int overwrite;    /* commit may replace an existing path */
    int temp_ticket;  /* tmp in the table a signal handler empties (pseq_temp.h), or -1 */
} pseq_output_t;

/* Name the temporary for `path` (keep_extension: end it in path's
 * extension) and register it for removal on a signal (pseq_temp.h) until
 * commit or abort, one of which must follow. Creates nothing.
 * PSEQ_ERR_INVALID_ARGUMENT for a path too long, with the message. */
PSEQ_EXPORT pseq_result_t pseq_output_begin(pseq_output_t *o, const char *path, int overwrite, int keep_extension,
                                            char message[PSEQ_MESSAGE_SIZE]);

/* Create the temporary and open o->file on it ("wb"). PSEQ_ERR_IO with the message. */
PSEQ_EXPORT pseq_result_t pseq_output_open(pseq_output_t *o, char message[PSEQ_MESSAGE_SIZE]);

/* Append n bytes to o->file; 0, or -1 with o->error set (later calls fail
 * too). Shaped for callbacks such as cairo's write functions. */
PSEQ_EXPORT int pseq_output_write(pseq_output_t *o, const void *data, size_t n);

/* The same for formatted text. */
PSEQ_EXPORT int pseq_output_printf(pseq_output_t *o, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Finish: sync the temporary to the disk and close o->file if open (its
 * earlier writes, the flush, the fsync and the close are all checked; a
 * temporary some library wrote and closed is synced too), then rename the
 * temporary into place — unless `ok` is 0 or a check failed, when the
 * temporary is removed. Refuses to replace a path that appeared meanwhile
 * unless o->overwrite. PSEQ_OK, or PSEQ_ERR_IO / PSEQ_ERR_EXISTS with the
 * message (the message is left alone when ok was 0). */
PSEQ_EXPORT pseq_result_t pseq_output_commit(pseq_output_t *o, int ok, char message[PSEQ_MESSAGE_SIZE]);

/* fsync the folder holding path, so a name just renamed into it survives a
 * power cut (best effort: a folder that cannot be opened is left alone).
 * The container's writer uses it too. */
PSEQ_EXPORT void pseq_output_sync_folder(const char *path);

/* Give up: close o->file if open and remove the temporary. */
PSEQ_EXPORT void pseq_output_abort(pseq_output_t *o);

#endif /* PSEQ_OUTPUT_H */
