/* image_io.h — reading and writing ordinary image files (EXR, Radiance .hdr,
 * TIFF, PNG, ... anything OpenImageIO handles), for importers, the simulator's
 * environment maps and previews.
 *
 * OpenImageIO (C++, and some 260 shared libraries) lives in a module,
 * pseq-oiio.so (image_io_oiio.cc), that image_io.c loads on the first call,
 * so that commands which never touch an image file start in milliseconds.
 * The module and its table of entry points (oiio_module.h) are found and
 * checked by libformat/util/module_load.h: in $PSEQ_MODULE_DIR, in the build
 * tree of the running program, or in the installed package library folder. */
#ifndef PSEQ_IMAGE_IO_H
#define PSEQ_IMAGE_IO_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A float image: `channels` interleaved floats per pixel, rows top first. */
typedef struct pseq_raster {
    uint32_t width, height, channels;
    float *pixels; /* malloc'd; free with pseq_raster_free */
} pseq_raster_t;

/* What a read says about the file's range and encoding. */
typedef struct pseq_raster_source {
    uint32_t integer_bits; /* the file's integer sample bits (8 for a PNG or JPEG): low dynamic
                              range, highlights clipped at the top code; 0 for float and half */
    int srgb_decoded;      /* the file was sRGB-encoded and its colours were decoded to linear */
} pseq_raster_source_t;

/* A string attribute of an image file's header (in an EXR, an attribute of
 * type string): written as given; read by name, `value` the file's string or
 * "" when the file has no string attribute of that name. */
typedef struct pseq_raster_attribute {
    const char *name;
    char value[128];
} pseq_raster_attribute_t;

/* Read the first subimage of `path` as float. `want_channels` 0 keeps the
 * file's channels; 3 gives RGB (grey is replicated, alpha dropped). Colour
 * channels of integer files in sRGB (OpenImageIO's oiio:ColorSpace) are
 * decoded to linear values, so that pixels are proportional to radiance.
 * Images wider or taller than `max_side` are refused before any pixel is read.
 * On failure `message` (MESSAGE_SIZE 512) says why, naming the file. */
pseq_result_t pseq_raster_read(const char *path, uint32_t want_channels, uint32_t max_side, pseq_raster_t *image,
                              char message[512]);
/* pseq_raster_read, also filling `source` (may be NULL). */
pseq_result_t pseq_raster_read_source(const char *path, uint32_t want_channels, uint32_t max_side,
                                      pseq_raster_t *image, pseq_raster_source_t *source, char message[512]);
/* pseq_raster_read, also filling the values of `attributes[count]` (names given). */
pseq_result_t pseq_raster_read_attributes(const char *path, uint32_t want_channels, uint32_t max_side,
                                          pseq_raster_t *image, pseq_raster_attribute_t *attributes, size_t count,
                                          char message[512]);

/* Output encodings for pseq_raster_write. */
enum {
    PSEQ_RASTER_FLOAT = 0, /* 32-bit float (EXR, TIFF, HDR) */
    PSEQ_RASTER_HALF = 1,  /* 16-bit half (EXR) */
    PSEQ_RASTER_UINT8 = 2  /* 8-bit, values clamped to [0,1] and sRGB-encoded (PNG, JPEG) */
};

/* Write `image` to `path` (format from the extension) via a temporary name
 * and a rename, so the file appears only when complete (pseq_output.h):
 * every write and the close are checked; the message names the path and
 * the reason. */
pseq_result_t pseq_raster_write(const char *path, const pseq_raster_t *image, int encoding, char message[512]);
/* pseq_raster_write, with `attributes[count]` in the file's header (formats
 * without string metadata, such as PNG, may drop them). */
pseq_result_t pseq_raster_write_attributes(const char *path, const pseq_raster_t *image, int encoding,
                                           const pseq_raster_attribute_t *attributes, size_t count,
                                           char message[512]);

void pseq_raster_free(pseq_raster_t *image);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_IMAGE_IO_H */
