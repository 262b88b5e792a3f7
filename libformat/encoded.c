/* encoded.c — records staged, compressed and hashed apart from the writer,
 * appended later (pseq.h, "Records encoded away from the writer"): the
 * stored bytes of spec/format.md §3, built on whichever thread has time. */
#include <zstd.h>

#include "internal.h"

struct pseq_encoded {
    pseq_context_t ctx;
    int codec, zstd_level;   /* the writer's defaults when opened */
    ZSTD_CCtx *zstd;
    uint8_t *buf;            /* the staged payload, then room for its compressed form */
    const uint8_t *src;      /* STAGED: the payload (buf, or the caller's memory lent) */
    size_t cap;
    record_header_t h;
    int level;               /* this record's zstd level */
    int state;               /* EMPTY, STAGED, READY, FAILED */
    pseq_result_t rc;        /* FAILED: why (and message) */
    const uint8_t *stored;   /* READY: h.stored_size bytes and zero padding to 64 */
    char message[PSEQ_MESSAGE_SIZE];
};
enum { EMPTY, STAGED, READY, FAILED };

/* A failure is kept with the record: appending it reports the message. */
static pseq_result_t failed(pseq_encoded_t *e, pseq_result_t rc)
{
    e->state = FAILED;
    e->rc = rc;
    return rc;
}

pseq_result_t pseq_encoded_open(pseq_encoded_t **out, const pseq_writer_t *w)
{
    if (!out)
        return PSEQ_ERR_INVALID_ARGUMENT;
    *out = NULL;
    if (!w)
        return PSEQ_ERR_INVALID_ARGUMENT;
    const pseq_context_t *ctx = writer_context(w);
    pseq_encoded_t *e = ctx_calloc(ctx, sizeof *e);
    if (!e)
        return PSEQ_ERR_OUT_OF_MEMORY;
    e->ctx = *ctx;
    writer_default_codec(w, &e->codec, &e->zstd_level);
    *out = e;
    return PSEQ_OK;
}

void pseq_encoded_close(pseq_encoded_t **pe)
{
    if (!pe || !*pe)
        return;
    pseq_encoded_t *e = *pe;
    const pseq_context_t ctx = e->ctx;
    ZSTD_freeCCtx(e->zstd);
    ctx_free(&ctx, e->buf);
    ctx_free(&ctx, e);
    *pe = NULL;
}

const char *pseq_encoded_message(const pseq_encoded_t *e)
{
    return e ? e->message : "";
}

uint64_t pseq_encoded_stored_size(const pseq_encoded_t *e)
{
    return e && e->state == READY ? e->h.stored_size : 0;
}

pseq_result_t encoded_refuse(pseq_encoded_t *e, pseq_result_t rc, const char *what)
{
    return failed(e, report(e->message, rc, "%s", what));
}

/* What staging needs, copied or lent: checks (`given`: the payload is), room, the header. */
static pseq_result_t prepare(pseq_encoded_t *e, const pseq_record_header_t *h, int given, uint64_t total)
{
    e->state = EMPTY;
    e->message[0] = 0;
    if (!h || h->kind == 0 || !given)
        return failed(e, report(e->message, PSEQ_ERR_INVALID_ARGUMENT, "no record header or payload, or kind 0"));
    int codec = h->codec < 0 ? e->codec : h->codec;
    if (codec != PSEQ_CODEC_NONE && codec != PSEQ_CODEC_ZSTD)
        return failed(e, report(e->message, PSEQ_ERR_INVALID_ARGUMENT, "unknown codec %d", codec));
    if (total > e->ctx.max_record_bytes)
        return failed(e, report(e->message, PSEQ_ERR_LIMIT, "record larger than the limit of %llu bytes",
                      (unsigned long long)e->ctx.max_record_bytes));
    /* The payload padded to 64, then room for zstd's worst case padded too. */
    uint64_t bound = codec == PSEQ_CODEC_ZSTD ? ZSTD_compressBound((size_t)total) : 0;
    uint64_t need = pad64(total) + pad64(bound);
    if (need > SIZE_MAX - ALIGN)
        return failed(e, report(e->message, PSEQ_ERR_LIMIT, "record of %llu bytes too large to encode",
                      (unsigned long long)total));
    if (need > e->cap || !e->buf) {
        uint8_t *grown = ctx_alloc(&e->ctx, (size_t)need + ALIGN);
        if (!grown)
            return failed(e, report(e->message, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for a record of %llu bytes",
                          (unsigned long long)total));
        ctx_free(&e->ctx, e->buf);
        e->buf = grown;
        e->cap = (size_t)need;
    }
    e->h = record_header_start(h, codec);
    e->h.raw_size = total;
    e->level = h->zstd_level ? h->zstd_level : e->zstd_level;
    return PSEQ_OK;
}

