/* test-assemble.c — pseq_assemble end to end on synthetic captures whose
 * radiance is known in every direction (tests/assemble/synth.c): accuracy of
 * the world-frame volume for orthographic and perspective views, latlong
 * and octahedral maps; colour alignment to a quarter pixel (and its failure
 * without the calibrated rotations); the rolling-shutter correction; the
 * path (backtracking, standing still); in-place replacement and
 * re-assembly; Eq. 2 from stacks. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "capture/assemble.h"
#include "check.h"
#include "capture/hdr.h"
#include "pseq_image.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "synth.h"

static char dir[64];

static int setup(void **state)
{
    (void)state;
    snprintf(dir, sizeof dir, "/tmp/pseq-assemble-XXXXXX");
    return mkdtemp(dir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    if (getenv("PSEQ_TEST_KEEP")) /* keep the files to look at */
        return 0;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf %s", dir);
    return system(cmd);
}

static void path_of(char *out, size_t n, const char *name)
{
    snprintf(out, n, "%s/%s", dir, name);
}

typedef struct result {
    pseq_reader_t *r;
    pseq_volume_t volume;
    pseq_payload_t payload;
    pseq_assemble_report_t report;
} result_t;

static void assemble_synth(const synth_options_t *so, pseq_assemble_options_t *ao, const char *name, result_t *res)
{
    char in[128], out[128];
    snprintf(in, sizeof in, "%s/%s-in.pseq", dir, name);
    snprintf(out, sizeof out, "%s/%s-out.pseq", dir, name);
    assert_int_equal(synth_write(in, so), PSEQ_OK);
    ao->sync_never = 1;
    ao->overwrite = 1;
    char message[PSEQ_MESSAGE_SIZE];
    pseq_result_t rc = pseq_assemble(in, out, ao, &res->report, message);
    if (rc)
        fail_msg("assemble %s: %s", name, message);
    assert_int_equal(pseq_verify(out, NULL, NULL, NULL, NULL), PSEQ_OK);
    assert_int_equal(pseq_reader_open(&res->r, out, NULL, 0), PSEQ_OK);
    size_t i;
    assert_int_equal(pseq_reader_find(res->r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
    pseq_record_info_t info;
    pseq_reader_info(res->r, i, &info);
    assert_int_equal(info.codec, PSEQ_CODEC_NONE); /* mapped by renderers */
    assert_int_equal(pseq_reader_load(res->r, i, &res->payload), PSEQ_OK);
    assert_int_equal(pseq_parse_volume(&res->payload, &res->volume), PSEQ_OK);
}

static void release(result_t *res)
{
    pseq_payload_release(res->r, &res->payload);
    pseq_reader_close(&res->r);
}

static void base_options(synth_options_t *so)
{
    synth_defaults(so);
    so->size = 192;
    so->radius_px = 88;
    so->frames = 3;
    so->speed_m_s = 0.5;
    /* 10^0..10^4 for a sensor 1000× as sensitive: well exposed, within
     * half floats, and smooth enough to measure resampling; test-hdr covers
     * the whole range at the pixel level. */
    so->sensitivity = 1000;
    so->dyn_range_log10 = 4;
}

/* Slice k against the truth for the rig orientation of its frame. */
static void slice_accuracy(const synth_options_t *so, const result_t *res, uint32_t k, accuracy_t *acc)
{
    const pseq_volume_t *v = &res->volume;
    float *rgb = check_slice(v, k);
    assert_non_null(rgb);
    check_accuracy(so, v->mapping, v->width, v->height, rgb, v->entries[k].orientation, 0.08, acc);
    free(rgb);
}

static void expect_accuracy(const char *what, const accuracy_t *a, double median, double p95)
{
    printf("# %s: %zu texels, relative error median %.3f%%, mean %.3f%%, p95 %.3f%%, max %.2f%%\n", what, a->texels,
           100 * a->median_rel, 100 * a->mean_rel, 100 * a->p95_rel, 100 * a->max_rel);
    assert_true(a->texels > 1000);
    if (a->median_rel > median || a->p95_rel > p95)
        fail_msg("%s: median %.3f%% (limit %.3f%%), p95 %.3f%% (limit %.3f%%)", what, 100 * a->median_rel,
                 100 * median, 100 * a->p95_rel, 100 * p95);
}

static void test_orthographic_latlong(void **state)
{
    (void)state;
    synth_options_t so;
    base_options(&so);
    pseq_assemble_options_t ao;
    memset(&ao, 0, sizeof ao);
    result_t res;
    assemble_synth(&so, &ao, "ortho", &res);
    assert_int_equal(res.volume.mapping, PSEQ_MAP_LATLONG);
    assert_int_equal(res.volume.count, so.frames);
    assert_int_equal(res.report.frames, so.frames);
    accuracy_t a;
    slice_accuracy(&so, &res, 1, &a);
    expect_accuracy("orthographic latlong half", &a, 0.01, 0.03);
    /* Each probe record holds the same world-frame pixels as its slice. */
    size_t i;
    assert_int_equal(pseq_reader_find(res.r, PSEQ_KIND_PROBE, PSEQ_NO_CAMERA, res.volume.entries[1].frame, 0, &i),
                     PSEQ_OK);
    pseq_payload_t p;
    pseq_probe_t pr;
    assert_int_equal(pseq_reader_load(res.r, i, &p), PSEQ_OK);
    assert_int_equal(pseq_parse_probe(&p, &pr), PSEQ_OK);
    assert_true(pr.flags & PSEQ_PROBE_ASSEMBLED);
    assert_true(pr.orientation[0] == 1 && pr.orientation[1] == 0);
    assert_true(fabs(pr.axis_z - res.volume.entries[1].z) < 1e-12);
    assert_memory_equal(pr.pixels, (const uint8_t *)res.volume.pixels + pseq_volume_slice_bytes(&res.volume),
                        pseq_volume_slice_bytes(&res.volume));
    pseq_payload_release(res.r, &p);
    release(&res);
}

static void test_perspective_octahedral(void **state)
{
    (void)state;
    synth_options_t so;
    base_options(&so);
    so.perspective = 1;
    so.distance_m = 0.4; /* 8 sphere radii */
    so.center_dx = 3.5;
    so.center_dy = -2.25;
    pseq_assemble_options_t ao;
    memset(&ao, 0, sizeof ao);
    ao.mapping = PSEQ_MAP_OCTAHEDRAL;
    ao.pixel_type = PSEQ_PIXEL_FLOAT;
    result_t res;
    assemble_synth(&so, &ao, "persp", &res);
    assert_int_equal(res.volume.mapping, PSEQ_MAP_OCTAHEDRAL);
    assert_int_equal(res.volume.pixel_type, PSEQ_PIXEL_FLOAT);
    assert_int_equal(res.volume.sphere.viewing, PSEQ_VIEW_PERSPECTIVE);
    accuracy_t a;
    slice_accuracy(&so, &res, 0, &a);
    expect_accuracy("perspective octahedral float", &a, 0.01, 0.03);
    release(&res);
}

/* Spot centroids of R and B against G, in camera pixels at the spot. */
static double misalignment_px(const synth_options_t *so, const result_t *res)
{
    const pseq_volume_t *v = &res->volume;
    float *rgb = check_slice(v, 0);
    double spot[3], cen[3][3];
    synth_spot_direction(spot);
    for (int c = 0; c < 3; c++)
        check_centroid(so, v->mapping, v->width, v->height, rgb, c, spot, 8 * PSEQ_PI / 180, cen[c]);
    free(rgb);
    /* Pixels per radian at the spot, along the larger (tangential) axis. */
    double inv[4], d_rig[3];
    pseq_quat_conjugate(v->entries[0].orientation, inv);
    pseq_quat_rotate(inv, spot, d_rig);
    double theta = acos(d_rig[2]);
    double px_per_rad = so->radius_px / (2 * cos(theta / 2));
    double worst = 0;
    for (int c = 0; c < 3; c += 2) {
        double x[3];
        pseq_cross3(cen[c], cen[1], x);
        double ang = atan2(pseq_length3(x), pseq_dot3(cen[c], cen[1]));
        if (ang * px_per_rad > worst)
            worst = ang * px_per_rad;
    }
    double x[3];
    pseq_cross3(cen[1], spot, x);
    printf("# spot: G centroid %.4f px from the true direction, R/B misalignment %.4f px\n",
           atan2(pseq_length3(x), pseq_dot3(cen[1], spot)) * px_per_rad, worst);
    return worst;
}

static void test_channel_alignment(void **state)
{
    (void)state;
    synth_options_t so;
    base_options(&so);
    so.frames = 1;
    so.spot = 1;
    so.size = 256;
    so.radius_px = 120;
    pseq_assemble_options_t ao;
    memset(&ao, 0, sizeof ao);
    ao.pixel_type = PSEQ_PIXEL_FLOAT;
    result_t res;
    assemble_synth(&so, &ao, "align", &res);
    double aligned = misalignment_px(&so, &res);
    release(&res);
    assert_true(aligned < 0.25);
    /* The same capture with a calibration that ignores the cameras' 5°. */
    so.wrong_alignment = 1;
    assemble_synth(&so, &ao, "misalign", &res);
    double wrong = misalignment_px(&so, &res);
    release(&res);
    assert_true(wrong > 10 * 0.25);
}

/* The rig turns 30°/s: rows see the world at their own instants. */
static void test_rolling_shutter(void **state)
{
    (void)state;
    synth_options_t so;
    base_options(&so);
    so.frames = 2;
    so.yaw_deg_s = 45;
    so.dyn_range_log10 = 3;
    pseq_assemble_options_t ao;
    memset(&ao, 0, sizeof ao);
    ao.pixel_type = PSEQ_PIXEL_FLOAT;
    result_t res;
    assemble_synth(&so, &ao, "rolling", &res);
    accuracy_t on, off;
    assert_int_equal(res.report.rolling_frames, so.frames);
    slice_accuracy(&so, &res, 1, &on);
    release(&res);
    ao.no_rolling = 1;
    assemble_synth(&so, &ao, "no-rolling", &res);
    assert_int_equal(res.report.rolling_frames, 0);
    slice_accuracy(&so, &res, 1, &off);
    release(&res);
    expect_accuracy("45°/s yaw, rolling correction", &on, 0.01, 0.03);
    printf("# without the correction: median %.3f%%, p95 %.3f%%\n", 100 * off.median_rel, 100 * off.p95_rel);
    assert_true(off.p95_rel > 1.5 * on.p95_rel);
}

/* Standing still then moving out and back: slices ordered, duplicates merged. */
static void test_path_backtrack_and_still(void **state)
{
    (void)state;
    synth_options_t so;
    base_options(&so);
    so.size = 64;
    so.radius_px = 29;
    so.frames = 16;
    so.still_frames = 4;
    so.backtrack = 1;
    pseq_assemble_options_t ao;
    memset(&ao, 0, sizeof ao);
    result_t res;
    assemble_synth(&so, &ao, "path", &res);
    const pseq_volume_t *v = &res.volume;
    printf("# %u frames: %u slices, merge distance %.2f mm, axis (%.3f %.3f %.3f)\n", so.frames, v->count,
           res.report.merge_m * 1e3, v->axis_direction[0], v->axis_direction[1], v->axis_direction[2]);
    assert_true(fabs(v->axis_direction[0]) > 0.999999);
    assert_true(v->count < so.frames);  /* the still frames became one slice */
    assert_true(v->count >= 6);
    for (uint32_t k = 1; k < v->count; k++)
        assert_true(v->entries[k].z > v->entries[k - 1].z);
    assert_true(v->entries[0].z >= 0 && v->entries[0].z <= res.report.merge_m);
    /* Every frame still has its probe. */
    assert_int_equal(pseq_reader_count_matching(res.r, PSEQ_KIND_PROBE, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), so.frames);
    release(&res);
}

static void test_in_place_and_reassembly(void **state)
{
    (void)state;
    synth_options_t so;
    base_options(&so);
    so.size = 64;
    so.radius_px = 29;
    so.frames = 4;
    char in[128];
    path_of(in, sizeof in, "inplace.pseq");
    assert_int_equal(synth_write(in, &so), PSEQ_OK);
    pseq_assemble_options_t ao;
    memset(&ao, 0, sizeof ao);
    ao.sync_never = 1;
    char message[PSEQ_MESSAGE_SIZE];
    for (int round = 0; round < 2; round++) {
        pseq_assemble_report_t rep;
        pseq_result_t rc = pseq_assemble(in, NULL, &ao, &rep, message);
        if (rc)
            fail_msg("round %d: %s", round, message);
        pseq_reader_t *r;
        assert_int_equal(pseq_reader_open(&r, in, NULL, 0), PSEQ_OK);
        assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_PROBE, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), so.frames);
        assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 1);
        assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_RAW_FRAME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME),
                         3 * so.frames);
        assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_PROVENANCE, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME),
                         (size_t)round + 1);
        pseq_reader_close(&r);
    }
    char partial[160];
    snprintf(partial, sizeof partial, "%s.partial", in);
    assert_int_not_equal(access(partial, F_OK), 0);
}

