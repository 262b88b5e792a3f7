/* probe_remap.c — TEMPORARY until the shared resampler lands. */
#include "probe_remap.h"

pseq_result_t probe_remap(const pseq_probe_t *src, const float *src_pixels, const pseq_probe_t *dst,
                          int sample_border, float *out)
{
    (void)src; (void)src_pixels; (void)dst; (void)sample_border; (void)out;
    return PSEQ_ERR_UNSUPPORTED;
}
