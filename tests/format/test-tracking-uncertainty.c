/* test-tracking-uncertainty.c — the tracking-uncertainty record (kind 15,
 * spec/format.md §6.13): written and read back, its bytes where the spec
 * puts them (read here from the payload by offset, not through the struct),
 * and pseq verify's value rules. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "fixtures.h"
#include "pseq.h"
#include "pseq_records.h"

static void make(pseq_tracking_uncertainty_t s[3])
{
    memset(s, 0, 3 * sizeof *s);
    for (int i = 0; i < 3; i++) {
        s[i].frame = 10 + i;
        s[i].time_us = 40000 * (10 + i);
        for (int k = 0; k < 6; k++) {
            s[i].position_cov[k] = (k == 0 || k == 3 || k == 5) ? 1e-6 * (i + 1) : 1e-8;
            s[i].rotation_cov[k] = (k == 0 || k == 3 || k == 5) ? 1e-5 : 0;
        }
        s[i].rms_rad = 0.001;
        s[i].sightings = 7 + (uint32_t)i;
    }
}

static pseq_result_t write_file(const char *path, const pseq_tracking_uncertainty_t *s, size_t n)
{
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.flags = PSEQ_WRITE_OVERWRITE;
    pseq_writer_t *w = NULL;
    pseq_result_t rc = pseq_writer_open(&w, path, NULL, &wo);
    if (!rc)
        rc = pseq_write_tracking_uncertainty(w, s, n);
    if (!rc)
        rc = pseq_writer_finish(w);
    pseq_writer_close(&w);
    return rc;
}

static double f64_at(const uint8_t *d, size_t off)
{
    double v;
    memcpy(&v, d + off, sizeof v);
    return v;
}

static void test_round_trip(void **st)
{
    (void)st;
    pseq_tracking_uncertainty_t s[3];
    make(s);
    const char *path = fixture_path("unc.pseq");
    assert_int_equal(write_file(path, s, 3), PSEQ_OK);
    pseq_verify_report_t rep;
    assert_int_equal(pseq_verify(path, NULL, NULL, NULL, &rep), PSEQ_OK);
    assert_int_equal(rep.unknown_kinds, 0); /* a kind this library knows */
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    size_t i;
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_TRACKING_UNCERTAINTY, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
    pseq_record_info_t info;
    pseq_reader_info(r, i, &info);
    assert_int_equal(info.frame, 10);
    assert_int_equal(info.time_us, 400000);
    assert_string_equal(pseq_kind_name(PSEQ_KIND_TRACKING_UNCERTAINTY), "tracking-uncertainty");
    pseq_payload_t p;
    assert_int_equal(pseq_reader_load(r, i, &p), PSEQ_OK);
    const uint8_t *d = p.data;
    uint32_t fixed, sample;
    uint64_t count;
    memcpy(&fixed, d, 4), memcpy(&sample, d + 4, 4), memcpy(&count, d + 8, 8);
    assert_int_equal(fixed, 16);
    assert_int_equal(sample, 128);
    assert_int_equal(count, 3);
    assert_int_equal(p.size, 16 + 3 * 128);
    /* sample 2: frame at +0, time at +8, position_cov at +16, rotation_cov
     * at +64, rms at +112, sightings at +120 */
    const uint8_t *s2 = d + 16 + 2 * 128;
    int64_t frame;
    uint32_t sightings;
    memcpy(&frame, s2, 8), memcpy(&sightings, s2 + 120, 4);
    assert_int_equal(frame, 12);
    assert_true(f64_at(s2, 16) == 3e-6 && f64_at(s2, 64 + 40) == 1e-5 && f64_at(s2, 112) == 0.001);
    assert_int_equal(sightings, 9);
    pseq_tracking_uncertainty_list_t t;
    assert_int_equal(pseq_parse_tracking_uncertainty(&p, &t), PSEQ_OK);
    assert_int_equal(t.count, 3);
    assert_memory_equal(t.samples, s, sizeof s);
    pseq_payload_release(r, &p);
    pseq_reader_close(&r);
}

static size_t problems;
static void count(void *user, const pseq_problem_t *pr)
{
    (void)user, (void)pr;
    problems++;
}

/* A negative variance, a non-finite entry, a reserved field set, samples
 * going back in time: each is a problem pseq verify reports. */
static void test_verify_rules(void **st)
{
    (void)st;
    for (int bad = 0; bad < 4; bad++) {
        pseq_tracking_uncertainty_t s[3];
        make(s);
        if (bad == 0)
            s[1].position_cov[3] = -1e-6;
        else if (bad == 1)
            s[2].rotation_cov[1] = NAN;
        else if (bad == 2)
            s[0].reserved = 1;
        else
            s[2].time_us = 0;
        const char *path = fixture_path("unc-bad.pseq");
        assert_int_equal(write_file(path, s, 3), PSEQ_OK);
        problems = 0;
        assert_int_not_equal(pseq_verify(path, NULL, count, NULL, NULL), PSEQ_OK);
        assert_true(problems > 0);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_round_trip),
        cmocka_unit_test(test_verify_rules),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
