/* test-raw-stream.c — the raw camera stream (capture/raw_stream.c): the
 * spec's test vector, round trips in chunks of every size, resynchronisation
 * after garbage, damaged, cut-short and truncated frames, frames over the
 * limits (never buffered), a pipe, and all of it with the buffer traded
 * after every frame. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "capture/raw_stream.h"

/* A deterministic test frame: planes filled from (camera, frame). */
struct frame {
    pseq_raw_frame_t f;
    uint8_t *planes;
};

static void make_frame(struct frame *fr, uint32_t camera, int64_t number, uint32_t w, uint32_t h, uint32_t bits)
{
    size_t m = (size_t)w * h, e = pseq_exponent_stride(w, bits) * h;
    fr->planes = malloc(m + e);
    assert_non_null(fr->planes);
    uint32_t x = (uint32_t)(camera * 2654435761u ^ (uint32_t)number * 40503u) | 1;
    for (size_t i = 0; i < m + e; i++) {
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        fr->planes[i] = (uint8_t)x;
    }
    if (bits == 4 && w % 2) /* the unused nibble is zero */
        for (uint32_t y = 0; y < h; y++)
            fr->planes[m + y * pseq_exponent_stride(w, 4) + w / 2] &= 0x0F;
    memset(&fr->f, 0, sizeof fr->f);
    fr->f.camera = camera;
    fr->f.frame = number;
    fr->f.time_us = 40000 * number + camera;
    fr->f.width = w;
    fr->f.height = h;
    fr->f.exposure_count = bits == 4 ? 8 : 200;
    fr->f.exponent_bits = bits;
    fr->f.row_time_us = 9.6;
    fr->f.mantissa = fr->planes;
    fr->f.exponent = fr->planes + m;
}

/* A growing byte buffer holding a stream. */
struct bytes {
    uint8_t *p;
    size_t n, cap;
};

static void put(struct bytes *b, const void *data, size_t n)
{
    if (b->n + n > b->cap) {
        b->cap = (b->n + n) * 2;
        b->p = realloc(b->p, b->cap);
        assert_non_null(b->p);
    }
    memcpy(b->p + b->n, data, n);
    b->n += n;
}

static void put_frame(struct bytes *b, const struct frame *fr)
{
    size_t n = pseq_raw_stream_frame_bytes(fr->f.width, fr->f.height, fr->f.exponent_bits);
    uint8_t *tmp = malloc(n);
    assert_int_equal(pseq_raw_stream_encode(&fr->f, PSEQ_BAND_RED, tmp, n), PSEQ_OK);
    put(b, tmp, n);
    free(tmp);
}

/* Everything a decoder reported, in order. */
struct seen {
    int type;
    uint64_t offset, skipped, received;
    uint32_t camera;
    int64_t frame;
    uint64_t plane_hash;
};

/* Set: after every frame the decoder's buffer is traded for a fresh one
 * (pseq_raw_decoder_swap, as the recorder does), and the old one is checked
 * to hold the frame and then spoilt, so a decoder still using it fails. */
static int swap_buffers;

