/* track_detect.h — landmarks in one probe image for `pseq track`: compact
 * bright regions (lamps, bright lights of the distant environment) of a
 * camera's image of the mirror sphere, each reduced to the direction its
 * light comes from and where on the sphere it is reflected
 * (spec/tracking.md §2). */
#ifndef PSEQ_TRACK_DETECT_H
#define PSEQ_TRACK_DETECT_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"
#include "pseq_records.h"

typedef struct pseq_blob {
    double direction[3]; /* unit, rig frame: the flux-weighted mean of the pixels' reflected directions */
    double origin[3];    /* metres, rig frame: the flux-weighted mean reflection point on the sphere */
    double flux;         /* Σ L·Ω over its pixels (radiance units · sr) */
    double extent_rad;   /* its angular radius: sqrt(Ω/π) */
    double sigma_rad;    /* standard deviation of `direction` (§2.3) */
    double row;          /* flux-weighted mean image row (for the rolling shutter's time) */
    uint32_t pixels;
} pseq_blob_t;

typedef struct pseq_detect_options {
    double threshold;     /* a pixel is bright above threshold × the median radiance of the disc (default 30) */
    double max_extent_deg;/* larger regions are not landmarks (default 12) */
    uint32_t min_pixels;  /* smaller regions are noise (default 1) */
} pseq_detect_options_t;

void pseq_detect_options_default(pseq_detect_options_t *o);

/* The blobs of radiance plane `L` [height][width] seen through `view`
 * (the camera is the rig's reference, so its frame is the rig's). At most
 * `capacity` of them, brightest first, into `out`; *count receives how many.
 * Regions touching the edge of the usable disc are left out (their centre is
 * cut off). PSEQ_ERR_OUT_OF_MEMORY or PSEQ_ERR_INVALID_ARGUMENT. */
pseq_result_t pseq_detect_blobs(const float *L, uint32_t width, uint32_t height, const pseq_sphere_view_t *view,
                                const pseq_detect_options_t *o, pseq_blob_t *out, size_t capacity, size_t *count);

#endif /* PSEQ_TRACK_DETECT_H */
