/* raw_stream.c — encoder and incremental decoder of the raw camera stream
 * (spec/raw-stream.md; API in raw_stream.h). */
#include "raw_stream.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/uio.h>
#include <unistd.h>
/* Header-only use of xxhash: no link dependency beyond libpseq's. */
#define XXH_INLINE_ALL
#include <xxhash.h>

/* Header offsets (spec/raw-stream.md §2). */
enum {
    H_MAGIC = 0,
    H_VERSION = 4,
    H_HEADER_SIZE = 6,
    H_CAMERA = 8,
    H_BAND = 12,
    H_EXPONENT_BITS = 13,
    H_EXPOSURES = 14,
    H_FRAME = 16,
    H_TIME = 24,
    H_WIDTH = 32,
    H_HEIGHT = 36,
    H_ROW_TIME = 40,
    H_PAYLOAD_HASH = 48,
    H_HEADER_HASH = 56
};
static const uint8_t magic[4] = { 'P', 'S', 'R', 'F' };

#define DEFAULT_SIDE 8192u
#define MIN_BUFFER (64u << 10)
#define HEADER_READ 4096u /* bytes asked for while no frame is pending */

/* Little-endian fields; configure refuses big-endian hosts, so memcpy is the layout. */
static uint16_t rd16(const uint8_t *p) { uint16_t v; memcpy(&v, p, 2); return v; }
static uint32_t rd32(const uint8_t *p) { uint32_t v; memcpy(&v, p, 4); return v; }
static uint64_t rd64(const uint8_t *p) { uint64_t v; memcpy(&v, p, 8); return v; }
static void wr16(uint8_t *p, uint16_t v) { memcpy(p, &v, 2); }
static void wr32(uint8_t *p, uint32_t v) { memcpy(p, &v, 4); }
static void wr64(uint8_t *p, uint64_t v) { memcpy(p, &v, 8); }

static uint64_t plane_bytes(uint32_t width, uint32_t height, uint32_t bits)
{
    return (uint64_t)width * height + (uint64_t)pseq_exponent_stride(width, bits) * height;
}

size_t pseq_raw_stream_frame_bytes(uint32_t width, uint32_t height, uint32_t bits)
{
    return PSEQ_RAW_HEADER_SIZE + (size_t)plane_bytes(width, height, bits);
}

/* What the header can carry; shared by the encoder and the decoder. */
static int fields_ok(uint32_t width, uint32_t height, uint32_t bits, uint32_t exposures, uint32_t band)
{
    return width > 0 && height > 0 && (bits == 4 || bits == 8) && exposures > 0 && exposures <= (1u << bits) &&
           band <= PSEQ_BAND_BLUE;
}

/* XXH3-64 (seed 0, as pseq_hash64) of the two planes as one run of bytes. */
static uint64_t payload_hash(const uint8_t *mantissa, size_t m_len, const uint8_t *exponent, size_t e_len)
{
    if (mantissa + m_len == exponent)
        return pseq_hash64(mantissa, m_len + e_len);
    XXH3_state_t state;
    XXH3_64bits_reset(&state);
    XXH3_64bits_update(&state, mantissa, m_len);
    XXH3_64bits_update(&state, exponent, e_len);
    return XXH3_64bits_digest(&state);
}

