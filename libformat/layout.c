/* layout.c — encoding and checking of the fixed structures of
 * spec/format.md: file header (§2), record header (§3), index entries and
 * footer (§8), and the payload hash. */
#include <stdio.h>
#define ZSTD_STATIC_LINKING_ONLY /* ZSTD_customMem: our allocator for zstd contexts */
#include <zstd.h>

#include "hash.h"
#include "internal.h"

uint64_t pseq_hash64(const void *data, size_t size)
{
    return hash64(data, size);
}

uint64_t payload_hash(const uint8_t *payload, uint64_t stored_size)
{
    /* The padding is part of the hashed region (§3), so the region is
     * contiguous in a mapped file and every pad byte is covered. */
    return hash64(payload, (size_t)pad64(stored_size));
}

static int all_zero(const uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (p[i])
            return 0;
    return 1;
}

pseq_result_t file_header_check(const uint8_t *map, uint64_t size, uint16_t *major, uint16_t *minor,
                                char *msg)
{
    if (size < FILE_HEADER_SIZE) {
        if (size >= 8 && memcmp(map, FILE_MAGIC, 8) != 0)
            return report(msg, PSEQ_ERR_BAD_MAGIC, "not a probeseq container (bad magic)");
        return report(msg, PSEQ_ERR_TRUNCATED, "file is %llu bytes, shorter than the 64-byte header",
                      (unsigned long long)size);
    }
    if (memcmp(map + FH_MAGIC, FILE_MAGIC, 8) != 0)
        return report(msg, PSEQ_ERR_BAD_MAGIC, "not a probeseq container (bad magic)");
    uint64_t want = hash64(map, FH_HASH);
    uint64_t have = rd64(map + FH_HASH);
    if (want != have)
        return report(msg, PSEQ_ERR_CHECKSUM, "checksum %016llx, expected %016llx",
                      (unsigned long long)have, (unsigned long long)want);
    uint16_t maj = rd16(map + FH_MAJOR), min = rd16(map + FH_MINOR);
    if (maj != PSEQ_FORMAT_MAJOR)
        return report(msg, PSEQ_ERR_VERSION, "format version %u.%u; this reader reads 1.x",
                      (unsigned)maj, (unsigned)min);
    if (rd32(map + FH_HEADER_SIZE) != FILE_HEADER_SIZE || rd64(map + FH_FLAGS) != 0 ||
        !all_zero(map + FH_RESERVED, 8))
        return report(msg, PSEQ_ERR_CORRUPT, "size, flags or reserved bytes not as in version 1.0");
    if (major)
        *major = maj;
    if (minor)
        *minor = min;
    return PSEQ_OK;
}

void record_header_encode(const record_header_t *h, uint8_t out[RECORD_HEADER_SIZE])
{
    memset(out, 0, RECORD_HEADER_SIZE);
    memcpy(out + RH_MAGIC, RECORD_MAGIC, 4);
    wr16(out + RH_KIND, h->kind);
    wr16(out + RH_FLAGS, h->flags);
    out[RH_CODEC] = h->codec;
    wr32(out + RH_CAMERA, h->camera);
    wri64(out + RH_FRAME, h->frame);
    wri64(out + RH_TIME, h->time_us);
    wr64(out + RH_STORED, h->stored_size);
    wr64(out + RH_RAW, h->raw_size);
    wr64(out + RH_PAYLOAD_HASH, h->payload_hash);
    wr64(out + RH_HASH, hash64(out, RH_HASH));
}

