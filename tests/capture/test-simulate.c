/* test-simulate.c — the capture simulator (capture/simulate.h): the same
 * output for a seed whatever the threads, Eq. 3 against the noise-free
 * truth within the quantization bound, unbiased noise, the latlong truth
 * against the scene, the true calibration, tracking, and the container it
 * writes (verify clean, records as listed in spec/simulator.md). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "capture/sim_container.h"
#include "capture/simulate.h"
#include "capture/sphere_optics.h"

static pseq_scene_t *scene;

static int setup(void **state)
{
    (void)state;
    const char *top = getenv("top_srcdir");
    char path[4096], m[512];
    snprintf(path, sizeof path, "%s/data/sim-scene.json", top ? top : ".");
    if (pseq_scene_load(path, &scene, m)) {
        fprintf(stderr, "%s\n", m);
        return -1;
    }
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    pseq_scene_free(&scene);
    return 0;
}

static void small_rig(pseq_rig_t *rig, uint32_t size)
{
    pseq_rig_paper(rig);
    pseq_rig_set_size(rig, size, size);
}

static pseq_sim_t *make(const pseq_rig_t *rig, const pseq_sim_options_t *o)
{
    pseq_sim_t *s = NULL;
    char m[512];
    if (pseq_sim_create(rig, scene, o, &s, m)) {
        fprintf(stderr, "%s\n", m);
        fail();
    }
    return s;
}

static void base_options(pseq_sim_options_t *o)
{
    pseq_sim_options_default(o);
    o->frames = 3;
    o->supersample = 1;
    o->truth_sensor = 1;
    o->truth_width = 32;
    o->truth_height = 16;
}

static void same_for_a_seed(void **state)
{
    (void)state;
    pseq_rig_t rig;
    small_rig(&rig, 40);
    pseq_sim_options_t o;
    base_options(&o);
    o.stacks = 1;
    o.jitter_m = 1e-3;
    o.roll_deg = 3;
    o.threads = 1;
    pseq_sim_t *a = make(&rig, &o);
    o.threads = 3;
    pseq_sim_t *b = make(&rig, &o);
    o.seed = 2;
    pseq_sim_t *c = make(&rig, &o);
    const size_t plane = 40 * 40;
    int differs = 0;
    for (uint32_t f = 0; f < 3; f++) {
        pseq_sim_frame_t *fa, *fb, *fc;
        assert_int_equal(pseq_sim_frame(a, f, &fa), PSEQ_OK);
        assert_int_equal(pseq_sim_frame(b, f, &fb), PSEQ_OK);
        assert_int_equal(pseq_sim_frame(c, f, &fc), PSEQ_OK);
        for (uint32_t k = 0; k < 3; k++) {
            assert_memory_equal(fa->raw[k].mantissa, fb->raw[k].mantissa, plane);
            assert_memory_equal(fa->raw[k].exponent, fb->raw[k].exponent, pseq_exponent_stride(40, 4) * 40);
            assert_memory_equal(fa->stack[k].samples, fb->stack[k].samples, plane * 8);
            assert_memory_equal(fa->truth_sensor[k].pixels, fb->truth_sensor[k].pixels, plane * sizeof(float));
            differs |= memcmp(fa->raw[k].mantissa, fc->raw[k].mantissa, plane) != 0;
        }
        assert_memory_equal(fa->truth_latlong.pixels, fb->truth_latlong.pixels, 32 * 16 * 3 * sizeof(float));
        assert_int_equal(fa->tracking_count, 1);
        assert_memory_equal(fa->tracking, fb->tracking, sizeof *fa->tracking);
    }
    assert_true(differs); /* another seed: other noise */
    pseq_sim_free(&a);
    pseq_sim_free(&b);
    pseq_sim_free(&c);
}

/* Eq. 3 with the true calibration, for an ideal sensor: every unsaturated
 * pixel within half a DN of the truth; saturated ones only where even the
 * shortest readout saturates. With noise: unbiased, and a few percent. */
