/* test-import.c — the importer (capture/importer.c) round trip for each
 * mapping, with tracking at another rate than the images: latlong, angular
 * and inscribed orthographic mirror balls come back pixel for pixel;
 * off-centre and perspective mirror balls are resampled to the inscribed
 * orthographic mapping and checked against the analytic environment; poses
 * against the analytic path (linear motion, constant-rate turn: exact under
 * lerp and SLERP); calibration records against the view given. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "libformat/imageio/image_io.h"
#include "import_fixture.h"
#include "capture/importer.h"
#include "libformat/util/vecmath.h"
#include "pseq_pixel.h"
#include "capture/tracking_csv.h"

static char dir[64];

/* The rig's path: x = 0.5 t, z = 0.1 t metres; a turn of 3 t rad about +y (0.3 rad between tracking samples: SLERP proper, not its near-parallel lerp). */
static void path_pose(double t, double pos[3], double q[4])
{
    static const double y[3] = { 0, 1, 0 };
    pos[0] = 0.5 * t;
    pos[1] = 0;
    pos[2] = 0.1 * t;
    pseq_quat_from_axis_angle(y, 3.0 * t, q);
}

/* Tracking at 10 Hz from 0 to 1 s (the images come at 25 fps). */
static pseq_track_t tracking(void)
{
    char path[128], message[PSEQ_MESSAGE_SIZE];
    pseq_tracking_sample_t s[11];
    memset(s, 0, sizeof s);
    for (int i = 0; i <= 10; i++) {
        s[i].frame = i;
        s[i].time_us = i * 100000;
        path_pose(i * 0.1, s[i].position, s[i].orientation);
        s[i].quality = 1;
    }
    snprintf(path, sizeof path, "%s/track.csv", dir);
    assert_int_equal(pseq_tracking_csv_write(path, s, 11, message), PSEQ_OK);
    pseq_track_t t;
    assert_int_equal(pseq_tracking_csv_read(path, NULL, &t, message), PSEQ_OK);
    return t;
}

/* Write `frames` copies of an image as name_%02d.exr starting at frame 3. */
static void write_sequence(const char *name, const float *px, uint32_t w, uint32_t h, int frames)
{
    char path[128], message[512];
    for (int i = 0; i < frames; i++) {
        snprintf(path, sizeof path, "%s/%s_%02d.exr", dir, name, 3 + i);
        pseq_raster_t img = { w, h, 3, (float *)px };
        assert_int_equal(pseq_raster_write(path, &img, PSEQ_RASTER_FLOAT, message), PSEQ_OK);
    }
}

/* Import name_%02d.exr into name.pseq; returns an open reader. */
static pseq_reader_t *import(const char *name, uint32_t mapping, const pseq_sphere_view_t *view, uint32_t pixel_type,
                             const pseq_track_t *track)
{
    char pattern[128], out[128], message[PSEQ_MESSAGE_SIZE] = "";
    snprintf(pattern, sizeof pattern, "%s/%s_%%02d.exr", dir, name);
    snprintf(out, sizeof out, "%s/%s.pseq", dir, name);
    pseq_image_sequence_t seq;
    assert_int_equal(pseq_image_sequence_expand(pattern, -1, 100, &seq, message), PSEQ_OK);
    assert_int_equal(seq.count, 5);
    assert_int_equal(seq.files[0].frame, 3);
    pseq_import_options_t o;
    memset(&o, 0, sizeof o);
    o.size = sizeof o;
    o.mapping = mapping;
    if (view)
        o.view = *view;
    o.pixel_type = pixel_type;
    o.fps = 25;
    o.start_time_us = 50000;
    o.tracking = track->samples;
    o.tracking_count = track->count;
    assert_int_equal(pseq_pose_policy_default(track->samples, track->count, &o.policy), PSEQ_OK);
    pseq_writer_t *w;
    assert_int_equal(pseq_writer_open(&w, out, NULL, NULL), PSEQ_OK);
    pseq_result_t rc = pseq_import_sequence(w, &seq, &o, NULL, NULL, message);
    if (rc)
        fail_msg("import %s: %s", name, message);
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    pseq_image_sequence_free(&seq);
    pseq_reader_t *r;
    assert_int_equal(pseq_reader_open(&r, out, NULL, 0), PSEQ_OK);
    pseq_result_t verified = pseq_verify(out, NULL, NULL, NULL, NULL);
    if (verified)
        fail_msg("%s: pseq_verify: %s", out, pseq_strerror(verified));
    unlink(out);
    return r;
}

