/* calibrate_sphere.c — the mirror sphere's centre and radius in each
 * camera's image, from the images (calibrate.h).
 *
 * The outline of a mirror sphere need not be an edge in radiance: a perfect
 * mirror at grazing incidence reflects what lies straight behind the
 * sphere, which is also what the camera sees just outside the outline. What
 * marks the outline is texture: inside, the reflection compresses the whole
 * sphere of directions into the disc, ever more towards the rim
 * (θ = 2·asin(r/R)); outside, the camera sees a small patch of the scene
 * behind, magnified and smooth. So the measure is the local variation of
 * log radiance, |∇ ln L| averaged over the frames, and the outline is where
 * it falls. Along every direction from the centre it is modelled as
 *
 *   a + c·max(0, R − r) inside the circle, b outside, + e·bump(r − R),
 *
 * with the step spread over the two pixels a central difference spans and a
 * bump for outlines that are also edges in radiance (a real sphere's dark
 * rim, a contrasting background); a, b, c, e are free for every sector of
 * about 8 pixels of arc. For a candidate
 * (cx, cy, R) the model is fitted by least squares; the candidate's score is
 * the fraction of the measure's variance in a band around the circle that
 * the model leaves unexplained, summed over sectors. Candidates come from a
 * scan of R and of the centre, then Nelder–Mead, re-centring the band of
 * pixels each round until the estimate settles.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "calibrate_common.h"
#include "nelder_mead.h"
#include "parallel.h"
#include "pseq_math.h"

#define TERMS 4
#define BAND_PX 5.0    /* half-width of the band of pixels around the outline */
#define BUMP_PX 1.0    /* half-width of the edge bump */
#define SCALE_PX 4.0   /* radial scale of the slope term (conditioning) */
#define NOISE_FLOOR_DN 4.0 /* radiance below this many DN of the longest readout counts as dark */

typedef struct sphere_fit {
    uint32_t width, height;
    const float *measure;       /* [height][width] mean |∇ ln L| over the frames */
    /* the band of pixels used in a round */
    size_t count;
    uint32_t *pixels;
    double band_cx, band_cy, band_r;
    uint32_t sectors;
} sphere_fit_t;

/* The band: pixels whose centres lie within BAND_PX of the circle. */
static int choose_band(sphere_fit_t *s, double cx, double cy, double r)
{
    s->band_cx = cx;
    s->band_cy = cy;
    s->band_r = r;
    s->count = 0;
    double lo = r - BAND_PX, hi = r + BAND_PX;
    for (uint32_t y = 0; y < s->height; y++)
        for (uint32_t x = 0; x < s->width; x++) {
            double dx = x + 0.5 - cx, dy = y + 0.5 - cy, d = sqrt(dx * dx + dy * dy);
            if (d >= lo && d <= hi && x > 0 && y > 0 && x + 1 < s->width && y + 1 < s->height)
                s->pixels[s->count++] = y * s->width + x;
        }
    uint32_t sec = (uint32_t)lround(2 * PSEQ_PI * r / 8);
    s->sectors = sec < 12 ? 12 : sec > 256 ? 256 : sec;
    return s->count >= 16 * s->sectors;
}

/* The model's terms at a pixel whose centre lies at distance d from the
 * centre: inside fraction of the two pixels a central difference spans,
 * outside fraction, the inside slope, and a bump on the circle (the measure peaks there when the outline is also an edge in
 * radiance, as for a real sphere's dark rim or a contrasting background). */
static void terms(double d, double r, double t[TERMS])
{
    double in = (r - d + 1) / 2;
    in = in < 0 ? 0 : in > 1 ? 1 : in;
    double bump = 1 - fabs(d - r) / BUMP_PX;
    t[0] = in;
    t[1] = 1 - in;
    t[2] = in * (r - d > 0 ? (r - d) / SCALE_PX : 0);
    t[3] = bump > 0 ? bump : 0;
}

/* Least squares a, b, c, e for one sector from its normal equations; returns the
 * residual sum of squares. Small ridge keeps degenerate sectors solvable. */