static void test_eq2_method(void **state)
{
    (void)state;
    synth_options_t so;
    base_options(&so);
    so.size = 64;
    so.radius_px = 29;
    so.frames = 2;
    so.stacks = 1;
    pseq_assemble_options_t ao;
    memset(&ao, 0, sizeof ao);
    ao.pixel_type = PSEQ_PIXEL_FLOAT;
    result_t a, b;
    assemble_synth(&so, &ao, "eq3", &a);
    ao.method = PSEQ_HDR_EQ2;
    assemble_synth(&so, &ao, "eq2", &b);
    /* The host picked the highest unsaturated readout: Eq. 2 finds the same. */
    assert_memory_equal(a.volume.pixels, b.volume.pixels, pseq_volume_slice_bytes(&a.volume) * a.volume.count);
    release(&a);
    release(&b);
    ao.method = PSEQ_HDR_DEBEVEC;
    assemble_synth(&so, &ao, "debevec", &b);
    accuracy_t acc;
    slice_accuracy(&so, &b, 0, &acc);
    expect_accuracy("Debevec–Malik merge", &acc, 0.05, 0.2);
    release(&b);
}

/* Energy of the reference camera's image, Σ L·Ω over its usable disc. */
static double disc_energy(const pseq_sphere_view_t *v, uint32_t w, uint32_t h, const float *L, uint32_t channels,
                          uint32_t channel)
{
    double e = 0;
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            double om = pseq_sphere_view_pixel_solid_angle(v, x, y);
            if (om > 0)
                e += om * L[((size_t)y * w + x) * channels + channel];
        }
    return e;
}

