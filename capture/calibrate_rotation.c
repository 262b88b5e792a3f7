/* calibrate_rotation.c — each camera's rotation onto the reference camera,
 * from the data itself (calibrate.h; the paper's Fig. 6).
 *
 * The cameras look at the same sphere from directions a few degrees apart,
 * so a world direction d reaches the reference camera as d and camera c as
 * q⁻¹·d, q the rotation of the calibration's alignment field. For a
 * candidate q the radiance both cameras see is sampled (libformat's
 * pseq_image_lookup on their sphere views) in a few thousand directions
 * spread evenly over the part of the sphere the reference sees reliably, in
 * every frame used; the candidate's score is the correlation of the detail
 * of the logarithms (ln radiance minus its local mean, so that exposure and
 * the bands' colours, which vary slowly, do not matter, only where edges
 * are), with radiance clamped a few DN above the longest readout's floor
 * (below is noise). Near objects are seen
 * with parallax between the cameras (the paper's section 4.1): estimate
 * from frames of distant surroundings. A scan over rotations about the
 * image axes finds the basin, Nelder–Mead the maximum.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "calibrate_common.h"
#include "nelder_mead.h"
#include "libformat/util/parallel.h"
#include "pseq_image.h"
#include "libformat/util/vecmath.h"

#define DIRECTIONS 6000
#define SCAN_DEG 10.0

typedef struct rotation_fit {
    const cal_camera_t *cam, *ref;
    size_t frames;
    float **cam_planes;
    size_t count;          /* sample directions kept */
    double (*dirs)[3];     /* [count] reference-frame directions */
    double *ref_log;       /* [frames][count] the reference's ln-radiance detail; NaN if unseen */
    double q0[4];          /* the rotation candidates are relative to */
    size_t stride;         /* use every stride-th direction (coarse scans) */
} rotation_fit_t;

/* q = exp(v)·q0, v a rotation vector in radians. */
static void candidate(const rotation_fit_t *s, const double v[3], double q[4])
{
    double angle = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), dq[4] = { 1, 0, 0, 0 };
    if (angle > 0) {
        double axis[3] = { v[0] / angle, v[1] / angle, v[2] / angle };
        pseq_quat_from_axis_angle(axis, angle, dq);
    }
    pseq_quat_mul(dq, s->q0, q);
    pseq_quat_normalize(q);
}

/* Minus the correlation of ln-radiance detail between the camera and the reference. */
static double score(void *user, const double *v)
{
    rotation_fit_t *s = user;
    double q[4], inv[4];
    candidate(s, v, q);
    pseq_quat_conjugate(q, inv);
    double sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0, n = 0;
    for (size_t f = 0; f < s->frames; f++) {
        pseq_image_t img = { 0, &s->cam->cal.sphere, s->cam->cal.width, s->cam->cal.height, 1, 0, 0,
                             s->cam_planes[f], NULL, NULL, NULL };
        for (size_t k = 0; k < s->count; k += s->stride) {
            double y = s->ref_log[f * s->count + k];
            if (!isfinite(y))
                continue;
            double dc[3];
            pseq_quat_rotate(inv, s->dirs[k], dc);
            float got;
            if (!pseq_image_lookup(&img, dc, &got))
                continue;
            double x = got;
            sx += x;
            sy += y;
            sxx += x * x;
            syy += y * y;
            sxy += x * y;
            n++;
        }
    }
    if (n < 100)
        return 1;
    double cov = sxy - sx * sy / n, vx = sxx - sx * sx / n, vy = syy - sy * sy / n;
    if (!(vx > 0 && vy > 0))
        return 1;
    return -cov / sqrt(vx * vy);
}

/* Directions spread evenly over the sphere (a Fibonacci lattice), kept where
 * the reference camera sees them inside its usable disc. */
/* A few DN of a camera's longest readout, in radiance. */
static double noise_floor(const pseq_calibration_t *c)
{
    double k_min = INFINITY;
    for (uint32_t j = 0; j < c->exposure_count; j++)
        k_min = fmin(k_min, c->exposures[j].k);
    return 4 * k_min;
}

