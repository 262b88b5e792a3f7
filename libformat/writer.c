/* writer.c — the streaming writer: file header, records appended one after
 * another (optionally zstd-compressed), and at close the index and footer
 * (spec/format.md §2–§3, §8–§9). Output goes to "<path>.partial" and is
 * renamed into place only when complete. */
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <sys/time.h>
#include <unistd.h>
#include <xxhash.h>
#define ZSTD_STATIC_LINKING_ONLY /* ZSTD_customMem: our allocator for zstd contexts */
#include <zstd.h>

#include "hash.h"
#include "internal.h"
#include "pseq_output.h"
#include "pseq_temp.h"

#define BUFFER_SIZE (4u << 20)  /* bytes collected before one write() */
#define DIRECT_SIZE (64u << 10) /* larger pieces go to the kernel straight from the caller's memory */
#define SPARSE_BLOCK (64u << 10)

struct pseq_writer {
    pseq_context_t ctx;
    pseq_writer_options_t opt;
    int fd;
    char *path;          /* final name */
    char *write_path;    /* the name bytes go to (.partial unless in place) */
    int lock_fd;         /* holds the .partial's lock until it is renamed or removed (pseq_temp.h) */
    int temp_ticket;     /* its entry in the table a signal handler empties */
    uint8_t *buf;        /* pending bytes, not yet written */
    size_t buf_len;
    uint64_t flushed;    /* bytes already handed to the kernel */
    uint8_t header_hash[8];

    pseq_record_info_t *index;
    size_t index_len, index_cap;

    /* the open record (between begin and end) */
    int open;
    record_header_t rec;
    uint64_t rec_offset;  /* of its header */
    hash_state_t *hash;
    ZSTD_CCtx *zstd;
    uint8_t *zout;        /* ZSTD_CStreamOutSize() bytes */
    size_t zout_size;
    int rec_zstd;         /* this record is compressed */

    /* the reserved record (pseq_writer_reserve .. fill_end) */
    int reserved;
    record_header_t res;
    uint64_t res_offset;  /* of its header */
    size_t res_index;     /* its entry in the index */
    hash_state_t *res_hash;

    uint32_t since_flush;
    int failed;           /* a write failed: every later call fails */
    int finished;         /* pseq_writer_finish ran */
    char message[PSEQ_MESSAGE_SIZE];
};