static size_t decode_all(const struct bytes *b, size_t chunk, uint32_t max_side, struct seen *out, size_t max,
                         size_t *peak_room)
{
    pseq_raw_decoder_limits_t lim = { max_side, max_side };
    pseq_raw_decoder_t *d;
    assert_int_equal(pseq_raw_decoder_open(&d, &lim), PSEQ_OK);
    size_t count = 0, pos = 0;
    int done = 0;
    while (!done) {
        pseq_raw_event_t ev;
        int t = pseq_raw_decoder_next(d, &ev);
        if (t == PSEQ_RAW_NEED_MORE) {
            if (pos == b->n) {
                pseq_raw_decoder_end(d);
                continue;
            }
            uint8_t *space;
            size_t room;
            assert_int_equal(pseq_raw_decoder_space(d, &space, &room), PSEQ_OK);
            if (peak_room && room > *peak_room)
                *peak_room = room;
            size_t n = b->n - pos < chunk ? b->n - pos : chunk;
            if (n > room)
                n = room;
            memcpy(space, b->p + pos, n);
            pseq_raw_decoder_commit(d, n);
            pos += n;
            continue;
        }
        if (t == PSEQ_RAW_END) {
            done = 1;
            continue;
        }
        assert_true(count < max);
        struct seen *s = &out[count++];
        memset(s, 0, sizeof *s);
        s->type = t;
        s->offset = ev.offset;
        s->skipped = ev.skipped;
        s->received = ev.received;
        s->camera = ev.frame.camera;
        s->frame = ev.frame.frame;
        if (t == PSEQ_RAW_FRAME) {
            assert_int_equal(ev.band, PSEQ_BAND_RED);
            s->plane_hash = pseq_hash64(ev.frame.mantissa, ev.payload_bytes);
            assert_ptr_equal(ev.frame.exponent, ev.frame.mantissa + (size_t)ev.frame.width * ev.frame.height);
            if (swap_buffers) {
                uint8_t *taken;
                size_t cap;
                assert_int_equal(pseq_raw_decoder_swap(d, malloc(16), 16, &taken, &cap), PSEQ_OK);
                assert_true(ev.frame.mantissa - PSEQ_RAW_HEADER_SIZE >= taken &&
                            ev.frame.mantissa + ev.payload_bytes <= taken + cap);
                assert_true(pseq_hash64(ev.frame.mantissa, ev.payload_bytes) == s->plane_hash);
                memset(taken, 0xA5, cap);
                free(taken);
            }
        } else if (swap_buffers) {
            uint8_t *taken = NULL, *fresh = malloc(16);
            size_t cap = 0;
            assert_int_equal(pseq_raw_decoder_swap(d, fresh, 16, &taken, &cap), PSEQ_ERR_STATE);
            assert_null(taken);
            free(fresh);
        }
    }
    pseq_raw_decoder_close(&d);
    assert_null(d);
    return count;
}

static uint64_t frame_hash(const struct frame *fr)
{
    return pseq_hash64(fr->f.mantissa, pseq_raw_stream_frame_bytes(fr->f.width, fr->f.height, fr->f.exponent_bits) -
                                           PSEQ_RAW_HEADER_SIZE);
}

static void test_vector(void **state)
{
    (void)state;
    uint8_t planes[10] = { 0, 1, 2, 3, 4, 5 };
    uint8_t e[6] = { 0, 1, 2, 3, 4, 5 };
    pseq_exponent_pack_row(e, 3, 4, planes + 6);
    pseq_exponent_pack_row(e + 3, 3, 4, planes + 8);
    static const uint8_t packed[4] = { 0x10, 0x02, 0x43, 0x05 };
    assert_memory_equal(planes + 6, packed, 4);
    pseq_raw_frame_t f = { 7, 5, 1000, 3, 2, 8, 4, 9.6, planes, planes + 6 };
    uint8_t msg[74];
    assert_int_equal(pseq_raw_stream_frame_bytes(3, 2, 4), 74);
    assert_int_equal(pseq_raw_stream_encode(&f, PSEQ_BAND_GREEN, msg, sizeof msg), PSEQ_OK);
    /* spec/raw-stream.md §4 */
    static const uint8_t expect[74] = {
        0x50, 0x53, 0x52, 0x46, 0x01, 0x00, 0x40, 0x00, 0x07, 0x00, 0x00, 0x00, 0x02, 0x04, 0x08, 0x00,
        0x05, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xe8, 0x03, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
        0x03, 0x00, 0x00, 0x00, 0x02, 0x00, 0x00, 0x00, 0x33, 0x33, 0x33, 0x33, 0x33, 0x33, 0x23, 0x40,
        0x97, 0x33, 0x9a, 0x44, 0x59, 0x95, 0x00, 0x00, 0xf4, 0xbd, 0xa2, 0x52, 0x0c, 0xf8, 0x9d, 0xc9,
        0x00, 0x01, 0x02, 0x03, 0x04, 0x05, 0x10, 0x02, 0x43, 0x05,
    };
    assert_memory_equal(msg, expect, sizeof expect);
    assert_int_equal(pseq_raw_stream_encode(&f, PSEQ_BAND_GREEN, msg, 73), PSEQ_ERR_BUFFER_TOO_SMALL);
    /* What the format cannot carry. */
    pseq_raw_frame_t bad = f;
    bad.exponent_bits = 5;
    assert_int_equal(pseq_raw_stream_encode(&bad, 0, msg, sizeof msg), PSEQ_ERR_INVALID_ARGUMENT);
    bad = f;
    bad.exposure_count = 17;
    assert_int_equal(pseq_raw_stream_encode(&bad, 0, msg, sizeof msg), PSEQ_ERR_INVALID_ARGUMENT);
    assert_int_equal(pseq_raw_stream_encode(&f, 4, msg, sizeof msg), PSEQ_ERR_INVALID_ARGUMENT);
}

