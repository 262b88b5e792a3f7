/* rec_probe.c — probe records and probe volumes (spec/format.md §6.7, §6.8);
 * the volume's codec also serves probe sets (§6.12, rec_probe_set.c), whose
 * payload differs only in its kind and in allowing equal z. */
#include <math.h>

#include "internal.h"

#define PROBE_FIXED 192
#define VOLUME_FIXED 256
#define ENTRY_BYTES 72

size_t pseq_pixel_bytes(uint32_t pixel_type, uint32_t channels, uint64_t pixel_count)
{
    switch (pixel_type) {
    case PSEQ_PIXEL_HALF: return (size_t)(pixel_count * channels * 2);
    case PSEQ_PIXEL_FLOAT: return (size_t)(pixel_count * channels * 4);
    case PSEQ_PIXEL_RGB9E5:
    case PSEQ_PIXEL_RGBE: return channels == 3 ? (size_t)(pixel_count * 4) : 0;
    }
    return 0;
}

static int valid_mapping(uint32_t m)
{
    return m >= PSEQ_MAP_LATLONG && m <= PSEQ_MAP_MIRROR_BALL;
}

/* A probe may also be a camera's own view of the sphere, which its camera's
 * calibration resolves (spec/format.md §6.7); a volume may not. */
static int valid_probe_mapping(uint32_t m, uint32_t camera)
{
    return valid_mapping(m) || (m == PSEQ_MAP_SPHERE_VIEW && camera != PSEQ_NO_CAMERA);
}

static int valid_pixels(uint32_t type, uint32_t channels)
{
    if (channels == 0 || channels > 4)
        return 0;
    return pseq_pixel_bytes(type, channels, 1) != 0;
}

pseq_result_t pseq_write_probe(pseq_writer_t *w, const pseq_probe_t *pr)
{
    if (!w || !pr || !pr->pixels || pr->width == 0 || pr->height == 0 ||
        !valid_probe_mapping(pr->mapping, pr->camera) || !valid_pixels(pr->pixel_type, pr->channels))
        return PSEQ_ERR_INVALID_ARGUMENT;
    layout_part_t part = { pr->pixels, pseq_pixel_bytes(pr->pixel_type, pr->channels, (uint64_t)pr->width * pr->height), 0 };
    layout_place(PROBE_FIXED, &part, 1, 1);
    uint8_t f[PROBE_FIXED] = { 0 };
    wr32(f + 0, PROBE_FIXED);
    wr32(f + 4, pr->camera);
    wri64(f + 8, pr->frame);
    wri64(f + 16, pr->time_us);
    wr32(f + 24, pr->mapping);
    wr32(f + 28, pr->width);
    wr32(f + 32, pr->height);
    wr32(f + 36, pr->channels);
    wr32(f + 40, pr->pixel_type);
    wr32(f + 44, pr->flags);
    for (int k = 0; k < 3; k++)
        wrf64(f + 48 + 8 * k, pr->position[k]);
    for (int k = 0; k < 4; k++)
        wrf64(f + 72 + 8 * k, pr->orientation[k]);
    wrf64(f + 104, pr->axis_z);
    wr64(f + 112, part.offset);
    wr64(f + 120, part.size);
    pseq_record_header_t h = PSEQ_RECORD_HEADER(PSEQ_KIND_PROBE);
    h.camera = pr->camera;
    h.frame = pr->frame;
    h.time_us = pr->time_us;
    h.flags = (pr->flags & PSEQ_PROBE_GROUND_TRUTH) ? PSEQ_RECORD_GROUND_TRUTH : 0;
    return layout_append(w, &h, f, sizeof f, &part, 1);
}