static pseq_result_t fail(pseq_writer_t *w, pseq_result_t code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

static pseq_result_t vfail(pseq_writer_t *w, pseq_result_t code, const char *fmt, va_list ap)
{
    vsnprintf(w->message, sizeof w->message, fmt, ap);
    return code;
}

static pseq_result_t fail(pseq_writer_t *w, pseq_result_t code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vfail(w, code, fmt, ap);
    va_end(ap);
    return code;
}

/* The same, for the record helpers of other files (internal.h). */
pseq_result_t writer_fail(pseq_writer_t *w, pseq_result_t code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vfail(w, code, fmt, ap);
    va_end(ap);
    return code;
}

static uint64_t position(const pseq_writer_t *w)
{
    return w->flushed + w->buf_len;
}

static int is_zero_block(const uint8_t *p, size_t n)
{
    /* Cheap early exit on the first word, then a full compare. */
    if (n == 0 || p[0] != 0 || memcmp(p, p + 1, n - 1) != 0)
        return 0;
    return 1;
}

/* write() all of it at the current end, leaving holes for zero blocks when sparse. */
static pseq_result_t write_all(pseq_writer_t *w, const uint8_t *p, size_t n)
{
    int sparse = (w->opt.flags & PSEQ_WRITE_SPARSE) != 0;
    while (n > 0) {
        size_t chunk = n;
        if (sparse) {
            /* Align blocks to the file so holes fall on whole blocks. */
            size_t into = (size_t)(w->flushed % SPARSE_BLOCK);
            chunk = SPARSE_BLOCK - into;
            if (chunk > n)
                chunk = n;
            /* Zero bytes need not be written at all: seeking past them leaves
             * a hole that reads back as zeros. */
            if (is_zero_block(p, chunk)) {
                if (lseek(w->fd, (off_t)chunk, SEEK_CUR) < 0)
                    return fail(w, PSEQ_ERR_IO, "%s: seek: %s", w->write_path, strerror(errno));
                w->flushed += chunk;
                p += chunk;
                n -= chunk;
                continue;
            }
        }
        ssize_t got = write(w->fd, p, chunk);
        if (got < 0) {
            if (errno == EINTR)
                continue;
            w->failed = 1;
            return fail(w, PSEQ_ERR_IO, "%s: write: %s", w->write_path, strerror(errno));
        }
        w->flushed += (uint64_t)got;
        p += got;
        n -= (size_t)got;
    }
    return PSEQ_OK;
}

static pseq_result_t drain(pseq_writer_t *w)
{
    pseq_result_t rc = write_all(w, w->buf, w->buf_len);
    w->buf_len = 0;
    return rc;
}

/* The buffer and then `n` more bytes, in one writev(2) where possible:
 * large pieces are never copied into the buffer. */
static pseq_result_t drain_with(pseq_writer_t *w, const uint8_t *p, size_t n)
{
    if (w->opt.flags & PSEQ_WRITE_SPARSE) {
        pseq_result_t rc = drain(w);
        return rc ? rc : write_all(w, p, n);
    }
    struct iovec v[2] = { { w->buf, w->buf_len }, { (void *)p, n } };
    int at = w->buf_len ? 0 : 1;
    while (at < 2) {
        ssize_t got = writev(w->fd, v + at, 2 - at);
        if (got < 0) {
            if (errno == EINTR)
                continue;
            w->failed = 1;
            return fail(w, PSEQ_ERR_IO, "%s: write: %s", w->write_path, strerror(errno));
        }
        w->flushed += (uint64_t)got;
        size_t left = (size_t)got;
        while (at < 2 && left >= v[at].iov_len) {
            left -= v[at].iov_len;
            at++;
        }
        if (at < 2) {
            v[at].iov_base = (uint8_t *)v[at].iov_base + left;
            v[at].iov_len -= left;
        }
    }
    w->buf_len = 0;
    return PSEQ_OK;
}

/* Queue bytes at the end of the file. */
static pseq_result_t emit(pseq_writer_t *w, const void *data, size_t n)
{
    const uint8_t *p = data;
    if (n >= DIRECT_SIZE && p)
        return drain_with(w, p, n);
    while (n > 0) {
        size_t room = BUFFER_SIZE - w->buf_len;
        size_t take = n < room ? n : room;
        if (p)
            memcpy(w->buf + w->buf_len, p, take);
        else
            memset(w->buf + w->buf_len, 0, take);
        w->buf_len += take;
        if (p)
            p += take;
        n -= take;
        if (w->buf_len == BUFFER_SIZE) {
            pseq_result_t rc = drain(w);
            if (rc)
                return rc;
        }
    }
    return PSEQ_OK;
}

static pseq_result_t emit_zeros(pseq_writer_t *w, size_t n)
{
    static const uint8_t zeros[ALIGN];
    while (n > 0) {
        size_t take = n < sizeof zeros ? n : sizeof zeros;
        pseq_result_t rc = emit(w, zeros, take);
        if (rc)
            return rc;
        n -= take;
    }
    return PSEQ_OK;
}

/* pwrite all of it at `offset` (below the flushed end). */
static pseq_result_t write_at(pseq_writer_t *w, uint64_t offset, const uint8_t *p, size_t n)
{
    while (n > 0) {
        ssize_t got = pwrite(w->fd, p, n, (off_t)offset);
        if (got < 0) {
            if (errno == EINTR)
                continue;
            w->failed = 1;
            return fail(w, PSEQ_ERR_IO, "%s: pwrite: %s", w->write_path, strerror(errno));
        }
        p += got;
        offset += (uint64_t)got;
        n -= (size_t)got;
    }
    return PSEQ_OK;
}

/* Overwrite bytes at an earlier offset: in the buffer if still there, else pwrite. */
static pseq_result_t patch(pseq_writer_t *w, uint64_t offset, const uint8_t *p, size_t n)
{
    if (offset >= w->flushed) {
        memcpy(w->buf + (offset - w->flushed), p, n);
        return PSEQ_OK;
    }
    /* A header split across the flushed boundary: patch both sides. */
    size_t in_file = (size_t)(w->flushed - offset) < n ? (size_t)(w->flushed - offset) : n;
    pseq_result_t rc = write_at(w, offset, p, in_file);
    if (rc)
        return rc;
    p += in_file;
    n -= in_file;
    if (n > 0)
        memcpy(w->buf, p, n);
    return PSEQ_OK;
}

static void *zstd_alloc(void *opaque, size_t n)
{
    return ctx_alloc(opaque, n);
}

static void zstd_free(void *opaque, void *p)
{
    ctx_free(opaque, p);
}

/* The .partial was renamed into place or removed: nothing left to guard. */
static void release_temporary(pseq_writer_t *w)
{
    pseq_temp_forget(w->temp_ticket);
    w->temp_ticket = -1;
    if (w->lock_fd >= 0)
        close(w->lock_fd);
    w->lock_fd = -1;
}

static void writer_free(pseq_writer_t *w)
{
    const pseq_context_t ctx = w->ctx;
    release_temporary(w);
    if (w->fd >= 0)
        close(w->fd);
    ZSTD_freeCCtx(w->zstd);
    if (w->hash)
        hash_free(w->hash);
    if (w->res_hash)
        hash_free(w->res_hash);
    ctx_free(&ctx, w->zout);
    ctx_free(&ctx, w->buf);
    ctx_free(&ctx, w->index);
    ctx_free(&ctx, w->path);
    ctx_free(&ctx, w->write_path);
    ctx_free(&ctx, w);
}

pseq_result_t pseq_writer_open(pseq_writer_t **out, const char *path, const pseq_init_t *init,
                               const pseq_writer_options_t *options)
{
    if (!out)
        return PSEQ_ERR_INVALID_ARGUMENT;
    *out = NULL;
    pseq_context_t ctx;
    pseq_result_t rc = context_init(&ctx, init);
    if (rc)
        return rc;
    pseq_writer_t *w = ctx_calloc(&ctx, sizeof *w);
    if (!w)
        return PSEQ_ERR_OUT_OF_MEMORY;
    w->ctx = ctx;
    w->fd = -1;
    w->lock_fd = -1;
    w->temp_ticket = -1;
    *out = w;
    pseq_writer_options_t defaults = PSEQ_WRITER_OPTIONS;
    if (!options)
        options = &defaults;
    if (options->size != sizeof(pseq_writer_options_t))
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "writer options: size field is %zu, expected %zu",
                    options->size, sizeof(pseq_writer_options_t));
    w->opt = *options;
    if (w->opt.codec != PSEQ_CODEC_NONE && w->opt.codec != PSEQ_CODEC_ZSTD)
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "unknown codec %u", (unsigned)w->opt.codec);
    if (w->opt.zstd_level == 0)
        w->opt.zstd_level = 1;
    if (w->opt.zstd_level < ZSTD_minCLevel() || w->opt.zstd_level > ZSTD_maxCLevel())
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "zstd level %d outside %d..%d", w->opt.zstd_level,
                    ZSTD_minCLevel(), ZSTD_maxCLevel());
    if (!path || !*path)
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "no output path");

    w->path = ctx_strdup(&ctx, path);
    size_t n = strlen(path);
    w->write_path = ctx_alloc(&ctx, n + sizeof ".partial");
    w->buf = ctx_alloc(&ctx, BUFFER_SIZE);
    w->hash = hash_new();
    if (!w->path || !w->write_path || !w->buf || !w->hash)
        return fail(w, PSEQ_ERR_OUT_OF_MEMORY, "out of memory opening %s", path);
    memcpy(w->write_path, path, n + 1);
    int in_place = (w->opt.flags & PSEQ_WRITE_IN_PLACE) != 0;
    if (!in_place)
        memcpy(w->write_path + n, ".partial", sizeof ".partial");

    struct stat st;
    if (!(w->opt.flags & PSEQ_WRITE_OVERWRITE) && stat(path, &st) == 0)
        return fail(w, PSEQ_ERR_EXISTS, "%s exists (not overwriting it)", path);
    int flags = O_WRONLY | O_CREAT | O_CLOEXEC | O_EXCL;
    if (in_place && (w->opt.flags & PSEQ_WRITE_OVERWRITE))
        flags = (flags & ~O_EXCL) | O_TRUNC;
    /* Registered before it is created, so that a signal between the two
     * cannot leave it behind; only when absent, so that a signal can never
     * remove another process's .partial (open then fails with EEXIST). */
    if (!in_place && access(w->write_path, F_OK) != 0)
        w->temp_ticket = pseq_temp_register(w->write_path);
    w->fd = open(w->write_path, flags, 0666);
    if (w->fd < 0) {
        int why = errno;
        pseq_temp_forget(w->temp_ticket);
        w->temp_ticket = -1;
        if (why == EEXIST && pseq_temp_state(w->write_path, 0) == PSEQ_TEMP_LIVE)
            return fail(w, PSEQ_ERR_EXISTS, "%s is being written by a running process (it holds the file's lock)",
                        w->write_path);
        errno = why;
        if (errno == EEXIST)
            return fail(w, PSEQ_ERR_EXISTS,
                        "%s exists: an interrupted write? recover it with 'pseq recover' or remove it",
                        w->write_path);
        return fail(w, PSEQ_ERR_IO, "%s: %s", w->write_path, strerror(errno));
    }
    if (!in_place) {
        /* Locked, so that a later run knows a .partial nobody holds is stale;
         * on a second descriptor, so that the lock outlasts close() until the
         * rename. */
        w->lock_fd = fcntl(w->fd, F_DUPFD_CLOEXEC, 0);
        if (w->lock_fd >= 0)
            pseq_temp_lock(w->lock_fd);
    }

    /* File header (§2). */
    uint8_t h[FILE_HEADER_SIZE] = { 0 };
    memcpy(h + FH_MAGIC, FILE_MAGIC, 8);
    wr16(h + FH_MAJOR, PSEQ_FORMAT_MAJOR);
    wr16(h + FH_MINOR, PSEQ_FORMAT_MINOR);
    wr32(h + FH_HEADER_SIZE, FILE_HEADER_SIZE);
    struct timeval tv;
    gettimeofday(&tv, NULL);
    int64_t now_us = (int64_t)tv.tv_sec * 1000000 + tv.tv_usec;
    /* A file id tells files apart (and ties the footer to its header);
     * it needs to be unique, not secret. */
    uint64_t id0 = XXH3_64bits_withSeed(&now_us, sizeof now_us, (uint64_t)getpid());
    uint64_t id1 = XXH3_64bits_withSeed(path, n, id0 ^ (uint64_t)(uintptr_t)w);
    wr64(h + FH_FILE_ID, id0);
    wr64(h + FH_FILE_ID + 8, id1);
    wri64(h + FH_CREATED_US, now_us);
    wr64(h + FH_HASH, hash64(h, FH_HASH));
    memcpy(w->header_hash, h + FH_HASH, 8);
    return emit(w, h, sizeof h);
}

