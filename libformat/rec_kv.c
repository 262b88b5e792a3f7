/* rec_kv.c — session and provenance records: ordered key/value text
 * (spec/format.md §6.1). */
#include "internal.h"

static pseq_result_t write_kv(pseq_writer_t *w, uint16_t kind, const pseq_kv_t *items, size_t count)
{
    if (!w || (!items && count) || count > UINT32_MAX)
        return PSEQ_ERR_INVALID_ARGUMENT;
    /* Encode into one buffer (§6.1), then append it as one record. */
    size_t total = 8;
    for (size_t i = 0; i < count; i++) {
        if (!items[i].key || !items[i].value || !*items[i].key)
            return PSEQ_ERR_INVALID_ARGUMENT;
        size_t kl = strlen(items[i].key), vl = strlen(items[i].value);
        if (kl > UINT32_MAX - 1 || vl > UINT32_MAX - 1 || total > SIZE_MAX / 2)
            return PSEQ_ERR_INVALID_ARGUMENT;
        total += 8 + kl + 1 + vl + 1;
    }
    const pseq_context_t *ctx = writer_context(w);
    uint8_t *buf = ctx_alloc(ctx, total);
    if (!buf)
        return PSEQ_ERR_OUT_OF_MEMORY;
    memset(buf, 0, 8);
    wr32(buf, (uint32_t)count);
    size_t at = 8;
    for (size_t i = 0; i < count; i++) {
        size_t kl = strlen(items[i].key), vl = strlen(items[i].value);
        wr32(buf + at, (uint32_t)kl);
        wr32(buf + at + 4, (uint32_t)vl);
        at += 8;
        memcpy(buf + at, items[i].key, kl + 1);
        at += kl + 1;
        memcpy(buf + at, items[i].value, vl + 1);
        at += vl + 1;
    }
    pseq_record_header_t h = PSEQ_RECORD_HEADER(kind);
    pseq_span_t s = { buf, total };
    pseq_result_t rc = pseq_writer_append(w, &h, &s, 1);
    ctx_free(ctx, buf);
    return rc;
}

pseq_result_t pseq_write_session(pseq_writer_t *w, const pseq_kv_t *items, size_t count)
{
    return write_kv(w, PSEQ_KIND_SESSION, items, count);
}

pseq_result_t pseq_write_provenance(pseq_writer_t *w, const pseq_kv_t *items, size_t count)
{
    return write_kv(w, PSEQ_KIND_PROVENANCE, items, count);
}

/* Walk the entries; when `out` is given, fill it. Returns the entry count or
 * -1 when the layout is broken. */
static long long walk_kv(const uint8_t *d, size_t size, pseq_kv_t *out, uint32_t max_items)
{
    if (size < 8 || rd32(d + 4) != 0)
        return -1;
    uint32_t count = rd32(d);
    /* Each entry takes at least 11 bytes: bounds count by the payload. */
    if (count > (size - 8) / 11 || count > max_items)
        return -1;
    size_t at = 8;
    for (uint32_t i = 0; i < count; i++) {
        if (size - at < 8)
            return -1;
        uint64_t kl = rd32(d + at), vl = rd32(d + at + 4);
        at += 8;
        if (kl == 0 || kl + 1 > size - at)
            return -1;
        const char *key = (const char *)d + at;
        if (memchr(key, 0, (size_t)kl) || key[kl] != 0)
            return -1;
        at += (size_t)kl + 1;
        if (vl + 1 > size - at)
            return -1;
        const char *value = (const char *)d + at;
        if (memchr(value, 0, (size_t)vl) || value[vl] != 0)
            return -1;
        at += (size_t)vl + 1;
        if (out)
            out[i] = (pseq_kv_t){ key, value };
    }
    return at == size ? (long long)count : -1;
}

pseq_result_t kv_check(const pseq_payload_t *p, uint32_t max_items);
pseq_result_t kv_check(const pseq_payload_t *p, uint32_t max_items)
{
    return walk_kv(p->data, p->size, NULL, max_items) < 0 ? PSEQ_ERR_CORRUPT : PSEQ_OK;
}

pseq_result_t pseq_read_kv(pseq_reader_t *r, size_t i, pseq_kv_list_t *list)
{
    if (!r || !list)
        return PSEQ_ERR_INVALID_ARGUMENT;
    memset(list, 0, sizeof *list);
    pseq_record_info_t info;
    pseq_result_t rc = pseq_reader_info(r, i, &info);
    if (rc)
        return rc;
    if (info.kind != PSEQ_KIND_SESSION && info.kind != PSEQ_KIND_PROVENANCE)
        return PSEQ_ERR_WRONG_KIND;
    const pseq_context_t *ctx = reader_context(r);
    /* One block: the entry array, then a copy of the payload the entries point into. */
    if (info.raw_size > SIZE_MAX / 2)
        return PSEQ_ERR_LIMIT;
    pseq_payload_t p;
    if ((rc = pseq_reader_load(r, i, &p)))
        return rc;
    long long count = walk_kv(p.data, p.size, NULL, ctx->max_items);
    if (count < 0) {
        pseq_payload_release(r, &p);
        return PSEQ_ERR_CORRUPT;
    }
    size_t table = (size_t)count * sizeof(pseq_kv_t);
    uint8_t *block = ctx_alloc(ctx, table + p.size);
    if (!block) {
        pseq_payload_release(r, &p);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    memcpy(block + table, p.data, p.size);
    walk_kv(block + table, p.size, (pseq_kv_t *)(void *)block, ctx->max_items);
    pseq_payload_release(r, &p);
    list->count = (size_t)count;
    list->items = (const pseq_kv_t *)(void *)block;
    list->storage_ = block;
    return PSEQ_OK;
}

void pseq_kv_list_free(pseq_reader_t *r, pseq_kv_list_t *list)
{
    if (!r || !list)
        return;
    ctx_free(reader_context(r), list->storage_);
    memset(list, 0, sizeof *list);
}

const char *pseq_kv_get(const pseq_kv_list_t *list, const char *key)
{
    for (size_t i = 0; list && i < list->count; i++)
        if (strcmp(list->items[i].key, key) == 0)
            return list->items[i].value;
    return NULL;
}
