/* simulate.c — the capture simulator (see simulate.h; spec/simulator.md):
 * optics (exact mirror-sphere reflection, supersampled, per camera rotated
 * about the sphere centre), rolling-shutter row timing along the moving
 * rig's path, the sensor (noise, fixed pattern, quantization, the two-stage
 * selection), the noise-free truth and the tracker. */
#include "simulate.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pseq_mapping.h"
#include "pseq_math.h"
#include "rng.h"
#include "sphere_optics.h"

#define TAG_NOISE (1ull << 63) /* frame noise streams: (seed, TAG_NOISE | frame, camera, pixel) */
#define MAX_THREADS 64

struct pseq_sim {
    pseq_rig_t rig;
    const pseq_scene_t *scene;
    pseq_sim_options_t opt;
    pseq_sensor_timing_t timing;
    double frame_s, row_s;     /* frame time and time slot actually used */
    double integration_s;      /* one row's integrations head to tail */
    uint32_t frames;
    sim_motion_t motion;
    uint32_t truth_w, truth_h;
    pseq_sim_camera_t cams[PSEQ_RIG_MAX_CAMERAS];
    pseq_exposure_t *exposures[PSEQ_RIG_MAX_CAMERAS];
    float *dark[PSEQ_RIG_MAX_CAMERAS], *flat[PSEQ_RIG_MAX_CAMERAS];
    pseq_sphere_view_t views[PSEQ_RIG_MAX_CAMERAS];
    /* per-frame buffers */
    uint8_t *mantissa[PSEQ_RIG_MAX_CAMERAS], *exponent[PSEQ_RIG_MAX_CAMERAS], *stack[PSEQ_RIG_MAX_CAMERAS];
    float *truth[PSEQ_RIG_MAX_CAMERAS], *latlong;
    pseq_tracking_sample_t *tracking;
    size_t tracking_cap;
    pseq_sim_frame_t out;
    /* the frame being computed */
    uint32_t cur;
    atomic_uint next_task;
    uint32_t task_count;
};

void pseq_sim_options_default(pseq_sim_options_t *o)
{
    memset(o, 0, sizeof *o);
    o->frames = 60;
    o->supersample = 2;
    o->noise = 1;
    o->seed = 1;
    o->rolling_shutter = 1;
    o->truth_latlong = 1;
}

static double band_value(uint32_t band, const float rgb[3])
{
    switch (band) {
    case PSEQ_BAND_RED: return rgb[0];
    case PSEQ_BAND_GREEN: return rgb[1];
    case PSEQ_BAND_BLUE: return rgb[2];
    }
    return (rgb[0] + rgb[1] + rgb[2]) / 3; /* a monochrome camera: the channels' mean */
}

/* Time (s) the integrations of row y of frame f are centred on. */
static double row_time(const pseq_sim_t *s, uint32_t f, double y)
{
    double slot = s->opt.rolling_shutter ? y : 0.5 * s->rig.sensor.height;
    return f * s->frame_s + slot * s->row_s + 0.5 * s->integration_s;
}

static double frame_mid_time(const pseq_sim_t *s, uint32_t f)
{
    return f * s->frame_s + 0.5 * s->rig.sensor.height * s->row_s + 0.5 * s->integration_s;
}