/* Mirror ball → latlong (assembly) → mirror ball (libformat's resampler):
 * the energy of the usable disc survives within 1 %. */
static void test_energy_round_trip(void **state)
{
    (void)state;
    synth_options_t so;
    base_options(&so);
    so.frames = 1;
    so.speed_m_s = 0;
    pseq_assemble_options_t ao;
    memset(&ao, 0, sizeof ao);
    ao.pixel_type = PSEQ_PIXEL_FLOAT;
    result_t res;
    assemble_synth(&so, &ao, "energy", &res);
    /* The green (reference) camera's radiance, by Eq. 3. */
    size_t ci, fi;
    pseq_payload_t pc, pf;
    pseq_calibration_t cal;
    pseq_raw_frame_t f;
    assert_int_equal(pseq_find_calibration(res.r, 2, 0, &ci), PSEQ_OK);
    assert_int_equal(pseq_reader_load(res.r, ci, &pc), PSEQ_OK);
    assert_int_equal(pseq_parse_calibration(&pc, &cal), PSEQ_OK);
    assert_int_equal(pseq_reader_find(res.r, PSEQ_KIND_RAW_FRAME, 2, 0, 0, &fi), PSEQ_OK);
    assert_int_equal(pseq_reader_load(res.r, fi, &pf), PSEQ_OK);
    assert_int_equal(pseq_parse_raw_frame(&pf, &f), PSEQ_OK);
    pseq_shading_t sh;
    assert_int_equal(pseq_shading_init(&sh, &cal), PSEQ_OK);
    size_t n = (size_t)f.width * f.height;
    float *ball = malloc(n * sizeof *ball), *back = malloc(n * 3 * sizeof *back);
    pseq_hdr_eq3_rows(&sh, &f, 0, f.height, ball, NULL);
    double before = disc_energy(&cal.sphere, f.width, f.height, ball, 1, 0);
    /* The volume's slice is the world frame, here the rig's. */
    const pseq_volume_t *v = &res.volume;
    float *lat = check_slice(v, 0);
    pseq_image_t src = { v->mapping, NULL, v->width, v->height, 3, 0, 0, lat, NULL, NULL, NULL };
    pseq_image_t dst = { 0, &cal.sphere, f.width, f.height, 3, 0, 0, NULL, NULL, NULL, NULL };
    pseq_resample_options_t ro = PSEQ_RESAMPLE_OPTIONS_INIT;
    assert_int_equal(pseq_image_resample(&src, &dst, back, NULL, &ro), PSEQ_OK);
    double after = disc_energy(&cal.sphere, f.width, f.height, back, 3, 1);
    printf("# round trip mirror ball → %s %ux%u → mirror ball: energy %.6g → %.6g (%+.3f%%)\n",
           v->mapping == PSEQ_MAP_LATLONG ? "latlong" : "octahedral", v->width, v->height, before, after,
           100 * (after / before - 1));
    assert_true(fabs(after / before - 1) < 0.01);
    free(ball);
    free(back);
    free(lat);
    pseq_shading_free(&sh);
    pseq_payload_release(res.r, &pc);
    pseq_payload_release(res.r, &pf);
    release(&res);
}

