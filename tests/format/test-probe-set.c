/* test-probe-set.c — probe-set records (kind 13, spec/format.md §6.12):
 * round trip with passes that meet the same z, the writer's refusals, and
 * damaged payloads the parser and verify must reject (each built from a
 * valid record by changing the bytes §6.8/§6.12 constrain). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>
#include "fixtures.h"
#include "pseq.h"
#include "pseq_records.h"

enum { W = 8, H = 4, N = 6 };

/* Two passes 0.1 m apart in x, three probes each at the same z: the case a
 * volume (z strictly increasing) cannot hold. */
static void two_passes(pseq_volume_entry_t ent[N], float px[N][H * W * 3], pseq_probe_set_t *s)
{
    for (int k = 0; k < N; k++) {
        int pass = k & 1, step = k / 2;
        ent[k] = (pseq_volume_entry_t){ 0.05 * step, k, { 0.1 * pass, 0, 0.05 * step }, { 1, 0, 0, 0 } };
        for (int i = 0; i < H * W * 3; i++)
            px[k][i] = (float)(k * 100 + i);
    }
    memset(s, 0, sizeof *s);
    s->mapping = PSEQ_MAP_LATLONG;
    s->width = W;
    s->height = H;
    s->channels = 3;
    s->pixel_type = PSEQ_PIXEL_FLOAT;
    s->count = N;
    s->axis_direction[2] = 1;
    s->entries = ent;
    s->pixels = px;
}

/* The payload of record 0 of `path`, copied into a 64-byte aligned buffer. */
static void *load_payload(const char *path, size_t *size)
{
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    pseq_record_info_t info;
    assert_int_equal(pseq_reader_info(r, 0, &info), PSEQ_OK);
    assert_int_equal(info.kind, PSEQ_KIND_PROBE_SET);
    assert_int_equal(info.codec, PSEQ_CODEC_NONE);
    void *buf = aligned_alloc(64, (info.raw_size + 63) / 64 * 64);
    assert_non_null(buf);
    assert_int_equal(pseq_reader_read(r, 0, buf, info.raw_size), PSEQ_OK);
    *size = info.raw_size;
    pseq_reader_close(&r);
    return buf;
}

static void write_set(const char *path, const pseq_probe_set_t *s)
{
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.sync = PSEQ_SYNC_NEVER;
    o.flags = PSEQ_WRITE_OVERWRITE;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, &o), PSEQ_OK);
    assert_int_equal(pseq_write_probe_set(w, s), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
}

static void test_round_trip(void **state)
{
    (void)state;
    pseq_volume_entry_t ent[N];
    static float px[N][H * W * 3];
    pseq_probe_set_t s;
    two_passes(ent, px, &s);
    const char *path = fixture_path("set.pseq");
    write_set(path, &s);
    pseq_verify_report_t rep;
    assert_int_equal(pseq_verify(path, NULL, NULL, NULL, &rep), PSEQ_OK);
    assert_string_equal(pseq_kind_name(PSEQ_KIND_PROBE_SET), "probe-set");
    size_t n;
    void *d = load_payload(path, &n);
    pseq_payload_t p = { d, n, NULL };
    pseq_probe_set_t back;
    assert_int_equal(pseq_parse_probe_set(&p, &back), PSEQ_OK);
    assert_int_equal(back.count, N);
    assert_memory_equal(back.entries, ent, sizeof ent);
    assert_memory_equal(back.pixels, px, sizeof px);
    /* the same bytes are no volume: its z repeats */
    pseq_volume_t v;
    assert_int_equal(pseq_parse_volume(&p, &v), PSEQ_ERR_CORRUPT);
    assert_int_equal(pseq_parse_any(PSEQ_KIND_PROBE_SET, &p, NULL), PSEQ_OK);
    free(d);
}