/* ---- one row of one camera ---- */
static void camera_row(pseq_sim_t *s, uint32_t c, uint32_t y)
{
    const pseq_sensor_config_t *sc = &s->rig.sensor;
    const pseq_rig_camera_t *cam = &s->rig.cameras[c];
    const uint32_t w = sc->width, n = sc->readout_count, ss = s->opt.supersample;
    const size_t plane = (size_t)w * sc->height;
    double p[3], q[4], qt[4];
    sim_motion_pose(&s->motion, row_time(s, s->cur, y + 0.5), p, q, NULL);
    pseq_quat_mul(q, cam->rotation, qt); /* camera frame → rig → world */
    uint8_t exps[32768];
    const pseq_sphere_view_t *view = &s->views[c];
    for (uint32_t x = 0; x < w; x++) {
        /* A pixel wholly outside the sphere's outline sees only the
         * background behind it: one ray at its centre is enough there. */
        double dx = fabs(x + 0.5 - view->center_px[0]), dy = fabs(y + 0.5 - view->center_px[1]);
        double gap = hypot(dx > 0.5 ? dx - 0.5 : 0, dy > 0.5 ? dy - 0.5 : 0);
        const uint32_t n_ss = gap > view->radius_px ? 1 : ss;
        double sum = 0;
        for (uint32_t j = 0; j < n_ss; j++)
            for (uint32_t i = 0; i < n_ss; i++) {
                sphere_ray_t ray;
                sphere_optics_ray(view, x + (i + 0.5) / n_ss, y + (j + 0.5) / n_ss, &ray);
                double o[3], d[3];
                pseq_quat_rotate(qt, ray.origin, o);
                pseq_quat_rotate(qt, ray.direction, d);
                for (int k = 0; k < 3; k++)
                    o[k] += p[k];
                float rgb[3];
                pseq_scene_radiance(s->scene, o, d, rgb);
                sum += band_value(cam->band, rgb);
            }
        double radiance = sum / (n_ss * n_ss);
        size_t i = (size_t)y * w + x;
        if (s->truth[c])
            s->truth[c][i] = (float)radiance;
        uint16_t values[PSEQ_SENSOR_MAX_READOUTS];
        double signal = radiance * cam->sensitivity * s->flat[c][i];
        pseq_sensor_expose(sc, signal, s->dark[c] + i, plane, s->opt.noise,
                           rng_key(s->opt.seed, TAG_NOISE | s->cur, c, i), values);
        pseq_sensor_select(sc, values, &s->mantissa[c][i], &exps[x]);
        if (s->stack[c])
            for (uint32_t j = 0; j < n; j++)
                s->stack[c][j * plane + i] = (uint8_t)values[j];
    }
    pseq_exponent_pack_row(exps, w, 4, s->exponent[c] + (size_t)y * pseq_exponent_stride(w, 4));
}

/* ---- one row of the latlong truth ---- */
static void truth_row(pseq_sim_t *s, uint32_t y)
{
    const uint32_t ref = s->rig.reference_camera, ss = s->opt.supersample, tw = s->truth_w, th = s->truth_h;
    double p[3], q[4], qi[4], qr[4], qri[4];
    sim_motion_pose(&s->motion, frame_mid_time(s, s->cur), p, q, NULL);
    pseq_quat_conjugate(q, qi);
    memcpy(qr, s->rig.cameras[ref].rotation, sizeof qr);
    pseq_quat_conjugate(qr, qri);
    for (uint32_t x = 0; x < tw; x++) {
        double acc[3] = { 0, 0, 0 };
        for (uint32_t j = 0; j < ss; j++)
            for (uint32_t i = 0; i < ss; i++) {
                double w[3], dr[3], dc[3], pc[3] = { 0, 0, 0 }, o[3];
                pseq_mapping_direction(PSEQ_MAP_LATLONG, (x + (i + 0.5) / ss) / tw, (y + (j + 0.5) / ss) / th, w);
                /* The sphere point that reflects w into the reference
                 * camera; the blind spot behind the sphere uses its centre. */
                pseq_quat_rotate(qi, w, dr);
                pseq_quat_rotate(qri, dr, dc);
                sphere_optics_point(&s->views[ref], dc, pc);
                pseq_quat_rotate(qr, pc, o);
                pseq_quat_rotate(q, o, o);
                for (int k = 0; k < 3; k++)
                    o[k] += p[k];
                float rgb[3];
                pseq_scene_radiance(s->scene, o, w, rgb);
                for (int k = 0; k < 3; k++)
                    acc[k] += rgb[k];
            }
        for (int k = 0; k < 3; k++)
            s->latlong[3 * ((size_t)y * tw + x) + k] = (float)(acc[k] / (ss * ss));
    }
}