pseq_result_t pseq_raw_stream_encode_header(const pseq_raw_frame_t *f, uint32_t band, uint8_t h[PSEQ_RAW_HEADER_SIZE])
{
    if (!f || !h || !f->mantissa || !f->exponent ||
        !fields_ok(f->width, f->height, f->exponent_bits, f->exposure_count, band) ||
        f->frame == PSEQ_NO_FRAME || !(f->row_time_us >= 0) || f->exposure_count > UINT16_MAX)
        return PSEQ_ERR_INVALID_ARGUMENT;
    size_t m_len = (size_t)f->width * f->height;
    size_t e_len = pseq_exponent_stride(f->width, f->exponent_bits) * f->height;
    uint64_t ph = payload_hash(f->mantissa, m_len, f->exponent, e_len);
    memset(h, 0, PSEQ_RAW_HEADER_SIZE);
    memcpy(h + H_MAGIC, magic, 4);
    wr16(h + H_VERSION, PSEQ_RAW_STREAM_VERSION);
    wr16(h + H_HEADER_SIZE, PSEQ_RAW_HEADER_SIZE);
    wr32(h + H_CAMERA, f->camera);
    h[H_BAND] = (uint8_t)band;
    h[H_EXPONENT_BITS] = (uint8_t)f->exponent_bits;
    wr16(h + H_EXPOSURES, (uint16_t)f->exposure_count);
    wr64(h + H_FRAME, (uint64_t)f->frame);
    wr64(h + H_TIME, (uint64_t)f->time_us);
    wr32(h + H_WIDTH, f->width);
    wr32(h + H_HEIGHT, f->height);
    memcpy(h + H_ROW_TIME, &f->row_time_us, 8);
    wr64(h + H_PAYLOAD_HASH, ph);
    wr64(h + H_HEADER_HASH, XXH3_64bits(h, H_HEADER_HASH));
    return PSEQ_OK;
}

pseq_result_t pseq_raw_stream_encode(const pseq_raw_frame_t *f, uint32_t band, void *out, size_t capacity)
{
    uint8_t h[PSEQ_RAW_HEADER_SIZE];
    pseq_result_t rc = pseq_raw_stream_encode_header(f, band, h);
    if (rc)
        return rc;
    size_t m_len = (size_t)f->width * f->height;
    size_t e_len = pseq_exponent_stride(f->width, f->exponent_bits) * f->height;
    if (!out || capacity < sizeof h + m_len + e_len)
        return PSEQ_ERR_BUFFER_TOO_SMALL;
    uint8_t *o = out;
    memcpy(o, h, sizeof h);
    memcpy(o + sizeof h, f->mantissa, m_len);
    memcpy(o + sizeof h + m_len, f->exponent, e_len);
    return PSEQ_OK;
}

pseq_result_t pseq_raw_stream_write(int fd, const pseq_raw_frame_t *f, uint32_t band)
{
    uint8_t h[PSEQ_RAW_HEADER_SIZE];
    pseq_result_t rc = pseq_raw_stream_encode_header(f, band, h);
    if (rc)
        return rc;
    struct iovec v[3] = {
        { h, sizeof h },
        { (void *)f->mantissa, (size_t)f->width * f->height },
        { (void *)f->exponent, pseq_exponent_stride(f->width, f->exponent_bits) * f->height },
    };
    int i = 0;
    while (i < 3) {
        ssize_t n = writev(fd, v + i, 3 - i);
        if (n < 0) {
            if (errno == EINTR)
                continue;
            return PSEQ_ERR_IO;
        }
        while (i < 3 && (size_t)n >= v[i].iov_len) {
            n -= (ssize_t)v[i].iov_len;
            i++;
        }
        if (i < 3) {
            v[i].iov_base = (uint8_t *)v[i].iov_base + n;
            v[i].iov_len -= (size_t)n;
        }
    }
    return PSEQ_OK;
}

/* ================================ Decoder ================================ */

struct pseq_raw_decoder {
    uint32_t max_width, max_height;
    size_t max_cap;        /* largest buffer: one largest frame */
    uint8_t *buf;
    size_t cap, start, end; /* bytes not yet consumed: buf[start, end) */
    uint64_t base;         /* stream offset of buf[0] */
    size_t release;        /* consumed at the next call: the frame just returned */
    size_t need;           /* buffer size the frame at start needs */
    uint64_t discard;      /* bytes of an over-limit frame still to drop unbuffered */
    uint64_t skip_count;   /* skipped bytes not yet reported */
    uint64_t skip_offset;  /* stream offset of the first of them */
    uint64_t owned_until;  /* bytes before this offset belong to a frame already reported */
    int eof;
};