/* Probes imported as latlong images in the rig frame (as pseq import
 * stores them, with the rig's pose): assembly turns them into the world
 * frame exactly like captured frames. */
static void test_imported_latlong(void **state)
{
    (void)state;
    synth_options_t so;
    base_options(&so);
    so.rim_exclude = 0; /* nothing is hidden in an imported latlong */
    char in[128], out[128];
    path_of(in, sizeof in, "import-in.pseq");
    path_of(out, sizeof out, "import-out.pseq");
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.flags = PSEQ_WRITE_OVERWRITE;
    wo.sync = PSEQ_SYNC_NEVER;
    pseq_writer_t *w;
    assert_int_equal(pseq_writer_open(&w, in, NULL, &wo), PSEQ_OK);
    const uint32_t W = 256, H = 128;
    float *px = malloc((size_t)W * H * 3 * sizeof *px);
    double yaw[3] = { 0, 30, 75 }, yax[3] = { 0, 1, 0 };
    for (int f = 0; f < 3; f++) {
        pseq_probe_t pr;
        memset(&pr, 0, sizeof pr);
        pr.frame = f;
        pr.time_us = f * 40000;
        pr.camera = PSEQ_NO_CAMERA;
        pr.mapping = PSEQ_MAP_LATLONG;
        pr.width = W;
        pr.height = H;
        pr.channels = 3;
        pr.pixel_type = PSEQ_PIXEL_FLOAT;
        pr.position[0] = 0.1 * f;
        pseq_quat_from_axis_angle(yax, yaw[f] * PSEQ_PI / 180, pr.orientation);
        pr.axis_z = NAN;
        for (uint32_t y = 0; y < H; y++)
            for (uint32_t x = 0; x < W; x++) {
                double d[3], dw[3];
                pseq_mapping_direction(PSEQ_MAP_LATLONG, (x + 0.5) / W, (y + 0.5) / H, d);
                pseq_quat_rotate(pr.orientation, d, dw);
                for (int c = 0; c < 3; c++)
                    px[3 * ((size_t)y * W + x) + (size_t)c] = (float)synth_radiance(&so, c, dw);
            }
        pr.pixels = px;
        assert_int_equal(pseq_write_probe(w, &pr), PSEQ_OK);
    }
    assert_int_equal(pseq_writer_finish(w), PSEQ_OK);
    pseq_writer_close(&w);
    free(px);
    pseq_assemble_options_t ao;
    memset(&ao, 0, sizeof ao);
    ao.pixel_type = PSEQ_PIXEL_FLOAT;
    ao.sync_never = 1;
    ao.overwrite = 1;
    ao.width = 128;
    ao.height = 64;
    char message[PSEQ_MESSAGE_SIZE];
    pseq_assemble_report_t rep;
    if (pseq_assemble(in, out, &ao, &rep, message))
        fail_msg("%s", message);
    result_t res;
    assert_int_equal(pseq_reader_open(&res.r, out, NULL, 0), PSEQ_OK);
    size_t i;
    assert_int_equal(pseq_reader_find(res.r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i), PSEQ_OK);
    assert_int_equal(pseq_reader_load(res.r, i, &res.payload), PSEQ_OK);
    assert_int_equal(pseq_parse_volume(&res.payload, &res.volume), PSEQ_OK);
    assert_int_equal(res.volume.count, 3);
    for (uint32_t k = 0; k < 3; k++) {
        float *rgb = check_slice(&res.volume, k);
        accuracy_t a;
        /* Whole sphere: an imported latlong has no blind spot. */
        double none[4] = { 1, 0, 0, 0 };
        synth_options_t whole = so;
        whole.rim_exclude = 1; /* check_accuracy then excludes nothing */
        check_accuracy(&whole, res.volume.mapping, res.volume.width, res.volume.height, rgb, none, -10, &a);
        char what[64];
        snprintf(what, sizeof what, "imported latlong, yaw %.0f°", yaw[k]);
        expect_accuracy(what, &a, 0.01, 0.03);
        free(rgb);
    }
    release(&res);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_orthographic_latlong),
        cmocka_unit_test(test_perspective_octahedral),
        cmocka_unit_test(test_channel_alignment),
        cmocka_unit_test(test_rolling_shutter),
        cmocka_unit_test(test_path_backtrack_and_still),
        cmocka_unit_test(test_in_place_and_reassembly),
        cmocka_unit_test(test_eq2_method),
        cmocka_unit_test(test_energy_round_trip),
        cmocka_unit_test(test_imported_latlong),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