static pseq_result_t check_usable(pseq_writer_t *w)
{
    if (!w)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (w->finished)
        return fail(w, PSEQ_ERR_STATE, "%s is finished", w->path);
    if (w->failed)
        return fail(w, PSEQ_ERR_STATE, "%s: an earlier write failed; the writer is unusable",
                    w->write_path);
    return PSEQ_OK;
}

static pseq_result_t index_push(pseq_writer_t *w, const pseq_record_info_t *info)
{
    if (w->index_len == w->index_cap) {
        size_t cap = w->index_cap ? w->index_cap * 2 : 256;
        pseq_record_info_t *grown = ctx_alloc(&w->ctx, cap * sizeof *grown);
        if (!grown)
            return fail(w, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for the index of %s", w->path);
        if (w->index_len)
            memcpy(grown, w->index, w->index_len * sizeof *grown);
        ctx_free(&w->ctx, w->index);
        w->index = grown;
        w->index_cap = cap;
    }
    w->index[w->index_len++] = *info;
    return PSEQ_OK;
}

/* What every new record needs: a usable writer, no record open, a kind,
 * and room in the index. */
static pseq_result_t check_record_start(pseq_writer_t *w, const pseq_record_header_t *h)
{
    pseq_result_t rc = check_usable(w);
    if (rc)
        return rc;
    if (w->open)
        return fail(w, PSEQ_ERR_STATE, "a record is already open");
    if (!h || h->kind == 0)
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "record kind 0 is not allowed");
    if ((uint64_t)w->index_len >= w->ctx.max_records)
        return fail(w, PSEQ_ERR_LIMIT, "more than %llu records", (unsigned long long)w->ctx.max_records);
    return PSEQ_OK;
}