pseq_result_t record_header_decode(const uint8_t *p, const pseq_context_t *ctx, record_header_t *h,
                                   char *msg)
{
    if (memcmp(p + RH_MAGIC, RECORD_MAGIC, 4) != 0)
        return report(msg, PSEQ_ERR_CORRUPT, "no record header (bad record magic)");
    uint64_t want = hash64(p, RH_HASH), have = rd64(p + RH_HASH);
    if (want != have)
        return report(msg, PSEQ_ERR_CHECKSUM, "record header checksum %016llx, expected %016llx",
                      (unsigned long long)have, (unsigned long long)want);
    h->kind = rd16(p + RH_KIND);
    h->flags = rd16(p + RH_FLAGS);
    h->codec = p[RH_CODEC];
    h->camera = rd32(p + RH_CAMERA);
    h->frame = rdi64(p + RH_FRAME);
    h->time_us = rdi64(p + RH_TIME);
    h->stored_size = rd64(p + RH_STORED);
    h->raw_size = rd64(p + RH_RAW);
    h->payload_hash = rd64(p + RH_PAYLOAD_HASH);
    if (!all_zero(p + RH_RESERVED, 3))
        return report(msg, PSEQ_ERR_CORRUPT, "record header: reserved bytes are not zero");
    if (h->kind == 0)
        return report(msg, PSEQ_ERR_CORRUPT, "record header: kind 0 is not allowed");
    if (h->codec != PSEQ_CODEC_NONE && h->codec != PSEQ_CODEC_ZSTD)
        return report(msg, PSEQ_ERR_UNSUPPORTED, "record header: unknown codec %u", (unsigned)h->codec);
    if (h->codec == PSEQ_CODEC_NONE && h->raw_size != h->stored_size)
        return report(msg, PSEQ_ERR_CORRUPT, "record header: uncompressed record with stored size %llu != raw size %llu",
                      (unsigned long long)h->stored_size, (unsigned long long)h->raw_size);
    /* A zstd block yields at most 128 KiB from no fewer than 4 bytes, so no
     * valid payload expands more than 32768×: a structural bound that keeps a
     * hostile raw size from driving an allocation (§3). */
    if (h->codec == PSEQ_CODEC_ZSTD && h->raw_size / 32768 > h->stored_size)
        return report(msg, PSEQ_ERR_CORRUPT, "record header: %llu stored bytes cannot unpack to %llu",
                      (unsigned long long)h->stored_size, (unsigned long long)h->raw_size);
    if (h->stored_size > ctx->max_record_bytes || h->raw_size > ctx->max_record_bytes)
        return report(msg, PSEQ_ERR_LIMIT, "record of %llu bytes (%llu unpacked) exceeds the limit of %llu",
                      (unsigned long long)h->stored_size, (unsigned long long)h->raw_size,
                      (unsigned long long)ctx->max_record_bytes);
    return PSEQ_OK;
}

pseq_result_t footer_check(const uint8_t *map, uint64_t size, uint64_t *index_offset,
                           uint64_t *record_count, char *msg)
{
    if (size < FILE_HEADER_SIZE + RECORD_HEADER_SIZE + FOOTER_SIZE || size % ALIGN != 0)
        return report(msg, PSEQ_ERR_NO_INDEX, "file size %llu leaves no room for a footer (unfinished or truncated?)",
                      (unsigned long long)size);
    const uint8_t *f = map + size - FOOTER_SIZE;
    if (memcmp(f + FT_MAGIC, FOOTER_MAGIC, 8) != 0)
        return report(msg, PSEQ_ERR_NO_INDEX, "no footer at the end of the file (unfinished or truncated?)");
    uint64_t want = hash64(f, FT_HASH), have = rd64(f + FT_HASH);
    if (want != have)
        return report(msg, PSEQ_ERR_CHECKSUM, "footer checksum %016llx, expected %016llx",
                      (unsigned long long)have, (unsigned long long)want);
    uint64_t off = rd64(f + FT_INDEX_OFFSET);
    uint64_t count = rd64(f + FT_RECORD_COUNT);
    if (rd64(f + FT_FILE_SIZE) != size)
        return report(msg, PSEQ_ERR_CORRUPT, "footer says the file is %llu bytes, it is %llu",
                      (unsigned long long)rd64(f + FT_FILE_SIZE), (unsigned long long)size);
    if (rd64(f + FT_HEADER_HASH) != rd64(map + FH_HASH))
        return report(msg, PSEQ_ERR_CORRUPT, "footer belongs to another file (header hash differs)");
    if (!all_zero(f + FT_RESERVED, 16))
        return report(msg, PSEQ_ERR_CORRUPT, "footer: reserved bytes are not zero");
    if (off < FILE_HEADER_SIZE || off % ALIGN != 0 || off > size - FOOTER_SIZE - RECORD_HEADER_SIZE)
        return report(msg, PSEQ_ERR_CORRUPT, "footer: index offset %llu outside the file",
                      (unsigned long long)off);
    *index_offset = off;
    *record_count = count;
    return PSEQ_OK;
}

