/* rec_volume_coded.c — probe volumes stored by a transform codec
 * (spec/format.md §6.10). The layout is here; the codec's bitstream inside
 * each block is libpseq-export's (§6.10.1). */
#include <math.h>

#include "internal.h"

#define CODED_FIXED 256
#define ENTRY_BYTES 72
#define BLOCK_BYTES 32

/* Blocks in slice order, covering slices 0 .. count−1 once, inside the data
 * and in increasing, non-overlapping order. */
static int blocks_ok(const pseq_volume_block_t *b, uint32_t n, uint32_t count, uint64_t data_size)
{
    uint64_t next_slice = 0, end = 0;
    for (uint32_t i = 0; i < n; i++) {
        if (b[i].first_slice != next_slice || b[i].slice_count == 0 || b[i].reserved != 0 || b[i].offset < end ||
            b[i].offset > data_size || b[i].size > data_size - b[i].offset)
            return 0;
        next_slice += b[i].slice_count;
        end = b[i].offset + b[i].size;
    }
    return next_slice == count;
}

pseq_result_t pseq_write_volume_coded(pseq_writer_t *w, const pseq_volume_coded_t *c)
{
    if (!w || !c || !c->volume.entries || !c->blocks || c->block_count == 0 || (!c->data && c->data_size) ||
        c->codec != PSEQ_VOLUME_CODEC_WAVELET)
        return PSEQ_ERR_INVALID_ARGUMENT;
    const pseq_volume_t *v = &c->volume;
    uint8_t f[CODED_FIXED] = { 0 };
    volume_geometry_encode(v, f);
    pseq_volume_t check;
    if (volume_geometry_decode(f, &check) != PSEQ_OK)
        return PSEQ_ERR_INVALID_ARGUMENT;
    check.entries = v->entries;
    if (!volume_entries_ok(&check) || !blocks_ok(c->blocks, c->block_count, v->count, c->data_size))
        return PSEQ_ERR_INVALID_ARGUMENT;
    wr32(f + 0, CODED_FIXED);
    layout_part_t parts[3] = {
        { v->entries, (uint64_t)v->count * ENTRY_BYTES, 0 },
        { c->blocks, (uint64_t)c->block_count * BLOCK_BYTES, 0 },
        { c->data, c->data_size, 0 },
    };
    layout_place(CODED_FIXED, parts, 3, 1);
    wr64(f + 128, parts[0].offset);
    wr64(f + 136, parts[1].offset);
    wr64(f + 144, parts[2].offset);
    wr64(f + 152, parts[2].size);
    wr32(f + 160, c->codec);
    wr32(f + 164, c->block_count);
    wrf64(f + 168, c->error);
    pseq_record_header_t h = PSEQ_RECORD_HEADER(PSEQ_KIND_VOLUME_CODED);
    h.codec = PSEQ_CODEC_NONE;
    return layout_append(w, &h, f, sizeof f, parts, 3);
}

pseq_result_t pseq_parse_volume_coded(const pseq_payload_t *p, pseq_volume_coded_t *c)
{
    uint32_t fixed;
    if (!c)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = payload_check_fixed(p, CODED_FIXED, &fixed);
    if (rc)
        return rc;
    const uint8_t *d = p->data;
    memset(c, 0, sizeof *c);
    pseq_volume_t *v = &c->volume;
    if ((rc = volume_geometry_decode(d, v)))
        return rc;
    uint64_t e_off = rd64(d + 128), b_off = rd64(d + 136), d_off = rd64(d + 144), d_len = rd64(d + 152);
    c->codec = rd32(d + 160);
    c->block_count = rd32(d + 164);
    c->error = rdf64(d + 168);
    if (c->codec != PSEQ_VOLUME_CODEC_WAVELET || c->block_count == 0 || v->count > p->size / ENTRY_BYTES ||
        c->block_count > p->size / BLOCK_BYTES)
        return PSEQ_ERR_CORRUPT;
    uint64_t e_len = (uint64_t)v->count * ENTRY_BYTES, b_len = (uint64_t)c->block_count * BLOCK_BYTES;
    if (e_off < fixed || b_off < fixed || d_off < fixed || !payload_region_ok(p, e_off, e_len, 1) ||
        !payload_region_ok(p, b_off, b_len, 1) || !payload_region_ok(p, d_off, d_len, 1) ||
        (e_off < b_off + b_len && b_off < e_off + e_len) || (e_off < d_off + d_len && d_off < e_off + e_len) ||
        (b_off < d_off + d_len && d_off < b_off + b_len))
        return PSEQ_ERR_CORRUPT;
    v->entries = (const pseq_volume_entry_t *)(const void *)(d + e_off);
    c->blocks = (const pseq_volume_block_t *)(const void *)(d + b_off);
    c->data = d + d_off;
    c->data_size = d_len;
    if (!volume_entries_ok(v) || !blocks_ok(c->blocks, c->block_count, v->count, d_len))
        return PSEQ_ERR_CORRUPT;
    return PSEQ_OK;
}