pseq_result_t pseq_writer_begin(pseq_writer_t *w, const pseq_record_header_t *h)
{
    pseq_result_t rc = check_record_start(w, h);
    if (rc)
        return rc;
    int codec = h->codec < 0 ? w->opt.codec : h->codec;
    if (codec != PSEQ_CODEC_NONE && codec != PSEQ_CODEC_ZSTD)
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "unknown codec %d", codec);

    w->rec = record_header_start(h, codec);
    w->rec_offset = position(w);
    w->rec_zstd = codec == PSEQ_CODEC_ZSTD;
    hash_reset(w->hash);
    if (w->rec_zstd) {
        if (!w->zstd) {
            ZSTD_customMem mem = { zstd_alloc, zstd_free, &w->ctx };
            w->zstd = ZSTD_createCCtx_advanced(mem);
        }
        /* append_small may have made the encoder without the streaming buffer. */
        if (w->zstd && !w->zout) {
            w->zout_size = ZSTD_CStreamOutSize();
            w->zout = ctx_alloc(&w->ctx, w->zout_size);
        }
        if (!w->zstd || !w->zout)
            return fail(w, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for a zstd encoder");
        ZSTD_CCtx_reset(w->zstd, ZSTD_reset_session_and_parameters);
        int level = h->zstd_level ? h->zstd_level : w->opt.zstd_level;
        size_t e = ZSTD_CCtx_setParameter(w->zstd, ZSTD_c_compressionLevel, level);
        if (!ZSTD_isError(e) && w->opt.zstd_workers > 0)
            e = ZSTD_CCtx_setParameter(w->zstd, ZSTD_c_nbWorkers, w->opt.zstd_workers);
        if (ZSTD_isError(e))
            return fail(w, PSEQ_ERR_COMPRESS, "zstd: %s", ZSTD_getErrorName(e));
    }
    /* Reserve the header; it is filled in at end, when sizes and hash are known. */
    static const uint8_t blank[RECORD_HEADER_SIZE];
    rc = emit(w, blank, sizeof blank);
    if (rc)
        return rc;
    w->open = 1;
    return PSEQ_OK;
}

static pseq_result_t put_stored(pseq_writer_t *w, const void *data, size_t n)
{
    hash_update(w->hash, data, n);
    w->rec.stored_size += n;
    return emit(w, data, n);
}

static pseq_result_t compress_step(pseq_writer_t *w, const void *data, size_t n, ZSTD_EndDirective mode)
{
    ZSTD_inBuffer in = { data, n, 0 };
    for (;;) {
        ZSTD_outBuffer out = { w->zout, w->zout_size, 0 };
        size_t left = ZSTD_compressStream2(w->zstd, &out, &in, mode);
        if (ZSTD_isError(left)) {
            w->failed = 1;
            return fail(w, PSEQ_ERR_COMPRESS, "zstd: %s", ZSTD_getErrorName(left));
        }
        if (out.pos) {
            pseq_result_t rc = put_stored(w, w->zout, out.pos);
            if (rc)
                return rc;
        }
        if (mode == ZSTD_e_end ? left == 0 : in.pos == in.size)
            return PSEQ_OK;
    }
}

