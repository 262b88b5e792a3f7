/* simulate.c — the capture simulator (see simulate.h; spec/simulator.md):
 * optics (exact mirror-sphere reflection, supersampled, per camera rotated
 * about the sphere centre), rolling-shutter row timing along the moving
 * rig's path, the sensor (noise, fixed pattern, quantization, the two-stage
 * selection), the noise-free truth and the tracker. */
#include "simulate.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/util/parallel.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "libformat/util/rng.h"
#include "sphere_optics.h"

#define TAG_NOISE (1ull << 63) /* frame noise streams: (seed, TAG_NOISE | frame, camera, pixel) */
#define MAX_EMITTERS 8
#define EMITTER_DENSITY 128 /* samples per pixel width where a lamp may be */
#define EMITTER_MARGIN 0.25 /* pixels (or texels) of room around a lamp's image */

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
    pseq_sphere_view_t whole_views[PSEQ_RIG_MAX_CAMERAS]; /* the same without rim exclusion */
    pseq_scene_emitter_t emitters[MAX_EMITTERS];
    uint32_t emitter_count;
    /* per-frame buffers */
    uint8_t *mantissa[PSEQ_RIG_MAX_CAMERAS], *exponent[PSEQ_RIG_MAX_CAMERAS], *stack[PSEQ_RIG_MAX_CAMERAS];
    float *truth[PSEQ_RIG_MAX_CAMERAS], *latlong;
    pseq_tracking_sample_t *tracking;
    size_t tracking_cap;
    pseq_sim_frame_t out;
    /* the frame being computed */
    uint32_t cur;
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

/* ---- integrating a pixel ---- */

/* The radiance seen at image point (x, y) (pixel or texel units) into out[3]. */
typedef void (*sample_fn)(const void *ctx, double x, double y, double out[3]);

/* The mean over the pixel square [x, x+1]×[y, y+1] of an n×n grid of
 * samples, except inside `rect` (x0, x1, y0, y1; NULL for none): that part
 * is sampled at EMITTER_DENSITY points per pixel width and weighted by its
 * area, and the grid points outside it stand for the rest (a finer grid if
 * none falls outside). The lamp is far smaller than a pixel: s×s samples
 * would catch it in 0, 1 or 2 of them (spec/simulator.md §1). */
static void pixel_mean(sample_fn f, const void *ctx, double x, double y, uint32_t n, const double *rect,
                       double out[3])
{
    double r[4] = { 0, 0, 0, 0 }, in[3] = { 0, 0, 0 }, area = 0, v[3];
    if (rect) {
        r[0] = fmax(rect[0], x);
        r[1] = fmin(rect[1], x + 1);
        r[2] = fmax(rect[2], y);
        r[3] = fmin(rect[3], y + 1);
        if (r[1] > r[0] && r[3] > r[2])
            area = (r[1] - r[0]) * (r[3] - r[2]);
    }
    if (area > 0) {
        uint32_t nx = (uint32_t)ceil((r[1] - r[0]) * EMITTER_DENSITY), ny = (uint32_t)ceil((r[3] - r[2]) * EMITTER_DENSITY);
        for (uint32_t j = 0; j < ny; j++)
            for (uint32_t i = 0; i < nx; i++) {
                f(ctx, r[0] + (i + 0.5) * (r[1] - r[0]) / nx, r[2] + (j + 0.5) * (r[3] - r[2]) / ny, v);
                for (int k = 0; k < 3; k++)
                    in[k] += v[k];
            }
        for (int k = 0; k < 3; k++)
            in[k] /= (double)nx * ny;
    }
    double rest[3] = { 0, 0, 0 };
    if (area < 1 - 1e-12) {
        uint32_t count = 0;
        for (uint32_t g = n; count == 0 && g <= 64; g *= 2)
            for (uint32_t j = 0; j < g; j++)
                for (uint32_t i = 0; i < g; i++) {
                    double px = x + (i + 0.5) / g, py = y + (j + 0.5) / g;
                    if (area > 0 && px >= r[0] && px < r[1] && py >= r[2] && py < r[3])
                        continue;
                    f(ctx, px, py, v);
                    for (int k = 0; k < 3; k++)
                        rest[k] += v[k];
                    count++;
                }
        /* a box covering every grid point of the pixel leaves only slivers
         * of it outside: they take the box's mean (was 0/0, a NaN texel) */
        for (int k = 0; k < 3; k++)
            rest[k] = count ? rest[k] / count : in[k];
    }
    for (int k = 0; k < 3; k++)
        out[k] = area * in[k] + (1 - area) * rest[k];
}