static void test_round_trip_chunks(void **state)
{
    (void)state;
    struct frame fr[12];
    struct bytes b = { 0 };
    for (int i = 0; i < 12; i++) {
        make_frame(&fr[i], (uint32_t)(i % 3), i / 3, i % 2 ? 37 : 64, 9 + i, i % 4 == 3 ? 8 : 4);
        put_frame(&b, &fr[i]);
    }
    static const size_t chunks[] = { 1, 2, 3, 63, 64, 65, 1000, 4096, 1 << 20 };
    for (size_t c = 0; c < sizeof chunks / sizeof *chunks; c++) {
        struct seen s[32];
        size_t n = decode_all(&b, chunks[c], 0, s, 32, NULL);
        assert_int_equal(n, 12);
        uint64_t offset = 0;
        for (int i = 0; i < 12; i++) {
            assert_int_equal(s[i].type, PSEQ_RAW_FRAME);
            assert_int_equal(s[i].camera, fr[i].f.camera);
            assert_int_equal(s[i].frame, fr[i].f.frame);
            assert_int_equal(s[i].offset, offset);
            assert_true(s[i].plane_hash == frame_hash(&fr[i]));
            offset += pseq_raw_stream_frame_bytes(fr[i].f.width, fr[i].f.height, fr[i].f.exponent_bits);
        }
    }
    for (int i = 0; i < 12; i++)
        free(fr[i].planes);
    free(b.p);
}

/* The same events when the buffer is traded after every frame. */
static void test_round_trip_swapping(void **state)
{
    swap_buffers = 1;
    test_round_trip_chunks(state);
    swap_buffers = 0;
}

static void test_damage(void **state)
{
    (void)state;
    struct frame fr[6];
    for (int i = 0; i < 6; i++)
        make_frame(&fr[i], 1, i, 40, 30, 4);
    size_t size = pseq_raw_stream_frame_bytes(40, 30, 4);
    struct bytes b = { 0 };
    /* garbage (with a false magic in it), frame 0, frame 1 with a flipped
     * payload byte, frame 2 cut short after 1000 bytes, frames 3 and 4, then
     * frame 5 cut off by the end of input. */
    static const uint8_t junk[] = "noise PSRF more noise";
    put(&b, junk, sizeof junk);
    put_frame(&b, &fr[0]);
    size_t f1 = b.n;
    put_frame(&b, &fr[1]);
    b.p[f1 + 500] ^= 0x40;
    size_t f2 = b.n;
    put_frame(&b, &fr[2]);
    b.n = f2 + 1000;
    size_t f3 = b.n;
    put_frame(&b, &fr[3]);
    put_frame(&b, &fr[4]);
    size_t f5 = b.n;
    put_frame(&b, &fr[5]);
    b.n = f5 + 100;
    static const size_t chunks[] = { 1, 7, 4096, 1 << 20 };
    for (size_t c = 0; c < sizeof chunks / sizeof *chunks; c++) {
        struct seen s[16];
        size_t n = decode_all(&b, chunks[c], 0, s, 16, NULL);
        assert_int_equal(n, 7);
        assert_int_equal(s[0].type, PSEQ_RAW_SKIPPED);
        assert_int_equal(s[0].offset, 0);
        assert_int_equal(s[0].skipped, sizeof junk);
        assert_int_equal(s[1].type, PSEQ_RAW_FRAME);
        assert_int_equal(s[1].frame, 0);
        assert_int_equal(s[2].type, PSEQ_RAW_BAD_FRAME);
        assert_int_equal(s[2].frame, 1);
        assert_int_equal(s[2].offset, f1);
        assert_int_equal(s[3].type, PSEQ_RAW_BAD_FRAME); /* cut short: its checksum fails */
        assert_int_equal(s[3].frame, 2);
        assert_int_equal(s[3].offset, f2);
        assert_int_equal(s[4].type, PSEQ_RAW_FRAME);
        assert_int_equal(s[4].frame, 3);
        assert_int_equal(s[4].offset, f3);
        assert_true(s[4].plane_hash == frame_hash(&fr[3]));
        assert_int_equal(s[5].type, PSEQ_RAW_FRAME);
        assert_int_equal(s[5].frame, 4);
        assert_int_equal(s[6].type, PSEQ_RAW_TRUNCATED);
        assert_int_equal(s[6].frame, 5);
        assert_int_equal(s[6].received, 100 - PSEQ_RAW_HEADER_SIZE);
    }
    /* Garbage at the end is reported as skipped. */
    b.n = f3 + size;
    put(&b, junk, 5);
    struct seen s[16];
    size_t n = decode_all(&b, 333, 0, s, 16, NULL);
    assert_int_equal(s[n - 1].type, PSEQ_RAW_SKIPPED);
    assert_int_equal(s[n - 1].skipped, 5);
    assert_int_equal(s[n - 1].offset, f3 + size);
    for (int i = 0; i < 6; i++)
        free(fr[i].planes);
    free(b.p);
}

