/* rec_tracking.c — tracking records: blocks of rig poses (spec/format.md §6.6). */
#include <math.h>

#include "internal.h"

#define TRACK_FIXED 16
#define SAMPLE_BYTES 80

pseq_result_t pseq_write_tracking(pseq_writer_t *w, const pseq_tracking_sample_t *samples, size_t count)
{
    if (!w || !samples || count == 0)
        return PSEQ_ERR_INVALID_ARGUMENT;
    uint8_t f[TRACK_FIXED] = { 0 };
    wr32(f + 0, TRACK_FIXED);
    wr32(f + 4, SAMPLE_BYTES);
    wr64(f + 8, count);
    pseq_record_header_t h = PSEQ_RECORD_HEADER(PSEQ_KIND_TRACKING);
    h.frame = samples[0].frame;
    h.time_us = samples[0].time_us;
    pseq_span_t s[2] = { { f, sizeof f }, { samples, count * sizeof *samples } };
    return pseq_writer_append(w, &h, s, 2);
}

pseq_result_t pseq_parse_tracking(const pseq_payload_t *p, pseq_tracking_t *t)
{
    uint32_t fixed;
    if (!t)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = payload_check_fixed(p, TRACK_FIXED, &fixed);
    if (rc)
        return rc;
    const uint8_t *d = p->data;
    uint64_t count = rd64(d + 8);
    if (rd32(d + 4) != SAMPLE_BYTES || fixed % 8 != 0 || count == 0 || count > (p->size - fixed) / SAMPLE_BYTES ||
        fixed + count * SAMPLE_BYTES != p->size)
        return PSEQ_ERR_CORRUPT;
    t->count = (size_t)count;
    t->samples = (const pseq_tracking_sample_t *)(const void *)(d + fixed);
    for (size_t i = 0; i < t->count; i++) {
        const pseq_tracking_sample_t *s = &t->samples[i];
        double q = s->orientation[0] * s->orientation[0] + s->orientation[1] * s->orientation[1] +
                   s->orientation[2] * s->orientation[2] + s->orientation[3] * s->orientation[3];
        if (!isfinite(s->position[0]) || !isfinite(s->position[1]) || !isfinite(s->position[2]) ||
            !(fabs(q - 1) < 1e-6))
            return PSEQ_ERR_CORRUPT;
    }
    return PSEQ_OK;
}