pseq_result_t pseq_writer_put(pseq_writer_t *w, const void *data, size_t n)
{
    pseq_result_t rc = check_usable(w);
    if (rc)
        return rc;
    if (!w->open)
        return fail(w, PSEQ_ERR_STATE, "no record is open");
    if (n == 0)
        return PSEQ_OK;
    if (w->rec.raw_size + n > w->ctx.max_record_bytes)
        return fail(w, PSEQ_ERR_LIMIT, "record larger than the limit of %llu bytes",
                    (unsigned long long)w->ctx.max_record_bytes);
    w->rec.raw_size += n;
    if (!data) { /* zeros */
        static const uint8_t zeros[4096];
        while (n > 0) {
            size_t take = n < sizeof zeros ? n : sizeof zeros;
            rc = w->rec_zstd ? compress_step(w, zeros, take, ZSTD_e_continue) : put_stored(w, zeros, take);
            if (rc)
                return rc;
            n -= take;
        }
        return PSEQ_OK;
    }
    if (w->rec_zstd)
        return compress_step(w, data, n, ZSTD_e_continue);
    return put_stored(w, data, n);
}

static pseq_result_t maybe_auto_flush(pseq_writer_t *w)
{
    if (w->opt.flush_every && ++w->since_flush >= w->opt.flush_every)
        return pseq_writer_flush(w);
    return PSEQ_OK;
}

pseq_result_t pseq_writer_end(pseq_writer_t *w)
{
    pseq_result_t rc = check_usable(w);
    if (rc)
        return rc;
    if (!w->open)
        return fail(w, PSEQ_ERR_STATE, "no record is open");
    if (w->rec_zstd && (rc = compress_step(w, NULL, 0, ZSTD_e_end)))
        return rc;
    size_t pad = (size_t)(pad64(w->rec.stored_size) - w->rec.stored_size);
    if (pad) {
        static const uint8_t zeros[ALIGN];
        hash_update(w->hash, zeros, pad);
        if ((rc = emit_zeros(w, pad)))
            return rc;
    }
    w->rec.payload_hash = hash_digest(w->hash);
    uint8_t hdr[RECORD_HEADER_SIZE];
    record_header_encode(&w->rec, hdr);
    if ((rc = patch(w, w->rec_offset, hdr, sizeof hdr)))
        return rc;
    w->open = 0;
    pseq_record_info_t info = {
        .offset = w->rec_offset, .kind = w->rec.kind, .flags = w->rec.flags, .codec = w->rec.codec,
        .camera = w->rec.camera, .frame = w->rec.frame, .time_us = w->rec.time_us,
        .stored_size = w->rec.stored_size, .raw_size = w->rec.raw_size,
        .payload_hash = w->rec.payload_hash,
    };
    if ((rc = index_push(w, &info)))
        return rc;
    return maybe_auto_flush(w);
}

#define SMALL_RECORD (256u << 10)

/* A small record is compressed in memory first and stored uncompressed when
 * zstd does not make it smaller (short text, noise), so nothing grows. */