static void *worker(void *arg)
{
    pseq_sim_t *s = arg;
    const uint32_t h = s->rig.sensor.height, cams = s->rig.camera_count;
    for (;;) {
        uint32_t t = atomic_fetch_add(&s->next_task, 1);
        if (t >= s->task_count)
            return NULL;
        if (t < cams * h)
            camera_row(s, t / h, t % h);
        else
            truth_row(s, t - cams * h);
    }
}

static void tracking_for_frame(pseq_sim_t *s, uint32_t f)
{
    s->out.tracking_count = 0;
    const pseq_sim_options_t *o = &s->opt;
    if (o->tracking_rate_hz <= 0) {
        pseq_tracking_sample_t *t = &s->tracking[0];
        sim_motion_track(&s->motion, frame_mid_time(s, f), o->jitter_m, o->jitter_deg, o->seed, f, t);
        t->frame = f;
        s->out.tracking_count = 1;
        return;
    }
    /* Samples k at t = k / rate whose time falls in this frame's span:
     * from the previous frame's mid time (exclusive) to this one's
     * (inclusive); the last frame takes everything to its last row. */
    double lo = f == 0 ? -INFINITY : frame_mid_time(s, f - 1), hi = frame_mid_time(s, f);
    if (f + 1 == s->frames)
        hi = row_time(s, f, s->rig.sensor.height);
    double start = f == 0 ? 0 : floor(lo * o->tracking_rate_hz) + 1;
    for (double k = start; k / o->tracking_rate_hz <= hi; k++) {
        double t = k / o->tracking_rate_hz;
        if (!(t > lo) || s->out.tracking_count == s->tracking_cap)
            continue;
        pseq_tracking_sample_t *ts = &s->tracking[s->out.tracking_count++];
        sim_motion_track(&s->motion, t, o->jitter_m, o->jitter_deg, o->seed, (uint64_t)k, ts);
        ts->frame = PSEQ_NO_FRAME;
    }
}

pseq_result_t pseq_sim_frame(pseq_sim_t *s, uint32_t f, pseq_sim_frame_t **out)
{
    if (!s || f >= s->frames)
        return PSEQ_ERR_INVALID_ARGUMENT;
    const pseq_sensor_config_t *sc = &s->rig.sensor;
    s->cur = f;
    atomic_store(&s->next_task, 0);
    s->task_count = s->rig.camera_count * sc->height + (s->latlong ? s->truth_h : 0);
    uint32_t nt = s->opt.threads;
    pthread_t th[MAX_THREADS];
    uint32_t started = 0;
    for (; started + 1 < nt; started++)
        if (pthread_create(&th[started], NULL, worker, s) != 0)
            break; /* fewer threads: the work still gets done below */
    worker(s);
    for (uint32_t i = 0; i < started; i++)
        pthread_join(th[i], NULL);

    pseq_sim_frame_t *o = &s->out;
    o->frame = f;
    int64_t t_us = (int64_t)llround(f * s->frame_s * 1e6);
    double mid = frame_mid_time(s, f);
    sim_motion_pose(&s->motion, mid, o->position, o->orientation, &o->along_m);
    for (uint32_t c = 0; c < s->rig.camera_count; c++) {
        uint32_t id = s->cams[c].camera.id;
        o->raw[c] = (pseq_raw_frame_t){ id, f, t_us, sc->width, sc->height, sc->readout_count, 4,
                                        s->row_s * 1e6, s->mantissa[c], s->exponent[c] };
        if (s->stack[c])
            o->stack[c] = (pseq_exposure_stack_t){ id, f, t_us, sc->width, sc->height, sc->readout_count, 8,
                                                   s->stack[c] };
        if (s->truth[c]) {
            pseq_probe_t *pr = &o->truth_sensor[c];
            memset(pr, 0, sizeof *pr);
            pr->frame = f;
            pr->time_us = t_us;
            pr->camera = id;
            pr->mapping = PSEQ_MAP_MIRROR_BALL;
            pr->width = sc->width;
            pr->height = sc->height;
            pr->channels = 1;
            pr->pixel_type = PSEQ_PIXEL_FLOAT;
            pr->flags = PSEQ_PROBE_GROUND_TRUTH;
            memcpy(pr->position, o->position, sizeof pr->position);
            memcpy(pr->orientation, o->orientation, sizeof pr->orientation);
            pr->axis_z = o->along_m;
            pr->pixels = s->truth[c];
        }
    }
    if (s->latlong) {
        pseq_probe_t *pr = &o->truth_latlong;
        memset(pr, 0, sizeof *pr);
        pr->frame = f;
        pr->time_us = (int64_t)llround(mid * 1e6);
        pr->camera = PSEQ_NO_CAMERA;
        pr->mapping = PSEQ_MAP_LATLONG;
        pr->width = s->truth_w;
        pr->height = s->truth_h;
        pr->channels = 3;
        pr->pixel_type = PSEQ_PIXEL_FLOAT;
        pr->flags = PSEQ_PROBE_GROUND_TRUTH;
        memcpy(pr->position, o->position, sizeof pr->position);
        pr->orientation[0] = 1; /* pixels are world directions */
        pr->axis_z = o->along_m;
        pr->pixels = s->latlong;
    }
    tracking_for_frame(s, f);
    o->tracking = s->tracking;
    *out = o;
    return PSEQ_OK;
}