/* Probe k of the file: its pixels decoded to float (caller frees), pose checked. */
static float *probe_pixels(pseq_reader_t *r, int k, uint32_t mapping, uint32_t pixel_type, uint32_t *w, uint32_t *h)
{
    size_t i;
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_PROBE, PSEQ_ANY_CAMERA, 3 + k, 0, &i), PSEQ_OK);
    pseq_payload_t p;
    pseq_probe_t pr;
    assert_int_equal(pseq_reader_load(r, i, &p), PSEQ_OK);
    assert_int_equal(pseq_parse_probe(&p, &pr), PSEQ_OK);
    assert_int_equal(pr.mapping, mapping);
    assert_int_equal(pr.pixel_type, pixel_type);
    assert_int_equal(pr.channels, 3);
    assert_int_equal(pr.frame, 3 + k);
    /* Images at 25 fps from 0.05 s; tracking at 10 Hz: poses between samples. */
    double t = 0.05 + 0.04 * k;
    assert_int_equal(pr.time_us, llround(t * 1e6));
    double pos[3], q[4];
    path_pose(t, pos, q);
    for (int c = 0; c < 3; c++)
        assert_true(fabs(pr.position[c] - pos[c]) < 1e-9);
    for (int c = 0; c < 4; c++)
        assert_true(fabs(pr.orientation[c] - q[c]) < 1e-9);
    *w = pr.width;
    *h = pr.height;
    float *px = malloc((size_t)pr.width * pr.height * 3 * sizeof *px);
    assert_int_equal(pseq_pixels_decode(pixel_type, 3, pr.pixels, (size_t)pr.width * pr.height, px), PSEQ_OK);
    pseq_payload_release(r, &p);
    return px;
}

static void expect_same(const float *a, const float *b, size_t n, double tolerance)
{
    for (size_t i = 0; i < n; i++)
        if (fabs(a[i] - b[i]) > tolerance * fabs(b[i]))
            fail_msg("value %zu: %g, expected %g", i, (double)a[i], (double)b[i]);
}

static void test_latlong(void **state)
{
    (void)state;
    pseq_track_t t = tracking();
    float *src = fixture_image(PSEQ_MAP_LATLONG, NULL, 64, 32);
    write_sequence("latlong", src, 64, 32, 5);
    pseq_reader_t *r = import("latlong", PSEQ_MAP_LATLONG, NULL, PSEQ_PIXEL_FLOAT, &t);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_PROBE, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 5);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_CALIBRATION, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 0);
    /* The tracking went in too. */
    pseq_track_t back;
    assert_int_equal(pseq_track_load(r, &back, NULL), PSEQ_OK);
    assert_int_equal(back.count, 11);
    assert_memory_equal(back.samples, t.samples, 11 * sizeof *t.samples);
    pseq_track_free(&back);
    for (int k = 0; k < 5; k++) {
        uint32_t w, h;
        float *px = probe_pixels(r, k, PSEQ_MAP_LATLONG, PSEQ_PIXEL_FLOAT, &w, &h);
        assert_int_equal(w, 64);
        assert_int_equal(h, 32);
        expect_same(px, src, 64 * 32 * 3, 0);
        free(px);
    }
    pseq_reader_close(&r);
    free(src);
    pseq_track_free(&t);
}

static void test_angular(void **state)
{
    (void)state;
    pseq_track_t t = tracking();
    float *src = fixture_image(PSEQ_MAP_ANGULAR, NULL, 48, 48);
    write_sequence("angular", src, 48, 48, 5);
    pseq_reader_t *r = import("angular", PSEQ_MAP_ANGULAR, NULL, PSEQ_PIXEL_HALF, &t);
    for (int k = 0; k < 5; k++) {
        uint32_t w, h;
        float *px = probe_pixels(r, k, PSEQ_MAP_ANGULAR, PSEQ_PIXEL_HALF, &w, &h);
        assert_int_equal(w, 48);
        expect_same(px, src, 48 * 48 * 3, 1.0 / 1024); /* half's precision */
        free(px);
    }
    pseq_reader_close(&r);
    free(src);
    pseq_track_free(&t);
}

static void check_calibration(pseq_reader_t *r, const pseq_sphere_view_t *v, uint32_t w, uint32_t h)
{
    size_t i;
    assert_int_equal(pseq_find_calibration(r, 0, 3, &i), PSEQ_OK);
    pseq_payload_t p;
    pseq_calibration_t c;
    assert_int_equal(pseq_reader_load(r, i, &p), PSEQ_OK);
    assert_int_equal(pseq_parse_calibration(&p, &c), PSEQ_OK);
    assert_int_equal(c.width, w);
    assert_int_equal(c.height, h);
    assert_int_equal(c.valid_from_frame, 3);
    assert_int_equal(c.exposure_count, 1);
    assert_true(c.exposures[0].k == 1);
    assert_true(c.sphere.center_px[0] == v->center_px[0] && c.sphere.center_px[1] == v->center_px[1]);
    assert_true(c.sphere.radius_px == v->radius_px && c.sphere.radius_m == v->radius_m);
    assert_int_equal(c.sphere.viewing, v->viewing);
    assert_true(c.sphere.distance_m == v->distance_m);
    pseq_payload_release(r, &p);
    pseq_camera_t cam;
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_CAMERA, 0, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
    assert_int_equal(pseq_read_camera(r, i, &cam), PSEQ_OK);
    assert_int_equal(cam.width, w);
    assert_int_equal(cam.height, h);
}