pseq_result_t pseq_parse_probe(const pseq_payload_t *p, pseq_probe_t *pr)
{
    uint32_t fixed;
    if (!pr)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = payload_check_fixed(p, PROBE_FIXED, &fixed);
    if (rc)
        return rc;
    const uint8_t *d = p->data;
    memset(pr, 0, sizeof *pr);
    pr->camera = rd32(d + 4);
    pr->frame = rdi64(d + 8);
    pr->time_us = rdi64(d + 16);
    pr->mapping = rd32(d + 24);
    pr->width = rd32(d + 28);
    pr->height = rd32(d + 32);
    pr->channels = rd32(d + 36);
    pr->pixel_type = rd32(d + 40);
    pr->flags = rd32(d + 44);
    for (int k = 0; k < 3; k++)
        pr->position[k] = rdf64(d + 48 + 8 * k);
    for (int k = 0; k < 4; k++)
        pr->orientation[k] = rdf64(d + 72 + 8 * k);
    pr->axis_z = rdf64(d + 104);
    uint64_t off = rd64(d + 112), len = rd64(d + 120);
    if (pr->width == 0 || pr->height == 0 || !valid_probe_mapping(pr->mapping, pr->camera) ||
        !valid_pixels(pr->pixel_type, pr->channels))
        return PSEQ_ERR_CORRUPT;
    uint64_t want = (uint64_t)pr->width * pr->height;
    if (want > p->size || len != pseq_pixel_bytes(pr->pixel_type, pr->channels, want) || off < fixed ||
        !payload_region_ok(p, off, len, 1))
        return PSEQ_ERR_CORRUPT;
    pr->pixels = d + off;
    return PSEQ_OK;
}

size_t pseq_volume_slice_bytes(const pseq_volume_t *v)
{
    return pseq_pixel_bytes(v->pixel_type, v->channels, (uint64_t)v->width * v->height);
}

void volume_geometry_encode(const pseq_volume_t *v, uint8_t f[128])
{
    memset(f, 0, 128);
    wr32(f + 0, VOLUME_FIXED);
    wr32(f + 4, v->mapping);
    wr32(f + 8, v->width);
    wr32(f + 12, v->height);
    wr32(f + 16, v->channels);
    wr32(f + 20, v->pixel_type);
    wr32(f + 24, v->count);
    wr32(f + 28, v->sphere.viewing);
    for (int k = 0; k < 3; k++) {
        wrf64(f + 32 + 8 * k, v->axis_origin[k]);
        wrf64(f + 56 + 8 * k, v->axis_direction[k]);
    }
    wrf64(f + 80, v->sphere.center_px[0]);
    wrf64(f + 88, v->sphere.center_px[1]);
    wrf64(f + 96, v->sphere.radius_px);
    wrf64(f + 104, v->sphere.radius_m);
    wrf64(f + 112, v->sphere.distance_m);
    wrf64(f + 120, v->sphere.rim_exclude);
}

pseq_result_t volume_geometry_decode(const uint8_t *d, pseq_volume_t *v)
{
    memset(v, 0, sizeof *v);
    v->mapping = rd32(d + 4);
    v->width = rd32(d + 8);
    v->height = rd32(d + 12);
    v->channels = rd32(d + 16);
    v->pixel_type = rd32(d + 20);
    v->count = rd32(d + 24);
    v->sphere.viewing = rd32(d + 28);
    for (int k = 0; k < 3; k++) {
        v->axis_origin[k] = rdf64(d + 32 + 8 * k);
        v->axis_direction[k] = rdf64(d + 56 + 8 * k);
    }
    v->sphere.center_px[0] = rdf64(d + 80);
    v->sphere.center_px[1] = rdf64(d + 88);
    v->sphere.radius_px = rdf64(d + 96);
    v->sphere.radius_m = rdf64(d + 104);
    v->sphere.distance_m = rdf64(d + 112);
    v->sphere.rim_exclude = rdf64(d + 120);
    if (v->count == 0 || v->width == 0 || v->height == 0 || !valid_mapping(v->mapping) ||
        !valid_pixels(v->pixel_type, v->channels) || v->sphere.viewing > PSEQ_VIEW_PERSPECTIVE)
        return PSEQ_ERR_CORRUPT;
    return PSEQ_OK;
}

