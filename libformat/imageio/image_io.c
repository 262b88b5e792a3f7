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
#include "pseq_output.h"

#define MODULE_NAME "pseq-oiio.so"

typedef pseq_result_t (*read_fn)(const char *, uint32_t, uint32_t, pseq_raster_t *, pseq_raster_source_t *,
                                 pseq_raster_attribute_t *, size_t, char *);
typedef pseq_result_t (*write_fn)(const char *, const char *, const pseq_raster_t *, int,
                                  const pseq_raster_attribute_t *, size_t, unsigned char **, size_t *, char *);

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
    module_read = (read_fn)dlsym(h, "pseq_oiio_read_attributes");
    module_write = (write_fn)dlsym(h, "pseq_oiio_encode_attributes");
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

/* The one read every entry point below is a view of. */
static pseq_result_t read_image(const char *path, uint32_t want_channels, uint32_t max_side, pseq_raster_t *image,
                                pseq_raster_source_t *source, pseq_raster_attribute_t *attributes, size_t count,
                                char message[512])
{
    pseq_raster_source_t unused;
    memset(image, 0, sizeof *image);
    pseq_result_t rc = ready(path, message);
    return rc ? rc
              : module_read(path, want_channels, max_side, image, source ? source : &unused, attributes, count,
                            message);
}

pseq_result_t pseq_raster_read(const char *path, uint32_t want_channels, uint32_t max_side, pseq_raster_t *image,
                               char message[512])
{
    return read_image(path, want_channels, max_side, image, NULL, NULL, 0, message);
}

pseq_result_t pseq_raster_read_source(const char *path, uint32_t want_channels, uint32_t max_side,
                                      pseq_raster_t *image, pseq_raster_source_t *source, char message[512])
{
    return read_image(path, want_channels, max_side, image, source, NULL, 0, message);
}

pseq_result_t pseq_raster_read_attributes(const char *path, uint32_t want_channels, uint32_t max_side,
                                          pseq_raster_t *image, pseq_raster_attribute_t *attributes, size_t count,
                                          char message[512])
{
    return read_image(path, want_channels, max_side, image, NULL, attributes, count, message);
}

pseq_result_t pseq_raster_write(const char *path, const pseq_raster_t *image, int encoding, char message[512])
{
    return pseq_raster_write_attributes(path, image, encoding, NULL, 0, message);
}

pseq_result_t pseq_raster_write_attributes(const char *path, const pseq_raster_t *image, int encoding,
                                           const pseq_raster_attribute_t *attributes, size_t count,
                                           char message[512])
{
    pseq_result_t rc = ready(path, message);
    pseq_output_t o;
    /* The temporary keeps the extension: OpenImageIO picks the format by it. */
    if (rc || (rc = pseq_output_begin(&o, path, 1, 1, message)))
        return rc;
    unsigned char *bytes = NULL;
    size_t size = 0;
    if ((rc = module_write(path, o.tmp, image, encoding, attributes, count, &bytes, &size, message))) {
        pseq_output_abort(&o);
        return rc;
    }
    if (bytes) { /* encoded in memory: every write of the file is ours to check */
        if (!(rc = pseq_output_open(&o, message)))
            pseq_output_write(&o, bytes, size);
        free(bytes);
        if (rc) {
            pseq_output_abort(&o);
            return rc;
        }
    }
    return pseq_output_commit(&o, 1, message);
}

void pseq_raster_free(pseq_raster_t *image)
{
    /* The module allocates with malloc: the same heap as ours. */
    if (image) {
        free(image->pixels);
        image->pixels = NULL;
    }
}