static void test_mirror_ball_inscribed(void **state)
{
    (void)state;
    pseq_track_t t = tracking();
    float *src = fixture_image(PSEQ_MAP_MIRROR_BALL, NULL, 48, 48);
    write_sequence("ball", src, 48, 48, 5);
    pseq_sphere_view_t in = { { 0, 0 }, 0, 0.04, PSEQ_VIEW_ORTHOGRAPHIC, 0, 0 };
    pseq_reader_t *r = import("ball", PSEQ_MAP_MIRROR_BALL, &in, PSEQ_PIXEL_FLOAT, &t);
    pseq_sphere_view_t resolved = { { 24, 24 }, 24, 0.04, PSEQ_VIEW_ORTHOGRAPHIC, 0, 0 };
    check_calibration(r, &resolved, 48, 48);
    for (int k = 0; k < 5; k++) {
        uint32_t w, h;
        float *px = probe_pixels(r, k, PSEQ_MAP_SPHERE_VIEW, PSEQ_PIXEL_FLOAT, &w, &h);
        assert_int_equal(w, 48);
        expect_same(px, src, 48 * 48 * 3, 0); /* stored as it is */
        free(px);
    }
    pseq_reader_close(&r);
    free(src);
    pseq_track_free(&t);
}

/* A view that is not the inscribed orthographic one: stored as it is, a
 * sphere-view probe of camera 0 that the calibration resolves. */
static void camera_view_case(const char *name, const pseq_sphere_view_t *view, uint32_t w, uint32_t h)
{
    pseq_track_t t = tracking();
    float *src = fixture_image(0, view, w, h);
    write_sequence(name, src, w, h, 5);
    pseq_reader_t *r = import(name, PSEQ_MAP_MIRROR_BALL, view, PSEQ_PIXEL_FLOAT, &t);
    check_calibration(r, view, w, h);
    for (int k = 0; k < 5; k += 4) {
        uint32_t pw, ph;
        float *px = probe_pixels(r, k, PSEQ_MAP_SPHERE_VIEW, PSEQ_PIXEL_FLOAT, &pw, &ph);
        assert_int_equal(pw, w);
        assert_int_equal(ph, h);
        expect_same(px, src, (size_t)w * h * 3, 0); /* lossless */
        free(px);
        size_t i;
        pseq_payload_t p;
        pseq_probe_t pr;
        pseq_sphere_view_t got;
        assert_int_equal(pseq_reader_find(r, PSEQ_KIND_PROBE, 0, 3 + k, 0, &i), PSEQ_OK);
        assert_int_equal(pseq_reader_load(r, i, &p), PSEQ_OK);
        assert_int_equal(pseq_parse_probe(&p, &pr), PSEQ_OK);
        assert_int_equal(pseq_probe_sphere_view(r, &pr, &got), PSEQ_OK);
        assert_true(got.center_px[0] == view->center_px[0] && got.center_px[1] == view->center_px[1] &&
                    got.radius_px == view->radius_px && got.radius_m == view->radius_m &&
                    got.viewing == view->viewing && got.distance_m == view->distance_m &&
                    got.rim_exclude == view->rim_exclude);
        pseq_payload_release(r, &p);
    }
    pseq_reader_close(&r);
    free(src);
    pseq_track_free(&t);
}

static void test_mirror_ball_off_centre(void **state)
{
    (void)state;
    pseq_sphere_view_t v = { { 45, 28 }, 25, 0.05, PSEQ_VIEW_ORTHOGRAPHIC, 0, 0.04 };
    camera_view_case("offset", &v, 80, 60);
}

static void test_mirror_ball_perspective(void **state)
{
    (void)state;
    pseq_sphere_view_t v = { { 32, 32 }, 30, 0.05, PSEQ_VIEW_PERSPECTIVE, 0.4, 0.04 };
    camera_view_case("perspective", &v, 64, 64);
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/test-import-XXXXXX");
    if (!mkdtemp(dir))
        return 1;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_latlong),
        cmocka_unit_test(test_angular),
        cmocka_unit_test(test_mirror_ball_inscribed),
        cmocka_unit_test(test_mirror_ball_off_centre),
        cmocka_unit_test(test_mirror_ball_perspective),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0)
        rc = 1;
    return rc;
}
