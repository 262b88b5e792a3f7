/* test-verify-sphere-view.c — pseq verify's rule of spec/format.md §6.7: a
 * sphere-view probe needs the calibration of its camera in force at its
 * frame (§5: the greatest first frame <= the probe's, the last in file order
 * of equals), of the probe's width and height, with a sphere. Each case is a
 * small file written through the public writer; the verdict is checked
 * against the rule as stated, and against the reader's own lookup
 * (pseq_probe_sphere_view), which must refuse exactly the same probes. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <math.h>
#include <cmocka.h>

#include "fixtures.h"

/* One calibration of a case: camera, first frame, size, sphere radius (px). */
struct cal {
    uint32_t camera;
    int64_t from;
    uint32_t side;
    double radius_px;
};

struct problems {
    int count;
    char first[512];
};

static void collect(void *user, const pseq_problem_t *p)
{
    struct problems *s = user;
    if (s->count++ == 0)
        snprintf(s->first, sizeof s->first, "%s", p->message);
}

/* Write the calibrations, then one probe of camera 0 (mapping, frame,
 * side x side); verify; and ask the reader for the probe's view. */
static pseq_result_t check(const struct cal *cals, int n, uint32_t mapping, int64_t frame, uint32_t side,
                           struct problems *found, pseq_result_t *lookup)
{
    const char *path = fixture_path("sv.pseq");
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.sync = PSEQ_SYNC_NEVER;
    o.flags = PSEQ_WRITE_OVERWRITE;
    pseq_writer_t *w = NULL;
    assert_int_equal(pseq_writer_open(&w, path, NULL, &o), PSEQ_OK);
    pseq_exposure_t one = { 1, 1, 1 };
    for (int i = 0; i < n; i++) {
        pseq_calibration_t c = { .camera = cals[i].camera, .valid_from_frame = cals[i].from,
                                 .width = cals[i].side, .height = cals[i].side, .exposure_count = 1,
                                 .exposures = &one, .saturation_level = 65504,
                                 .sphere = { { cals[i].side / 2.0, cals[i].side / 2.0 }, cals[i].radius_px, 0.04,
                                             PSEQ_VIEW_ORTHOGRAPHIC, 0, 0 },
                                 .alignment = { 1, 0, 0, 0 } };
        assert_int_equal(pseq_write_calibration(w, &c), PSEQ_OK);
    }
    float px[16 * 16 * 3] = { 0 };
    uint32_t pw = mapping == PSEQ_MAP_LATLONG ? 2 * side : side;
    pseq_probe_t p = { frame, 0, 0, mapping, pw, side, 3, PSEQ_PIXEL_FLOAT, 0, { 0, 0, 0 }, { 1, 0, 0, 0 },
                       NAN, px };
    assert_int_equal(pseq_write_probe(w, &p), PSEQ_OK);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);

    memset(found, 0, sizeof *found);
    pseq_result_t rc = pseq_verify(path, NULL, collect, found, NULL);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    size_t i;
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_PROBE, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
    pseq_payload_t pl;
    pseq_probe_t back;
    pseq_sphere_view_t view;
    assert_int_equal(pseq_reader_load(r, i, &pl), PSEQ_OK);
    assert_int_equal(pseq_parse_probe(&pl, &back), PSEQ_OK);
    *lookup = mapping == PSEQ_MAP_SPHERE_VIEW ? pseq_probe_sphere_view(r, &back, &view) : PSEQ_OK;
    pseq_payload_release(r, &pl);
    pseq_reader_close(&r);
    return rc;
}

static void expect_ok(const struct cal *cals, int n, uint32_t mapping, int64_t frame, uint32_t side)
{
    struct problems found;
    pseq_result_t lookup;
    pseq_result_t rc = check(cals, n, mapping, frame, side, &found, &lookup);
    if (rc)
        print_error("unexpected problem: %s\n", found.first);
    assert_int_equal(rc, PSEQ_OK);
    assert_int_equal(found.count, 0);
    assert_int_equal(lookup, PSEQ_OK);
}

static void expect_refused(const struct cal *cals, int n, int64_t frame, uint32_t side, const char *words)
{
    struct problems found;
    pseq_result_t lookup;
    pseq_result_t rc = check(cals, n, PSEQ_MAP_SPHERE_VIEW, frame, side, &found, &lookup);
    assert_int_equal(rc, PSEQ_ERR_CORRUPT);
    assert_int_equal(found.count, 1);
    if (!strstr(found.first, words))
        print_error("message '%s' lacks '%s'\n", found.first, words);
    assert_non_null(strstr(found.first, words));
    assert_int_not_equal(lookup, PSEQ_OK);
}

static void test_in_force(void **state)
{
    (void)state;
    const struct cal right[] = { { 0, 0, 8, 4 } };
    expect_ok(right, 1, PSEQ_MAP_SPHERE_VIEW, 3, 8);
    /* The latest first frame <= the probe's holds: a wrong older one is replaced. */
    const struct cal replaced[] = { { 0, 0, 16, 4 }, { 0, 2, 8, 4 } };
    expect_ok(replaced, 2, PSEQ_MAP_SPHERE_VIEW, 3, 8);
    /* ... and a later one does not hold yet. */
    const struct cal later[] = { { 0, 0, 8, 4 }, { 0, 5, 16, 0 } };
    expect_ok(later, 2, PSEQ_MAP_SPHERE_VIEW, 4, 8);
    /* The rule is sphere-view's: a latlong probe of camera 0 needs none. */
    expect_ok(NULL, 0, PSEQ_MAP_LATLONG, 3, 8);
}

static void test_refused(void **state)
{
    (void)state;
    expect_refused(NULL, 0, 3, 8, "no calibration of camera 0 holds");
    const struct cal not_yet[] = { { 0, 10, 8, 4 } };
    expect_refused(not_yet, 1, 3, 8, "no calibration of camera 0 holds");
    const struct cal other_camera[] = { { 1, 0, 8, 4 } };
    expect_refused(other_camera, 1, 3, 8, "no calibration of camera 0 holds");
    const struct cal size[] = { { 0, 0, 16, 4 } };
    expect_refused(size, 1, 3, 8, "is 8x8, but the calibration of camera 0 in force");
    const struct cal no_sphere[] = { { 0, 0, 8, 0 } };
    expect_refused(no_sphere, 1, 3, 8, "holds no sphere");
    /* A newer calibration replaces a right one and is wrong. */
    const struct cal newer_wrong[] = { { 0, 0, 8, 4 }, { 0, 5, 16, 4 } };
    expect_refused(newer_wrong, 2, 6, 8, "is 8x8, but the calibration of camera 0 in force");
    /* Two of the same first frame: the last in file order holds. */
    const struct cal same_frame[] = { { 0, 0, 8, 4 }, { 0, 0, 8, 0 } };
    expect_refused(same_frame, 2, 3, 8, "holds no sphere");
}

int main(void)
{
    const struct CMUnitTest tests[] = { cmocka_unit_test(test_in_force), cmocka_unit_test(test_refused) };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    fixture_cleanup();
    return rc;
}
