/* image_io.c — the C side of image_io.h: loads the OpenImageIO module
 * pseq-oiio.so on first use (see image_io.h for why and where). */
#include <dlfcn.h>
#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "config.h"
#include "image_io.h"
#include "pseq_temp.h"

#define MODULE_NAME "pseq-oiio.so"

typedef pseq_result_t (*read_fn)(const char *, uint32_t, uint32_t, pseq_raster_t *, char *);
typedef pseq_result_t (*write_fn)(const char *, const pseq_raster_t *, int, char *);

static pthread_once_t once = PTHREAD_ONCE_INIT;
static read_fn module_read;
static write_fn module_write;
static char load_error[512];

static void *try_open(const char *dir, size_t *tried, char *list, size_t list_size)
{
    char path[PATH_MAX];
    if (snprintf(path, sizeof path, "%s/%s", dir, MODULE_NAME) >= (int)sizeof path)
        return NULL;
    void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        size_t used = strlen(list);
        snprintf(list + used, list_size - used, "%s%s", (*tried)++ ? ", " : "", dir);
    }
    return h;
}

static void load(void)
{
    char tried_dirs[1024] = "";
    size_t tried = 0;
    void *h = NULL;
    const char *env = getenv("PSEQ_MODULE_DIR");
    if (env && *env)
        h = try_open(env, &tried, tried_dirs, sizeof tried_dirs);
    /* A build tree: the module sits in capture/.libs below the top folder,
     * which is where the running program is, or up to three levels above it. */
    char exe[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (!h && n > 0) {
        exe[n] = 0;
        for (int up = 0; up <= 3 && !h; up++) {
            char *slash = strrchr(exe, '/');
            if (!slash)
                break;
            *slash = 0;
            char dir[PATH_MAX];
            if (snprintf(dir, sizeof dir, "%s/capture/.libs", exe) < (int)sizeof dir) {
                char probe[PATH_MAX + 32];
                snprintf(probe, sizeof probe, "%s/%s", dir, MODULE_NAME);
                if (access(probe, R_OK) == 0)
                    h = try_open(dir, &tried, tried_dirs, sizeof tried_dirs);
            }
        }
    }
    if (!h)
        h = try_open(PSEQ_MODULE_INSTALL_DIR, &tried, tried_dirs, sizeof tried_dirs);
    if (!h) {
        snprintf(load_error, sizeof load_error, "the OpenImageIO module %s was not found (looked in %s): %s",
                 MODULE_NAME, tried_dirs, dlerror());
        return;
    }
    module_read = (read_fn)dlsym(h, "pseq_oiio_read");
    module_write = (write_fn)dlsym(h, "pseq_oiio_write");
    if (!module_read || !module_write)
        snprintf(load_error, sizeof load_error, "%s lacks its entry points: %s", MODULE_NAME, dlerror());
}

static pseq_result_t ready(const char *path, char message[512])
{
    pthread_once(&once, load);
    if (module_read && module_write)
        return PSEQ_OK;
    if (message)
        snprintf(message, 512, "%.160s: %.340s", path, load_error);
    return PSEQ_ERR_UNSUPPORTED;
}

pseq_result_t pseq_raster_read(const char *path, uint32_t want_channels, uint32_t max_side, pseq_raster_t *image,
                               char message[512])
{
    memset(image, 0, sizeof *image);
    pseq_result_t rc = ready(path, message);
    return rc ? rc : module_read(path, want_channels, max_side, image, message);
}

/* The module writes STEM.tmp-PID.EXT (image_io_oiio.cc: OpenImageIO picks
 * the format by the extension) and renames it; registered for that long, so
 * that a signal removes it (pseq_temp.h). */
pseq_result_t pseq_raster_write(const char *path, const pseq_raster_t *image, int encoding, char message[512])
{
    pseq_result_t rc = ready(path, message);
    if (rc)
        return rc;
    const char *dot = strrchr(path, '.'), *slash = strrchr(path, '/');
    char tmp[PATH_MAX];
    int ticket = -1;
    if (dot && (!slash || dot > slash) &&
        snprintf(tmp, sizeof tmp, "%.*s.tmp-%ld%s", (int)(dot - path), path, (long)getpid(), dot) < (int)sizeof tmp)
        ticket = pseq_temp_register(tmp);
    rc = module_write(path, image, encoding, message);
    pseq_temp_forget(ticket);
    return rc;
}

void pseq_raster_free(pseq_raster_t *image)
{
    /* The module allocates with malloc: the same heap as ours. */
    if (image) {
        free(image->pixels);
        image->pixels = NULL;
    }
}