int volume_entries_ok(const pseq_volume_t *v)
{
    return volume_entries_ordered(v, 1);
}

int volume_entries_ordered(const pseq_volume_t *v, int strict)
{
    double len = sqrt(v->axis_direction[0] * v->axis_direction[0] + v->axis_direction[1] * v->axis_direction[1] +
                      v->axis_direction[2] * v->axis_direction[2]);
    if (!(fabs(len - 1) < 1e-6))
        return 0;
    for (uint32_t k = 0; k < v->count; k++)
        if (!isfinite(v->entries[k].z) ||
            (k > 0 && !(strict ? v->entries[k].z > v->entries[k - 1].z : v->entries[k].z >= v->entries[k - 1].z)))
            return 0;
    return 1;
}

/* The fixed part of a volume record (§6.8) for `v`, with the places of its
 * two regions; shared by the one-shot and the streaming writer. */
static pseq_result_t volume_fixed(const pseq_volume_t *v, uint8_t f[VOLUME_FIXED], layout_part_t parts[2],
                                  int strict)
{
    if (!v || !v->entries || v->count == 0 || v->width == 0 || v->height == 0 || !valid_mapping(v->mapping) ||
        !valid_pixels(v->pixel_type, v->channels))
        return PSEQ_ERR_INVALID_ARGUMENT;
    for (uint32_t k = 1; k < v->count; k++)
        if (!(strict ? v->entries[k].z > v->entries[k - 1].z : v->entries[k].z >= v->entries[k - 1].z))
            return PSEQ_ERR_INVALID_ARGUMENT;
    parts[0] = (layout_part_t){ v->entries, (uint64_t)v->count * ENTRY_BYTES, 0 };
    parts[1] = (layout_part_t){ v->pixels, (uint64_t)pseq_volume_slice_bytes(v) * v->count, 0 };
    layout_place(VOLUME_FIXED, parts, 2, 1);
    memset(f, 0, VOLUME_FIXED);
    volume_geometry_encode(v, f);
    wr64(f + 128, parts[0].offset);
    wr64(f + 136, parts[1].offset);
    wr64(f + 144, parts[1].size);
    return PSEQ_OK;
}

static pseq_record_header_t volume_header(int codec, uint16_t kind)
{
    pseq_record_header_t h = PSEQ_RECORD_HEADER(kind);
    h.codec = codec < 0 ? PSEQ_CODEC_NONE : codec;
    return h;
}

pseq_result_t pseq_write_volume(pseq_writer_t *w, const pseq_volume_t *v, int codec)
{
    return volume_kind_write(w, v, codec, PSEQ_KIND_VOLUME);
}

pseq_result_t volume_kind_write(pseq_writer_t *w, const pseq_volume_t *v, int codec, uint16_t kind)
{
    uint8_t f[VOLUME_FIXED];
    layout_part_t parts[2];
    if (!w || !v || !v->pixels)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = volume_fixed(v, f, parts, kind == PSEQ_KIND_VOLUME);
    if (rc)
        return rc;
    pseq_record_header_t h = volume_header(codec, kind);
    return layout_append(w, &h, f, sizeof f, parts, 2);
}

/* Everything of a volume record up to its pixels, through `put`
 * (pseq_writer_put into an open record, or pseq_writer_fill into a reserved
 * one). */
static pseq_result_t volume_head(pseq_writer_t *w, const uint8_t f[VOLUME_FIXED], const layout_part_t parts[2],
                                 pseq_result_t (*put)(pseq_writer_t *, const void *, size_t))
{
    pseq_result_t rc;
    if ((rc = put(w, f, VOLUME_FIXED)) || (rc = put(w, NULL, (size_t)(parts[0].offset - VOLUME_FIXED))) ||
        (rc = put(w, parts[0].data, (size_t)parts[0].size)))
        return rc;
    return put(w, NULL, (size_t)(parts[1].offset - parts[0].offset - parts[0].size));
}

