/* rec_camera.c — camera records (spec/format.md §6.2). */
#include "internal.h"

#define CAMERA_FIXED 64

pseq_result_t pseq_write_camera(pseq_writer_t *w, const pseq_camera_t *c)
{
    /* FFFFFFFF means "no camera" (spec/format.md §6.2): not an id. */
    if (!w || !c || memchr(c->name, 0, sizeof c->name) == NULL || c->id == PSEQ_NO_CAMERA)
        return PSEQ_ERR_INVALID_ARGUMENT;
    uint8_t f[CAMERA_FIXED] = { 0 };
    wr32(f + 0, CAMERA_FIXED);
    wr32(f + 4, c->id);
    wr32(f + 8, c->band);
    wr32(f + 12, c->width);
    wr32(f + 16, c->height);
    wr32(f + 20, c->bit_depth);
    wr32(f + 24, c->exposure_count);
    memcpy(f + 32, c->name, sizeof c->name);
    pseq_record_header_t h = PSEQ_RECORD_HEADER(PSEQ_KIND_CAMERA);
    h.camera = c->id;
    pseq_span_t s = { f, sizeof f };
    return pseq_writer_append(w, &h, &s, 1);
}

pseq_result_t pseq_parse_camera(const pseq_payload_t *p, pseq_camera_t *c)
{
    uint32_t fixed;
    if (!c)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = payload_check_fixed(p, CAMERA_FIXED, &fixed);
    if (rc)
        return rc;
    const uint8_t *d = p->data;
    memset(c, 0, sizeof *c);
    c->id = rd32(d + 4);
    c->band = rd32(d + 8);
    c->width = rd32(d + 12);
    c->height = rd32(d + 16);
    c->bit_depth = rd32(d + 20);
    c->exposure_count = rd32(d + 24);
    memcpy(c->name, d + 32, sizeof c->name);
    if (memchr(c->name, 0, sizeof c->name) == NULL || c->band > PSEQ_BAND_BLUE || c->bit_depth == 0 ||
        c->bit_depth > 16)
        return PSEQ_ERR_CORRUPT;
    return PSEQ_OK;
}

pseq_result_t pseq_read_camera(pseq_reader_t *r, size_t i, pseq_camera_t *c)
{
    pseq_record_info_t info;
    pseq_result_t rc = pseq_reader_info(r, i, &info);
    if (rc)
        return rc;
    if (info.kind != PSEQ_KIND_CAMERA)
        return PSEQ_ERR_WRONG_KIND;
    pseq_payload_t p;
    if ((rc = pseq_reader_load(r, i, &p)))
        return rc;
    rc = pseq_parse_camera(&p, c);
    pseq_payload_release(r, &p);
    return rc;
}
