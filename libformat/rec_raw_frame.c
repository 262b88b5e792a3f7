/* rec_raw_frame.c — raw frames (mantissa plane, packed exponent plane) and
 * exposure stacks (spec/format.md §6.4, §6.5). */
#include "internal.h"

#define RAW_FIXED 64
#define STACK_FIXED 64

size_t pseq_exponent_stride(uint32_t width, uint32_t exponent_bits)
{
    return exponent_bits == 8 ? width : ((size_t)width + 1) / 2;
}

void pseq_exponent_pack_row(const uint8_t *e, uint32_t width, uint32_t bits, uint8_t *row)
{
    if (bits == 8) {
        memcpy(row, e, width);
        return;
    }
    uint32_t x = 0;
    for (; x + 1 < width; x += 2)
        row[x >> 1] = (uint8_t)((e[x] & 0xFu) | ((e[x + 1] & 0xFu) << 4));
    if (x < width)
        row[x >> 1] = (uint8_t)(e[x] & 0xFu); /* the unused high nibble is zero */
}

void pseq_exponent_unpack_row(const uint8_t *row, uint32_t width, uint32_t bits, uint8_t *e)
{
    if (bits == 8) {
        memcpy(e, row, width);
        return;
    }
    /* Byte by byte, both nibbles at once (even x in the low nibble), so that
     * the loop vectorizes: assembly unpacks every row of every frame. */
    uint32_t pairs = width / 2;
    for (uint32_t i = 0; i < pairs; i++) {
        e[2 * i] = (uint8_t)(row[i] & 0xFu);
        e[2 * i + 1] = (uint8_t)(row[i] >> 4);
    }
    if (width & 1u)
        e[width - 1] = (uint8_t)(row[pairs] & 0xFu);
}

/* The record of frame `fr` (§6.4): its header, fixed part and two regions. */
static int raw_frame_layout(const pseq_raw_frame_t *fr, pseq_record_header_t *h, uint8_t f[RAW_FIXED],
                            layout_part_t parts[2])
{
    if (!fr || !fr->mantissa || !fr->exponent || fr->width == 0 || fr->height == 0 ||
        (fr->exponent_bits != 4 && fr->exponent_bits != 8) || fr->exposure_count == 0 ||
        fr->exposure_count > (1u << fr->exponent_bits) || fr->camera == PSEQ_NO_CAMERA)
        return 0;
    parts[0] = (layout_part_t){ fr->mantissa, (uint64_t)fr->width * fr->height, 0 };
    parts[1] = (layout_part_t){ fr->exponent, (uint64_t)pseq_exponent_stride(fr->width, fr->exponent_bits) * fr->height, 0 };
    layout_place(RAW_FIXED, parts, 2, 1);
    memset(f, 0, RAW_FIXED);
    wr32(f + 0, RAW_FIXED);
    wr32(f + 4, fr->camera);
    wri64(f + 8, fr->frame);
    wri64(f + 16, fr->time_us);
    wr32(f + 24, fr->width);
    wr32(f + 28, fr->height);
    wr32(f + 32, fr->exposure_count);
    wr32(f + 36, fr->exponent_bits);
    wrf64(f + 40, fr->row_time_us);
    wr64(f + 48, parts[0].offset);
    wr64(f + 56, parts[1].offset);
    *h = (pseq_record_header_t)PSEQ_RECORD_HEADER(PSEQ_KIND_RAW_FRAME);
    h->camera = fr->camera;
    h->frame = fr->frame;
    h->time_us = fr->time_us;
    return 1;
}

pseq_result_t pseq_write_raw_frame(pseq_writer_t *w, const pseq_raw_frame_t *fr)
{
    pseq_record_header_t h;
    uint8_t f[RAW_FIXED];
    layout_part_t parts[2];
    if (!w || !raw_frame_layout(fr, &h, f, parts))
        return PSEQ_ERR_INVALID_ARGUMENT;
    return layout_append(w, &h, f, sizeof f, parts, 2);
}

pseq_result_t pseq_stage_raw_frame(pseq_encoded_t *e, const pseq_raw_frame_t *fr)
{
    pseq_record_header_t h;
    uint8_t f[RAW_FIXED];
    layout_part_t parts[2];
    pseq_span_t spans[LAYOUT_MAX_SPANS(2)];
    if (!e)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (!raw_frame_layout(fr, &h, f, parts))
        return encoded_refuse(e, PSEQ_ERR_INVALID_ARGUMENT, "not a raw frame the format can carry");
    return pseq_encoded_stage(e, &h, spans, layout_spans(f, sizeof f, parts, 2, spans));
}