static void eq3_against_truth(void **state)
{
    (void)state;
    pseq_rig_t rig;
    small_rig(&rig, 48);
    const size_t plane = 48 * 48;
    for (int noise = 0; noise <= 1; noise++) {
        pseq_sim_options_t o;
        base_options(&o);
        o.noise = noise;
        o.supersample = 2;
        pseq_sim_t *s = make(&rig, &o);
        double sum = 0, sum2 = 0;
        long n = 0, saturated = 0;
        for (uint32_t f = 0; f < 3; f++) {
            pseq_sim_frame_t *fr;
            assert_int_equal(pseq_sim_frame(s, f, &fr), PSEQ_OK);
            for (uint32_t c = 0; c < 3; c++) {
                const pseq_calibration_t *cal = &pseq_sim_camera(s, c)->calibration;
                const pseq_raw_frame_t *raw = &fr->raw[c];
                const float *truth = fr->truth_sensor[c].pixels;
                for (uint32_t y = 0; y < 48; y++)
                    for (uint32_t x = 0; x < 48; x++) {
                        size_t i = (size_t)y * 48 + x;
                        unsigned e = pseq_exponent_at(raw->exponent + y * pseq_exponent_stride(48, 4), x, 4);
                        assert_true(e < 8);
                        double m = raw->mantissa[i];
                        double k = cal->exposures[e].k;
                        if (m >= cal->saturation_level) {
                            assert_int_equal(e, 0);
                            assert_true(truth[i] / k * cal->flat[i] + cal->black_level >= cal->saturation_level - 3);
                            saturated++;
                            continue;
                        }
                        double mc = (m - cal->black_level - cal->dark[e * plane + i]) / cal->flat[i];
                        double est = mc * k, l = truth[i];
                        if (!noise) {
                            if (fabs(est - l) > 0.5 * k * (1 + 1e-6) + 1e-6 * l) {
                                fprintf(stderr, "camera %u pixel %u,%u: m %g e %u estimate %g truth %g\n", c, x, y, m,
                                        e, est, l);
                                fail();
                            }
                        } else if (mc > 50) {
                            double rel = (est - l) / l;
                            sum += rel;
                            sum2 += rel * rel;
                            n++;
                        }
                    }
            }
        }
        if (noise) {
            double mean = sum / n, sd = sqrt(sum2 / n - mean * mean);
            if (!(fabs(mean) < 0.003 && sd < 0.03 && sd > 0.002)) {
                fprintf(stderr, "noise: mean %g, sd %g over %ld pixels\n", mean, sd, n);
                fail();
            }
        }
        (void)saturated;
        pseq_sim_free(&s);
    }
}

/* The latlong truth texel (one ray, supersample 1) is the scene's radiance
 * along its direction from the sphere point that reflects it into the
 * reference camera, at the frame's pose. */
static void latlong_truth(void **state)
{
    (void)state;
    pseq_rig_t rig;
    small_rig(&rig, 32);
    for (int view = 0; view < 2; view++) {
        rig.viewing = view ? PSEQ_VIEW_PERSPECTIVE : PSEQ_VIEW_ORTHOGRAPHIC;
        pseq_sim_options_t o;
        base_options(&o);
        o.roll_deg = 20;
        o.frames = 5;
        pseq_sim_t *s = make(&rig, &o);
        pseq_sim_frame_t *fr;
        assert_int_equal(pseq_sim_frame(s, 1, &fr), PSEQ_OK);
        const pseq_probe_t *p = &fr->truth_latlong;
        assert_int_equal(p->mapping, PSEQ_MAP_LATLONG);
        assert_int_equal(p->flags, PSEQ_PROBE_GROUND_TRUTH);
        assert_int_equal(p->camera, PSEQ_NO_CAMERA);
        assert_true(p->orientation[0] == 1 && p->orientation[1] == 0);
        pseq_sphere_view_t v;
        pseq_rig_sphere_view(&rig, rig.reference_camera, &v);
        double qi[4];
        pseq_quat_conjugate(fr->orientation, qi);
        const float *px = p->pixels;
        int matched = 0;
        pseq_scene_emitter_t em;
        assert_int_equal(pseq_scene_get_emitter(scene, 0, &em), PSEQ_OK);
        for (uint32_t y = 0; y < 16; y++)
            for (uint32_t x = 0; x < 32; x++) {
                double w[3], d[3], pt[3] = { 0, 0, 0 }, o3[3];
                pseq_mapping_direction(PSEQ_MAP_LATLONG, (x + 0.5) / 32, (y + 0.5) / 16, w);
                pseq_quat_rotate(qi, w, d);
                if (!sphere_optics_point(&v, d, pt))
                    continue;
                pseq_quat_rotate(fr->orientation, pt, o3);
                double toward[3];
                for (int k = 0; k < 3; k++) {
                    o3[k] += fr->position[k];
                    toward[k] = em.center[k] - o3[k];
                }
                pseq_normalize3(toward);
                if (pseq_dot3(toward, w) > cos(20 * PSEQ_PI / 180))
                    continue; /* near the lamp texels take many rays: emitter_energy checks those */
                float rgb[3];
                pseq_scene_radiance(scene, o3, w, rgb);
                for (int k = 0; k < 3; k++)
                    assert_true(fabs(rgb[k] - px[3 * (y * 32 + x) + k]) <= 1e-5 * fabs(rgb[k]) + 1e-6);
                matched++;
            }
        assert_true(matched > 400);
        pseq_sim_free(&s);
    }
}


