/* rec_layout.c — what the typed records share (spec/format.md §6): a fixed
 * part whose first u32 is its own size, then regions at 64-byte aligned
 * offsets, zero bytes between. */
#include "internal.h"

pseq_result_t payload_check_fixed(const pseq_payload_t *p, uint32_t min_fixed, uint32_t *fixed)
{
    if (!p || !p->data)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (p->size < 4)
        return PSEQ_ERR_CORRUPT;
    uint32_t f = rd32(p->data);
    /* Newer minor versions may append fields: a larger fixed part is fine. */
    if (f < min_fixed || f > p->size || f % 4 != 0)
        return PSEQ_ERR_CORRUPT;
    *fixed = f;
    return PSEQ_OK;
}

int payload_region_ok(const pseq_payload_t *p, uint64_t off, uint64_t len, int aligned)
{
    if (off > p->size || len > p->size - off)
        return 0;
    if (aligned && off % ALIGN != 0)
        return 0;
    return 1;
}

uint64_t layout_place(uint64_t fixed, layout_part_t *parts, size_t count, int aligned)
{
    uint64_t at = fixed;
    for (size_t i = 0; i < count; i++) {
        if (aligned)
            at = pad64(at);
        parts[i].offset = at;
        at += parts[i].size;
    }
    return at;
}

size_t layout_spans(const uint8_t *fixed, uint64_t fixed_size, const layout_part_t *parts, size_t count,
                    pseq_span_t *spans)
{
    size_t n = 0;
    spans[n++] = (pseq_span_t){ fixed, (size_t)fixed_size };
    uint64_t at = fixed_size;
    for (size_t i = 0; i < count; i++) {
        if (parts[i].offset > at)
            spans[n++] = (pseq_span_t){ NULL, (size_t)(parts[i].offset - at) };
        spans[n++] = (pseq_span_t){ parts[i].data, (size_t)parts[i].size };
        at = parts[i].offset + parts[i].size;
    }
    return n;
}

pseq_result_t layout_append(pseq_writer_t *w, const pseq_record_header_t *h, const uint8_t *fixed,
                            uint64_t fixed_size, const layout_part_t *parts, size_t count)
{
    pseq_span_t spans[LAYOUT_MAX_SPANS(8)];
    if (count > 8)
        return PSEQ_ERR_INVALID_ARGUMENT;
    return pseq_writer_append(w, h, spans, layout_spans(fixed, fixed_size, parts, count, spans));
}
