/* raw_stream.h — the byte stream a camera host emits (spec/raw-stream.md):
 * per camera per frame a 64-byte header, then the mantissa plane and the
 * packed exponent plane. An encoder (the simulator's --stream, tests) and an
 * incremental decoder (the recorder) whose memory is bounded by its limits,
 * which resynchronises after garbage and reports damaged and truncated frames.
 *
 * Frames are the container's pseq_raw_frame_t (pseq_records.h), plus the
 * camera's colour band, so a decoded frame is appended as it is. */
#ifndef PSEQ_RAW_STREAM_H
#define PSEQ_RAW_STREAM_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"
#include "pseq_records.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PSEQ_RAW_HEADER_SIZE 64
#define PSEQ_RAW_STREAM_VERSION 1

/* Bytes of one frame on the wire: header and both planes. */
size_t pseq_raw_stream_frame_bytes(uint32_t width, uint32_t height, uint32_t exponent_bits);

/* Encode the header of `f` (band: PSEQ_BAND_*), hashing its planes.
 * PSEQ_ERR_INVALID_ARGUMENT for a frame the format cannot carry. */
pseq_result_t pseq_raw_stream_encode_header(const pseq_raw_frame_t *f, uint32_t band,
                                            uint8_t header[PSEQ_RAW_HEADER_SIZE]);

/* Encode a whole frame into `out` (caller allocates
 * pseq_raw_stream_frame_bytes). PSEQ_ERR_BUFFER_TOO_SMALL if it does not fit. */
pseq_result_t pseq_raw_stream_encode(const pseq_raw_frame_t *f, uint32_t band, void *out, size_t capacity);

/* Write a whole frame to a file descriptor (file, pipe or socket), retrying
 * short writes and EINTR. PSEQ_ERR_IO with errno set on failure (EPIPE when
 * the reader went away). */
pseq_result_t pseq_raw_stream_write(int fd, const pseq_raw_frame_t *f, uint32_t band);

/* ---- Decoder ---- */
typedef struct pseq_raw_decoder pseq_raw_decoder_t;

/* Largest frame accepted; larger ones are reported (PSEQ_RAW_BAD_FRAME) and
 * skipped without being buffered. The decoder never holds more than about
 * one largest frame. 0 takes the default, 8192. */
typedef struct pseq_raw_decoder_limits {
    uint32_t max_width, max_height;
} pseq_raw_decoder_limits_t;

/* NULL limits: the defaults. PSEQ_ERR_OUT_OF_MEMORY, else PSEQ_OK. */
pseq_result_t pseq_raw_decoder_open(pseq_raw_decoder_t **d, const pseq_raw_decoder_limits_t *limits);
/* Accepts NULL; sets *d to NULL. */
void pseq_raw_decoder_close(pseq_raw_decoder_t **d);

/* Where the next input bytes go: `*room` (> 0) bytes at `*space`, valid until
 * the next call on the decoder. Read into it, then commit what was read.
 * PSEQ_ERR_OUT_OF_MEMORY if the buffer could not grow. */
pseq_result_t pseq_raw_decoder_space(pseq_raw_decoder_t *d, uint8_t **space, size_t *room);
void pseq_raw_decoder_commit(pseq_raw_decoder_t *d, size_t n);
/* The input has ended: next then reports what is left (truncated frame,
 * trailing garbage) and finally PSEQ_RAW_END. */
void pseq_raw_decoder_end(pseq_raw_decoder_t *d);

enum {
    PSEQ_RAW_NEED_MORE = 0, /* no event until more input is committed */
    PSEQ_RAW_FRAME = 1,     /* a complete, intact frame */
    PSEQ_RAW_SKIPPED = 2,   /* `skipped` bytes that were no frame (garbage, lost sync) */
    PSEQ_RAW_BAD_FRAME = 3, /* a valid header whose frame cannot be used: `reason` */
    PSEQ_RAW_TRUNCATED = 4, /* the input ended inside this frame */
    PSEQ_RAW_END = 5        /* after pseq_raw_decoder_end: nothing is left */
};

typedef struct pseq_raw_event {
    int type;                /* PSEQ_RAW_* */
    uint64_t offset;         /* stream offset of the frame's header, or of the skipped bytes */
    uint64_t skipped;        /* SKIPPED: how many bytes */
    uint64_t received;       /* TRUNCATED: payload bytes received of payload_bytes */
    uint64_t payload_bytes;  /* FRAME, BAD_FRAME, TRUNCATED: the planes' size per the header */
    uint32_t band;           /* PSEQ_BAND_* from the header */
    const char *reason;      /* BAD_FRAME: static text ("payload checksum mismatch", ...) */
    pseq_raw_frame_t frame;  /* header fields for FRAME, BAD_FRAME, TRUNCATED; the planes only
                                for FRAME, borrowed until the next call on the decoder */
} pseq_raw_event_t;

/* The next event from the bytes committed so far. Returns the event type. */
int pseq_raw_decoder_next(pseq_raw_decoder_t *d, pseq_raw_event_t *ev);

/* Right after a PSEQ_RAW_FRAME event (before any other call on `d`): hand
 * the buffer that holds the frame to the caller, its planes where the event
 * says, and go on with `fresh` instead (malloc'd, `fresh_cap` bytes; NULL:
 * one is allocated); the bytes after the frame move into it (it grows if
 * need be). The caller owns *taken (*taken_cap bytes, 64 of them before the
 * mantissa: the frame's header) and frees it with free(), or gives it back
 * as a later `fresh`: the recorder compresses frames where they were read,
 * with no copy. PSEQ_ERR_STATE if the last event was no frame (`fresh` is
 * then the caller's still); PSEQ_ERR_OUT_OF_MEMORY (`fresh` freed, the
 * decoder unchanged). */
pseq_result_t pseq_raw_decoder_swap(pseq_raw_decoder_t *d, uint8_t *fresh, size_t fresh_cap, uint8_t **taken,
                                    size_t *taken_cap);

/* Stream bytes committed so far. */
uint64_t pseq_raw_decoder_offset(const pseq_raw_decoder_t *d);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_RAW_STREAM_H */