/* Integrate f over the pixel square at (x, y) with n×n rays. */
typedef double (*ray_fn)(void *ctx, double px, double py);
static double pixel_mean(ray_fn f, void *ctx, double x, double y, int n)
{
    double sum = 0;
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++)
            sum += f(ctx, x + (i + 0.5) / n, y + (j + 0.5) / n);
    return sum / (n * n);
}

typedef struct camera_ctx {
    const pseq_sphere_view_t *view;
    double q[4], p[3];
    int band;
} camera_ctx_t;

static double camera_ray_radiance(void *c_, double px, double py)
{
    camera_ctx_t *c = c_;
    sphere_ray_t ray;
    sphere_optics_ray(c->view, px, py, &ray);
    double o[3], d[3];
    pseq_quat_rotate(c->q, ray.origin, o);
    pseq_quat_rotate(c->q, ray.direction, d);
    for (int k = 0; k < 3; k++)
        o[k] += c->p[k];
    float rgb[3];
    pseq_scene_radiance(scene, o, d, rgb);
    return rgb[c->band];
}

typedef struct latlong_ctx {
    const pseq_sphere_view_t *view; /* the reference camera's */
    double q[4], p[3];              /* rig → world at the frame's mid time (reference rotation identity) */
    uint32_t width, height;
} latlong_ctx_t;

/* Green radiance of the latlong truth at texel point (tx, ty): from the
 * sphere point reflecting that direction into the reference camera. */
static double latlong_ray_radiance(void *c_, double tx, double ty)
{
    latlong_ctx_t *c = c_;
    double w[3], d[3], pt[3] = { 0, 0, 0 }, o[3], qi[4];
    pseq_mapping_direction(PSEQ_MAP_LATLONG, tx / c->width, ty / c->height, w);
    pseq_quat_conjugate(c->q, qi);
    pseq_quat_rotate(qi, w, d);
    sphere_optics_point(c->view, d, pt);
    pseq_quat_rotate(c->q, pt, o);
    for (int k = 0; k < 3; k++)
        o[k] += c->p[k];
    float rgb[3];
    pseq_scene_radiance(scene, o, w, rgb);
    return rgb[1];
}

/* The projector's lamp is smaller than a pixel: the pixels (and truth
 * texels) around it must hold its energy, as a brute-force 320×320 rays per
 * pixel says, not what 2×2 rays happen to catch. */
