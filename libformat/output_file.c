/* output_file.c — outputs that appear only when complete (pseq_output.h). */
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "pseq_output.h"
#include "pseq_temp.h"

static pseq_result_t say(char *message, pseq_result_t code, const char *path, const char *why)
{
    /* A path too long for the message is cut; the line stays one line. */
    if (message && snprintf(message, PSEQ_MESSAGE_SIZE, "%s: %s", path, why) >= PSEQ_MESSAGE_SIZE)
        message[PSEQ_MESSAGE_SIZE - 1] = 0;
    return code;
}

pseq_result_t pseq_output_begin(pseq_output_t *o, const char *path, int overwrite, int keep_extension,
                                char message[PSEQ_MESSAGE_SIZE])
{
    memset(o, 0, sizeof *o);
    o->overwrite = overwrite;
    o->temp_ticket = -1;
    if (!path || !*path)
        return say(message, PSEQ_ERR_INVALID_ARGUMENT, "(no path)", "no output path");
    size_t n = strlen(path);
    if (n >= sizeof o->path)
        return say(message, PSEQ_ERR_INVALID_ARGUMENT, path, "path too long");
    memcpy(o->path, path, n + 1);
    const char *slash = strrchr(path, '/'), *dot = strrchr(path, '.');
    const char *ext = keep_extension && dot && (!slash || dot > slash + 1) ? dot : "";
    snprintf(o->tmp, sizeof o->tmp, "%s.tmp-%ld%s", path, (long)getpid(), ext);
    o->temp_ticket = pseq_temp_register(o->tmp);
    return PSEQ_OK;
}

pseq_result_t pseq_output_open(pseq_output_t *o, char message[PSEQ_MESSAGE_SIZE])
{
    o->file = fopen(o->tmp, "wbx");
    return o->file ? PSEQ_OK : say(message, PSEQ_ERR_IO, o->path, strerror(errno));
}

int pseq_output_write(pseq_output_t *o, const void *data, size_t n)
{
    if (o->error || !o->file)
        return -1;
    if (n && fwrite(data, 1, n, o->file) != n) {
        o->error = errno ? errno : EIO;
        return -1;
    }
    return 0;
}

int pseq_output_printf(pseq_output_t *o, const char *fmt, ...)
{
    if (o->error || !o->file)
        return -1;
    va_list ap;
    va_start(ap, fmt);
    int n = vfprintf(o->file, fmt, ap);
    va_end(ap);
    if (n < 0) {
        o->error = errno ? errno : EIO;
        return -1;
    }
    return 0;
}

/* The temporary's bytes on the disk before it takes the destination's name:
 * a rename is durable before the data it names, so without this a power cut
 * can leave a complete-looking name on an empty or short file. A library
 * that wrote the temporary itself (OpenEXR, OpenVDB) closed it already: it
 * is opened again for the sync. 0 or an errno. */
static int sync_temporary(pseq_output_t *o)
{
    if (o->file)
        return fflush(o->file) != 0 || fsync(fileno(o->file)) != 0 ? (errno ? errno : EIO) : 0;
    int fd = open(o->tmp, O_WRONLY | O_CLOEXEC);
    if (fd < 0)
        return errno;
    int e = fsync(fd) != 0 ? errno : 0;
    if (close(fd) != 0 && !e)
        e = errno;
    return e;
}

void pseq_output_sync_folder(const char *path)
{
    char dir[sizeof ((pseq_output_t *)0)->path];
    const char *slash = strrchr(path, '/');
    size_t n = slash ? (slash == path ? 1 : (size_t)(slash - path)) : 1;
    memcpy(dir, slash ? path : ".", n);
    dir[n] = 0;
    int fd = open(dir, O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd >= 0) {
        fsync(fd);
        close(fd);
    }
}

static pseq_result_t finish(pseq_output_t *o, int ok, char message[PSEQ_MESSAGE_SIZE])
{
    int e = o->error;
    if (ok && !e)
        e = sync_temporary(o);
    if (o->file) {
        /* Every write went through pseq_output_write or _printf, which keep
         * the first errno; fclose flushes the rest and closes. */
        int unseen = ferror(o->file) && !e;
        if (fclose(o->file) != 0 && !e)
            e = errno ? errno : EIO;
        if (unseen && !e)
            e = EIO;
        o->file = NULL;
    }
    if (!ok || e) {
        unlink(o->tmp);
        return ok ? say(message, PSEQ_ERR_IO, o->path, strerror(e)) : PSEQ_ERR_IO;
    }
    struct stat st;
    if (!o->overwrite && stat(o->path, &st) == 0) {
        unlink(o->tmp);
        return say(message, PSEQ_ERR_EXISTS, o->path, "appeared while writing; not replacing it");
    }
    if (rename(o->tmp, o->path) != 0) {
        e = errno;
        unlink(o->tmp);
        return say(message, PSEQ_ERR_IO, o->path, strerror(e));
    }
    pseq_output_sync_folder(o->path);
    return PSEQ_OK;
}

pseq_result_t pseq_output_commit(pseq_output_t *o, int ok, char message[PSEQ_MESSAGE_SIZE])
{
    pseq_result_t rc = finish(o, ok, message);
    /* Renamed or removed by now: forgetting it earlier would let a signal
     * in between leave the temporary behind. */
    pseq_temp_forget(o->temp_ticket);
    o->temp_ticket = -1;
    return rc;
}

void pseq_output_abort(pseq_output_t *o)
{
    if (o->file)
        fclose(o->file);
    o->file = NULL;
    if (o->tmp[0])
        unlink(o->tmp);
    pseq_temp_forget(o->temp_ticket);
    o->temp_ticket = -1;
}
