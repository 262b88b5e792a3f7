/* pseq_pixel.h — the pixel types of probe and volume records: IEEE half,
 * float, shared-exponent RGB9E5 and Ward's RGBE. Truth: spec/format.md §7.
 * Pure functions; they allocate nothing. */
#ifndef PSEQ_PIXEL_H
#define PSEQ_PIXEL_H

#include "pseq_records.h"

#ifdef __cplusplus
extern "C" {
#endif

/* "half", "float", "rgb9e5", "rgbe"; NULL if unknown. */
PSEQ_EXPORT const char *pseq_pixel_type_name(uint32_t pixel_type);
PSEQ_EXPORT pseq_result_t pseq_pixel_type_from_name(const char *name, uint32_t *pixel_type);

/* IEEE 754 binary16 <-> binary32, round to nearest even; NaN and Inf kept. */
PSEQ_EXPORT uint16_t pseq_float_to_half(float f);
PSEQ_EXPORT float pseq_half_to_float(uint16_t h);

/* Encode `count` pixels of `channels` floats into `pixel_type`; decode back.
 * RGB9E5 and RGBE need channels == 3 (PSEQ_ERR_INVALID_ARGUMENT otherwise);
 * negative and NaN values encode as 0 in those two types. */
PSEQ_EXPORT pseq_result_t pseq_pixels_encode(uint32_t pixel_type, uint32_t channels, const float *src,
                                             size_t count, void *dst);
PSEQ_EXPORT pseq_result_t pseq_pixels_decode(uint32_t pixel_type, uint32_t channels, const void *src,
                                             size_t count, float *dst);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_PIXEL_H */
