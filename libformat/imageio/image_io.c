/* image_io.c — the C side of image_io.h: loads the OpenImageIO module
 * pseq-oiio.so on first use (see image_io.h for why and where). */
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "config.h"
#include "image_io.h"
#include "libformat/util/module_load.h"
#include "oiio_module.h"
#include "pseq_output.h"

static pthread_once_t once = PTHREAD_ONCE_INIT;
static const pseq_oiio_ops_t *ops;
static char load_error[1024];

static void load(void)
{
    static const pseq_module_spec_t spec = { PSEQ_OIIO_MODULE_NAME, PSEQ_OIIO_MODULE_SYMBOL, sizeof(pseq_oiio_ops_t),
                                             PSEQ_OIIO_MODULE_VERSION, "libformat/imageio/.libs",
                                             PSEQ_MODULE_INSTALL_DIR };
    ops = pseq_module_load(&spec, load_error, sizeof load_error);
}

static pseq_result_t ready(const char *path, char message[512])
{
    pthread_once(&once, load);
    if (ops)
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
              : ops->read(path, want_channels, max_side, image, source ? source : &unused, attributes, count,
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
    if ((rc = ops->encode(path, o.tmp, image, encoding, attributes, count, &bytes, &size, message))) {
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
