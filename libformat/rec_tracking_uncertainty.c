/* rec_tracking_uncertainty.c — tracking-uncertainty records: the per-sample
 * covariance of estimated tracking (spec/format.md §6.13). The layout
 * follows the tracking record's (§6.6): a 16-byte fixed part, then samples. */
#include <math.h>

#include "internal.h"

#define UNC_FIXED 16
#define UNC_SAMPLE_BYTES 128

_Static_assert(sizeof(pseq_tracking_uncertainty_t) == UNC_SAMPLE_BYTES, "the file layout of §6.13");

pseq_result_t pseq_write_tracking_uncertainty(pseq_writer_t *w, const pseq_tracking_uncertainty_t *samples,
                                              size_t count)
{
    if (!w || !samples || count == 0)
        return PSEQ_ERR_INVALID_ARGUMENT;
    uint8_t f[UNC_FIXED] = { 0 };
    wr32(f + 0, UNC_FIXED);
    wr32(f + 4, UNC_SAMPLE_BYTES);
    wr64(f + 8, count);
    pseq_record_header_t h = PSEQ_RECORD_HEADER(PSEQ_KIND_TRACKING_UNCERTAINTY);
    h.frame = samples[0].frame;
    h.time_us = samples[0].time_us;
    pseq_span_t s[2] = { { f, sizeof f }, { samples, count * sizeof *samples } };
    return pseq_writer_append(w, &h, s, 2);
}

pseq_result_t pseq_parse_tracking_uncertainty(const pseq_payload_t *p, pseq_tracking_uncertainty_list_t *t)
{
    uint32_t fixed;
    if (!t)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = payload_check_fixed(p, UNC_FIXED, &fixed);
    if (rc)
        return rc;
    const uint8_t *d = p->data;
    uint64_t count = rd64(d + 8);
    if (rd32(d + 4) != UNC_SAMPLE_BYTES || fixed % 8 != 0 || count == 0 ||
        count > (p->size - fixed) / UNC_SAMPLE_BYTES || fixed + count * UNC_SAMPLE_BYTES != p->size)
        return PSEQ_ERR_CORRUPT;
    t->count = (size_t)count;
    t->samples = (const pseq_tracking_uncertainty_t *)(const void *)(d + fixed);
    return PSEQ_OK;
}

pseq_result_t values_tracking_uncertainty(const pseq_tracking_uncertainty_list_t *t, char *msg)
{
    static const int diag[3] = { 0, 3, 5 };
    for (size_t i = 0; i < t->count; i++) {
        const pseq_tracking_uncertainty_t *s = &t->samples[i];
        for (int k = 0; k < 6; k++)
            if (!isfinite(s->position_cov[k]) || !isfinite(s->rotation_cov[k]))
                return report(msg, PSEQ_ERR_CORRUPT, "sample %zu: a covariance is not finite", i);
        for (int k = 0; k < 3; k++)
            if (s->position_cov[diag[k]] < 0 || s->rotation_cov[diag[k]] < 0)
                return report(msg, PSEQ_ERR_CORRUPT, "sample %zu: a variance is negative", i);
        if (!(s->rms_rad >= 0 && isfinite(s->rms_rad)))
            return report(msg, PSEQ_ERR_CORRUPT, "sample %zu: rms %g is not a finite non-negative angle", i, s->rms_rad);
        if (s->reserved != 0)
            return report(msg, PSEQ_ERR_CORRUPT, "sample %zu: the reserved field is not zero", i);
        if (i && s->time_us < t->samples[i - 1].time_us)
            return report(msg, PSEQ_ERR_CORRUPT, "sample %zu goes back in time", i);
    }
    return PSEQ_OK;
}
