/* hdr.h — from a camera's raw readouts to radiance (the paper's section 4.1):
 * shading correction of the raw mantissas (fixed-pattern noise: a dark offset
 * per pixel and exposure and a flat field; black level; saturation), then
 * Eq. 3, E = m·k(e). For comparison, Eq. 2 (the highest unsaturated value of a
 * full exposure stack) and a weighted merge in the manner of Debevec and Malik.
 *
 * Radiance is in the calibration's units: k_j is radiance per corrected DN.
 * All functions are pure over the rows they are given, so callers split a
 * frame into row ranges across threads.
 */
#ifndef PSEQ_HDR_H
#define PSEQ_HDR_H

#include <stdint.h>

#include "pseq_records.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PSEQ_HDR_MAX_EXPOSURES 64

/* Dark offsets are held in fixed point, 1/PSEQ_DARK_UNITS DN in an int16
 * (−256 to +256 DN: the whole range of an 8-bit readout). That halves the
 * bytes assembly streams per pixel (16 instead of 32 with 8 exposures) and
 * costs at most 1/256 DN, a 256th of the mantissa's own step. */
#define PSEQ_DARK_UNITS 128

/* A calibration record made ready for per-pixel work. */
typedef struct pseq_shading {
    uint32_t width, height, exposure_count;
    float k[PSEQ_HDR_MAX_EXPOSURES]; /* Eq. 3 factor of each exposure */
    float black;                     /* DN subtracted from every readout */
    float saturation;                /* raw DN at and above which a readout is saturated */
    const float *dark;               /* [N][H][W] DN, borrowed from the calibration; or NULL */
    int16_t *dark_by_pixel;          /* [H][W][N] the same offsets pixel by pixel, in 1/PSEQ_DARK_UNITS DN, owned
                                        (64-byte aligned, 128 zero bytes after the end); or NULL */
    float *inv_flat;                 /* [H][W] 1/flat, owned; NULL when there is no flat field */
} pseq_shading_t;

/* Counts gathered while converting (add them up across row ranges). */
typedef struct pseq_hdr_stats {
    uint64_t pixels;
    uint64_t saturated;   /* no exposure was below saturation: the value is a lower bound */
    uint64_t below_black; /* the corrected value was negative and clamped to 0 */
    uint64_t bad_exponents; /* exponents naming no exposure (a damaged frame) */
} pseq_hdr_stats_t;

/* Prepare `cal` (which must outlive `s`: the dark planes are borrowed).
 * PSEQ_ERR_INVALID_ARGUMENT for an unusable table (no exposures, more than
 * PSEQ_HDR_MAX_EXPOSURES, k not finite, saturation not above black, a flat
 * gain that is not positive, a dark offset not finite or below −256 DN;
 * offsets above 256 DN, which no 8-bit readout survives, are held as 256);
 * PSEQ_ERR_OUT_OF_MEMORY. */
pseq_result_t pseq_shading_init(pseq_shading_t *s, const pseq_calibration_t *cal);
void pseq_shading_free(pseq_shading_t *s);

/* 0 when `f` fits `s` (same size, no more exposures than the table); else a
 * code with `message` (256 bytes) saying what differs. */
pseq_result_t pseq_shading_check_frame(const pseq_shading_t *s, const pseq_raw_frame_t *f, char message[256]);

/* One corrected readout: (raw − black − dark_j) / flat, clamped at 0. */
static inline float pseq_shading_correct(const pseq_shading_t *s, float raw, uint32_t j, size_t pixel)
{
    float v = raw - s->black;
    if (s->dark_by_pixel) /* the offsets Eq. 3 uses, so that Eqs. 2 and 3 agree exactly */
        v -= (float)s->dark_by_pixel[pixel * s->exposure_count + j] * (1.0f / PSEQ_DARK_UNITS);
    if (s->inv_flat)
        v *= s->inv_flat[pixel];
    return v > 0 ? v : 0;
}

/* Eq. 3 over rows [y0, y1) of a raw frame: out[y][x] = corrected m · k(e).
 * `out` is the whole [H][W] plane. A saturated mantissa (every exposure was
 * saturated) gives its lower bound. `stats` may be NULL. */
void pseq_hdr_eq3_rows(const pseq_shading_t *s, const pseq_raw_frame_t *f, uint32_t y0, uint32_t y1, float *out,
                       pseq_hdr_stats_t *stats);
/* The same for the pixels [span[y][0], span[y][1]) of each row y only (the
 * ones a resampling table reads; the others of `out` are left as they
 * were). stats counts those pixels. */
void pseq_hdr_eq3_spans(const pseq_shading_t *s, const pseq_raw_frame_t *f, const uint32_t (*span)[2], float *out,
                        pseq_hdr_stats_t *stats);

/* Eq. 2 over rows [y0, y1) of a full exposure stack: the highest readout
 * below saturation, corrected, times its k. */
void pseq_hdr_eq2_rows(const pseq_shading_t *s, const pseq_exposure_stack_t *st, uint32_t y0, uint32_t y1,
                       float *out, pseq_hdr_stats_t *stats);

/* Debevec–Malik (SIGGRAPH 1997, Eq. 6) for a linear sensor: the weighted mean
 * of ln(corrected_j · k_j) over unsaturated readouts, with the hat weight
 * w(z) = min(z, saturation − black − z) of the corrected signal z. Pixels with
 * no usable readout fall back to Eq. 2. Readouts far below saturation carry
 * large relative quantization errors into the mean, which is why the paper
 * (section 3.2) uses the best readout alone. */
void pseq_hdr_debevec_rows(const pseq_shading_t *s, const pseq_exposure_stack_t *st, uint32_t y0, uint32_t y1,
                           float *out, pseq_hdr_stats_t *stats);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_HDR_H */