static void emitter_energy(void **state)
{
    (void)state;
    pseq_rig_t rig;
    small_rig(&rig, 128);
    rig.cameras[0] = rig.cameras[1]; /* green alone */
    rig.camera_count = 1;
    rig.reference_camera = 0;
    pseq_sim_options_t o;
    base_options(&o);
    o.supersample = 2;
    o.frames = 30;
    o.rolling_shutter = 0; /* every row at the frame's mid-time pose */
    o.noise = 0;
    o.truth_width = 128;
    o.truth_height = 64;
    pseq_sim_t *s = make(&rig, &o);
    int checked = 0;
    for (uint32_t f = 0; f < 30 && checked < 3; f++) {
        pseq_sim_frame_t *fr;
        assert_int_equal(pseq_sim_frame(s, f, &fr), PSEQ_OK);
        const uint32_t c = 0;
        const float *t = fr->truth_sensor[c].pixels;
        pseq_sphere_view_t view;
        pseq_rig_sphere_view(&rig, c, &view);
        view.rim_exclude = 0;
        camera_ctx_t ctx = { &view, { 0 }, { 0 }, 1 };
        pseq_quat_mul(fr->orientation, rig.cameras[c].rotation, ctx.q);
        memcpy(ctx.p, fr->position, sizeof ctx.p);
        /* Where the lamp is: its direction from the sphere centre, in the
         * camera's frame, imaged (the neighbourhood below covers the
         * parallax across the sphere). */
        pseq_scene_emitter_t em;
        pseq_scene_get_emitter(scene, 0, &em);
        double qi[4], w[3], dc[3], ex, ey;
        pseq_quat_conjugate(ctx.q, qi);
        for (int k = 0; k < 3; k++)
            w[k] = em.center[k] - fr->position[k];
        pseq_quat_rotate(qi, w, dc);
        assert_int_equal(pseq_sphere_view_position(&view, dc, &ex, &ey), 1);
        uint32_t bx = (uint32_t)ex, by = (uint32_t)ey, best = by * 128 + bx;
        for (uint32_t y = by - 3; y <= by + 3; y++)
            for (uint32_t x = bx - 3; x <= bx + 3; x++)
                if (t[y * 128 + x] > t[best])
                    best = y * 64 + x;
        if (t[best] < 300) /* the environment stays below 120 */
            continue; /* the lamp is behind a bar in this frame */
        bx = best % 128;
        by = best / 128;
        double sim = 0, ref = 0;
        for (uint32_t y = by - 2; y <= by + 2; y++)
            for (uint32_t x = bx - 2; x <= bx + 2; x++) {
                sim += t[y * 128 + x];
                ref += pixel_mean(camera_ray_radiance, &ctx, x, y, 320);
            }
        if (fabs(sim - ref) > 0.02 * ref) {
            fprintf(stderr, "frame %u: the lamp's pixels hold %g, brute force %g\n", f, sim, ref);
            fail();
        }
        /* The latlong truth: ∫L dω over the texels round the lamp. */
        latlong_ctx_t lc = { &view, { 0 }, { 0 }, 128, 64 };
        memcpy(lc.q, fr->orientation, sizeof lc.q);
        memcpy(lc.p, fr->position, sizeof lc.p);
        double u, v;
        pseq_mapping_position(PSEQ_MAP_LATLONG, w, &u, &v);
        const float *ll = fr->truth_latlong.pixels;
        double tsim = 0, tref = 0;
        for (int ty = (int)(v * 64) - 2; ty <= (int)(v * 64) + 2; ty++)
            for (int tx = (int)(u * 128) - 2; tx <= (int)(u * 128) + 2; tx++) {
                double om = pseq_mapping_texel_solid_angle(PSEQ_MAP_LATLONG, 128, 64, (uint32_t)tx, (uint32_t)ty);
                tsim += ll[3 * (ty * 128 + tx) + 1] * om;
                tref += pixel_mean(latlong_ray_radiance, &lc, tx, ty, 320) * om;
            }
        if (fabs(tsim - tref) > 0.02 * tref) {
            fprintf(stderr, "frame %u: the lamp's truth texels hold %g sr, brute force %g\n", f, tsim, tref);
            fail();
        }
        checked++;
    }
    assert_int_equal(checked, 3);
    pseq_sim_free(&s);
}