pseq_result_t pseq_raw_decoder_open(pseq_raw_decoder_t **out, const pseq_raw_decoder_limits_t *limits)
{
    if (!out)
        return PSEQ_ERR_INVALID_ARGUMENT;
    *out = NULL;
    pseq_raw_decoder_t *d = calloc(1, sizeof *d);
    if (!d)
        return PSEQ_ERR_OUT_OF_MEMORY;
    d->max_width = limits && limits->max_width ? limits->max_width : DEFAULT_SIDE;
    d->max_height = limits && limits->max_height ? limits->max_height : DEFAULT_SIDE;
    uint64_t largest = PSEQ_RAW_HEADER_SIZE + plane_bytes(d->max_width, d->max_height, 8);
    if (largest > SIZE_MAX / 2) {
        free(d);
        return PSEQ_ERR_INVALID_ARGUMENT;
    }
    d->max_cap = largest > MIN_BUFFER ? (size_t)largest : MIN_BUFFER;
    d->cap = MIN_BUFFER < d->max_cap ? MIN_BUFFER : d->max_cap;
    d->buf = malloc(d->cap);
    if (!d->buf) {
        free(d);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    *out = d;
    return PSEQ_OK;
}

void pseq_raw_decoder_close(pseq_raw_decoder_t **d)
{
    if (!d || !*d)
        return;
    free((*d)->buf);
    free(*d);
    *d = NULL;
}

static void apply_release(pseq_raw_decoder_t *d)
{
    d->start += d->release;
    d->release = 0;
}

pseq_result_t pseq_raw_decoder_space(pseq_raw_decoder_t *d, uint8_t **space, size_t *room)
{
    if (!d || !space || !room)
        return PSEQ_ERR_INVALID_ARGUMENT;
    apply_release(d);
    size_t want = d->need > d->cap ? d->need : d->cap;
    if (d->start > 0 && (d->end == d->cap || d->start >= d->cap / 2 || want > d->cap)) {
        memmove(d->buf, d->buf + d->start, d->end - d->start);
        d->base += d->start;
        d->end -= d->start;
        d->start = 0;
    }
    if (d->end == d->cap && want == d->cap && d->cap < d->max_cap)
        want = d->cap * 2 < d->max_cap ? d->cap * 2 : d->max_cap;
    if (want > d->cap) {
        uint8_t *grown = realloc(d->buf, want);
        if (!grown)
            return PSEQ_ERR_OUT_OF_MEMORY;
        d->buf = grown;
        d->cap = want;
    }
    if (d->end == d->cap)
        return PSEQ_ERR_STATE; /* next() was not called until it needed more */
    *space = d->buf + d->end;
    *room = d->cap - d->end;
    /* While a frame is incomplete, ask for just its rest: the buffer then
     * empties with the frame and never needs compacting (no second copy). */
    size_t avail = d->end - d->start;
    if (d->need > avail && d->need - avail < *room)
        *room = d->need - avail;
    /* Before a header is known, read little: what is read past a frame's end
     * is copied again when the buffer is compacted. */
    else if (d->need <= avail && *room > HEADER_READ)
        *room = HEADER_READ;
    return PSEQ_OK;
}

void pseq_raw_decoder_commit(pseq_raw_decoder_t *d, size_t n)
{
    if (d && n <= d->cap - d->end)
        d->end += n;
}

void pseq_raw_decoder_end(pseq_raw_decoder_t *d)
{
    if (d)
        d->eof = 1;
}

uint64_t pseq_raw_decoder_offset(const pseq_raw_decoder_t *d)
{
    return d ? d->base + d->end : 0;
}

pseq_result_t pseq_raw_decoder_swap(pseq_raw_decoder_t *d, uint8_t *fresh, size_t fresh_cap, uint8_t **taken,
                                    size_t *taken_cap)
{
    if (!d || !taken || !taken_cap || (!fresh && fresh_cap))
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (d->release == 0) /* the frame just returned is release bytes at start */
        return PSEQ_ERR_STATE;
    size_t after = d->start + d->release, rest = d->end - after;
    /* Keep the decoder's capacity: it has grown to hold the stream's frames. */
    size_t want = d->cap > rest ? d->cap : rest;
    if (!fresh || fresh_cap < want) {
        uint8_t *grown = realloc(fresh, want);
        if (!grown) {
            free(fresh);
            return PSEQ_ERR_OUT_OF_MEMORY;
        }
        fresh = grown;
        fresh_cap = want;
    }
    memcpy(fresh, d->buf + after, rest);
    *taken = d->buf;
    *taken_cap = d->cap;
    d->buf = fresh;
    d->cap = fresh_cap;
    d->base += after;
    d->start = d->release = 0;
    d->end = rest;
    return PSEQ_OK;
}

/* Drop n bytes at start as skipped, except those owned by a reported frame. */
static void skip(pseq_raw_decoder_t *d, size_t n)
{
    uint64_t from = d->base + d->start, to = from + n;
    if (to > d->owned_until) {
        uint64_t first = from > d->owned_until ? from : d->owned_until;
        if (d->skip_count == 0)
            d->skip_offset = first;
        d->skip_count += to - first;
    }
    d->start += n;
}

static int report_skip(pseq_raw_decoder_t *d, pseq_raw_event_t *ev)
{
    ev->type = PSEQ_RAW_SKIPPED;
    ev->offset = d->skip_offset;
    ev->skipped = d->skip_count;
    d->skip_count = 0;
    return ev->type;
}

enum { HEADER_INVALID, HEADER_OK, HEADER_TOO_LARGE, HEADER_VERSION };

/* Check the 64 bytes at p and fill the event's header fields. */
static int read_header(const pseq_raw_decoder_t *d, const uint8_t *p, pseq_raw_event_t *ev)
{
    if (memcmp(p, magic, 4) != 0 || rd16(p + H_HEADER_SIZE) != PSEQ_RAW_HEADER_SIZE ||
        rd64(p + H_HEADER_HASH) != XXH3_64bits(p, H_HEADER_HASH))
        return HEADER_INVALID;
    if (rd16(p + H_VERSION) != PSEQ_RAW_STREAM_VERSION)
        return HEADER_VERSION;
    pseq_raw_frame_t *f = &ev->frame;
    f->camera = rd32(p + H_CAMERA);
    f->exponent_bits = p[H_EXPONENT_BITS];
    f->exposure_count = rd16(p + H_EXPOSURES);
    f->frame = (int64_t)rd64(p + H_FRAME);
    f->time_us = (int64_t)rd64(p + H_TIME);
    f->width = rd32(p + H_WIDTH);
    f->height = rd32(p + H_HEIGHT);
    memcpy(&f->row_time_us, p + H_ROW_TIME, 8);
    ev->band = p[H_BAND];
    if (!fields_ok(f->width, f->height, f->exponent_bits, f->exposure_count, ev->band) ||
        f->frame == PSEQ_NO_FRAME || !(f->row_time_us >= 0))
        return HEADER_INVALID; /* hashed but meaningless: a broken sender, treated as garbage */
    if (f->width > d->max_width || f->height > d->max_height)
        return HEADER_TOO_LARGE;
    ev->payload_bytes = plane_bytes(f->width, f->height, f->exponent_bits);
    return HEADER_OK;
}

int pseq_raw_decoder_next(pseq_raw_decoder_t *d, pseq_raw_event_t *ev)
{
    memset(ev, 0, sizeof *ev);
    if (!d)
        return ev->type = PSEQ_RAW_END;
    apply_release(d);
    d->need = 0;
    for (;;) {
        size_t avail = d->end - d->start;
        if (d->discard) {
            size_t take = d->discard < avail ? (size_t)d->discard : avail;
            d->start += take;
            d->discard -= take;
            if (d->discard) {
                if (!d->eof)
                    return ev->type = PSEQ_RAW_NEED_MORE;
                d->discard = 0; /* ended inside a frame already reported as too large */
            }
            continue;
        }
        const uint8_t *p = d->buf + d->start;
        const uint8_t *m = avail >= 4 ? memmem(p, avail, magic, 4) : NULL;
        if (!m) {
            /* Keep a tail that could be the start of a magic. */
            size_t keep = d->eof ? 0 : (avail < 3 ? avail : 3);
            skip(d, avail - keep);
            if (!d->eof)
                return ev->type = PSEQ_RAW_NEED_MORE;
            if (d->skip_count)
                return report_skip(d, ev);
            return ev->type = PSEQ_RAW_END;
        }
        skip(d, (size_t)(m - p));
        avail = d->end - d->start;
        p = d->buf + d->start;
        if (avail < PSEQ_RAW_HEADER_SIZE) {
            if (!d->eof)
                return ev->type = PSEQ_RAW_NEED_MORE;
            skip(d, avail);
            continue;
        }
        pseq_raw_event_t h;
        memset(&h, 0, sizeof h);
        int kind = read_header(d, p, &h);
        if (kind == HEADER_INVALID) {
            skip(d, 1);
            continue;
        }
        /* Garbage before this header is reported first; the header stays for the next call. */
        if (d->skip_count)
            return report_skip(d, ev);
        *ev = h;
        ev->offset = d->base + d->start;
        if (kind == HEADER_VERSION) {
            ev->type = PSEQ_RAW_BAD_FRAME;
            ev->reason = "unsupported stream version";
            d->owned_until = ev->offset + PSEQ_RAW_HEADER_SIZE;
            d->start += PSEQ_RAW_HEADER_SIZE;
            return ev->type;
        }
        if (kind == HEADER_TOO_LARGE) {
            ev->type = PSEQ_RAW_BAD_FRAME;
            ev->reason = "frame larger than the decoder's limits";
            ev->payload_bytes = plane_bytes(ev->frame.width, ev->frame.height, ev->frame.exponent_bits);
            d->start += PSEQ_RAW_HEADER_SIZE;
            d->discard = ev->payload_bytes;
            d->owned_until = ev->offset + PSEQ_RAW_HEADER_SIZE + ev->payload_bytes;
            return ev->type;
        }
        size_t total = PSEQ_RAW_HEADER_SIZE + (size_t)ev->payload_bytes;
        if (avail < total) {
            if (!d->eof) {
                d->need = total;
                ev->type = PSEQ_RAW_NEED_MORE;
                return ev->type;
            }
            /* The input ended inside this frame. Later bytes are scanned again:
             * a frame cut short may be followed by whole ones. */
            ev->type = PSEQ_RAW_TRUNCATED;
            ev->received = avail - PSEQ_RAW_HEADER_SIZE;
            d->owned_until = d->base + d->end;
            d->start += 4;
            return ev->type;
        }
        pseq_raw_frame_t *f = &ev->frame;
        const uint8_t *payload = p + PSEQ_RAW_HEADER_SIZE;
        if (pseq_hash64(payload, (size_t)ev->payload_bytes) != rd64(p + H_PAYLOAD_HASH)) {
            /* Cut short or corrupt: the rest of its extent is scanned for the next sync. */
            ev->type = PSEQ_RAW_BAD_FRAME;
            ev->reason = "payload checksum mismatch (frame cut short or corrupt)";
            d->owned_until = ev->offset + total;
            d->start += 4;
            return ev->type;
        }
        f->mantissa = payload;
        f->exponent = payload + (size_t)f->width * f->height;
        d->release = total;
        d->owned_until = ev->offset + total;
        return ev->type = PSEQ_RAW_FRAME;
    }
}
