/* reader.c — the indexed reader: opening maps the file, checks the header
 * and footer and loads the index (spec/format.md §8) without touching the
 * records; records are then reached in O(1) by position or O(log n) by
 * (kind, camera, frame), read into caller buffers, or mapped in place. */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>


#include "hash.h"
#include "internal.h"

struct pseq_reader {
    pseq_context_t ctx;
    uint32_t flags;
    char *path;
    const uint8_t *map;
    uint64_t size;
    int borrowed;                /* map is the caller's memory, not an mmap */
    uint16_t major, minor;
    pseq_record_info_t *records; /* file order */
    size_t count;
    uint32_t *sorted;            /* positions sorted by (kind, camera, frame, position) */
    char message[PSEQ_MESSAGE_SIZE];
};

static pseq_result_t fail(pseq_reader_t *r, pseq_result_t code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static pseq_result_t fail(pseq_reader_t *r, pseq_result_t code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->message, sizeof r->message, fmt, ap);
    va_end(ap);
    return code;
}

/* The message from a layout helper, prefixed with the path. */
static pseq_result_t fail_msg(pseq_reader_t *r, pseq_result_t code, const char *msg)
{
    return fail(r, code, "%s", msg);
}

static int compare_key(const pseq_record_info_t *a, uint32_t pa, const pseq_record_info_t *b, uint32_t pb)
{
    if (a->kind != b->kind)
        return a->kind < b->kind ? -1 : 1;
    if (a->camera != b->camera)
        return a->camera < b->camera ? -1 : 1;
    if (a->frame != b->frame)
        return a->frame < b->frame ? -1 : 1;
    return pa < pb ? -1 : pa > pb;
}

