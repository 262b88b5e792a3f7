/* test-light-tables.c — light-tables records (spec/format.md §6.11): written
 * and read back field for field and byte for byte, verified; hostile
 * payloads (sizes beyond the payload, counts that overflow, misaligned or
 * overlapping regions, CDFs that are not CDFs, sources out of range, sizes
 * beyond the reader's limits) refused with the codes §6, §6.11 and §13 name,
 * without reading outside the payload; bad structs refused by the writer. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cmocka.h>

#include "fixtures.h"
#include "pseq.h"
#include "pseq_records.h"

#define NU 4
#define NV 2
#define COUNT 2

static float conditional[(COUNT + 1) * NV * NU], marginal[(COUNT + 1) * NV];
static double total[COUNT + 1], power[COUNT];
static pseq_light_source_t source = { { 0.1, 0.2, -0.3 }, 0.05, 2.5 };

/* A valid record: CDFs made by hand (cumulative sums of positive weights). */
static pseq_light_tables_t sample(void)
{
    for (int j = 0; j <= COUNT; j++) {
        for (int r = 0; r < NV; r++) {
            float *c = conditional + (j * NV + r) * NU;
            for (int i = 0; i < NU; i++)
                c[i] = (float)(i + 1) / NU;
            marginal[j * NV + r] = r == NV - 1 ? 1.0f : 0.25f;
        }
        total[j] = 1.5 + j;
        if (j < COUNT)
            power[j] = 3.0 * j;
    }
    pseq_light_tables_t t;
    memset(&t, 0, sizeof t);
    t.version = 1;
    t.flags = PSEQ_LIGHT_TABLES_SOURCES_SEARCHED;
    t.volume_hash = 0x0123456789abcdefull;
    t.key = 0xfedcba9876543210ull;
    t.count = COUNT, t.nu = NU, t.nv = NV, t.subsamples = 2;
    t.axis[2] = 1;
    t.pole[1] = 1;
    t.origin[0] = 0.5;
    t.z_first = -0.4, t.z_last = 0.4;
    t.global_weight = 0.1;
    t.source_count = 1;
    t.conditional = conditional, t.marginal = marginal, t.total = total, t.power = power, t.sources = &source;
    return t;
}

static pseq_writer_t *scratch_writer(const char *path)
{
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.sync = PSEQ_SYNC_NEVER;
    wo.flags = PSEQ_WRITE_OVERWRITE;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, &wo), PSEQ_OK);
    return w;
}