/* ---- setup ---- */

static int check_options(const pseq_sim_options_t *o, char *message)
{
    const char *bad = NULL;
    if (o->supersample < 1 || o->supersample > 16)
        bad = "supersample: must be 1 to 16";
    else if (!(o->speed_variation >= 0 && o->speed_variation < 1))
        bad = "speed variation: must be from 0 to below 1";
    else if (!(o->jitter_m >= 0 && o->jitter_deg >= 0 && isfinite(o->jitter_m + o->jitter_deg)))
        bad = "tracking jitter: must be finite and >= 0";
    else if (!(fabs(o->roll_deg) <= 180))
        bad = "roll: must be within 180 degrees";
    else if (!(o->tracking_rate_hz >= 0 && o->tracking_rate_hz <= 1e5))
        bad = "tracking rate: must be 0 (one sample per frame) to 100000 Hz";
    else if (o->truth_width > 16384 || o->truth_height > 8192)
        bad = "latlong truth: at most 16384 x 8192";
    else if (!(o->length_m >= 0 && o->length_m <= 1e6 && o->speed_m_s >= 0 && o->speed_m_s <= 1e6))
        bad = "path length and speed: must be from 0 to 1e6";
    if (bad)
        snprintf(message, 512, "%s", bad);
    return bad ? -1 : 0;
}

