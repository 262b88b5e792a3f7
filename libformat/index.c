/* index.c — loading and checking the index that the footer names
 * (spec/format.md §8). Used by the reader at open and by pseq_verify. */
#include "internal.h"

/* Entries must describe records that lie in order, inside the file, before
 * the index, without overlapping. */
static pseq_result_t check_entries(const pseq_context_t *ctx, const pseq_record_info_t *records, size_t count,
                                   uint64_t index_offset, char *msg)
{
    uint64_t next_free = FILE_HEADER_SIZE;
    for (size_t i = 0; i < count; i++) {
        const pseq_record_info_t *e = &records[i];
        if (e->offset < next_free || e->offset % ALIGN != 0)
            return report(msg, PSEQ_ERR_CORRUPT, "index entry %zu: offset %llu out of order or misaligned", i,
                          (unsigned long long)e->offset);
        if (e->stored_size > ctx->max_record_bytes || e->raw_size > ctx->max_record_bytes)
            return report(msg, PSEQ_ERR_LIMIT, "index entry %zu: record of %llu bytes exceeds the limit of %llu", i,
                          (unsigned long long)(e->raw_size > e->stored_size ? e->raw_size : e->stored_size),
                          (unsigned long long)ctx->max_record_bytes);
        if (e->stored_size > index_offset) /* keeps the sum below from overflowing */
            return report(msg, PSEQ_ERR_CORRUPT, "index entry %zu: record larger than the file", i);
        uint64_t end = e->offset + RECORD_HEADER_SIZE + pad64(e->stored_size);
        if (end > index_offset)
            return report(msg, PSEQ_ERR_CORRUPT, "index entry %zu: record at %llu runs past the index at %llu", i,
                          (unsigned long long)e->offset, (unsigned long long)index_offset);
        if (e->kind == 0 || e->kind == PSEQ_KIND_INDEX || e->codec > PSEQ_CODEC_ZSTD ||
            (e->codec == PSEQ_CODEC_NONE && e->raw_size != e->stored_size))
            return report(msg, PSEQ_ERR_CORRUPT, "index entry %zu: invalid kind, codec or sizes", i);
        next_free = end;
    }
    return PSEQ_OK;
}

pseq_result_t index_load(const pseq_context_t *ctx, const uint8_t *map, uint64_t size,
                         pseq_record_info_t **records_out, size_t *count_out, uint64_t *index_offset_out,
                         char *msg)
{
    *records_out = NULL;
    *count_out = 0;
    uint64_t index_offset, count;
    char why[PSEQ_MESSAGE_SIZE];
    pseq_result_t rc = footer_check(map, size, &index_offset, &count, msg);
    if (rc)
        return rc;
    *index_offset_out = index_offset;
    record_header_t h;
    if ((rc = record_header_decode(map + index_offset, ctx, &h, why)))
        return report(msg, rc, "index record at offset %llu: %s", (unsigned long long)index_offset, why);
    if (h.kind != PSEQ_KIND_INDEX)
        return report(msg, PSEQ_ERR_CORRUPT, "footer points at a %s record, not the index",
                      pseq_kind_name(h.kind) ? pseq_kind_name(h.kind) : "unknown");
    if (h.stored_size > size || index_offset + RECORD_HEADER_SIZE + pad64(h.stored_size) != size - FOOTER_SIZE)
        return report(msg, PSEQ_ERR_CORRUPT, "index record does not end where the footer begins");
    if (count > ctx->max_records)
        return report(msg, PSEQ_ERR_LIMIT, "index lists %llu records, more than the limit of %llu",
                      (unsigned long long)count, (unsigned long long)ctx->max_records);
    /* Every record takes at least 64 bytes before the index: this bounds count by the file. */
    if (count > index_offset / RECORD_HEADER_SIZE)
        return report(msg, PSEQ_ERR_CORRUPT, "index lists %llu records; the file has room for %llu",
                      (unsigned long long)count, (unsigned long long)(index_offset / RECORD_HEADER_SIZE));
    if (h.raw_size != count * INDEX_ENTRY_SIZE)
        return report(msg, PSEQ_ERR_CORRUPT, "index holds %llu bytes for %llu records",
                      (unsigned long long)h.raw_size, (unsigned long long)count);
    const uint8_t *payload = map + index_offset + RECORD_HEADER_SIZE;
    uint64_t have = payload_hash(payload, h.stored_size);
    if (have != h.payload_hash)
        return report(msg, PSEQ_ERR_CHECKSUM, "index payload checksum %016llx, expected %016llx",
                      (unsigned long long)have, (unsigned long long)h.payload_hash);
    const uint8_t *entries = payload;
    uint8_t *decoded = NULL;
    if (h.codec == PSEQ_CODEC_ZSTD) {
        decoded = ctx_alloc(ctx, (size_t)h.raw_size);
        if (!decoded)
            return report(msg, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for an index of %llu bytes",
                          (unsigned long long)h.raw_size);
        if ((rc = zstd_decode(ctx, payload, (size_t)h.stored_size, decoded, (size_t)h.raw_size, why))) {
            ctx_free(ctx, decoded);
            return report(msg, rc, "index: %s", why);
        }
        entries = decoded;
    }
    pseq_record_info_t *records = ctx_alloc(ctx, (size_t)(count ? count : 1) * sizeof *records);
    if (!records) {
        ctx_free(ctx, decoded);
        return report(msg, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for %llu index entries", (unsigned long long)count);
    }
    for (size_t i = 0; i < (size_t)count; i++)
        if (index_entry_decode(entries + i * INDEX_ENTRY_SIZE, &records[i])) {
            ctx_free(ctx, decoded);
            ctx_free(ctx, records);
            return report(msg, PSEQ_ERR_CORRUPT, "index entry %zu: reserved bytes are not zero", i);
        }
    ctx_free(ctx, decoded);
    if ((rc = check_entries(ctx, records, (size_t)count, index_offset, msg))) {
        ctx_free(ctx, records);
        return rc;
    }
    *records_out = records;
    *count_out = (size_t)count;
    return PSEQ_OK;
}