static const char *write_sample(const char *name)
{
    const char *path = fixture_path(name);
    pseq_writer_t *w = scratch_writer(path);
    pseq_light_tables_t t = sample();
    assert_int_equal(pseq_write_light_tables(w, &t), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    return path;
}

static void test_round_trip(void **state)
{
    (void)state;
    const char *path = write_sample("tables.pseq");
    pseq_verify_report_t rep;
    assert_int_equal(pseq_verify(path, NULL, NULL, NULL, &rep), PSEQ_OK);
    assert_int_equal(rep.problems, 0);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    pseq_record_info_t info;
    assert_int_equal(pseq_reader_info(r, 0, &info), PSEQ_OK);
    assert_int_equal(info.kind, PSEQ_KIND_LIGHT_TABLES);
    assert_int_equal(info.codec, PSEQ_CODEC_NONE); /* mapped in place */
    assert_string_equal(pseq_kind_name(PSEQ_KIND_LIGHT_TABLES), "light-tables");
    pseq_payload_t p;
    assert_int_equal(pseq_reader_load(r, 0, &p), PSEQ_OK);
    pseq_light_tables_t got, want = sample();
    assert_int_equal(pseq_parse_light_tables(&p, &got), PSEQ_OK);
    assert_int_equal(got.version, want.version);
    assert_int_equal(got.flags, want.flags);
    assert_true(got.volume_hash == want.volume_hash && got.key == want.key);
    assert_int_equal(got.count, COUNT);
    assert_int_equal(got.nu, NU);
    assert_int_equal(got.nv, NV);
    assert_int_equal(got.subsamples, 2);
    assert_memory_equal(got.origin, want.origin, sizeof got.origin);
    assert_memory_equal(got.axis, want.axis, sizeof got.axis);
    assert_memory_equal(got.pole, want.pole, sizeof got.pole);
    assert_true(got.z_first == want.z_first && got.z_last == want.z_last && got.global_weight == 0.1);
    assert_memory_equal(got.conditional, conditional, sizeof conditional);
    assert_memory_equal(got.marginal, marginal, sizeof marginal);
    assert_memory_equal(got.total, total, sizeof total);
    assert_memory_equal(got.power, power, sizeof power);
    assert_int_equal(got.source_count, 1);
    assert_memory_equal(got.sources, &source, sizeof source);
    /* arrays 64-byte aligned in the payload (§6) */
    assert_int_equal(((const unsigned char *)got.conditional - (const unsigned char *)p.data) % 64, 0);
    assert_int_equal(((const unsigned char *)got.sources - (const unsigned char *)p.data) % 64, 0);
    pseq_payload_release(r, &p);
    pseq_reader_close(&r);
}

/* The payload of the sample record in an aligned buffer of its own. */
static unsigned char *payload_copy(size_t *size)
{
    const char *path = write_sample("hostile.pseq");
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    pseq_payload_t p;
    assert_int_equal(pseq_reader_load(r, 0, &p), PSEQ_OK);
    unsigned char *b = aligned_alloc(64, (p.size + 63) / 64 * 64);
    assert_non_null(b);
    memcpy(b, p.data, p.size);
    *size = p.size;
    pseq_payload_release(r, &p);
    pseq_reader_close(&r);
    return b;
}

static void put32(unsigned char *b, size_t at, uint32_t v) { memcpy(b + at, &v, 4); }
static void put64(unsigned char *b, size_t at, uint64_t v) { memcpy(b + at, &v, 8); }
static uint64_t get64(const unsigned char *b, size_t at)
{
    uint64_t v;
    memcpy(&v, b + at, 8);
    return v;
}

/* parse_any of the payload after `edit`, then the pristine one again. */
static pseq_result_t edited(const unsigned char *orig, size_t size, void (*edit)(unsigned char *),
                            const pseq_init_t *limits)
{
    unsigned char *b = aligned_alloc(64, (size + 63) / 64 * 64);
    assert_non_null(b);
    memcpy(b, orig, size);
    edit(b);
    pseq_payload_t p = { b, size, NULL };
    pseq_result_t rc = pseq_parse_any(PSEQ_KIND_LIGHT_TABLES, &p, limits);
    free(b);
    return rc;
}

static void huge_nu(unsigned char *b) { put32(b, 28, 0x40000000u); }
static void huge_count(unsigned char *b) { put32(b, 24, UINT32_MAX); }
static void overflow_cells(unsigned char *b) { put32(b, 28, UINT32_MAX), put32(b, 32, UINT32_MAX); }
static void zero_count(unsigned char *b) { put32(b, 24, 0); }
static void small_fixed(unsigned char *b) { put32(b, 0, 128); }
static void misaligned(unsigned char *b) { put64(b, 152, get64(b, 152) + 4); }
static void overlapping(unsigned char *b) { put64(b, 152, get64(b, 144)); }
static void outside(unsigned char *b) { put64(b, 176, 1u << 30); }
static void many_sources(unsigned char *b) { put32(b, 136, 65); }
static void cdf_decreasing(unsigned char *b)
{
    float v = 0.9f; /* entry 1 of row 0 of table 0 above entry 2 (0.75) */
    memcpy(b + get64(b, 144) + 4, &v, 4);
}
static void cdf_not_ending_at_one(unsigned char *b)
{
    float v = 0.5f;
    memcpy(b + get64(b, 152) + 4 * (NV - 1), &v, 4);
}
static void cdf_nan(unsigned char *b)
{
    float v = NAN;
    memcpy(b + get64(b, 144), &v, 4);
}
static void negative_total(unsigned char *b)
{
    double v = -1;
    memcpy(b + get64(b, 160), &v, 8);
}
static void wide_source(unsigned char *b)
{
    double v = 2.0; /* radius beyond π/2 */
    memcpy(b + get64(b, 176) + 24, &v, 8);
}
static void axis_not_unit(unsigned char *b)
{
    double v = 2.0;
    memcpy(b + 80, &v, 8);
}
static void weight_one(unsigned char *b)
{
    double v = 1.0;
    memcpy(b + 128, &v, 8);
}
static void nothing(unsigned char *b) { (void)b; }

static void test_hostile(void **state)
{
    (void)state;
    size_t size;
    unsigned char *b = payload_copy(&size);
    assert_int_equal(edited(b, size, nothing, NULL), PSEQ_OK);
    void (*corrupt[])(unsigned char *) = { huge_nu,         huge_count,      overflow_cells, zero_count,
                                           small_fixed,     misaligned,      overlapping,    outside,
                                           many_sources,    cdf_decreasing,  cdf_not_ending_at_one,
                                           cdf_nan,         negative_total,  wide_source,    axis_not_unit,
                                           weight_one };
    for (size_t i = 0; i < sizeof corrupt / sizeof *corrupt; i++) {
        pseq_result_t rc = edited(b, size, corrupt[i], NULL);
        if (rc != PSEQ_ERR_CORRUPT)
            fail_msg("edit %zu: %s, not corrupt", i, pseq_strerror(rc));
    }
    /* §13: table sides count as image sides, positions as items */
    pseq_init_t narrow = PSEQ_INIT;
    narrow.max_image_side = NU - 1;
    assert_int_equal(edited(b, size, nothing, &narrow), PSEQ_ERR_LIMIT);
    pseq_init_t few = PSEQ_INIT;
    few.max_items = COUNT - 1;
    assert_int_equal(edited(b, size, nothing, &few), PSEQ_ERR_LIMIT);
    free(b);
}

static void test_writer_refuses(void **state)
{
    (void)state;
    pseq_writer_t *w = scratch_writer(fixture_path("refused.pseq"));
    pseq_light_tables_t t = sample();
    t.axis[2] = 0.5;
    assert_int_equal(pseq_write_light_tables(w, &t), PSEQ_ERR_INVALID_ARGUMENT);
    t = sample();
    t.nu = 1;
    assert_int_equal(pseq_write_light_tables(w, &t), PSEQ_ERR_INVALID_ARGUMENT);
    t = sample();
    t.sources = NULL;
    assert_int_equal(pseq_write_light_tables(w, &t), PSEQ_ERR_INVALID_ARGUMENT);
    t = sample();
    t.z_last = t.z_first;
    assert_int_equal(pseq_write_light_tables(w, &t), PSEQ_ERR_INVALID_ARGUMENT);
    assert_int_equal(pseq_writer_count(w), 0);
    pseq_writer_close(&w);
}

static int teardown(void **state)
{
    (void)state;
    fixture_cleanup();
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_hostile),
        cmocka_unit_test(test_writer_refuses),
    };
    return cmocka_run_group_tests(tests, NULL, teardown);
}