pseq_result_t pseq_stage_raw_frame_in_place(pseq_encoded_t *e, const pseq_raw_frame_t *fr, uint8_t *fixed)
{
    pseq_record_header_t h;
    uint8_t f[RAW_FIXED];
    layout_part_t parts[2];
    if (!e || !fixed)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (!raw_frame_layout(fr, &h, f, parts))
        return encoded_refuse(e, PSEQ_ERR_INVALID_ARGUMENT, "not a raw frame the format can carry");
    /* Where the layout puts both planes right after the fixed part, it is the stream's. */
    if (fr->mantissa != fixed + RAW_FIXED || parts[0].offset != RAW_FIXED ||
        fr->exponent != fr->mantissa + parts[0].size || parts[1].offset != RAW_FIXED + parts[0].size)
        return PSEQ_ERR_UNSUPPORTED;
    memcpy(fixed, f, RAW_FIXED);
    return pseq_encoded_stage_lent(e, &h, fixed, (size_t)(parts[1].offset + parts[1].size));
}

pseq_result_t pseq_parse_raw_frame(const pseq_payload_t *p, pseq_raw_frame_t *fr)
{
    uint32_t fixed;
    if (!fr)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = payload_check_fixed(p, RAW_FIXED, &fixed);
    if (rc)
        return rc;
    const uint8_t *d = p->data;
    memset(fr, 0, sizeof *fr);
    fr->camera = rd32(d + 4);
    fr->frame = rdi64(d + 8);
    fr->time_us = rdi64(d + 16);
    fr->width = rd32(d + 24);
    fr->height = rd32(d + 28);
    fr->exposure_count = rd32(d + 32);
    fr->exponent_bits = rd32(d + 36);
    fr->row_time_us = rdf64(d + 40);
    uint64_t m_off = rd64(d + 48), e_off = rd64(d + 56);
    if (fr->width == 0 || fr->height == 0 || (fr->exponent_bits != 4 && fr->exponent_bits != 8) ||
        fr->exposure_count == 0 || fr->exposure_count > (1u << fr->exponent_bits))
        return PSEQ_ERR_CORRUPT;
    uint64_t m_len = (uint64_t)fr->width * fr->height;
    uint64_t e_len = (uint64_t)pseq_exponent_stride(fr->width, fr->exponent_bits) * fr->height;
    if (m_off < fixed || e_off < fixed || !payload_region_ok(p, m_off, m_len, 1) ||
        !payload_region_ok(p, e_off, e_len, 1) || (m_off < e_off + e_len && e_off < m_off + m_len))
        return PSEQ_ERR_CORRUPT;
    fr->mantissa = d + m_off;
    fr->exponent = d + e_off;
    return PSEQ_OK;
}

pseq_result_t pseq_write_exposure_stack(pseq_writer_t *w, const pseq_exposure_stack_t *s)
{
    if (!w || !s || !s->samples || s->width == 0 || s->height == 0 || s->exposure_count == 0 ||
        (s->sample_bits != 8 && s->sample_bits != 16))
        return PSEQ_ERR_INVALID_ARGUMENT;
    layout_part_t part = { s->samples, (uint64_t)s->width * s->height * s->exposure_count * (s->sample_bits / 8), 0 };
    layout_place(STACK_FIXED, &part, 1, 1);
    uint8_t f[STACK_FIXED] = { 0 };
    wr32(f + 0, STACK_FIXED);
    wr32(f + 4, s->camera);
    wri64(f + 8, s->frame);
    wri64(f + 16, s->time_us);
    wr32(f + 24, s->width);
    wr32(f + 28, s->height);
    wr32(f + 32, s->exposure_count);
    wr32(f + 36, s->sample_bits);
    wr64(f + 40, part.offset);
    pseq_record_header_t h = PSEQ_RECORD_HEADER(PSEQ_KIND_EXPOSURE_STACK);
    h.camera = s->camera;
    h.frame = s->frame;
    h.time_us = s->time_us;
    return layout_append(w, &h, f, sizeof f, &part, 1);
}

pseq_result_t pseq_parse_exposure_stack(const pseq_payload_t *p, pseq_exposure_stack_t *s)
{
    uint32_t fixed;
    if (!s)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = payload_check_fixed(p, STACK_FIXED, &fixed);
    if (rc)
        return rc;
    const uint8_t *d = p->data;
    memset(s, 0, sizeof *s);
    s->camera = rd32(d + 4);
    s->frame = rdi64(d + 8);
    s->time_us = rdi64(d + 16);
    s->width = rd32(d + 24);
    s->height = rd32(d + 28);
    s->exposure_count = rd32(d + 32);
    s->sample_bits = rd32(d + 36);
    uint64_t off = rd64(d + 40);
    if (s->width == 0 || s->height == 0 || s->exposure_count == 0 || s->exposure_count > 64 ||
        (s->sample_bits != 8 && s->sample_bits != 16))
        return PSEQ_ERR_CORRUPT;
    uint64_t len = (uint64_t)s->width * s->height * s->exposure_count * (s->sample_bits / 8);
    if (off < fixed || !payload_region_ok(p, off, len, 1))
        return PSEQ_ERR_CORRUPT;
    s->samples = d + off;
    return PSEQ_OK;
}