static void test_damage_swapping(void **state)
{
    swap_buffers = 1;
    test_damage(state);
    swap_buffers = 0;
}

static void test_limits(void **state)
{
    (void)state;
    struct frame big, small;
    make_frame(&big, 0, 1, 600, 500, 8);
    make_frame(&small, 0, 2, 100, 100, 4);
    struct bytes b = { 0 };
    put_frame(&b, &big);
    put_frame(&b, &small);
    struct seen s[4];
    size_t peak = 0;
    size_t n = decode_all(&b, 4096, 128, s, 4, &peak);
    assert_int_equal(n, 2);
    assert_int_equal(s[0].type, PSEQ_RAW_BAD_FRAME);
    assert_int_equal(s[0].frame, 1);
    assert_int_equal(s[1].type, PSEQ_RAW_FRAME);
    assert_int_equal(s[1].frame, 2);
    /* Memory stays bounded by the limit (128×128 frames, 64 KiB minimum), not the 300 kB frame. */
    assert_true(peak <= 64 + 2 * 128 * 128 + (64u << 10));
    free(big.planes);
    free(small.planes);
    free(b.p);
}

static void test_pipe(void **state)
{
    (void)state;
    int fds[2];
    assert_int_equal(pipe(fds), 0);
    struct frame fr[4];
    for (int i = 0; i < 4; i++)
        make_frame(&fr[i], 2, 10 + i, 33, 8, 4);
    /* Small frames fit the pipe's buffer: write them all, then read. */
    for (int i = 0; i < 4; i++)
        assert_int_equal(pseq_raw_stream_write(fds[1], &fr[i].f, PSEQ_BAND_BLUE), PSEQ_OK);
    close(fds[1]);
    pseq_raw_decoder_t *d;
    assert_int_equal(pseq_raw_decoder_open(&d, NULL), PSEQ_OK);
    int got = 0, ended = 0;
    while (!ended) {
        pseq_raw_event_t ev;
        switch (pseq_raw_decoder_next(d, &ev)) {
        case PSEQ_RAW_NEED_MORE: {
            uint8_t *space;
            size_t room;
            assert_int_equal(pseq_raw_decoder_space(d, &space, &room), PSEQ_OK);
            ssize_t r = read(fds[0], space, room);
            assert_true(r >= 0);
            if (r == 0)
                pseq_raw_decoder_end(d);
            pseq_raw_decoder_commit(d, (size_t)r);
            break;
        }
        case PSEQ_RAW_FRAME:
            assert_int_equal(ev.band, PSEQ_BAND_BLUE);
            assert_int_equal(ev.frame.frame, 10 + got);
            assert_true(pseq_hash64(ev.frame.mantissa, ev.payload_bytes) == frame_hash(&fr[got]));
            assert_true(ev.frame.row_time_us == 9.6);
            got++;
            break;
        case PSEQ_RAW_END:
            ended = 1;
            break;
        default:
            fail_msg("unexpected event %d", ev.type);
        }
    }
    assert_int_equal(got, 4);
    assert_int_equal(pseq_raw_decoder_offset(d), 4 * pseq_raw_stream_frame_bytes(33, 8, 4));
    pseq_raw_decoder_close(&d);
    close(fds[0]);
    for (int i = 0; i < 4; i++)
        free(fr[i].planes);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_vector), cmocka_unit_test(test_round_trip_chunks), cmocka_unit_test(test_damage),
        cmocka_unit_test(test_limits), cmocka_unit_test(test_pipe), cmocka_unit_test(test_round_trip_swapping),
        cmocka_unit_test(test_damage_swapping),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
