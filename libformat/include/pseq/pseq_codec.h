/* pseq_codec.h — the transform codec of volume-coded records (codec 1,
 * wavelet; bitstream: spec/format.md §6.10.1), part of libpseq so that the
 * library decodes every record kind it parses:
 * one block of consecutive volume slices in, bytes out, and back. */
#ifndef PSEQ_CODEC_H
#define PSEQ_CODEC_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct pseq_wavelet_options {
    size_t size;          /* sizeof(pseq_wavelet_options_t) */
    double step;          /* quantization step Δ in radiance units; 0: chosen for `error` */
    double error;         /* with step 0: the largest relative RMSE ‖x̂ − x‖/‖x‖ of the block */
    uint32_t levels_xy;   /* 0: as many as the image allows, up to 5 */
    uint32_t levels_z;    /* 0: as many as the block allows, up to 5 */
    int colour;           /* 1: YCoCg for three channels (default), 0: none */
    int zstd_level;       /* 0: 9 */
    int tone;             /* PSEQ_WAVELET_AUTO: log coding for non-negative blocks (radiance), else linear */
} pseq_wavelet_options_t;
enum { PSEQ_WAVELET_AUTO = 0, PSEQ_WAVELET_LINEAR = 1, PSEQ_WAVELET_LOG = 2 };
#define PSEQ_WAVELET_OPTIONS { sizeof(pseq_wavelet_options_t), 0, 0.01, 0, 0, 1, 0, PSEQ_WAVELET_AUTO }

/* Encode `slices` slices of width × height × channels floats
 * ([slices][height][width][channels], as volume slices) into *bytes
 * (malloc'd, free with free). *error receives the relative RMSE of the
 * decoded block, *step the Δ used. Non-finite values are coded as 0 (and
 * the error measured against 0 there). PSEQ_ERR_INVALID_ARGUMENT for bad
 * sizes or options, PSEQ_ERR_OUT_OF_MEMORY, PSEQ_ERR_COMPRESS. */
PSEQ_EXPORT pseq_result_t pseq_wavelet_encode(const float *block, uint32_t width, uint32_t height, uint32_t channels,
                                  uint32_t slices, const pseq_wavelet_options_t *options, uint8_t **bytes,
                                  size_t *size, double *error, double *step);

/* Decode one block's bytes into `out` ([slices][height][width][channels]
 * floats, caller allocates); every header field is checked against the
 * sizes given. PSEQ_ERR_CORRUPT or PSEQ_ERR_DECOMPRESS for bad bytes. */
PSEQ_EXPORT pseq_result_t pseq_wavelet_decode(const uint8_t *bytes, size_t size, uint32_t width, uint32_t height,
                                  uint32_t channels, uint32_t slices, float *out);

#ifdef __cplusplus
}
#endif

#endif /* PSEQ_CODEC_H */
