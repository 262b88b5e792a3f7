/* fuzz-raw-stream.c — the raw stream decoder (capture/raw_stream.c) on
 * arbitrary bytes, fed in chunks whose sizes come from the input: it must
 * never crash, never account for more bytes than it was given, deliver only
 * frames whose payload checksum holds, and stay within its memory limit. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "capture/raw_stream.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define SIDE 64u

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    /* The first byte picks the chunk size: 1..256 bytes, or all at once. */
    size_t chunk = data[0] == 255 ? size : (size_t)data[0] + 1;
    data++;
    size--;
    pseq_raw_decoder_limits_t lim = { SIDE, SIDE };
    pseq_raw_decoder_t *d;
    if (pseq_raw_decoder_open(&d, &lim) != PSEQ_OK)
        return 0;
    size_t pos = 0;
    uint64_t frame_bytes = 0, skipped = 0;
    for (;;) {
        pseq_raw_event_t ev;
        int t = pseq_raw_decoder_next(d, &ev);
        if (t == PSEQ_RAW_END)
            break;
        if (t == PSEQ_RAW_NEED_MORE) {
            if (pos == size) {
                pseq_raw_decoder_end(d);
                continue;
            }
            uint8_t *space;
            size_t room;
            if (pseq_raw_decoder_space(d, &space, &room) != PSEQ_OK)
                abort();
            if (room > 64 + 2 * SIDE * SIDE + (64u << 10))
                abort();
            size_t n = size - pos < chunk ? size - pos : chunk;
            n = n < room ? n : room;
            memcpy(space, data + pos, n);
            pseq_raw_decoder_commit(d, n);
            pos += n;
            continue;
        }
        if (ev.offset > size)
            abort();
        if (t == PSEQ_RAW_FRAME) {
            const pseq_raw_frame_t *f = &ev.frame;
            if (f->width > SIDE || f->height > SIDE || ev.offset + PSEQ_RAW_HEADER_SIZE + ev.payload_bytes > size ||
                memcmp(f->mantissa - PSEQ_RAW_HEADER_SIZE, data + ev.offset, PSEQ_RAW_HEADER_SIZE) != 0)
                abort();
            /* Touch every byte of both planes. */
            uint64_t h = pseq_hash64(f->mantissa, ev.payload_bytes);
            if (h != pseq_hash64(data + ev.offset + PSEQ_RAW_HEADER_SIZE, ev.payload_bytes))
                abort();
            frame_bytes += PSEQ_RAW_HEADER_SIZE + ev.payload_bytes;
        } else if (t == PSEQ_RAW_SKIPPED) {
            skipped += ev.skipped;
        } else if (t == PSEQ_RAW_TRUNCATED) {
            if (ev.received >= ev.payload_bytes)
                abort();
        }
        if (frame_bytes + skipped > size)
            abort();
    }
    if (pseq_raw_decoder_offset(d) != size)
        abort();
    pseq_raw_decoder_close(&d);
    return 0;
}