/* Grow box (x0, x1, y0, y1) to hold (x, y). */
static void box_add(double box[4], double x, double y)
{
    box[0] = fmin(box[0], x);
    box[1] = fmax(box[1], x);
    box[2] = fmin(box[2], y);
    box[3] = fmax(box[3], y);
}

static void box_widen(double box[4], double margin)
{
    box[0] -= margin;
    box[1] += margin;
    box[2] -= margin;
    box[3] += margin;
}

/* Corner k of emitter e (0 its centre, 1..4 its corners). */
static void emitter_point(const pseq_scene_emitter_t *e, int k, double x[3])
{
    double su = k == 0 ? 0 : (k & 1 ? 1 : -1), sv = k == 0 ? 0 : (k & 2 ? 1 : -1);
    for (int i = 0; i < 3; i++)
        x[i] = e->center[i] + su * e->half_u[i] + sv * e->half_v[i];
}

/* ---- one row of one camera ---- */

typedef struct camera_sampler {
    const pseq_sim_t *s;
    const pseq_sphere_view_t *view;
    double p[3], qt[4]; /* the rig's position and camera → world rotation for this row */
    uint32_t band;
} camera_sampler_t;

static void camera_sample(const void *ctx, double px, double py, double out[3])
{
    const camera_sampler_t *cs = ctx;
    sphere_ray_t ray;
    sphere_optics_ray(cs->view, px, py, &ray);
    double o[3], d[3];
    pseq_quat_rotate(cs->qt, ray.origin, o);
    pseq_quat_rotate(cs->qt, ray.direction, d);
    for (int k = 0; k < 3; k++)
        o[k] += cs->p[k];
    float rgb[3];
    pseq_scene_radiance(cs->s->scene, o, d, rgb);
    out[0] = band_value(cs->band, rgb);
    out[1] = out[2] = 0;
}

/* The image box of emitter e in camera view `view` at pose (p, qt): its
 * centre's and corners' image points, each reflected from the sphere point
 * that sends it to the camera (fixed-point steps for the parallax across
 * the sphere). 0 if none is seen. */
static int emitter_image_box(const pseq_sphere_view_t *view, const pseq_scene_emitter_t *e, const double p[3],
                             const double qt[4], double box[4])
{
    double qi[4];
    pseq_quat_conjugate(qt, qi);
    box[0] = box[2] = INFINITY;
    box[1] = box[3] = -INFINITY;
    int seen = 0;
    for (int k = 0; k < 5; k++) {
        double x[3], pc[3] = { 0, 0, 0 }, dc[3];
        emitter_point(e, k, x);
        int ok = 1;
        for (int it = 0; it < 3 && ok; it++) {
            double pw[3], w[3];
            pseq_quat_rotate(qt, pc, pw);
            for (int i = 0; i < 3; i++)
                w[i] = x[i] - (p[i] + pw[i]);
            pseq_quat_rotate(qi, w, dc);
            ok = it == 2 || sphere_optics_point(view, dc, pc);
        }
        double px, py;
        if (ok && pseq_sphere_view_position(view, dc, &px, &py)) {
            box_add(box, px, py);
            seen = 1;
        }
    }
    box_widen(box, EMITTER_MARGIN);
    return seen;
}