pseq_result_t pseq_encoded_stage(pseq_encoded_t *e, const pseq_record_header_t *h, const pseq_span_t *parts,
                                 size_t part_count)
{
    if (!e)
        return PSEQ_ERR_INVALID_ARGUMENT;
    uint64_t total = 0;
    for (size_t i = 0; parts && i < part_count; i++)
        total += parts[i].size;
    pseq_result_t rc = prepare(e, h, parts || !part_count, total);
    if (rc)
        return rc;
    size_t at = 0;
    for (size_t i = 0; i < part_count; i++) {
        if (parts[i].data)
            memcpy(e->buf + at, parts[i].data, parts[i].size);
        else
            memset(e->buf + at, 0, parts[i].size);
        at += parts[i].size;
    }
    memset(e->buf + at, 0, (size_t)(pad64(total) - total));
    e->src = e->buf;
    e->state = STAGED;
    return PSEQ_OK;
}

pseq_result_t pseq_encoded_stage_lent(pseq_encoded_t *e, const pseq_record_header_t *h, const void *payload,
                                      size_t size)
{
    if (!e)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = prepare(e, h, payload || !size, size);
    if (rc)
        return rc;
    e->src = payload;
    e->state = STAGED;
    return PSEQ_OK;
}

pseq_result_t pseq_encoded_compress(pseq_encoded_t *e)
{
    if (!e)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (e->state == FAILED)
        return e->rc; /* staging failed: its message stays */
    if (e->state != STAGED)
        return report(e->message, PSEQ_ERR_STATE, e->state == READY ? "already compressed" : "nothing staged");
    size_t total = (size_t)e->h.raw_size;
    e->stored = e->buf;
    e->h.stored_size = total;
    if (e->h.codec == PSEQ_CODEC_ZSTD) {
        if (!e->zstd) {
            e->zstd = writer_cctx_new(&e->ctx);
            if (!e->zstd)
                return failed(e, report(e->message, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for a zstd encoder"));
        }
        uint8_t *packed = e->buf + pad64(total);
        size_t bound = e->cap - (size_t)pad64(total);
        ZSTD_CCtx_reset(e->zstd, ZSTD_reset_session_and_parameters);
        size_t n = ZSTD_CCtx_setParameter(e->zstd, ZSTD_c_compressionLevel, e->level);
        if (!ZSTD_isError(n))
            n = ZSTD_compress2(e->zstd, packed, bound, e->src, total);
        if (ZSTD_isError(n))
            return failed(e, report(e->message, PSEQ_ERR_COMPRESS, "zstd: %s", ZSTD_getErrorName(n)));
        if (n < total) {
            memset(packed + n, 0, (size_t)(pad64(n) - n));
            e->stored = packed;
            e->h.stored_size = n;
        } else {
            e->h.codec = PSEQ_CODEC_NONE; /* zstd did not make it smaller: nothing grows */
        }
    }
    if (e->stored == e->buf && e->src != e->buf) { /* stored as it is: out of the lent memory, padded */
        memcpy(e->buf, e->src, total);
        memset(e->buf + total, 0, (size_t)(pad64(total) - total));
    }
    e->h.payload_hash = payload_hash(e->stored, e->h.stored_size);
    e->state = READY;
    return PSEQ_OK;
}

pseq_result_t pseq_writer_append_encoded(pseq_writer_t *w, const pseq_encoded_t *e)
{
    if (!w)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (e && e->state == FAILED)
        return writer_fail(w, e->rc, "%s", e->message);
    if (!e || e->state != READY)
        return writer_fail(w, PSEQ_ERR_STATE, "no compressed record to append");
    if (e->h.raw_size > writer_context(w)->max_record_bytes)
        return writer_fail(w, PSEQ_ERR_LIMIT, "record larger than the limit of %llu bytes",
                           (unsigned long long)writer_context(w)->max_record_bytes);
    return writer_append_stored(w, &e->h, e->stored);
}
