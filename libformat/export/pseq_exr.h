/* pseq_exr.h — writing probes as OpenEXR files through OpenEXR's C core
 * (libOpenEXRCore), part of libpseq-export.
 *
 * One file holds one part or many (a multi-part file); every part is a
 * scanline image with half or float channels (R, G, B, or Y for one
 * channel) and the probe's attributes (README, "pseq export"):
 *   envmap            latlong, for latlong probes (OpenEXR's orientation)
 *   pseq:mapping      "latlong", "angular", "mirror-ball", "octahedral"
 *   pseq:frame        int (double when the frame does not fit in 32 bits)
 *   pseq:timeUs       double, microseconds
 *   pseq:position     v3d, world metres of the sphere centre
 *   pseq:rigToWorld   m33d, the orientation in Imath's row-vector
 *                     convention: world = rig · M
 *   worldToCamera     m44f (standard attribute), rig frame as the camera
 *   pseq:axisZ        double, metres along the capture axis (when known)
 *   pseq:camera       int, for single-camera probes
 *   pseq:groundTruth  int 1, for the simulator's noise-free probes
 *   comments          free text (what exported it, from which file)
 *
 * The file is written under "<path>.tmp-<pid>" and renamed into place by
 * pseq_exr_finish; a writer closed unfinished removes it. Chunks of a part
 * are compressed by several threads and written in order.
 */
#ifndef PSEQ_EXR_H
#define PSEQ_EXR_H

#include <stddef.h>
#include <stdint.h>

#include "pseq_records.h"

#ifdef __cplusplus
extern "C" {
#endif

/* OpenEXR compressions, numbered as in OpenEXR (exr_compression_t). */
enum {
    PSEQ_EXR_NONE = 0,
    PSEQ_EXR_RLE = 1,
    PSEQ_EXR_ZIPS = 2,
    PSEQ_EXR_ZIP = 3,
    PSEQ_EXR_PIZ = 4,
    PSEQ_EXR_PXR24 = 5,
    PSEQ_EXR_B44 = 6,
    PSEQ_EXR_B44A = 7,
    PSEQ_EXR_DWAA = 8,
    PSEQ_EXR_DWAB = 9
};
/* "none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa",
 * "dwab"; NULL if unknown. */
const char *pseq_exr_compression_name(int compression);
/* PSEQ_ERR_UNSUPPORTED for a name not in the list above. */
pseq_result_t pseq_exr_compression_from_name(const char *name, int *compression);

#define PSEQ_EXR_OVERWRITE 0x1u /* the rename may replace an existing file */

typedef struct pseq_exr_options {
    size_t size;          /* sizeof(pseq_exr_options_t) */
    uint32_t pixel_type;  /* channel type in the file: PSEQ_PIXEL_HALF or _FLOAT */
    int compression;      /* PSEQ_EXR_* */
    int zip_level;        /* 1..9 for zip/zips; 0: OpenEXR's default */
    uint32_t threads;     /* chunk-compressing threads; 0: one per usable core (pseq_cpu_count) */
    uint32_t flags;       /* PSEQ_EXR_* flags */
    const char *comments; /* written as "comments" in every part; may be NULL */
} pseq_exr_options_t;
#define PSEQ_EXR_OPTIONS { sizeof(pseq_exr_options_t), PSEQ_PIXEL_HALF, PSEQ_EXR_ZIP, 0, 0, 0, NULL }

typedef struct pseq_exr_writer pseq_exr_writer_t;

/* Start a file of `count` parts, described by probe headers (their pixels
 * are not read; width, height, channels 1, 3 or 4, mapping, pose, frame,
 * time, camera and flags are). `names` gives each part's name; it may be
 * NULL for one part and is required for more. Headers are written now, so
 * all parts are known up front; pixels follow part by part. The strings
 * and probes are copied. On failure *w is still set (unless memory ran
 * out) for pseq_exr_message; close it in every case. */
pseq_result_t pseq_exr_open(pseq_exr_writer_t **w, const char *path, const pseq_probe_t *parts,
                            const char *const *names, size_t count, const pseq_exr_options_t *options);

/* Write part `part`'s pixels: [height][width][channels] of `pixel_type`
 * (PSEQ_PIXEL_HALF or _FLOAT), row 0 at the top, as in a probe. Parts go in
 * order 0, 1, ... (PSEQ_ERR_STATE otherwise). */
pseq_result_t pseq_exr_write_part(pseq_exr_writer_t *w, size_t part, const void *pixels,
                                  uint32_t pixel_type);

/* Finish the file (offset tables), close it and rename it into place.
 * PSEQ_ERR_STATE if a part was not written. On failure nothing appears at
 * the path. Close the writer afterwards either way. */
pseq_result_t pseq_exr_finish(pseq_exr_writer_t *w);

/* Free the writer and set *w to NULL (NULL accepted); an unfinished file is
 * removed. */
void pseq_exr_close(pseq_exr_writer_t **w);

/* The message behind the last failure, naming the file; "" if none. Borrowed. */
const char *pseq_exr_message(const pseq_exr_writer_t *w);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_EXR_H */
