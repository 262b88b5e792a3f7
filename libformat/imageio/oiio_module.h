/* oiio_module.h — private: the table of entry points that the module
 * pseq-oiio.so (image_io_oiio.cc) exports as PSEQ_OIIO_MODULE_SYMBOL and
 * image_io.c loads (module_load.h) and calls. */
#ifndef PSEQ_OIIO_MODULE_H
#define PSEQ_OIIO_MODULE_H

#include "image_io.h"

#define PSEQ_OIIO_MODULE_NAME "pseq-oiio.so"
#define PSEQ_OIIO_MODULE_SYMBOL "pseq_oiio_module_ops"
/* Bumped whenever an entry's contract changes without changing the table's
 * size. */
#define PSEQ_OIIO_MODULE_VERSION 1u

/* Size and version first, as every module table (module_load.h). */
typedef struct pseq_oiio_ops {
    size_t size;      /* sizeof(pseq_oiio_ops_t) of the module's build: checked on load */
    uint32_t version; /* PSEQ_OIIO_MODULE_VERSION of the module's build: checked on load */
    /* pseq_raster_read_attributes, `source` never NULL. */
    pseq_result_t (*read)(const char *path, uint32_t want_channels, uint32_t max_side, pseq_raster_t *image,
                          pseq_raster_source_t *source, pseq_raster_attribute_t *attributes, size_t count,
                          char message[512]);
    /* Encode `image` in the format `path`'s extension names: into memory
     * (*bytes, malloc'ed, *size) when the format's writer takes an IOProxy,
     * else into the file `file_path` (*bytes NULL). The caller owns the
     * temporary file, its checked writes and its renaming (pseq_output.h). */
    pseq_result_t (*encode)(const char *path, const char *file_path, const pseq_raster_t *image, int encoding,
                            const pseq_raster_attribute_t *attributes, size_t count, unsigned char **bytes,
                            size_t *size, char message[512]);
} pseq_oiio_ops_t;

#endif /* PSEQ_OIIO_MODULE_H */