pseq_result_t pseq_sim_create(const pseq_rig_t *rig, const pseq_scene_t *scene, const pseq_sim_options_t *opt,
                              pseq_sim_t **out, char message[512])
{
    *out = NULL;
    message[0] = 0;
    if (pseq_rig_validate(rig, message))
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (rig->sensor.bits > 8) {
        snprintf(message, 512, "sensor: %u-bit readouts; raw frames hold 8-bit mantissas", rig->sensor.bits);
        return PSEQ_ERR_INVALID_ARGUMENT;
    }
    if (check_options(opt, message))
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_sim_t *s = calloc(1, sizeof *s);
    if (!s)
        return PSEQ_ERR_OUT_OF_MEMORY;
    s->rig = *rig;
    s->scene = scene;
    s->opt = *opt;
    const pseq_sensor_config_t *sc = &s->rig.sensor;
    pseq_sensor_timing(sc, &s->timing);
    s->frame_s = s->timing.frame_s;
    if (opt->fps > 0) {
        if (1.0 / opt->fps < s->timing.frame_s * (1 - 1e-12)) {
            snprintf(message, 512, "--fps %g: this sensor runs at most %.4g frames per second", opt->fps,
                     s->timing.fps);
            free(s);
            return PSEQ_ERR_INVALID_ARGUMENT;
        }
        s->frame_s = 1.0 / opt->fps;
    }
    s->row_s = s->frame_s / sc->height;
    s->integration_s = s->timing.integration_s;
    if (s->opt.threads == 0) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        s->opt.threads = n > 0 ? (uint32_t)n : 1;
    }
    if (s->opt.threads > MAX_THREADS)
        s->opt.threads = MAX_THREADS;

    /* The path: the scene's, or as long as asked along its direction. */
    double start[3], end[3];
    pseq_scene_path(scene, start, end);
    double dir[3] = { end[0] - start[0], end[1] - start[1], end[2] - start[2] };
    double len = pseq_normalize3(dir);
    if (len == 0)
        dir[2] = 1;
    if (opt->length_m > 0) {
        double mid[3];
        for (int k = 0; k < 3; k++) {
            mid[k] = 0.5 * (start[k] + end[k]);
            start[k] = mid[k] - 0.5 * opt->length_m * dir[k];
            end[k] = mid[k] + 0.5 * opt->length_m * dir[k];
        }
        len = opt->length_m;
    }
    s->frames = opt->frames;
    if (s->frames == 0) {
        if (!(opt->speed_m_s > 0)) {
            snprintf(message, 512, "give a number of frames or a speed");
            free(s);
            return PSEQ_ERR_INVALID_ARGUMENT;
        }
        double n = floor(len / (opt->speed_m_s * s->frame_s)) + 1;
        if (n > 1e7) {
            snprintf(message, 512, "speed %g m/s: %.3g frames would be needed (at most 10000000)", opt->speed_m_s, n);
            free(s);
            return PSEQ_ERR_INVALID_ARGUMENT;
        }
        s->frames = (uint32_t)n;
        /* The last frame lands on the path's end only if the speed divides it:
         * keep the speed and shorten the path. */
        for (int k = 0; k < 3; k++)
            end[k] = start[k] + opt->speed_m_s * s->frame_s * (s->frames - 1) * dir[k];
    }
    sim_motion_init(&s->motion, start, end, frame_mid_time(s, 0), (s->frames - 1) * s->frame_s,
                    opt->speed_variation, opt->roll_deg);

    s->truth_w = opt->truth_width ? opt->truth_width : sc->width;
    s->truth_h = opt->truth_height ? opt->truth_height : (s->truth_w + 1) / 2;
    const size_t plane = (size_t)sc->width * sc->height;
    int ok = 1;
    for (uint32_t c = 0; c < rig->camera_count; c++) {
        const pseq_rig_camera_t *rc = &rig->cameras[c];
        s->exposures[c] = calloc(sc->readout_count, sizeof(pseq_exposure_t));
        s->dark[c] = calloc(plane * sc->readout_count, sizeof(float));
        s->flat[c] = calloc(plane, sizeof(float));
        s->mantissa[c] = malloc(plane);
        s->exponent[c] = malloc(pseq_exponent_stride(sc->width, 4) * sc->height);
        if (opt->stacks)
            ok &= (s->stack[c] = malloc(plane * sc->readout_count)) != NULL;
        if (opt->truth_sensor)
            ok &= (s->truth[c] = malloc(plane * sizeof(float))) != NULL;
        ok &= s->exposures[c] && s->dark[c] && s->flat[c] && s->mantissa[c] && s->exponent[c];
        if (!ok)
            break;
        if (opt->noise) {
            pseq_sensor_fixed_pattern(sc, opt->seed, c, s->dark[c], s->flat[c]);
        } else {
            for (size_t i = 0; i < plane; i++)
                s->flat[c][i] = 1; /* an ideal sensor: no fixed pattern; dark stays 0 */
        }
        for (uint32_t j = 0; j < sc->readout_count; j++)
            s->exposures[c][j] = (pseq_exposure_t){ sc->readouts[j].time_s, sc->readouts[j].gain,
                                                    pseq_sensor_k(sc, rc->sensitivity, j) };
        pseq_rig_sphere_view(rig, c, &s->views[c]);
        pseq_sim_camera_t *sc_out = &s->cams[c];
        sc_out->camera = (pseq_camera_t){ c, rc->band, sc->width, sc->height, sc->bits, sc->readout_count, { 0 } };
        snprintf(sc_out->camera.name, sizeof sc_out->camera.name, "%s", rc->name);
        pseq_calibration_t *cal = &sc_out->calibration;
        cal->camera = c;
        cal->valid_from_frame = 0;
        cal->width = sc->width;
        cal->height = sc->height;
        cal->exposure_count = sc->readout_count;
        cal->exposures = s->exposures[c];
        cal->black_level = sc->black_level_dn;
        cal->saturation_level = sc->saturation_dn;
        cal->dark = s->dark[c];
        cal->flat = s->flat[c];
        cal->sphere = s->views[c];
        cal->reference_camera = rig->reference_camera;
        /* Directions this camera computes in its own frame, rotated onto the
         * reference camera's (= the rig frame): the camera's rotation
         * relative to the reference's. */
        double qi[4];
        pseq_quat_conjugate(rig->cameras[rig->reference_camera].rotation, qi);
        pseq_quat_mul(qi, rc->rotation, cal->alignment);
    }
    if (ok && opt->truth_latlong)
        ok = (s->latlong = malloc((size_t)s->truth_w * s->truth_h * 3 * sizeof(float))) != NULL;
    s->tracking_cap = opt->tracking_rate_hz > 0 ? (size_t)ceil(2 * s->frame_s * opt->tracking_rate_hz) + 4 : 1;
    if (ok)
        ok = (s->tracking = calloc(s->tracking_cap, sizeof *s->tracking)) != NULL;
    if (!ok) {
        pseq_sim_free(&s);
        snprintf(message, 512, "out of memory");
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    *out = s;
    return PSEQ_OK;
}