void index_entry_encode(const pseq_record_info_t *info, uint8_t out[INDEX_ENTRY_SIZE])
{
    memset(out, 0, INDEX_ENTRY_SIZE);
    wr64(out + IE_OFFSET, info->offset);
    wr16(out + IE_KIND, info->kind);
    wr16(out + IE_FLAGS, info->flags);
    out[IE_CODEC] = info->codec;
    wr32(out + IE_CAMERA, info->camera);
    wri64(out + IE_FRAME, info->frame);
    wri64(out + IE_TIME, info->time_us);
    wr64(out + IE_STORED, info->stored_size);
    wr64(out + IE_RAW, info->raw_size);
    wr64(out + IE_PAYLOAD_HASH, info->payload_hash);
}

pseq_result_t index_entry_decode(const uint8_t *p, pseq_record_info_t *info)
{
    if (!all_zero(p + 13, 3) || !all_zero(p + 20, 4))
        return PSEQ_ERR_CORRUPT;
    info->offset = rd64(p + IE_OFFSET);
    info->kind = rd16(p + IE_KIND);
    info->flags = rd16(p + IE_FLAGS);
    info->codec = p[IE_CODEC];
    info->camera = rd32(p + IE_CAMERA);
    info->frame = rdi64(p + IE_FRAME);
    info->time_us = rdi64(p + IE_TIME);
    info->stored_size = rd64(p + IE_STORED);
    info->raw_size = rd64(p + IE_RAW);
    info->payload_hash = rd64(p + IE_PAYLOAD_HASH);
    return PSEQ_OK;
}

static void *zstd_alloc(void *opaque, size_t n)
{
    const pseq_context_t *ctx = opaque;
    return ctx_alloc(ctx, n);
}

static void zstd_free(void *opaque, void *p)
{
    const pseq_context_t *ctx = opaque;
    ctx_free(ctx, p);
}

pseq_result_t zstd_decode(const pseq_context_t *ctx, const void *src, size_t stored, void *dst,
                          size_t raw_size, char *msg)
{
    unsigned long long content = ZSTD_getFrameContentSize(src, stored);
    if (content == ZSTD_CONTENTSIZE_ERROR)
        return report(msg, PSEQ_ERR_DECOMPRESS, "payload is not a zstd frame");
    if (content != ZSTD_CONTENTSIZE_UNKNOWN && content != raw_size)
        return report(msg, PSEQ_ERR_CORRUPT, "zstd frame holds %llu bytes, the header says %llu",
                      content, (unsigned long long)raw_size);
    ZSTD_customMem mem = { zstd_alloc, zstd_free, (void *)ctx };
    ZSTD_DCtx *d = ZSTD_createDCtx_advanced(mem);
    if (!d)
        return report(msg, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for a zstd decoder");
    size_t got = ZSTD_decompressDCtx(d, dst, raw_size, src, stored);
    ZSTD_freeDCtx(d);
    if (ZSTD_isError(got))
        return report(msg, PSEQ_ERR_DECOMPRESS, "zstd: %s", ZSTD_getErrorName(got));
    if (got != raw_size)
        return report(msg, PSEQ_ERR_DECOMPRESS, "zstd produced %zu bytes, expected %llu", got,
                      (unsigned long long)raw_size);
    return PSEQ_OK;
}