static pseq_result_t append_small(pseq_writer_t *w, const pseq_record_header_t *h, const pseq_span_t *parts,
                                  size_t part_count, size_t total)
{
    size_t bound = ZSTD_compressBound(total);
    uint8_t *raw = ctx_alloc(&w->ctx, total + bound + 2 * ALIGN);
    if (!raw)
        return fail(w, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for a record of %zu bytes", total);
    uint8_t *packed = raw + pad64(total) + ALIGN;
    size_t at = 0;
    for (size_t i = 0; i < part_count; i++) {
        if (parts[i].data)
            memcpy(raw + at, parts[i].data, parts[i].size);
        else
            memset(raw + at, 0, parts[i].size);
        at += parts[i].size;
    }
    pseq_result_t rc = PSEQ_OK;
    if (!w->zstd) {
        ZSTD_customMem mem = { zstd_alloc, zstd_free, &w->ctx };
        w->zstd = ZSTD_createCCtx_advanced(mem);
        if (!w->zstd)
            rc = fail(w, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for a zstd encoder");
    }
    size_t packed_size = 0;
    if (!rc) {
        ZSTD_CCtx_reset(w->zstd, ZSTD_reset_session_and_parameters);
        ZSTD_CCtx_setParameter(w->zstd, ZSTD_c_compressionLevel, h->zstd_level ? h->zstd_level : w->opt.zstd_level);
        packed_size = ZSTD_compress2(w->zstd, packed, bound, raw, total);
        if (ZSTD_isError(packed_size))
            rc = fail(w, PSEQ_ERR_COMPRESS, "zstd: %s", ZSTD_getErrorName(packed_size));
    }
    if (!rc) {
        int keep_packed = packed_size < total;
        const uint8_t *stored = keep_packed ? packed : raw;
        size_t stored_size = keep_packed ? packed_size : total;
        memset((uint8_t *)stored + stored_size, 0, (size_t)(pad64(stored_size) - stored_size));
        record_header_t rh = {
            .kind = h->kind, .flags = h->flags, .codec = keep_packed ? PSEQ_CODEC_ZSTD : PSEQ_CODEC_NONE,
            .camera = h->camera, .frame = h->frame, .time_us = h->time_us, .stored_size = stored_size,
            .raw_size = total, .payload_hash = payload_hash(stored, stored_size),
        };
        rc = writer_append_stored(w, &rh, stored);
    }
    ctx_free(&w->ctx, raw);
    return rc;
}

pseq_result_t pseq_writer_append(pseq_writer_t *w, const pseq_record_header_t *h,
                                 const pseq_span_t *parts, size_t part_count)
{
    pseq_result_t rc = check_usable(w);
    if (rc)
        return rc;
    if (!h || (!parts && part_count))
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "no record header or parts");
    uint64_t total = 0;
    for (size_t i = 0; i < part_count; i++)
        total += parts[i].size;
    int codec = h->codec < 0 ? w->opt.codec : h->codec;
    if (codec == PSEQ_CODEC_ZSTD && total <= SMALL_RECORD && !w->open && h->kind != 0)
        return append_small(w, h, parts, part_count, (size_t)total);
    if ((rc = pseq_writer_begin(w, h)))
        return rc;
    if (w->rec_zstd)
        ZSTD_CCtx_setPledgedSrcSize(w->zstd, total); /* lets zstd size its window and record the size */
    for (size_t i = 0; i < part_count; i++)
        if ((rc = pseq_writer_put(w, parts[i].data, parts[i].size)))
            return rc;
    return pseq_writer_end(w);
}

void writer_pledge(pseq_writer_t *w, uint64_t total)
{
    if (w && w->open && w->rec_zstd && w->rec.raw_size == 0)
        ZSTD_CCtx_setPledgedSrcSize(w->zstd, total);
}

uint64_t writer_open_size(const pseq_writer_t *w)
{
    return w && w->open ? w->rec.raw_size : 0;
}

/* Append a record whose stored bytes are already encoded (copy, recover). */
pseq_result_t writer_append_stored(pseq_writer_t *w, const record_header_t *h, const uint8_t *stored)
{
    return writer_append_stored_pieces(w, h, stored, 0, NULL, NULL);
}

pseq_result_t writer_append_stored_pieces(pseq_writer_t *w, const record_header_t *h, const uint8_t *stored,
                                          size_t piece, void (*done)(void *user, const uint8_t *p, size_t n),
                                          void *user)
{
    pseq_result_t rc = check_usable(w);
    if (rc)
        return rc;
    if (w->open)
        return fail(w, PSEQ_ERR_STATE, "a record is open");
    if ((uint64_t)w->index_len >= w->ctx.max_records)
        return fail(w, PSEQ_ERR_LIMIT, "more than %llu records", (unsigned long long)w->ctx.max_records);
    uint8_t hdr[RECORD_HEADER_SIZE];
    record_header_encode(h, hdr);
    pseq_record_info_t info = {
        .offset = position(w), .kind = h->kind, .flags = h->flags, .codec = h->codec,
        .camera = h->camera, .frame = h->frame, .time_us = h->time_us,
        .stored_size = h->stored_size, .raw_size = h->raw_size, .payload_hash = h->payload_hash,
    };
    if ((rc = emit(w, hdr, sizeof hdr)))
        return rc;
    size_t total = (size_t)pad64(h->stored_size);
    if (!piece)
        piece = total ? total : 1;
    for (size_t at = 0; at < total; at += piece) {
        size_t n = total - at < piece ? total - at : piece;
        if ((rc = emit(w, stored + at, n)))
            return rc;
        if (done)
            done(user, stored + at, n);
    }
    if ((rc = index_push(w, &info)))
        return rc;
    return maybe_auto_flush(w);
}

/* ---- Reserved records (pseq.h) ---- */

pseq_result_t pseq_writer_reserve(pseq_writer_t *w, const pseq_record_header_t *h, uint64_t size)
{
    pseq_result_t rc = check_record_start(w, h);
    if (rc)
        return rc;
    if (w->reserved)
        return fail(w, PSEQ_ERR_STATE, "a record is already reserved");
    if (size > w->ctx.max_record_bytes)
        return fail(w, PSEQ_ERR_LIMIT, "record larger than the limit of %llu bytes",
                    (unsigned long long)w->ctx.max_record_bytes);
    if (!w->res_hash && !(w->res_hash = hash_new()))
        return fail(w, PSEQ_ERR_OUT_OF_MEMORY, "out of memory for a hash state");
    memset(&w->res, 0, sizeof w->res);
    w->res.kind = h->kind;
    w->res.flags = h->flags;
    w->res.codec = PSEQ_CODEC_NONE;
    w->res.camera = h->camera;
    w->res.frame = h->frame;
    w->res.time_us = h->time_us;
    w->res.raw_size = size;
    w->res_offset = position(w);
    /* The header goes out blank now; the payload's place is skipped (a hole
     * until filled) so that later records follow it. */
    static const uint8_t blank[RECORD_HEADER_SIZE];
    if ((rc = emit(w, blank, sizeof blank)) || (rc = drain(w)))
        return rc;
    uint64_t room = pad64(size);
    if (lseek(w->fd, (off_t)room, SEEK_CUR) < 0) {
        w->failed = 1;
        return fail(w, PSEQ_ERR_IO, "%s: seek: %s", w->write_path, strerror(errno));
    }
    w->flushed += room;
    pseq_record_info_t info = {
        .offset = w->res_offset, .kind = w->res.kind, .flags = w->res.flags, .codec = PSEQ_CODEC_NONE,
        .camera = w->res.camera, .frame = w->res.frame, .time_us = w->res.time_us,
        .stored_size = size, .raw_size = size,
    };
    w->res_index = w->index_len;
    if ((rc = index_push(w, &info)))
        return rc;
    hash_reset(w->res_hash);
    w->reserved = 1;
    return PSEQ_OK;
}

pseq_result_t pseq_writer_fill(pseq_writer_t *w, const void *data, size_t n)
{
    pseq_result_t rc = check_usable(w);
    if (rc)
        return rc;
    if (!w->reserved)
        return fail(w, PSEQ_ERR_STATE, "no record is reserved");
    if (n > w->res.raw_size - w->res.stored_size)
        return fail(w, PSEQ_ERR_STATE, "%zu bytes more than the %llu reserved", n,
                    (unsigned long long)w->res.raw_size);
    if (!data) { /* zeros */
        static const uint8_t zeros[4096];
        for (size_t take; n > 0; n -= take) {
            take = n < sizeof zeros ? n : sizeof zeros;
            if ((rc = pseq_writer_fill(w, zeros, take)))
                return rc;
        }
        return PSEQ_OK;
    }
    if (n == 0)
        return PSEQ_OK;
    if ((rc = write_at(w, w->res_offset + RECORD_HEADER_SIZE + w->res.stored_size, data, n)))
        return rc;
    hash_update(w->res_hash, data, n);
    w->res.stored_size += n;
    return PSEQ_OK;
}

pseq_result_t pseq_writer_fill_end(pseq_writer_t *w)
{
    pseq_result_t rc = check_usable(w);
    if (rc)
        return rc;
    if (!w->reserved)
        return fail(w, PSEQ_ERR_STATE, "no record is reserved");
    if (w->res.stored_size != w->res.raw_size)
        return fail(w, PSEQ_ERR_STATE, "reserved record filled with %llu of its %llu bytes",
                    (unsigned long long)w->res.stored_size, (unsigned long long)w->res.raw_size);
    static const uint8_t zeros[ALIGN];
    size_t pad = (size_t)(pad64(w->res.stored_size) - w->res.stored_size);
    hash_update(w->res_hash, zeros, pad);
    if ((rc = write_at(w, w->res_offset + RECORD_HEADER_SIZE + w->res.stored_size, zeros, pad)))
        return rc;
    w->res.payload_hash = hash_digest(w->res_hash);
    uint8_t hdr[RECORD_HEADER_SIZE];
    record_header_encode(&w->res, hdr);
    if ((rc = write_at(w, w->res_offset, hdr, sizeof hdr)))
        return rc;
    w->index[w->res_index].payload_hash = w->res.payload_hash;
    w->reserved = 0;
    return PSEQ_OK;
}

pseq_result_t pseq_writer_flush(pseq_writer_t *w)
{
    pseq_result_t rc = check_usable(w);
    if (rc)
        return rc;
    if (w->open)
        return fail(w, PSEQ_ERR_STATE, "flush while a record is open");
    w->since_flush = 0;
    if ((rc = drain(w)))
        return rc;
    if (w->opt.sync == PSEQ_SYNC_EVERY_FLUSH && fdatasync(w->fd) != 0) {
        w->failed = 1;
        return fail(w, PSEQ_ERR_IO, "%s: fdatasync: %s", w->write_path, strerror(errno));
    }
    return PSEQ_OK;
}

pseq_result_t pseq_writer_set_codec(pseq_writer_t *w, int codec, int zstd_level)
{
    pseq_result_t rc = check_usable(w);
    if (rc)
        return rc;
    if (codec != PSEQ_CODEC_NONE && codec != PSEQ_CODEC_ZSTD)
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "unknown codec %d", codec);
    if (zstd_level && (zstd_level < ZSTD_minCLevel() || zstd_level > ZSTD_maxCLevel()))
        return fail(w, PSEQ_ERR_INVALID_ARGUMENT, "zstd level %d outside %d..%d", zstd_level, ZSTD_minCLevel(),
                    ZSTD_maxCLevel());
    w->opt.codec = (uint8_t)codec;
    if (zstd_level)
        w->opt.zstd_level = zstd_level;
    return PSEQ_OK;
}

