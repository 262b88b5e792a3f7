/* rec_calibration.c — calibration records (spec/format.md §6.3). */
#include <math.h>

#include "internal.h"

#define CAL_FIXED 256
#define CAL_HAS_DARK 0x1u
#define CAL_HAS_FLAT 0x2u

pseq_result_t pseq_write_calibration(pseq_writer_t *w, const pseq_calibration_t *c)
{
    if (!w || !c || !c->exposures || c->exposure_count == 0 || c->width == 0 || c->height == 0)
        return PSEQ_ERR_INVALID_ARGUMENT;
    uint64_t plane = (uint64_t)c->width * c->height * sizeof(float);
    layout_part_t parts[3];
    size_t n = 0;
    parts[n++] = (layout_part_t){ c->exposures, (uint64_t)c->exposure_count * sizeof(pseq_exposure_t), 0 };
    if (c->dark)
        parts[n++] = (layout_part_t){ c->dark, plane * c->exposure_count, 0 };
    if (c->flat)
        parts[n++] = (layout_part_t){ c->flat, plane, 0 };
    layout_place(CAL_FIXED, parts, n, 1);

    uint8_t f[CAL_FIXED] = { 0 };
    wr32(f + 0, CAL_FIXED);
    wr32(f + 4, c->camera);
    wri64(f + 8, c->valid_from_frame);
    wr32(f + 16, c->width);
    wr32(f + 20, c->height);
    wr32(f + 24, c->exposure_count);
    wr32(f + 28, c->sphere.viewing);
    wrf64(f + 32, c->black_level);
    wrf64(f + 40, c->saturation_level);
    wrf64(f + 48, c->sphere.center_px[0]);
    wrf64(f + 56, c->sphere.center_px[1]);
    wrf64(f + 64, c->sphere.radius_px);
    wrf64(f + 72, c->sphere.radius_m);
    wrf64(f + 80, c->sphere.distance_m);
    wrf64(f + 88, c->sphere.rim_exclude);
    wr32(f + 96, c->reference_camera);
    wr32(f + 100, (c->dark ? CAL_HAS_DARK : 0) | (c->flat ? CAL_HAS_FLAT : 0));
    for (int k = 0; k < 4; k++)
        wrf64(f + 104 + 8 * k, c->alignment[k]);
    wr64(f + 136, parts[0].offset);
    wr64(f + 144, c->dark ? parts[1].offset : 0);
    wr64(f + 152, c->flat ? parts[n - 1].offset : 0);
    pseq_record_header_t h = PSEQ_RECORD_HEADER(PSEQ_KIND_CALIBRATION);
    h.camera = c->camera;
    h.frame = c->valid_from_frame;
    return layout_append(w, &h, f, sizeof f, parts, n);
}

pseq_result_t pseq_parse_calibration(const pseq_payload_t *p, pseq_calibration_t *c)
{
    uint32_t fixed;
    if (!c)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = payload_check_fixed(p, CAL_FIXED, &fixed);
    if (rc)
        return rc;
    const uint8_t *d = p->data;
    memset(c, 0, sizeof *c);
    c->camera = rd32(d + 4);
    c->valid_from_frame = rdi64(d + 8);
    c->width = rd32(d + 16);
    c->height = rd32(d + 20);
    c->exposure_count = rd32(d + 24);
    c->sphere.viewing = rd32(d + 28);
    c->black_level = rdf64(d + 32);
    c->saturation_level = rdf64(d + 40);
    c->sphere.center_px[0] = rdf64(d + 48);
    c->sphere.center_px[1] = rdf64(d + 56);
    c->sphere.radius_px = rdf64(d + 64);
    c->sphere.radius_m = rdf64(d + 72);
    c->sphere.distance_m = rdf64(d + 80);
    c->sphere.rim_exclude = rdf64(d + 88);
    c->reference_camera = rd32(d + 96);
    uint32_t flags = rd32(d + 100);
    for (int k = 0; k < 4; k++)
        c->alignment[k] = rdf64(d + 104 + 8 * k);
    uint64_t exp_off = rd64(d + 136), dark_off = rd64(d + 144), flat_off = rd64(d + 152);
    if (c->width == 0 || c->height == 0 || c->exposure_count == 0 || c->exposure_count > 64 ||
        c->sphere.viewing > PSEQ_VIEW_PERSPECTIVE || (flags & ~(CAL_HAS_DARK | CAL_HAS_FLAT)))
        return PSEQ_ERR_CORRUPT;
    uint64_t plane = (uint64_t)c->width * c->height * sizeof(float);
    if (exp_off < fixed || !payload_region_ok(p, exp_off, (uint64_t)c->exposure_count * sizeof(pseq_exposure_t), 1))
        return PSEQ_ERR_CORRUPT;
    c->exposures = (const pseq_exposure_t *)(const void *)(d + exp_off);
    if (flags & CAL_HAS_DARK) {
        if (dark_off < fixed || plane > p->size || !payload_region_ok(p, dark_off, plane * c->exposure_count, 1))
            return PSEQ_ERR_CORRUPT;
        c->dark = (const float *)(const void *)(d + dark_off);
    } else if (dark_off) {
        return PSEQ_ERR_CORRUPT;
    }
    if (flags & CAL_HAS_FLAT) {
        if (flat_off < fixed || !payload_region_ok(p, flat_off, plane, 1))
            return PSEQ_ERR_CORRUPT;
        c->flat = (const float *)(const void *)(d + flat_off);
    } else if (flat_off) {
        return PSEQ_ERR_CORRUPT;
    }
    for (uint32_t j = 0; j < c->exposure_count; j++)
        if (!(c->exposures[j].time_s > 0) || !(c->exposures[j].gain > 0) || !isfinite(c->exposures[j].k))
            return PSEQ_ERR_CORRUPT;
    return PSEQ_OK;
}

pseq_result_t pseq_find_calibration(const pseq_reader_t *r, uint32_t camera, int64_t frame, size_t *index)
{
    return pseq_reader_find_before(r, PSEQ_KIND_CALIBRATION, camera, frame, index);
}

pseq_result_t pseq_probe_sphere_view(pseq_reader_t *r, const pseq_probe_t *probe, pseq_sphere_view_t *view)
{
    if (!r || !probe || !view || probe->mapping != PSEQ_MAP_SPHERE_VIEW)
        return PSEQ_ERR_INVALID_ARGUMENT;
    size_t i;
    pseq_result_t rc = pseq_find_calibration(r, probe->camera, probe->frame, &i);
    if (rc)
        return rc;
    pseq_payload_t p;
    pseq_calibration_t c;
    if ((rc = pseq_reader_load(r, i, &p)))
        return rc;
    if (!(rc = pseq_parse_calibration(&p, &c))) {
        /* The view is in the camera's pixels: a probe of another size is not that camera's image. */
        if (c.width != probe->width || c.height != probe->height || !(c.sphere.radius_px > 0))
            rc = PSEQ_ERR_CORRUPT;
        else
            *view = c.sphere;
    }
    pseq_payload_release(r, &p);
    return rc;
}