static void calibration_and_tracking(void **state)
{
    (void)state;
    pseq_rig_t rig;
    small_rig(&rig, 32);
    pseq_sim_options_t o;
    base_options(&o);
    o.frames = 4;
    pseq_sim_t *s = make(&rig, &o);
    assert_int_equal(pseq_sim_camera_count(s), 3);
    for (uint32_t c = 0; c < 3; c++) {
        const pseq_sim_camera_t *sc = pseq_sim_camera(s, c);
        assert_int_equal(sc->camera.id, c);
        assert_int_equal(sc->camera.band, rig.cameras[c].band);
        const pseq_calibration_t *cal = &sc->calibration;
        for (uint32_t j = 0; j < 8; j++)
            assert_true(fabs(cal->exposures[j].k * rig.cameras[c].sensitivity * rig.sensor.readouts[j].time_s *
                                 rig.sensor.readouts[j].gain -
                             1) < 1e-12);
        assert_int_equal(cal->reference_camera, 1);
        /* Red is rotated +5° about y from green (Fig. 2): its alignment is that rotation. */
        if (c == 0)
            assert_true(fabs(2 * asin(cal->alignment[2]) - 5 * PSEQ_PI / 180) < 1e-12);
        if (c == 1)
            assert_true(cal->alignment[0] == 1);
        assert_true(fabs(cal->sphere.center_px[0] - (16 + rig.cameras[c].center_offset_px[0])) < 1e-12);
    }
    /* Tracking without jitter: the true pose, from the path's start to its end. */
    double start[3], end[3];
    pseq_scene_path(scene, start, end);
    const double frame_us = pseq_sim_frame_time(s) * 1e6;
    for (uint32_t f = 0; f < 4; f++) {
        pseq_sim_frame_t *fr;
        assert_int_equal(pseq_sim_frame(s, f, &fr), PSEQ_OK);
        assert_int_equal(fr->tracking_count, 1);
        const pseq_tracking_sample_t *t = &fr->tracking[0];
        assert_int_equal(t->frame, f);
        assert_true(t->quality == 1);
        for (int k = 0; k < 3; k++) {
            double want = start[k] + (end[k] - start[k]) * f / 3.0;
            assert_true(fabs(t->position[k] - want) < 1e-12);
            assert_true(fabs(fr->position[k] - want) < 1e-12);
        }
        /* The rig looks along the path: rig +z is world +z here. */
        assert_true(fabs(t->orientation[0] - 1) < 1e-12);
        assert_int_equal(fr->raw[0].time_us, llround(f * frame_us));
        assert_true(fabs(fr->raw[0].row_time_us - frame_us / 32) < 1e-9);
    }
    pseq_sim_free(&s);
    /* A tracker at 100 Hz: about four samples a frame, in time order, tied to no frame. */
    o.tracking_rate_hz = 100;
    o.jitter_m = 2e-3;
    s = make(&rig, &o);
    int64_t last = INT64_MIN;
    size_t total = 0;
    for (uint32_t f = 0; f < 4; f++) {
        pseq_sim_frame_t *fr;
        assert_int_equal(pseq_sim_frame(s, f, &fr), PSEQ_OK);
        for (size_t i = 0; i < fr->tracking_count; i++) {
            assert_true(fr->tracking[i].time_us > last);
            last = fr->tracking[i].time_us;
            assert_true(fr->tracking[i].frame == PSEQ_NO_FRAME);
            assert_true(fr->tracking[i].quality < 1);
        }
        total += fr->tracking_count;
    }
    assert_true(total >= 14 && total <= 18);
    pseq_sim_free(&s);
}

static void bad_options(void **state)
{
    (void)state;
    pseq_rig_t rig;
    small_rig(&rig, 32);
    pseq_sim_options_t o;
    base_options(&o);
    pseq_sim_t *s = NULL;
    char m[512];
    o.supersample = 0;
    assert_int_equal(pseq_sim_create(&rig, scene, &o, &s, m), PSEQ_ERR_INVALID_ARGUMENT);
    assert_null(s);
    base_options(&o);
    o.fps = 1000; /* faster than the sensor */
    assert_int_equal(pseq_sim_create(&rig, scene, &o, &s, m), PSEQ_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(m, "frames per second"));
    base_options(&o);
    rig.sensor.bits = 10;
    rig.sensor.saturation_dn = 1000;
    assert_int_equal(pseq_sim_create(&rig, scene, &o, &s, m), PSEQ_ERR_INVALID_ARGUMENT);
    assert_non_null(strstr(m, "8-bit"));
}