uint64_t pseq_writer_count(const pseq_writer_t *w)
{
    return w ? w->index_len : 0;
}

uint64_t pseq_writer_bytes(const pseq_writer_t *w)
{
    return w ? position(w) : 0;
}

const pseq_context_t *writer_context(const pseq_writer_t *w)
{
    return &w->ctx;
}

struct ZSTD_CCtx_s *writer_cctx_new(const pseq_context_t *ctx)
{
    ZSTD_customMem mem = { zstd_alloc, zstd_free, (void *)ctx };
    return ZSTD_createCCtx_advanced(mem);
}

void writer_default_codec(const pseq_writer_t *w, int *codec, int *zstd_level)
{
    *codec = w->opt.codec;
    *zstd_level = w->opt.zstd_level;
}

const char *pseq_writer_message(const pseq_writer_t *w)
{
    return w ? w->message : "";
}

static pseq_result_t write_index_and_footer(pseq_writer_t *w)
{
    pseq_record_header_t h = PSEQ_RECORD_HEADER(PSEQ_KIND_INDEX);
    h.codec = w->index_len > 64 ? PSEQ_CODEC_ZSTD : PSEQ_CODEC_NONE;
    pseq_result_t rc = pseq_writer_begin(w, &h);
    if (rc)
        return rc;
    if (w->rec_zstd)
        ZSTD_CCtx_setPledgedSrcSize(w->zstd, (uint64_t)w->index_len * INDEX_ENTRY_SIZE);
    uint8_t chunk[INDEX_ENTRY_SIZE * 64];
    size_t used = 0;
    size_t count = w->index_len;
    for (size_t i = 0; i < count; i++) {
        index_entry_encode(&w->index[i], chunk + used);
        used += INDEX_ENTRY_SIZE;
        if (used == sizeof chunk || i + 1 == count) {
            if ((rc = pseq_writer_put(w, chunk, used)))
                return rc;
            used = 0;
        }
    }
    uint64_t index_offset = w->rec_offset;
    /* end pushes the index onto the index; take it off again */
    if ((rc = pseq_writer_end(w)))
        return rc;
    w->index_len--;

    uint8_t f[FOOTER_SIZE] = { 0 };
    wr64(f + FT_INDEX_OFFSET, index_offset);
    wr64(f + FT_RECORD_COUNT, count);
    wr64(f + FT_FILE_SIZE, position(w) + FOOTER_SIZE);
    memcpy(f + FT_HEADER_HASH, w->header_hash, 8);
    wr64(f + FT_HASH, hash64(f, FT_HASH));
    memcpy(f + FT_MAGIC, FOOTER_MAGIC, 8);
    if ((rc = emit(w, f, sizeof f)) || (rc = drain(w)))
        return rc;
    /* Sparse writes may end on a hole: make the length real. */
    if ((w->opt.flags & PSEQ_WRITE_SPARSE) && ftruncate(w->fd, (off_t)w->flushed) != 0)
        return fail(w, PSEQ_ERR_IO, "%s: ftruncate: %s", w->write_path, strerror(errno));
    return PSEQ_OK;
}