static pseq_result_t sample_reference(rotation_fit_t *s, float **ref_planes)
{
    s->dirs = malloc(DIRECTIONS * sizeof *s->dirs);
    s->ref_log = malloc(DIRECTIONS * s->frames * sizeof *s->ref_log);
    if (!s->dirs || !s->ref_log)
        return PSEQ_ERR_OUT_OF_MEMORY;
    const double golden = PSEQ_PI * (3 - sqrt(5.0));
    for (int i = 0; i < DIRECTIONS; i++) {
        double z = 1 - 2 * (i + 0.5) / DIRECTIONS, r = sqrt(1 - z * z), phi = golden * i;
        double d[3] = { r * cos(phi), r * sin(phi), z }, px, py;
        if (!pseq_sphere_view_position(&s->ref->cal.sphere, d, &px, &py))
            continue;
        memcpy(s->dirs[s->count++], d, sizeof d);
    }
    for (size_t f = 0; f < s->frames; f++) {
        pseq_image_t img = { 0, &s->ref->cal.sphere, s->ref->cal.width, s->ref->cal.height, 1, 0, 0,
                             ref_planes[f], NULL, NULL, NULL };
        for (size_t k = 0; k < s->count; k++) {
            float got;
            s->ref_log[f * s->count + k] = pseq_image_lookup(&img, s->dirs[k], &got) ? got : NAN;
        }
    }
    return PSEQ_OK;
}

typedef struct rotation_job {
    rotation_fit_t fit;
    pseq_calibrate_camera_t *result;
} rotation_job_t;

static void fit_rotation(rotation_job_t *job)
{
    rotation_fit_t *s = &job->fit;
    pseq_calibrate_camera_t *res = job->result;
    double v[3] = { 0, 0, 0 };
    s->stride = 1;
    res->score_before = score(s, v);
    /* The basin: rotations about the image's axes (the cameras sit a few
     * degrees apart around the sphere), coarse and on a quarter of the
     * directions. */
    s->stride = 4;
    double best = score(s, v), step = PSEQ_PI / 180;
    for (int axis = 0; axis < 3; axis++) {
        double keep = v[axis];
        for (double a = -SCAN_DEG; a <= SCAN_DEG + 1e-9; a += 1.0) {
            double t[3] = { v[0], v[1], v[2] };
            t[axis] = keep + a * step;
            double sc = score(s, t);
            if (sc < best) {
                best = sc;
                v[axis] = t[axis];
            }
        }
    }
    s->stride = 1;
    double steps[3] = { 0.5 * step, 0.5 * step, 0.5 * step };
    res->score_after = pseq_nelder_mead(score, s, 3, v, steps, 1e-6, 600);
    candidate(s, v, res->alignment_after);
}

static void fit_range(void *user, size_t begin, size_t end, int thread)
{
    (void)thread;
    rotation_job_t *jobs = user;
    for (size_t i = begin; i < end; i++)
        fit_rotation(&jobs[i]);
}

/* Box blur of radius r along rows then columns, in place (tmp: n floats). */
static void box_blur(float *v, uint32_t w, uint32_t h, int r, float *tmp)
{
    for (uint32_t y = 0; y < h; y++) {
        const float *row = v + (size_t)y * w;
        for (uint32_t x = 0; x < w; x++) {
            double sum = 0;
            int n = 0;
            for (int k = -r; k <= r; k++) {
                int xx = (int)x + k;
                if (xx >= 0 && xx < (int)w) {
                    sum += row[xx];
                    n++;
                }
            }
            tmp[(size_t)y * w + x] = (float)(sum / n);
        }
    }
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            double sum = 0;
            int n = 0;
            for (int k = -r; k <= r; k++) {
                int yy = (int)y + k;
                if (yy >= 0 && yy < (int)h) {
                    sum += tmp[(size_t)yy * w + x];
                    n++;
                }
            }
            v[(size_t)y * w + x] = (float)(sum / n);
        }
}

/* The detail of ln radiance: ln max(L, floor) minus its local mean (two box
 * blurs of 3 pixels), so that the bands' different colours, which vary
 * slowly over the scene, do not pull the alignment; only where edges are. */
static pseq_result_t high_pass(float *plane, uint32_t w, uint32_t h, double floor_v)
{
    size_t n = (size_t)w * h;
    float *low = malloc(n * sizeof *low), *tmp = malloc(n * sizeof *tmp);
    if (!low || !tmp) {
        free(low);
        free(tmp);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < n; i++)
        plane[i] = logf(plane[i] > floor_v ? plane[i] : (float)floor_v);
    memcpy(low, plane, n * sizeof *low);
    box_blur(low, w, h, 3, tmp);
    box_blur(low, w, h, 3, tmp);
    for (size_t i = 0; i < n; i++)
        plane[i] -= low[i];
    free(low);
    free(tmp);
    return PSEQ_OK;
}

