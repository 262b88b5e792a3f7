/* walk.c — walking a file record by record without its index
 * (spec/format.md §10), with resynchronisation after damage. Shared by
 * pseq_verify, pseq_recover and PSEQ_OPEN_SCAN. */
#include <stdio.h>

#include "internal.h"

/* The next 64-byte boundary after `from` holding an intact record header, or `end`. */
static uint64_t resync(const pseq_context_t *ctx, const uint8_t *map, uint64_t from, uint64_t end)
{
    record_header_t h;
    for (uint64_t off = from; off + RECORD_HEADER_SIZE <= end; off += ALIGN)
        if (memcmp(map + off, RECORD_MAGIC, 4) == 0 && record_header_decode(map + off, ctx, &h, NULL) == PSEQ_OK)
            return off;
    return end;
}

void walk_records(const pseq_context_t *ctx, const uint8_t *map, uint64_t end, int check_payloads,
                  walk_fn fn, void *user)
{
    uint64_t off = FILE_HEADER_SIZE;
    walk_item_t item;
    while (off < end) {
        memset(&item, 0, sizeof item);
        item.offset = off;
        if (off + RECORD_HEADER_SIZE > end) {
            item.code = report(item.message, PSEQ_ERR_TRUNCATED, "%llu bytes at the end are too few for a record header",
                               (unsigned long long)(end - off));
            item.skipped = end - off;
            fn(user, &item, NULL);
            return;
        }
        pseq_result_t rc = record_header_decode(map + off, ctx, &item.header, item.message);
        if (rc) {
            uint64_t next = resync(ctx, map, off + ALIGN, end);
            item.code = rc;
            item.skipped = next - off;
            if (fn(user, &item, NULL))
                return;
            off = next;
            continue;
        }
        item.header_ok = 1;
        uint64_t span = pad64(item.header.stored_size);
        if (span > end - off - RECORD_HEADER_SIZE) {
            /* The payload runs past the end: the writer died inside it. */
            item.code = report(item.message, PSEQ_ERR_TRUNCATED, "payload of %llu bytes runs past the end of the file",
                               (unsigned long long)item.header.stored_size);
            uint64_t next = resync(ctx, map, off + ALIGN, end);
            item.skipped = next - off;
            if (fn(user, &item, NULL))
                return;
            off = next;
            continue;
        }
        const uint8_t *payload = map + off + RECORD_HEADER_SIZE;
        if (check_payloads) {
            uint64_t have = payload_hash(payload, item.header.stored_size);
            if (have != item.header.payload_hash)
                item.code = report(item.message, PSEQ_ERR_CHECKSUM, "payload checksum %016llx, expected %016llx",
                                   (unsigned long long)have, (unsigned long long)item.header.payload_hash);
        }
        if (fn(user, &item, payload))
            return;
        off += RECORD_HEADER_SIZE + span;
    }
}