pseq_result_t pseq_writer_finish(pseq_writer_t *w)
{
    pseq_result_t rc = check_usable(w);
    if (rc)
        return rc;
    if (w->finished)
        return fail(w, PSEQ_ERR_STATE, "%s is already finished", w->path);
    if (w->open)
        return fail(w, PSEQ_ERR_STATE, "finish while a record is open");
    if (w->reserved)
        return fail(w, PSEQ_ERR_STATE, "finish while a reserved record is not filled");
    rc = write_index_and_footer(w);
    if (!rc && w->opt.sync != PSEQ_SYNC_NEVER && fsync(w->fd) != 0)
        rc = fail(w, PSEQ_ERR_IO, "%s: fsync: %s", w->write_path, strerror(errno));
    if (close(w->fd) != 0 && !rc)
        rc = fail(w, PSEQ_ERR_IO, "%s: close: %s", w->write_path, strerror(errno));
    w->fd = -1;
    int in_place = (w->opt.flags & PSEQ_WRITE_IN_PLACE) != 0;
    if (!rc && !in_place) {
        struct stat st;
        if (!(w->opt.flags & PSEQ_WRITE_OVERWRITE) && stat(w->path, &st) == 0)
            rc = fail(w, PSEQ_ERR_EXISTS, "%s appeared while writing; not replacing it", w->path);
        else if (rename(w->write_path, w->path) != 0)
            rc = fail(w, PSEQ_ERR_IO, "rename %s to %s: %s", w->write_path, w->path, strerror(errno));
        else if (w->opt.sync != PSEQ_SYNC_NEVER)
            pseq_output_sync_folder(w->path);
    }
    if (rc && !in_place)
        unlink(w->write_path);
    release_temporary(w);
    w->failed = rc != PSEQ_OK;
    w->finished = 1;
    return rc;
}

void pseq_writer_close(pseq_writer_t **pw)
{
    if (!pw || !*pw)
        return;
    pseq_writer_t *w = *pw;
    *pw = NULL;
    if (w->fd >= 0) { /* never finished: discard */
        close(w->fd);
        w->fd = -1;
        if (!(w->opt.flags & PSEQ_WRITE_IN_PLACE))
            unlink(w->write_path);
    }
    writer_free(w); /* after the unlink: releases the lock and the registration */
}