static double solve_rss(double A[TERMS][TERMS], const double b[TERMS], double yy)
{
    double L[TERMS][TERMS], z[TERMS], x[TERMS];
    double ridge = 1e-9 * (A[0][0] + 1e-300);
    for (int i = 0; i < TERMS; i++)
        for (int j = 0; j <= i; j++) {
            double v = A[i][j] + (i == j ? ridge : 0);
            for (int k = 0; k < j; k++)
                v -= L[i][k] * L[j][k];
            if (i == j)
                L[i][i] = sqrt(v > 1e-300 ? v : 1e-300);
            else
                L[i][j] = v / L[j][j];
        }
    for (int i = 0; i < TERMS; i++) {
        double v = b[i];
        for (int k = 0; k < i; k++)
            v -= L[i][k] * z[k];
        z[i] = v / L[i][i];
    }
    for (int i = TERMS - 1; i >= 0; i--) {
        double v = z[i];
        for (int k = i + 1; k < TERMS; k++)
            v -= L[k][i] * x[k];
        x[i] = v / L[i][i];
    }
    double fit = 0;
    for (int i = 0; i < TERMS; i++)
        fit += x[i] * b[i];
    return yy - fit;
}

typedef struct sector_sums {
    double A[TERMS][TERMS], b[TERMS], yy, y, n;
} sector_sums_t;

/* Unexplained variance fraction for (cx, cy, r), summed over sectors and frames. */
static double score(void *user, const double *p)
{
    sphere_fit_t *s = user;
    double cx = p[0], cy = p[1], r = p[2];
    if (!(r > 2 * BAND_PX))
        return 1e30;
    size_t nsec = s->sectors;
    sector_sums_t *acc = calloc(nsec, sizeof *acc);
    if (!acc)
        return 1e30;
    for (size_t k = 0; k < s->count; k++) {
        uint32_t idx = s->pixels[k], x = idx % s->width, y = idx / s->width;
        double t[TERMS], dx = x + 0.5 - cx, dy = y + 0.5 - cy;
        terms(sqrt(dx * dx + dy * dy), r, t);
        double phi = atan2(dy, dx);
        size_t sec = (size_t)((phi + PSEQ_PI) / (2 * PSEQ_PI) * nsec);
        if (sec >= nsec)
            sec = nsec - 1;
        {
            double v = s->measure[idx];
            if (!isfinite(v))
                continue;
            sector_sums_t *a = &acc[sec];
            for (int i = 0; i < TERMS; i++) {
                for (int j = 0; j <= i; j++)
                    a->A[i][j] += t[i] * t[j];
                a->b[i] += t[i] * v;
            }
            a->yy += v * v;
            a->y += v;
            a->n += 1;
        }
    }
    double total = 0;
    for (size_t q = 0; q < nsec; q++) {
        sector_sums_t *a = &acc[q];
        if (a->n < 2 * TERMS)
            continue;
        double tss = a->yy - a->y * a->y / a->n;
        if (!(tss > 1e-20 * a->yy))
            continue; /* no structure: says nothing about the outline */
        total += solve_rss(a->A, a->b, a->yy) / tss;
    }
    free(acc);
    return total;
}

/* A scan of one parameter over [lo, hi] in `steps`; keeps the best. */
static void scan(sphere_fit_t *s, double p[3], int which, double lo, double hi, int steps)
{
    double best = INFINITY, arg = p[which];
    for (int i = 0; i <= steps; i++) {
        double q[3] = { p[0], p[1], p[2] };
        q[which] = lo + (hi - lo) * i / steps;
        if (!choose_band(s, q[0], q[1], q[2]))
            continue;
        double v = score(s, q);
        if (v < best)
            best = v, arg = q[which];
    }
    p[which] = arg;
}

