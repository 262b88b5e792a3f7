/* rec_gap.c — gap records: frames a recorder did not receive as expected
 * (spec/format.md §6.9). */
#include "internal.h"

#define GAP_FIXED 48

pseq_result_t pseq_write_gap(pseq_writer_t *w, const pseq_gap_t *g)
{
    if (!w || !g || g->reason < PSEQ_GAP_DROPPED || g->reason > PSEQ_GAP_TRUNCATED || g->count < 1)
        return PSEQ_ERR_INVALID_ARGUMENT;
    uint8_t f[GAP_FIXED] = { 0 };
    wr32(f + 0, GAP_FIXED);
    wr32(f + 4, g->camera);
    wr32(f + 8, g->reason);
    wri64(f + 16, g->first_frame);
    wri64(f + 24, g->count);
    wri64(f + 32, g->time_us);
    pseq_record_header_t h = PSEQ_RECORD_HEADER(PSEQ_KIND_GAP);
    h.camera = g->camera;
    h.frame = g->first_frame;
    h.time_us = g->time_us;
    pseq_span_t s = { f, sizeof f };
    return pseq_writer_append(w, &h, &s, 1);
}

pseq_result_t pseq_parse_gap(const pseq_payload_t *p, pseq_gap_t *g)
{
    uint32_t fixed;
    if (!g)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = payload_check_fixed(p, GAP_FIXED, &fixed);
    if (rc)
        return rc;
    const uint8_t *d = p->data;
    g->camera = rd32(d + 4);
    g->reason = rd32(d + 8);
    g->first_frame = rdi64(d + 16);
    g->count = rdi64(d + 24);
    g->time_us = rdi64(d + 32);
    if (g->reason < PSEQ_GAP_DROPPED || g->reason > PSEQ_GAP_TRUNCATED || g->count < 1)
        return PSEQ_ERR_CORRUPT;
    return PSEQ_OK;
}
