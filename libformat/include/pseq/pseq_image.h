/* pseq_image.h — sampling float images of the sphere of directions, in any
 * mapping of pseq_mapping.h or as a camera's view of the mirror sphere: the
 * one lookup and the one resampler that assembly, rendering and conversion
 * all use. Truth: spec/conventions.md §6.
 *
 * Images are caller-owned float arrays [height][stride] (row 0 at the top,
 * `channels` floats per pixel). Nothing here allocates, locks or keeps
 * state: every function is thread-safe for distinct outputs, and an image
 * descriptor only borrows its arrays.
 */
#ifndef PSEQ_IMAGE_H
#define PSEQ_IMAGE_H

#include <stddef.h>
#include <stdint.h>

#include "pseq_mapping.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PSEQ_IMAGE_MAX_CHANNELS 16

/* Latlong images whose pixel centres follow OpenEXR's LatLongMap: pixel
 * (x, y) at u = x/(W−1), v = y/(H−1) (pseq_latlong_openexr_uv). Without the
 * flag, pixel centres are at ((x+0.5)/W, (y+0.5)/H). Ignored for other
 * mappings. */
#define PSEQ_IMAGE_SAMPLE_BORDER 0x1u

/* Nonzero when pixel (x, y) holds usable data. */
typedef int (*pseq_pixel_valid_fn)(void *ctx, uint32_t x, uint32_t y);

typedef struct pseq_image {
    uint32_t mapping;               /* PSEQ_MAP_*; ignored when view is set */
    const pseq_sphere_view_t *view; /* non-NULL: a camera image of the mirror sphere
                                       (pixel geometry as pseq_sphere_view_direction); borrowed */
    uint32_t width, height;         /* pixels, each ≥ 1 (≥ 2 with PSEQ_IMAGE_SAMPLE_BORDER) */
    uint32_t channels;              /* 1..PSEQ_IMAGE_MAX_CHANNELS */
    uint32_t flags;                 /* PSEQ_IMAGE_* */
    size_t stride;                  /* floats from one row to the next; 0 means width·channels */
    const float *pixels;            /* [height][stride]; borrowed */
    const uint8_t *mask;            /* optional [height][width]: 0 excludes a pixel; borrowed */
    pseq_pixel_valid_fn valid;      /* optional: 0 excludes a pixel */
    void *valid_ctx;                /* passed to valid */
} pseq_image_t;

/* Which pixels a lookup may use, besides mask and valid: every pixel of
 * latlong and octahedral images; pixels that overlap the disc of angular and
 * mirror-ball images; pixels whose centre lies in the usable disc
 * (ρ ≤ 1 − rim_exclude) of sphere views — choose rim_exclude ≥ 1/radius_px
 * so that no usable pixel mixes in the background. */

/* Bilinear radiance seen in direction `dir` (the image's frame, non-zero):
 * out[channels]. Borders wrap as the sphere does: latlong wraps in u (period
 * W, or W−1 with PSEQ_IMAGE_SAMPLE_BORDER, whose first and last columns are
 * the same seam) and a tap beyond a pole is the edge row half a turn round
 * (x + W/2: the meridian continues there; odd W clamps; with
 * PSEQ_IMAGE_SAMPLE_BORDER the edge rows are the poles); octahedral taps beyond an
 * edge mirror across that edge's midpoint (the square folds there); disc
 * images and sphere views clamp. Excluded taps get no weight and the others
 * are renormalised. Returns 1, or 0 with out zeroed when no tap is usable
 * (or the direction is hidden from a sphere view, or lies in its rim). */
PSEQ_EXPORT int pseq_image_lookup(const pseq_image_t *img, const double dir[3], float *out);

/* The same at a continuous image position (u, v), clamped to [0,1]² (pixel
 * centres as set by flags; for sphere views u = px/W, v = py/H), wrapping as
 * above. Non-finite u or v: 0 and zeros. A zero or non-finite direction in
 * pseq_image_lookup looks along +z (as pseq_mapping_position). */
PSEQ_EXPORT int pseq_image_lookup_uv(const pseq_image_t *img, double u, double v, float *out);

/* Options of pseq_image_resample; set with PSEQ_RESAMPLE_OPTIONS_INIT. */
typedef struct pseq_resample_options {
    uint32_t size;            /* sizeof(pseq_resample_options_t) */
    uint32_t min_samples;     /* per destination texel and axis (default 2) */
    uint32_t max_samples;     /* cap per axis (default 256) */
    double density;           /* samples per source texel width (default 2) */
    uint32_t row_begin;       /* destination rows [row_begin, row_end) to compute, */
    uint32_t row_end;         /*   so threads can split an image; row_end 0 = all */
    const double *rotation;   /* optional unit quaternion (w,x,y,z) taking destination-
                                 frame directions into the source's frame */
} pseq_resample_options_t;
#define PSEQ_RESAMPLE_OPTIONS_INIT { sizeof(pseq_resample_options_t), 2, 256, 2.0, 0, 0, NULL }

/* Area-correct resampling: each destination texel receives the mean
 * radiance over its solid angle, (∫ L dω)/Ω, estimated with an n×n grid of
 * samples weighted by dω (the mapping's Jacobian), n chosen per texel from
 * the ratio of destination to source texel solid angle so that large
 * downsampling factors still see every source texel. Sample radiance is the
 * bilinear lookup above.
 * `dst` gives the destination geometry (mapping or view, size, channels =
 * src's, flags, stride; its pixels field is ignored); results go to
 * `dst_pixels`. Destination texels excluded by dst's mask/valid are left
 * untouched. `coverage` (optional, [height][width]) receives the fraction
 * of each texel's solid angle that had usable source data (0 outside the
 * destination's domain); texels with none are set to 0.
 * Returns PSEQ_OK, or PSEQ_ERR_INVALID_ARGUMENT for inconsistent images or
 * options. */
PSEQ_EXPORT pseq_result_t pseq_image_resample(const pseq_image_t *src, const pseq_image_t *dst,
                                              float *dst_pixels, float *coverage,
                                              const pseq_resample_options_t *options);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_IMAGE_H */