/* Refine (cx, cy, r) from p: scans if `search`, then Nelder–Mead rounds. */
static double fit_sphere(sphere_fit_t *s, double p[3], int search, double *before)
{
    if (choose_band(s, p[0], p[1], p[2]))
        *before = score(s, p);
    else
        *before = INFINITY;
    if (search) {
        double m = s->width < s->height ? s->width : s->height;
        scan(s, p, 2, 0.25 * m, 0.5 * m, (int)(0.25 * m));
        for (int pass = 0; pass < 2; pass++) {
            scan(s, p, 0, p[0] - 0.08 * m, p[0] + 0.08 * m, (int)(0.16 * m));
            scan(s, p, 1, p[1] - 0.08 * m, p[1] + 0.08 * m, (int)(0.16 * m));
            scan(s, p, 2, p[2] - 4, p[2] + 4, 16);
        }
    }
    double v = INFINITY, first[3] = { p[0], p[1], p[2] };
    for (int round = 0; round < 8; round++) {
        double start[3] = { p[0], p[1], p[2] };
        if (!choose_band(s, p[0], p[1], p[2]))
            break;
        /* Restarts: the simplex can collapse before it reaches the minimum. */
        double step[3] = { 1, 1, 1 };
        for (int restart = 0; restart < 3; restart++) {
            double prev = v;
            v = pseq_nelder_mead(score, s, 3, p, step, 1e-3, 400);
            step[0] = step[1] = step[2] = 0.25;
            if (restart > 0 && prev - v < 1e-9 * fabs(v))
                break;
        }
        double moved = fmax(fabs(p[0] - start[0]), fmax(fabs(p[1] - start[1]), fabs(p[2] - start[2])));
        if (moved < 0.02)
            break;
    }
    /* The starting point's score in the final band, for the report. */
    if (isfinite(v))
        *before = score(s, first);
    return v;
}

/* Mean over the frames of |∇ ln max(L, floor)| by central differences; NaN
 * at the image border. The floor, a few DN of the longest readout, keeps
 * the sensor's noise in dark parts (the scene behind the sphere is often
 * dark) from passing for texture. */
static void gradient_measure(float *const *planes, size_t frames, uint32_t w, uint32_t h, float floor_v, float *out)
{
    size_t n = (size_t)w * h;
    for (size_t i = 0; i < n; i++)
        out[i] = 0;
    float *lg = malloc(n * sizeof *lg);
    if (!lg) {
        for (size_t i = 0; i < n; i++)
            out[i] = NAN;
        return;
    }
    for (size_t f = 0; f < frames; f++) {
        for (size_t i = 0; i < n; i++)
            lg[i] = logf(planes[f][i] > floor_v ? planes[f][i] : floor_v);
        for (uint32_t y = 1; y + 1 < h; y++)
            for (uint32_t x = 1; x + 1 < w; x++) {
                size_t i = (size_t)y * w + x;
                float gx = 0.5f * (lg[i + 1] - lg[i - 1]), gy = 0.5f * (lg[i + w] - lg[i - w]);
                out[i] += sqrtf(gx * gx + gy * gy) / (float)frames;
            }
    }
    for (uint32_t x = 0; x < w; x++)
        out[x] = out[(size_t)(h - 1) * w + x] = NAN;
    for (uint32_t y = 0; y < h; y++)
        out[(size_t)y * w] = out[(size_t)y * w + w - 1] = NAN;
    free(lg);
}

typedef struct sphere_job {
    cal_input_t *in;
    size_t k;
    float **planes; /* [in->frame_count] */
    pseq_calibrate_camera_t *result;
} sphere_job_t;

/* Radiance planes of job's camera for every frame used (the reader is not
 * shared between threads: loading happens before the fits). */
static pseq_result_t load_planes(sphere_job_t *job, char *message)
{
    cal_input_t *in = job->in;
    const cal_camera_t *c = &in->cams[job->k];
    size_t n = (size_t)c->cal.width * c->cal.height;
    job->planes = calloc(in->frame_count, sizeof *job->planes);
    if (!job->planes)
        return PSEQ_ERR_OUT_OF_MEMORY;
    for (size_t f = 0; f < in->frame_count; f++) {
        if (!(job->planes[f] = malloc(n * sizeof **job->planes)))
            return PSEQ_ERR_OUT_OF_MEMORY;
        pseq_result_t rc = cal_radiance(in, job->k, in->frames[f], job->planes[f], message);
        if (rc)
            return rc;
    }
    return PSEQ_OK;
}

static void free_planes(sphere_job_t *job)
{
    for (size_t f = 0; job->planes && f < job->in->frame_count; f++)
        free(job->planes[f]);
    free(job->planes);
    job->planes = NULL;
}