/* The container: clean, with the records of spec/simulator.md §5. */
static void container(void **state)
{
    (void)state;
    char dir[] = "/tmp/pseq-test-simulate-XXXXXX", path[256];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/out.pseq", dir);
    pseq_rig_t rig;
    small_rig(&rig, 24);
    pseq_sim_options_t o;
    base_options(&o);
    o.stacks = 1;
    pseq_sim_t *s = make(&rig, &o);
    pseq_sim_output_t out = { .scene_path = "scene.json", .command = "test" };
    char m[512];
    assert_int_equal(pseq_sim_write_container(s, path, &out, m), PSEQ_OK);
    pseq_verify_report_t rep;
    assert_int_equal(pseq_verify(path, NULL, NULL, NULL, &rep), PSEQ_OK);
    pseq_reader_t *r = NULL;
    assert_int_equal(pseq_reader_open(&r, path, NULL, 0), PSEQ_OK);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_SESSION, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 1);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_CAMERA, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 3);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_CALIBRATION, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 3);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_RAW_FRAME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 9);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_EXPOSURE_STACK, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 9);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_TRACKING, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 3);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_PROBE, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 12);
    assert_int_equal(pseq_reader_count_matching(r, PSEQ_KIND_PROVENANCE, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME), 1);
    /* Every probe is flagged ground truth, in the record header too. */
    size_t i = 0;
    int probes = 0;
    while (pseq_reader_find(r, PSEQ_KIND_PROBE, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, i, &i) == PSEQ_OK) {
        pseq_record_info_t info;
        pseq_reader_info(r, i, &info);
        assert_true(info.flags & PSEQ_RECORD_GROUND_TRUTH);
        probes++;
        i++;
    }
    assert_int_equal(probes, 12);
    /* The raw frame read back is the one simulated. */
    size_t k;
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_RAW_FRAME, 2, 1, 0, &k), PSEQ_OK);
    pseq_payload_t pl;
    assert_int_equal(pseq_reader_load(r, k, &pl), PSEQ_OK);
    pseq_raw_frame_t raw;
    assert_int_equal(pseq_parse_raw_frame(&pl, &raw), PSEQ_OK);
    pseq_sim_frame_t *fr;
    assert_int_equal(pseq_sim_frame(s, 1, &fr), PSEQ_OK);
    assert_memory_equal(raw.mantissa, fr->raw[2].mantissa, 24 * 24);
    pseq_payload_release(r, &pl);
    /* The session says what the calibration cannot. */
    assert_int_equal(pseq_reader_find(r, PSEQ_KIND_SESSION, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &k), PSEQ_OK);
    pseq_kv_list_t kv;
    assert_int_equal(pseq_read_kv(r, k, &kv), PSEQ_OK);
    assert_string_equal(pseq_kv_get(&kv, "sim.seed"), "1");
    assert_non_null(pseq_kv_get(&kv, "sim.sensor.read_noise_dn"));
    pseq_kv_list_free(r, &kv);
    pseq_reader_close(&r);
    /* It does not replace an existing file, and leaves nothing behind. */
    assert_int_equal(pseq_sim_write_container(s, path, &out, m), PSEQ_ERR_EXISTS);
    assert_non_null(strstr(m, path));
    char partial[300];
    snprintf(partial, sizeof partial, "%s.partial", path);
    assert_int_equal(access(partial, F_OK), -1);
    pseq_sim_free(&s);
    unlink(path);
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(same_for_a_seed),        cmocka_unit_test(eq3_against_truth), cmocka_unit_test(latlong_truth),
        cmocka_unit_test(emitter_energy),
        cmocka_unit_test(calibration_and_tracking), cmocka_unit_test(bad_options),     cmocka_unit_test(container),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