/* Bottom-up merge sort of positions; no recursion, one scratch array. */
static pseq_result_t build_sorted(pseq_reader_t *r)
{
    size_t n = r->count;
    r->sorted = ctx_alloc(&r->ctx, (n ? n : 1) * sizeof(uint32_t));
    uint32_t *tmp = ctx_alloc(&r->ctx, (n ? n : 1) * sizeof(uint32_t));
    if (!r->sorted || !tmp) {
        ctx_free(&r->ctx, tmp);
        return fail(r, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for the lookup table of %zu records", n);
    }
    for (size_t i = 0; i < n; i++)
        r->sorted[i] = (uint32_t)i;
    uint32_t *src = r->sorted, *dst = tmp;
    for (size_t width = 1; width < n; width *= 2) {
        for (size_t lo = 0; lo < n; lo += 2 * width) {
            size_t mid = lo + width < n ? lo + width : n;
            size_t hi = lo + 2 * width < n ? lo + 2 * width : n;
            size_t i = lo, j = mid, k = lo;
            while (i < mid && j < hi)
                dst[k++] = compare_key(&r->records[src[i]], src[i], &r->records[src[j]], src[j]) <= 0
                               ? src[i++]
                               : src[j++];
            while (i < mid)
                dst[k++] = src[i++];
            while (j < hi)
                dst[k++] = src[j++];
        }
        uint32_t *t = src;
        src = dst;
        dst = t;
    }
    if (src != r->sorted)
        memcpy(r->sorted, src, n * sizeof(uint32_t));
    ctx_free(&r->ctx, tmp);
    return PSEQ_OK;
}

static pseq_result_t load_index(pseq_reader_t *r)
{
    char msg[PSEQ_MESSAGE_SIZE];
    uint64_t index_offset;
    pseq_result_t rc = index_load(&r->ctx, r->map, r->size, &r->records, &r->count, &index_offset, msg);
    return rc ? fail(r, rc, "%s", msg) : PSEQ_OK;
}

/* PSEQ_OPEN_SCAN: build the table by walking the records instead. */
struct scan {
    pseq_reader_t *r;
    size_t cap;
    pseq_result_t rc;
};

static int scan_one(void *user, const walk_item_t *item, const uint8_t *payload)
{
    (void)payload;
    struct scan *s = user;
    pseq_reader_t *r = s->r;
    if (item->code != PSEQ_OK || item->header.kind == PSEQ_KIND_INDEX)
        return 0; /* damaged records are skipped; the index is rebuilt */
    if (r->count == s->cap) {
        size_t cap = s->cap ? s->cap * 2 : 256;
        if (cap > r->ctx.max_records)
            cap = (size_t)r->ctx.max_records;
        if (r->count >= cap) {
            s->rc = fail(r, PSEQ_ERR_LIMIT, "more than %llu records", (unsigned long long)r->ctx.max_records);
            return 1;
        }
        pseq_record_info_t *grown = ctx_alloc(&r->ctx, cap * sizeof *grown);
        if (!grown) {
            s->rc = fail(r, PSEQ_ERR_OUT_OF_MEMORY, "out of memory scanning records");
            return 1;
        }
        if (r->count)
            memcpy(grown, r->records, r->count * sizeof *grown);
        ctx_free(&r->ctx, r->records);
        r->records = grown;
        s->cap = cap;
    }
    const record_header_t *h = &item->header;
    r->records[r->count++] = (pseq_record_info_t){
        .offset = item->offset, .kind = h->kind, .flags = h->flags, .codec = h->codec,
        .camera = h->camera, .frame = h->frame, .time_us = h->time_us,
        .stored_size = h->stored_size, .raw_size = h->raw_size, .payload_hash = h->payload_hash,
    };
    return 0;
}

static pseq_result_t open_mapped(pseq_reader_t *r);

/* A new handle named `name` in *out (NULL only when out of memory). */
static pseq_result_t reader_new(pseq_reader_t **out, const char *name, const pseq_init_t *init, uint32_t flags)
{
    if (!out)
        return PSEQ_ERR_INVALID_ARGUMENT;
    *out = NULL;
    pseq_context_t ctx;
    pseq_result_t rc = context_init(&ctx, init);
    if (rc)
        return rc;
    pseq_reader_t *r = ctx_calloc(&ctx, sizeof *r);
    if (!r)
        return PSEQ_ERR_OUT_OF_MEMORY;
    r->ctx = ctx;
    r->flags = flags;
    *out = r;
    if (!name)
        return fail(r, PSEQ_ERR_INVALID_ARGUMENT, "no path");
    r->path = ctx_strdup(&ctx, name);
    if (!r->path)
        return fail(r, PSEQ_ERR_OUT_OF_MEMORY, "out of memory");
    return PSEQ_OK;
}

pseq_result_t pseq_reader_open(pseq_reader_t **out, const char *path, const pseq_init_t *init,
                               uint32_t flags)
{
    pseq_result_t rc = reader_new(out, path, init, flags);
    if (rc)
        return rc;
    pseq_reader_t *r = *out;
    char msg[PSEQ_MESSAGE_SIZE];
    if ((rc = map_file(path, &r->map, &r->size, msg)))
        return fail_msg(r, rc, msg);
    return open_mapped(r);
}

pseq_result_t pseq_reader_open_memory(pseq_reader_t **out, const void *data, size_t size, const pseq_init_t *init,
                                      uint32_t flags)
{
    pseq_result_t rc = reader_new(out, "(memory)", init, flags);
    if (rc)
        return rc;
    pseq_reader_t *r = *out;
    r->borrowed = 1;
    if (!data && size)
        return fail(r, PSEQ_ERR_INVALID_ARGUMENT, "no data");
    r->map = data;
    r->size = size;
    return open_mapped(r);
}

static pseq_result_t open_mapped(pseq_reader_t *r)
{
    pseq_result_t rc;
    uint32_t flags = r->flags;
    char msg[PSEQ_MESSAGE_SIZE];
    if ((rc = file_header_check(r->map, r->size, &r->major, &r->minor, msg))) {
        char where[PSEQ_MESSAGE_SIZE + 16];
        snprintf(where, sizeof where, "file header: %s", msg);
        return fail_msg(r, rc, where);
    }
    if (flags & PSEQ_OPEN_SCAN) {
        struct scan s = { r, 0, PSEQ_OK };
        uint64_t end = r->size & ~(uint64_t)(ALIGN - 1);
        uint64_t index_offset, count;
        if (footer_check(r->map, r->size, &index_offset, &count, msg) == PSEQ_OK)
            end = r->size - FOOTER_SIZE;
        walk_records(&r->ctx, r->map, end, 0, scan_one, &s);
        if (s.rc)
            return s.rc;
    } else if ((rc = load_index(r))) {
        return rc;
    }
    return build_sorted(r);
}

void pseq_reader_close(pseq_reader_t **pr)
{
    if (!pr || !*pr)
        return;
    pseq_reader_t *r = *pr;
    *pr = NULL;
    pseq_context_t ctx = r->ctx;
    if (!r->borrowed)
        unmap_file(r->map, r->size);
    ctx_free(&ctx, r->records);
    ctx_free(&ctx, r->sorted);
    ctx_free(&ctx, r->path);
    ctx_free(&ctx, r);
}

const char *pseq_reader_message(const pseq_reader_t *r)
{
    return r ? r->message : "";
}

const char *pseq_reader_path(const pseq_reader_t *r)
{
    return r && r->path ? r->path : "";
}

uint64_t pseq_reader_file_size(const pseq_reader_t *r)
{
    return r ? r->size : 0;
}

void pseq_reader_version(const pseq_reader_t *r, uint16_t *major, uint16_t *minor)
{
    if (major)
        *major = r ? r->major : 0;
    if (minor)
        *minor = r ? r->minor : 0;
}

size_t pseq_reader_count(const pseq_reader_t *r)
{
    return r ? r->count : 0;
}

pseq_result_t pseq_reader_info(const pseq_reader_t *r, size_t i, pseq_record_info_t *info)
{
    if (!r || !info)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (i >= r->count)
        return PSEQ_ERR_NOT_FOUND;
    *info = r->records[i];
    return PSEQ_OK;
}

static int matches(const pseq_record_info_t *e, uint16_t kind, uint32_t camera, int64_t frame)
{
    return (kind == PSEQ_ANY_KIND || e->kind == kind) && (camera == PSEQ_ANY_CAMERA || e->camera == camera) &&
           (frame == PSEQ_ANY_FRAME || e->frame == frame);
}

/* First sorted slot whose key is >= (kind, camera, frame, start). */
static size_t lower_bound(const pseq_reader_t *r, uint16_t kind, uint32_t camera, int64_t frame, size_t start)
{
    pseq_record_info_t key = { .kind = kind, .camera = camera, .frame = frame };
    size_t lo = 0, hi = r->count;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        uint32_t p = r->sorted[mid];
        if (compare_key(&r->records[p], p, &key, (uint32_t)start) < 0)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo;
}

pseq_result_t pseq_reader_find(const pseq_reader_t *r, uint16_t kind, uint32_t camera, int64_t frame,
                               size_t start, size_t *out)
{
    if (!r || !out)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (kind != PSEQ_ANY_KIND && camera != PSEQ_ANY_CAMERA && frame != PSEQ_ANY_FRAME) {
        size_t s = lower_bound(r, kind, camera, frame, start);
        if (s < r->count && matches(&r->records[r->sorted[s]], kind, camera, frame)) {
            *out = r->sorted[s];
            return PSEQ_OK;
        }
        return PSEQ_ERR_NOT_FOUND;
    }
    for (size_t i = start; i < r->count; i++)
        if (matches(&r->records[i], kind, camera, frame)) {
            *out = i;
            return PSEQ_OK;
        }
    return PSEQ_ERR_NOT_FOUND;
}

pseq_result_t pseq_reader_find_before(const pseq_reader_t *r, uint16_t kind, uint32_t camera, int64_t frame,
                                      size_t *out)
{
    if (!r || !out || kind == PSEQ_ANY_KIND || camera == PSEQ_ANY_CAMERA || frame == PSEQ_ANY_FRAME)
        return PSEQ_ERR_INVALID_ARGUMENT;
    /* The slot before the first key > (kind, camera, frame): a start position
     * past every record makes lower_bound an upper bound. */
    size_t s = lower_bound(r, kind, camera, frame, UINT32_MAX);
    if (s == 0)
        return PSEQ_ERR_NOT_FOUND;
    const pseq_record_info_t *e = &r->records[r->sorted[s - 1]];
    if (e->kind != kind || e->camera != camera || e->frame > frame)
        return PSEQ_ERR_NOT_FOUND;
    /* Several records may share the frame: take the last one in file order. */
    *out = r->sorted[s - 1];
    return PSEQ_OK;
}

size_t pseq_reader_count_matching(const pseq_reader_t *r, uint16_t kind, uint32_t camera, int64_t frame)
{
    size_t n = 0;
    if (!r)
        return 0;
    for (size_t i = 0; i < r->count; i++)
        n += (size_t)matches(&r->records[i], kind, camera, frame);
    return n;
}

/* The record header in the file must agree with the index (§8). */
static pseq_result_t check_header(pseq_reader_t *r, size_t i, const uint8_t **payload)
{
    const pseq_record_info_t *e = &r->records[i];
    char msg[PSEQ_MESSAGE_SIZE];
    record_header_t h;
    pseq_result_t rc = record_header_decode(r->map + e->offset, &r->ctx, &h, msg);
    if (rc)
        return fail(r, rc, "record %zu at offset %llu: %s", i, (unsigned long long)e->offset, msg);
    if (h.kind != e->kind || h.flags != e->flags || h.codec != e->codec || h.camera != e->camera ||
        h.frame != e->frame || h.time_us != e->time_us || h.stored_size != e->stored_size ||
        h.raw_size != e->raw_size || h.payload_hash != e->payload_hash)
        return fail(r, PSEQ_ERR_CORRUPT, "record %zu at offset %llu: header disagrees with the index", i,
                    (unsigned long long)e->offset);
    *payload = r->map + e->offset + RECORD_HEADER_SIZE;
    return PSEQ_OK;
}

/* Drop the whole pages inside [p, p + n) of a file mapping from the resident set. */
static pseq_result_t drop_range(const pseq_reader_t *r, const uint8_t *p, uint64_t n)
{
    if (r->borrowed) /* the caller's memory: MADV_DONTNEED would zero private pages */
        return PSEQ_OK;
    uint64_t page = (uint64_t)sysconf(_SC_PAGESIZE);
    uint64_t from = (uint64_t)(p - r->map), to = from + n;
    /* Whole pages, the ones shared with neighbouring records too: they come
     * back on their next access, and keeping them would leave a page per
     * record behind in a stream of small records. */
    uint64_t start = from / page * page, end = (to + page - 1) / page * page;
    uint64_t limit = (r->size + page - 1) / page * page;
    end = end < limit ? end : limit;
    /* A read-only shared mapping has no dirty pages, so MADV_DONTNEED only
     * unmaps them from this process (posix_madvise's variant is a no-op on Linux). */
    if (end > start && madvise((void *)(uintptr_t)(r->map + start), (size_t)(end - start), MADV_DONTNEED) != 0)
        return PSEQ_ERR_IO;
    return PSEQ_OK;
}

#define STREAM_PIECE (4u << 20)
#define DROP_BEHIND (2u << 20) /* a huge page's worth */

/* payload_hash (§3) in pieces, letting each piece's pages go (PSEQ_OPEN_STREAM). */
static uint64_t streamed_payload_hash(const pseq_reader_t *r, const uint8_t *payload, uint64_t stored)
{
    uint64_t n = pad64(stored);
    hash_state_t *st = hash_new();
    if (!st)
        return payload_hash(payload, stored);
    for (uint64_t at = 0; at < n; at += STREAM_PIECE) {
        uint64_t take = n - at < STREAM_PIECE ? n - at : STREAM_PIECE;
        hash_update(st, payload + at, (size_t)take);
        drop_range(r, payload + at, take);
    }
    uint64_t h = hash_digest(st);
    hash_free(st);
    return h;
}

static pseq_result_t check_payload_hash(pseq_reader_t *r, size_t i, const uint8_t *payload)
{
    const pseq_record_info_t *e = &r->records[i];
    uint64_t have = (r->flags & PSEQ_OPEN_STREAM) && e->stored_size > STREAM_PIECE
                        ? streamed_payload_hash(r, payload, e->stored_size)
                        : payload_hash(payload, e->stored_size);
    if (have != e->payload_hash)
        return fail(r, PSEQ_ERR_CHECKSUM, "%s record %zu at offset %llu: payload checksum %016llx, expected %016llx",
                    pseq_kind_name(e->kind) ? pseq_kind_name(e->kind) : "unknown", i,
                    (unsigned long long)e->offset, (unsigned long long)have,
                    (unsigned long long)e->payload_hash);
    return PSEQ_OK;
}

static pseq_result_t decode_into(pseq_reader_t *r, size_t i, const uint8_t *payload, void *buffer)
{
    const pseq_record_info_t *e = &r->records[i];
    if (e->codec == PSEQ_CODEC_NONE) {
        memcpy(buffer, payload, (size_t)e->raw_size);
        return PSEQ_OK;
    }
    char msg[PSEQ_MESSAGE_SIZE];
    pseq_result_t rc = zstd_decode(&r->ctx, payload, (size_t)e->stored_size, buffer, (size_t)e->raw_size, msg);
    if (rc)
        return fail(r, rc, "record %zu at offset %llu: %s", i, (unsigned long long)e->offset, msg);
    return PSEQ_OK;
}

pseq_result_t pseq_reader_read(pseq_reader_t *r, size_t i, void *buffer, size_t capacity)
{
    if (!r || (!buffer && capacity))
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (i >= r->count)
        return fail(r, PSEQ_ERR_NOT_FOUND, "record %zu: the file has %zu", i, r->count);
    const pseq_record_info_t *e = &r->records[i];
    if (capacity < e->raw_size)
        return fail(r, PSEQ_ERR_BUFFER_TOO_SMALL, "record %zu needs %llu bytes, the buffer has %zu", i,
                    (unsigned long long)e->raw_size, capacity);
    const uint8_t *payload;
    pseq_result_t rc = check_header(r, i, &payload);
    if (!rc && !(r->flags & PSEQ_OPEN_NO_VERIFY))
        rc = check_payload_hash(r, i, payload);
    if (!rc)
        rc = decode_into(r, i, payload, buffer);
    return rc;
}

pseq_result_t pseq_reader_map(pseq_reader_t *r, size_t i, const void **data, size_t *size)
{
    if (!r || !data || !size)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (i >= r->count)
        return fail(r, PSEQ_ERR_NOT_FOUND, "record %zu: the file has %zu", i, r->count);
    if (r->records[i].codec != PSEQ_CODEC_NONE)
        return fail(r, PSEQ_ERR_UNSUPPORTED, "record %zu is compressed and cannot be mapped; convert with --codec none", i);
    const uint8_t *payload;
    pseq_result_t rc = check_header(r, i, &payload);
    if (rc)
        return rc;
    *data = payload;
    *size = (size_t)r->records[i].stored_size;
    return PSEQ_OK;
}

pseq_result_t pseq_reader_load(pseq_reader_t *r, size_t i, pseq_payload_t *p)
{
    if (!r || !p)
        return PSEQ_ERR_INVALID_ARGUMENT;
    memset(p, 0, sizeof *p);
    if (i >= r->count)
        return fail(r, PSEQ_ERR_NOT_FOUND, "record %zu: the file has %zu", i, r->count);
    const pseq_record_info_t *e = &r->records[i];
    const uint8_t *payload;
    pseq_result_t rc = check_header(r, i, &payload);
    if (!rc && !(r->flags & PSEQ_OPEN_NO_VERIFY))
        rc = check_payload_hash(r, i, payload);
    if (rc)
        return rc;
    if (e->codec == PSEQ_CODEC_NONE) {
        p->data = payload;
        p->size = (size_t)e->raw_size;
        return PSEQ_OK;
    }
    /* Decoded payloads are 64-byte aligned like mapped ones, so typed views
     * behave the same either way. */
    uint8_t *raw = ctx_alloc(&r->ctx, (size_t)e->raw_size + ALIGN);
    if (!raw)
        return fail(r, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for record %zu (%llu bytes)", i,
                    (unsigned long long)e->raw_size);
    uint8_t *aligned = raw + (ALIGN - ((uintptr_t)raw % ALIGN)) % ALIGN;
    if ((rc = decode_into(r, i, payload, aligned))) {
        ctx_free(&r->ctx, raw);
        return rc;
    }
    p->data = aligned;
    p->size = (size_t)e->raw_size;
    p->owned = raw;
    return PSEQ_OK;
}

void pseq_payload_release(pseq_reader_t *r, pseq_payload_t *p)
{
    if (!r || !p)
        return;
    ctx_free(&r->ctx, p->owned);
    memset(p, 0, sizeof *p);
}

pseq_result_t pseq_reader_drop_pages(pseq_reader_t *r, size_t i)
{
    if (!r)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (i >= r->count)
        return fail(r, PSEQ_ERR_NOT_FOUND, "record %zu: the file has %zu", i, r->count);
    const pseq_record_info_t *e = &r->records[i];
    /* From some way before the record too: faulting a page in maps its
     * neighbours (fault-around, large folios), those behind it included,
     * which a stream would otherwise leave resident record after record. */
    uint64_t behind = e->offset < DROP_BEHIND ? e->offset : DROP_BEHIND;
    if (drop_range(r, r->map + e->offset - behind, behind + RECORD_HEADER_SIZE + pad64(e->stored_size)))
        return fail(r, PSEQ_ERR_IO, "madvise: %s", strerror(errno));
    return PSEQ_OK;
}

pseq_result_t pseq_reader_check(pseq_reader_t *r, size_t i)
{
    if (!r)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (i >= r->count)
        return fail(r, PSEQ_ERR_NOT_FOUND, "record %zu: the file has %zu", i, r->count);
    const uint8_t *payload;
    pseq_result_t rc = check_header(r, i, &payload);
    if (!rc)
        rc = check_payload_hash(r, i, payload);
    return rc;
}

static void dropped_after_copy(void *user, const uint8_t *p, size_t n)
{
    drop_range(user, p, n);
}

pseq_result_t pseq_writer_copy(pseq_writer_t *w, pseq_reader_t *r, size_t i)
{
    if (!w || !r)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = pseq_reader_check(r, i);
    if (rc)
        return rc;
    const pseq_record_info_t *e = &r->records[i];
    record_header_t h = {
        .kind = e->kind, .flags = e->flags, .codec = e->codec, .camera = e->camera, .frame = e->frame,
        .time_us = e->time_us, .stored_size = e->stored_size, .raw_size = e->raw_size,
        .payload_hash = e->payload_hash,
    };
    if ((r->flags & PSEQ_OPEN_STREAM) && e->stored_size > STREAM_PIECE)
        return writer_append_stored_pieces(w, &h, r->map + e->offset + RECORD_HEADER_SIZE, STREAM_PIECE,
                                           dropped_after_copy, r);
    return writer_append_stored(w, &h, r->map + e->offset + RECORD_HEADER_SIZE);
}

const pseq_context_t *reader_context(const pseq_reader_t *r)
{
    return &r->ctx;
}