static float **load_planes(cal_input_t *in, size_t k, pseq_result_t *rc, char *message)
{
    size_t n = (size_t)in->cams[k].cal.width * in->cams[k].cal.height;
    float **planes = calloc(in->frame_count, sizeof *planes);
    if (!planes) {
        *rc = PSEQ_ERR_OUT_OF_MEMORY;
        return NULL;
    }
    for (size_t f = 0; f < in->frame_count && !*rc; f++) {
        planes[f] = malloc(n * sizeof **planes);
        *rc = planes[f] ? cal_radiance(in, k, in->frames[f], planes[f], message) : PSEQ_ERR_OUT_OF_MEMORY;
        if (!*rc)
            *rc = high_pass(planes[f], in->cams[k].cal.width, in->cams[k].cal.height, noise_floor(&in->cams[k].cal));
    }
    return planes;
}

static void free_planes(float **planes, size_t n)
{
    for (size_t f = 0; planes && f < n; f++)
        free(planes[f]);
    free(planes);
}

pseq_result_t pseq_calibrate_rotation(const char *in_path, const char *out, const pseq_calibrate_options_t *o,
                                      pseq_calibrate_report_t *report, char message[PSEQ_MESSAGE_SIZE])
{
    memset(report, 0, sizeof *report);
    cal_input_t in;
    pseq_result_t rc = cal_open(in_path, o, 1, &in, message);
    if (!rc && in.camera_count < 2) {
        snprintf(message, PSEQ_MESSAGE_SIZE, "%s: one camera: there is nothing to align", in_path);
        rc = PSEQ_ERR_NOT_FOUND;
    }
    if (rc) {
        cal_close(&in);
        return rc;
    }
    size_t ref = (size_t)in.reference;
    float **ref_planes = load_planes(&in, ref, &rc, message);
    rotation_job_t jobs[CAL_MAX_CAMERAS];
    memset(jobs, 0, sizeof jobs);
    size_t n = 0;
    for (size_t k = 0; k < in.camera_count && !rc; k++) {
        if (k == ref)
            continue;
        rotation_job_t *j = &jobs[n];
        j->result = &report->camera[n];
        j->result->camera = in.cams[k].id;
        memcpy(j->result->alignment_before, in.cams[k].cal.alignment, sizeof j->result->alignment_before);
        j->fit.cam = &in.cams[k];
        j->fit.ref = &in.cams[ref];
        j->fit.frames = in.frame_count;
        memcpy(j->fit.q0, in.cams[k].cal.alignment, sizeof j->fit.q0);
        pseq_quat_normalize(j->fit.q0);
        if (!(j->fit.q0[0] * j->fit.q0[0] + j->fit.q0[1] * j->fit.q0[1] + j->fit.q0[2] * j->fit.q0[2] +
              j->fit.q0[3] * j->fit.q0[3] > 0.5))
            j->fit.q0[0] = 1;
        j->result->frames_used = (uint32_t)in.frame_count;
        n++;
        j->fit.cam_planes = load_planes(&in, k, &rc, message);
        if (!rc)
            rc = sample_reference(&j->fit, ref_planes);
    }
    if (!rc)
        pseq_parallel_for(pseq_thread_count(o->threads), n, fit_range, jobs);
    pseq_calibration_t updated[CAL_MAX_CAMERAS];
    for (size_t j = 0; j < n; j++) {
        updated[j] = jobs[j].fit.cam->cal;
        memcpy(updated[j].alignment, report->camera[j].alignment_after, sizeof updated[j].alignment);
        updated[j].reference_camera = in.cams[ref].id;
        free_planes(jobs[j].fit.cam_planes, in.frame_count);
        free(jobs[j].fit.dirs);
        free(jobs[j].fit.ref_log);
    }
    free_planes(ref_planes, in.frame_count);
    report->cameras = (uint32_t)n;
    report->reference_camera = in.cams[ref].id;
    if (!rc && !o->dry_run)
        rc = cal_write(&in, out, updated, n, o, "estimated: each camera's rotation onto the reference", message);
    cal_close(&in);
    return rc;
}