static void fit_camera(sphere_job_t *job)
{
    cal_input_t *in = job->in;
    const cal_camera_t *c = &in->cams[job->k];
    uint32_t w = c->cal.width, h = c->cal.height;
    sphere_fit_t s;
    memset(&s, 0, sizeof s);
    s.width = w;
    s.height = h;
    s.pixels = malloc((size_t)w * h * sizeof *s.pixels);
    float *measure = malloc((size_t)w * h * sizeof *measure);
    double k_min = INFINITY;
    for (uint32_t j = 0; j < c->cal.exposure_count; j++)
        k_min = fmin(k_min, c->cal.exposures[j].k);
    if (measure)
        gradient_measure(job->planes, in->frame_count, w, h, (float)(NOISE_FLOOR_DN * k_min), measure);
    s.measure = measure;
    const pseq_sphere_view_t *v0 = &c->cal.sphere;
    int known = v0->radius_px > 2 * BAND_PX && v0->center_px[0] > 0 && v0->center_px[1] > 0;
    double p[3] = { known ? v0->center_px[0] : 0.5 * w, known ? v0->center_px[1] : 0.5 * h,
                    known ? v0->radius_px : 0.45 * (w < h ? w : h) };
    pseq_calibrate_camera_t *res = job->result;
    res->camera = c->id;
    res->before = *v0;
    res->after = *v0;
    res->frames_used = (uint32_t)in->frame_count;
    if (!s.pixels || !measure) {
        res->score_before = res->score_after = INFINITY;
        free(s.pixels);
        free(measure);
        return;
    }
    res->score_after = fit_sphere(&s, p, !known, &res->score_before);
    res->after.center_px[0] = p[0];
    res->after.center_px[1] = p[1];
    res->after.radius_px = p[2];
    free(s.pixels);
    free(measure);
}

static void fit_range(void *user, size_t begin, size_t end, int thread)
{
    (void)thread;
    sphere_job_t *jobs = user;
    for (size_t i = begin; i < end; i++)
        fit_camera(&jobs[i]);
}

pseq_result_t pseq_calibrate_sphere(const char *in_path, const char *out, const pseq_calibrate_options_t *o,
                                    pseq_calibrate_report_t *report, char message[PSEQ_CALIBRATE_MESSAGE_SIZE])
{
    memset(report, 0, sizeof *report);
    cal_input_t in;
    pseq_result_t rc = cal_open(in_path, o, 1, &in, message);
    if (rc) {
        cal_close(&in);
        return rc;
    }
    sphere_job_t jobs[CAL_MAX_CAMERAS];
    memset(jobs, 0, sizeof jobs);
    size_t n = 0;
    for (size_t k = 0; k < in.camera_count; k++) {
        if (o->camera != PSEQ_ANY_CAMERA && in.cams[k].id != o->camera)
            continue;
        jobs[n].in = &in;
        jobs[n].k = k;
        jobs[n].result = &report->camera[n];
        n++;
    }
    if (n == 0) {
        snprintf(message, PSEQ_CALIBRATE_MESSAGE_SIZE, "%s: no camera %u", in_path, o->camera);
        cal_close(&in);
        return PSEQ_ERR_NOT_FOUND;
    }
    for (size_t j = 0; j < n && !rc; j++)
        rc = load_planes(&jobs[j], message);
    if (!rc)
        pseq_parallel_for(o->threads > 0 ? o->threads : pseq_cpu_count(), n, fit_range, jobs);
    pseq_calibration_t updated[CAL_MAX_CAMERAS];
    for (size_t j = 0; j < n; j++) {
        free_planes(&jobs[j]);
        updated[j] = in.cams[jobs[j].k].cal;
        updated[j].sphere = report->camera[j].after;
        if (!rc && !isfinite(report->camera[j].score_after)) {
            snprintf(message, PSEQ_CALIBRATE_MESSAGE_SIZE, "%s: camera %u: no outline found near (%.1f, %.1f) r %.1f px",
                     in_path, report->camera[j].camera, report->camera[j].before.center_px[0],
                     report->camera[j].before.center_px[1], report->camera[j].before.radius_px);
            rc = PSEQ_ERR_NOT_FOUND;
        }
    }
    report->cameras = (uint32_t)n;
    report->reference_camera = in.cams[in.reference].id;
    if (!rc && !o->dry_run)
        rc = cal_write(&in, out, updated, n, o, "estimated: sphere centre and radius in the image", message);
    cal_close(&in);
    return rc;
}