/* A volume record opened (streamed with pseq_writer_put) or reserved
 * (filled with pseq_writer_fill), everything up to its pixels written. */
pseq_result_t volume_kind_start(pseq_writer_t *w, const pseq_volume_t *v, int codec, int reserve, uint16_t kind)
{
    uint8_t f[VOLUME_FIXED];
    layout_part_t parts[2];
    if (!w)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = volume_fixed(v, f, parts, kind == PSEQ_KIND_VOLUME);
    if (rc)
        return rc;
    pseq_record_header_t h = volume_header(codec, kind);
    uint64_t size = parts[1].offset + parts[1].size;
    if (reserve) {
        if ((rc = pseq_writer_reserve(w, &h, size)))
            return rc;
        return volume_head(w, f, parts, pseq_writer_fill);
    }
    if ((rc = pseq_writer_begin(w, &h)))
        return rc;
    writer_pledge(w, size);
    return volume_head(w, f, parts, pseq_writer_put);
}

/* Streaming: everything up to the pixels now; the slices follow through
 * pseq_writer_put, the pixel region being the last region of the payload. */
pseq_result_t pseq_write_volume_begin(pseq_writer_t *w, const pseq_volume_t *v, int codec)
{
    return volume_kind_start(w, v, codec, 0, PSEQ_KIND_VOLUME);
}

pseq_result_t pseq_write_volume_reserve(pseq_writer_t *w, const pseq_volume_t *v)
{
    return volume_kind_start(w, v, PSEQ_CODEC_NONE, 1, PSEQ_KIND_VOLUME);
}

pseq_result_t pseq_write_volume_end(pseq_writer_t *w, const pseq_volume_t *v)
{
    uint8_t f[VOLUME_FIXED];
    layout_part_t parts[2];
    if (!w)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = volume_fixed(v, f, parts, 1);
    if (rc)
        return rc;
    uint64_t want = parts[1].offset + parts[1].size, have = writer_open_size(w);
    if (have != want)
        return writer_fail(w, PSEQ_ERR_STATE, "volume record holds %llu bytes, %u slices need %llu",
                           (unsigned long long)have, v->count, (unsigned long long)want);
    return pseq_writer_end(w);
}

pseq_result_t pseq_parse_volume(const pseq_payload_t *p, pseq_volume_t *v)
{
    return volume_kind_parse(p, v, 1);
}

pseq_result_t volume_kind_parse(const pseq_payload_t *p, pseq_volume_t *v, int strict)
{
    uint32_t fixed;
    if (!v)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = payload_check_fixed(p, VOLUME_FIXED, &fixed);
    if (rc)
        return rc;
    const uint8_t *d = p->data;
    if ((rc = volume_geometry_decode(d, v)))
        return rc;
    uint64_t e_off = rd64(d + 128), px_off = rd64(d + 136), px_len = rd64(d + 144);
    uint64_t pixels = (uint64_t)v->width * v->height;
    if (pixels > p->size || v->count > p->size / ENTRY_BYTES)
        return PSEQ_ERR_CORRUPT;
    uint64_t slice = pseq_pixel_bytes(v->pixel_type, v->channels, pixels);
    if (e_off < fixed || !payload_region_ok(p, e_off, (uint64_t)v->count * ENTRY_BYTES, 1) || px_off < fixed ||
        slice > p->size || px_len != slice * v->count || !payload_region_ok(p, px_off, px_len, 1) ||
        (px_off < e_off + (uint64_t)v->count * ENTRY_BYTES && e_off < px_off + px_len))
        return PSEQ_ERR_CORRUPT;
    v->entries = (const pseq_volume_entry_t *)(const void *)(d + e_off);
    v->pixels = d + px_off;
    return volume_entries_ordered(v, strict) ? PSEQ_OK : PSEQ_ERR_CORRUPT;
}