void pseq_sim_free(pseq_sim_t **sp)
{
    if (!sp || !*sp)
        return;
    pseq_sim_t *s = *sp;
    for (uint32_t c = 0; c < PSEQ_RIG_MAX_CAMERAS; c++) {
        free(s->exposures[c]);
        free(s->dark[c]);
        free(s->flat[c]);
        free(s->mantissa[c]);
        free(s->exponent[c]);
        free(s->stack[c]);
        free(s->truth[c]);
    }
    free(s->latlong);
    free(s->tracking);
    free(s);
    *sp = NULL;
}

uint32_t pseq_sim_frame_count(const pseq_sim_t *s)
{
    return s->frames;
}

uint32_t pseq_sim_camera_count(const pseq_sim_t *s)
{
    return s->rig.camera_count;
}

const pseq_sim_camera_t *pseq_sim_camera(const pseq_sim_t *s, uint32_t i)
{
    return i < s->rig.camera_count ? &s->cams[i] : NULL;
}

double pseq_sim_frame_time(const pseq_sim_t *s)
{
    return s->frame_s;
}

const pseq_sensor_timing_t *pseq_sim_timing(const pseq_sim_t *s)
{
    return &s->timing;
}

const sim_motion_t *pseq_sim_motion(const pseq_sim_t *s)
{
    return &s->motion;
}

const pseq_sim_options_t *pseq_sim_options(const pseq_sim_t *s)
{
    return &s->opt;
}

const pseq_rig_t *pseq_sim_rig(const pseq_sim_t *s)
{
    return &s->rig;
}

const pseq_scene_t *pseq_sim_scene(const pseq_sim_t *s)
{
    return s->scene;
}

void pseq_sim_truth_size(const pseq_sim_t *s, uint32_t *width, uint32_t *height)
{
    *width = s->latlong ? s->truth_w : 0;
    *height = s->latlong ? s->truth_h : 0;
}