static void camera_row(pseq_sim_t *s, uint32_t c, uint32_t y)
{
    const pseq_sensor_config_t *sc = &s->rig.sensor;
    const pseq_rig_camera_t *cam = &s->rig.cameras[c];
    const uint32_t w = sc->width, n = sc->readout_count, ss = s->opt.supersample;
    const size_t plane = (size_t)w * sc->height;
    camera_sampler_t cs = { s, &s->views[c], { 0 }, { 0 }, cam->band };
    double q[4];
    sim_motion_pose(&s->motion, row_time(s, s->cur, y + 0.5), cs.p, q, NULL);
    pseq_quat_mul(q, cam->rotation, cs.qt); /* camera frame → rig → world */
    /* The lamps this row may see, as one box (they rarely share a row). */
    double box[4] = { INFINITY, -INFINITY, INFINITY, -INFINITY }, eb[4];
    for (uint32_t k = 0; k < s->emitter_count; k++)
        if (emitter_image_box(&s->whole_views[c], &s->emitters[k], cs.p, cs.qt, eb) && y + 1 > eb[2] && y < eb[3]) {
            box_add(box, eb[0], eb[2]);
            box_add(box, eb[1], eb[3]);
        }
    const int has_box = box[1] > box[0];
    uint8_t exps[32768];
    const pseq_sphere_view_t *view = &s->views[c];
    for (uint32_t x = 0; x < w; x++) {
        /* A pixel wholly outside the sphere's outline sees only the
         * background behind it: one ray at its centre is enough there. */
        double dx = fabs(x + 0.5 - view->center_px[0]), dy = fabs(y + 0.5 - view->center_px[1]);
        double gap = hypot(dx > 0.5 ? dx - 0.5 : 0, dy > 0.5 ? dy - 0.5 : 0);
        int outside = gap > view->radius_px;
        double mean[3];
        pixel_mean(camera_sample, &cs, x, y, outside ? 1 : ss, has_box && !outside ? box : NULL, mean);
        double radiance = mean[0];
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

typedef struct truth_sampler {
    const pseq_sim_t *s;
    double p[3], q[4]; /* the frame's mid-time pose */
} truth_sampler_t;

/* The world point of the sphere that reflects world direction w into the
 * reference camera; the blind spot behind the sphere uses its centre. */
static void reflection_point(const pseq_sim_t *s, const double p[3], const double q[4], const double w[3],
                             double o[3])
{
    const uint32_t ref = s->rig.reference_camera;
    const double *qr = s->rig.cameras[ref].rotation;
    double qi[4], qri[4], dr[3], dc[3], pc[3] = { 0, 0, 0 };
    pseq_quat_conjugate(q, qi);
    pseq_quat_conjugate(qr, qri);
    pseq_quat_rotate(qi, w, dr);
    pseq_quat_rotate(qri, dr, dc);
    sphere_optics_point(&s->views[ref], dc, pc);
    pseq_quat_rotate(qr, pc, o);
    pseq_quat_rotate(q, o, o);
    for (int k = 0; k < 3; k++)
        o[k] += p[k];
}

static void truth_sample(const void *ctx, double tx, double ty, double out[3])
{
    const truth_sampler_t *ts = ctx;
    double w[3], o[3];
    pseq_mapping_direction(PSEQ_MAP_LATLONG, tx / ts->s->truth_w, ty / ts->s->truth_h, w);
    reflection_point(ts->s, ts->p, ts->q, w, o);
    float rgb[3];
    pseq_scene_radiance(ts->s->scene, o, w, rgb);
    for (int k = 0; k < 3; k++)
        out[k] = rgb[k];
}

/* The texel box of emitter e in the latlong truth: its points' directions
 * from the sphere points that reflect them, in texel units, x unwrapped
 * about the centre's (the whole width round a pole). */
static int emitter_texel_box(const pseq_sim_t *s, const truth_sampler_t *ts, const pseq_scene_emitter_t *e,
                             double box[4])
{
    box[0] = box[2] = INFINITY;
    box[1] = box[3] = -INFINITY;
    double cx = 0;
    for (int k = 0; k < 5; k++) {
        double x[3], w[3], o[3] = { ts->p[0], ts->p[1], ts->p[2] }, u, v;
        emitter_point(e, k, x);
        for (int it = 0; it < 3; it++) {
            for (int i = 0; i < 3; i++)
                w[i] = x[i] - o[i];
            if (it < 2)
                reflection_point(s, ts->p, ts->q, w, o);
        }
        pseq_mapping_position(PSEQ_MAP_LATLONG, w, &u, &v);
        double tx = u * s->truth_w, ty = v * s->truth_h;
        if (k == 0)
            cx = tx;
        else if (tx - cx > 0.5 * s->truth_w)
            tx -= s->truth_w;
        else if (cx - tx > 0.5 * s->truth_w)
            tx += s->truth_w;
        box_add(box, tx, ty);
    }
    box_widen(box, EMITTER_MARGIN);
    if (box[1] - box[0] > 0.5 * s->truth_w) { /* around a pole */
        box[0] = 0;
        box[1] = s->truth_w;
    }
    return 1;
}

static void truth_row(pseq_sim_t *s, uint32_t y)
{
    const uint32_t ss = s->opt.supersample, tw = s->truth_w;
    truth_sampler_t ts = { s, { 0 }, { 0 } };
    sim_motion_pose(&s->motion, frame_mid_time(s, s->cur), ts.p, ts.q, NULL);
    double boxes[MAX_EMITTERS][4];
    uint32_t nbox = 0;
    for (uint32_t k = 0; k < s->emitter_count; k++)
        if (emitter_texel_box(s, &ts, &s->emitters[k], boxes[nbox]) && y + 1 > boxes[nbox][2] && y < boxes[nbox][3])
            nbox++;
    for (uint32_t x = 0; x < tw; x++) {
        /* The first lamp box over this texel, shifted by a turn if it
         * straddles the seam. */
        const double *rect = NULL;
        double shifted[4];
        for (uint32_t k = 0; k < nbox && !rect; k++)
            for (int turn = -1; turn <= 1 && !rect; turn++) {
                double x0 = boxes[k][0] + turn * (double)tw, x1 = boxes[k][1] + turn * (double)tw;
                if (x + 1 > x0 && x < x1) {
                    shifted[0] = x0;
                    shifted[1] = x1;
                    shifted[2] = boxes[k][2];
                    shifted[3] = boxes[k][3];
                    rect = shifted;
                }
            }
        double mean[3];
        pixel_mean(truth_sample, &ts, x, y, ss, rect, mean);
        for (int k = 0; k < 3; k++)
            s->latlong[3 * ((size_t)y * tw + x) + k] = (float)mean[k];
    }
}

/* Tasks: every camera's sensor rows, then the latlong truth's rows. */
static void simulate_rows(void *arg, size_t begin, size_t end, int thread)
{
    pseq_sim_t *s = arg;
    const uint32_t h = s->rig.sensor.height, cams = s->rig.camera_count;
    (void)thread;
    for (uint32_t t = (uint32_t)begin; t < end; t++) {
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

/* A ground-truth probe record of frame `o` (spec/simulator.md §4). */
static void truth_probe(pseq_probe_t *pr, const pseq_sim_frame_t *o, int64_t time_us, uint32_t camera,
                        uint32_t mapping, uint32_t width, uint32_t height, uint32_t channels, const float *pixels)
{
    memset(pr, 0, sizeof *pr);
    pr->frame = o->frame;
    pr->time_us = time_us;
    pr->camera = camera;
    pr->mapping = mapping;
    pr->width = width;
    pr->height = height;
    pr->channels = channels;
    pr->pixel_type = PSEQ_PIXEL_FLOAT;
    pr->flags = PSEQ_PROBE_GROUND_TRUTH;
    memcpy(pr->position, o->position, sizeof pr->position);
    memcpy(pr->orientation, o->orientation, sizeof pr->orientation);
    pr->axis_z = o->along_m;
    pr->pixels = pixels;
}

pseq_result_t pseq_sim_frame(pseq_sim_t *s, uint32_t f, pseq_sim_frame_t **out)
{
    if (!s || f >= s->frames)
        return PSEQ_ERR_INVALID_ARGUMENT;
    const pseq_sensor_config_t *sc = &s->rig.sensor;
    s->cur = f;
    size_t tasks = (size_t)s->rig.camera_count * sc->height + (s->latlong ? s->truth_h : 0);
    pseq_parallel_for_dynamic((int)s->opt.threads, tasks, 1, simulate_rows, s);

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
        if (s->truth[c])
            truth_probe(&o->truth_sensor[c], o, t_us, id, PSEQ_MAP_MIRROR_BALL, sc->width, sc->height, 1,
                        s->truth[c]);
    }
    if (s->latlong) {
        truth_probe(&o->truth_latlong, o, (int64_t)llround(mid * 1e6), PSEQ_NO_CAMERA, PSEQ_MAP_LATLONG,
                    s->truth_w, s->truth_h, 3, s->latlong);
        memset(o->truth_latlong.orientation, 0, sizeof o->truth_latlong.orientation);
        o->truth_latlong.orientation[0] = 1; /* pixels are world directions */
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
    else if (o->passes > 1 && (o->frames == 0 || o->frames % o->passes || o->frames / o->passes < 2))
        bad = "passes: need a number of frames that they divide, at least 2 a pass";
    else if (!(fabs(o->pass_spacing_m) <= 1e3 && o->wobble_m >= 0 && o->wobble_m <= 1 && o->wobble_deg >= 0 &&
               o->wobble_deg <= 90))
        bad = "pass spacing within 1 km, wobble 0 to 1 m and 0 to 90 degrees";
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

/* The pre-flight estimate (pseq_sim_options_t.preflight). Per camera and
 * pixel: the dark frames (a float per readout), the flat field, mantissa and
 * exponent planes, the stack and truth when kept (rows are imaged on the
 * stack, so supersampling costs time, not memory); the latlong truth. The
 * container: per frame and camera a raw frame (mantissa byte, exponent
 * nibble, a byte per readout with stacks, a float per pixel of truth) and
 * the half RGB latlong truth. */
static void sim_estimate(const pseq_sim_t *s, pseq_estimate_t *e)
{
    const pseq_sensor_config_t *sc = &s->rig.sensor;
    const pseq_sim_options_t *o = &s->opt;
    double plane = (double)sc->width * sc->height, readouts = sc->readout_count;
    double cams = s->rig.camera_count;
    double latlong = (double)s->truth_w * s->truth_h * 3;
    double per_camera = plane * (readouts * sizeof(float) + sizeof(float) + 1.5 + (o->stacks ? readouts : 0) +
                                 (o->truth_sensor ? sizeof(float) : 0));
    e->memory_bytes = cams * per_camera + (o->truth_latlong ? latlong * sizeof(float) : 0);
    double per_frame = cams * plane * (1.5 + (o->stacks ? readouts : 0) + (o->truth_sensor ? sizeof(float) : 0)) +
                       (o->truth_latlong ? latlong * 2 : 0);
    e->output_bytes = per_frame * s->frames;
    e->output = o->output;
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
    s->opt.threads = (uint32_t)pseq_thread_count(s->opt.threads);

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
    sim_motion_freeform(&s->motion, s->frames, opt->passes, opt->pass_spacing_m, opt->serpentine, opt->wobble_m,
                        opt->wobble_deg, opt->seed);

    s->emitter_count = (uint32_t)pseq_scene_emitter_count(scene);
    if (s->emitter_count > MAX_EMITTERS)
        s->emitter_count = MAX_EMITTERS; /* the rest are imaged with plain supersampling */
    for (uint32_t k = 0; k < s->emitter_count; k++)
        pseq_scene_get_emitter(scene, k, &s->emitters[k]);
    s->truth_w = opt->truth_width ? opt->truth_width : sc->width;
    s->truth_h = opt->truth_height ? opt->truth_height : (s->truth_w + 1) / 2;
    if (opt->preflight) {
        pseq_estimate_t e;
        sim_estimate(s, &e);
        if (opt->preflight(opt->preflight_user, &e, message, 512)) {
            free(s);
            return PSEQ_ERR_LIMIT;
        }
    }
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
        s->whole_views[c] = s->views[c];
        s->whole_views[c].rim_exclude = 0;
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