static void test_writer_refuses(void **state)
{
    (void)state;
    pseq_volume_entry_t ent[N];
    static float px[N][H * W * 3];
    pseq_probe_set_t s;
    two_passes(ent, px, &s);
    ent[3].z = -1; /* z must not decrease */
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.sync = PSEQ_SYNC_NEVER;
    o.flags = PSEQ_WRITE_OVERWRITE;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, fixture_path("refused.pseq"), NULL, &o), PSEQ_OK);
    assert_int_equal(pseq_write_probe_set(w, &s), PSEQ_ERR_INVALID_ARGUMENT);
    two_passes(ent, px, &s);
    s.count = 0;
    assert_int_equal(pseq_write_probe_set(w, &s), PSEQ_ERR_INVALID_ARGUMENT);
    pseq_writer_close(&w);
}

static void put_f64(uint8_t *p, double x)
{
    memcpy(p, &x, 8);
}

static void put_u64(uint8_t *p, uint64_t x)
{
    memcpy(p, &x, 8);
}

/* Each damage of a valid payload and the code parse_any must give. */
static void test_bad_records(void **state)
{
    (void)state;
    pseq_volume_entry_t ent[N];
    static float px[N][H * W * 3];
    pseq_probe_set_t s;
    two_passes(ent, px, &s);
    const char *path = fixture_path("set-bad.pseq");
    write_set(path, &s);
    size_t n;
    uint8_t *good = load_payload(path, &n);
    uint64_t entries;
    memcpy(&entries, good + 128, 8);
    uint8_t *d = aligned_alloc(64, (n + 63) / 64 * 64);
    assert_non_null(d);
    struct {
        const char *why;
        size_t offset;
        int kind; /* 0: u32, 1: f64, 2: u64 */
        double value;
        pseq_result_t want;
    } cases[] = {
        { "count beyond the payload", 24, 0, 1e6, PSEQ_ERR_CORRUPT },
        { "count 0", 24, 0, 0, PSEQ_ERR_CORRUPT },
        { "unknown mapping", 4, 0, 99, PSEQ_ERR_CORRUPT },
        { "unknown pixel type", 20, 0, 77, PSEQ_ERR_CORRUPT },
        { "width disagreeing with pixels_size", 8, 0, 40000, PSEQ_ERR_CORRUPT },
        { "axis not unit", 56 + 16, 1, 2.0, PSEQ_ERR_CORRUPT },
        { "entries outside the payload", 128, 2, 1e12, PSEQ_ERR_CORRUPT },
        { "pixels_size not K slices", 144, 2, 12345, PSEQ_ERR_CORRUPT },
        { "z decreasing", (size_t)entries + 72 * 2, 1, -1.0, PSEQ_ERR_CORRUPT },
        { "z not finite", (size_t)entries + 72 * 4, 1, NAN, PSEQ_ERR_CORRUPT },
        { "position not finite", (size_t)entries + 72 * 1 + 16, 1, INFINITY, PSEQ_ERR_CORRUPT },
        { "orientation not unit", (size_t)entries + 72 * 5 + 40, 1, 3.0, PSEQ_ERR_CORRUPT },
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        memcpy(d, good, n);
        if (cases[c].kind == 0) {
            uint32_t x = (uint32_t)cases[c].value;
            memcpy(d + cases[c].offset, &x, 4);
        } else if (cases[c].kind == 1) {
            put_f64(d + cases[c].offset, cases[c].value);
        } else {
            put_u64(d + cases[c].offset, (uint64_t)cases[c].value);
        }
        pseq_payload_t p = { d, n, NULL };
        pseq_result_t rc = pseq_parse_any(PSEQ_KIND_PROBE_SET, &p, NULL);
        if (rc != cases[c].want)
            fail_msg("%s: code %d, want %d", cases[c].why, rc, cases[c].want);
    }
    /* a width within the payload but beyond the reader's limit: refused before use */
    pseq_init_t limits = PSEQ_INIT;
    limits.max_image_side = W - 1;
    pseq_payload_t p = { good, n, NULL };
    assert_int_equal(pseq_parse_any(PSEQ_KIND_PROBE_SET, &p, &limits), PSEQ_ERR_LIMIT);
    /* the valid payload passes, so each refusal above is the damage's */
    assert_int_equal(pseq_parse_any(PSEQ_KIND_PROBE_SET, &p, NULL), PSEQ_OK);
    free(d);
    free(good);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_writer_refuses),
        cmocka_unit_test(test_bad_records),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
