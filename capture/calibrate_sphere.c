/* calibrate_sphere.c — the mirror sphere's centre and radius in each
 * camera's image, from the images (calibrate.h).
 *
 * The outline of a mirror sphere is not an edge in radiance: a perfect
 * mirror at grazing incidence reflects what lies straight behind the
 * sphere, which is also what the camera sees just outside the outline
 * (spec/mirror-sphere.md). What marks the outline is texture: inside, the
 * reflection compresses the whole sphere of directions into the disc, ever
 * more towards the rim (θ = 2·asin(r/R)); outside, the camera sees a small
 * patch of the scene behind, magnified and smooth (orthographic viewing of
 * a distant scene: one direction, a uniform field).
 *
 * So, per sector of about 8 pixels of arc around a candidate circle, the
 * background B is the median of the pixels just outside it, and every
 * pixel's deviation |L − B| (mean over the frames) is modelled as
 *
 *   a·f + c·f·max(0, R − d)/W + b,
 *
 * f the fraction of the pixel's square that the disc covers (a half-plane
 * at the pixel's distance d from the centre, exact to O(1/R)), W the
 * band's half-width. Linear radiance makes the step term exact in
 * expectation: a pixel part inside averages texture T over its covered
 * part and B over the rest, so L − B = f·(T − B). The slope c takes up the
 * drift of the texture's level with depth (near the rim a pixel averages
 * the scene over ever longer strips of directions, which lowers |T − B|);
 * b is the noise outside. a, b, c are free per sector, so texture and
 * noise may vary around the outline, but a must be positive: the outline
 * is where texture falls going outwards (circles inside the disc, where
 * texture grows denser towards the rim, would otherwise fit). A
 * candidate's score is the fraction of the deviation's variance in the
 * band that the model leaves unexplained, summed over sectors. It is
 * minimised by Nelder–Mead coarse to fine: first with f a ramp 8 and then
 * 4 pixels wide in a wide band (a start several pixels off still has the
 * outline inside the band and the background outside it; both narrower
 * for a small image of the sphere), then with the
 * exact coverage; the band, its sectors and the backgrounds are chosen
 * anew around each round's estimate until it settles. Without a start,
 * scans of the radius and of the centre at the coarsest scale give one.
 *
 * Limitation: where the scene behind the sphere has no structure close to
 * the direction straight behind it (a uniform wall), the last ring of the
 * disc is uniform too and the outline is where texture ends, short of the
 * true one by R·(1 − cos(δ/2)) for structure δ away from that direction.
 * A calibration target therefore needs fine structure all round.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "calibrate_common.h"
#include "nelder_mead.h"
#include "libformat/util/parallel.h"
#include "libformat/util/vecmath.h"

#define SECTOR_ARC_PX 8.0 /* arc length of a sector */
#define MIN_SECTORS 12
#define MAX_SECTORS 512

/* One scale of the coarse-to-fine fit: the ramp width (0: exact pixel
 * coverage) and the band's half-width, both pixels. The background comes
 * from the band's outer half. */
typedef struct fit_scale {
    double ramp_px, band_px;
} fit_scale_t;

static const fit_scale_t scales[] = { { 8, 24 }, { 4, 12 }, { 0, 6 } };
#define SCALE_COUNT (sizeof scales / sizeof scales[0])

typedef struct sphere_fit {
    uint32_t width, height;
    float *const *planes; /* [frames][height][width] radiance */
    size_t frames;
    double ramp_px, band_px;
    /* the band of pixels used in a round, with its deviations and sectors */
    size_t count, sectors;
    uint32_t *pixels;
    float *deviation;
    uint16_t *sector;
    /* scratch for the backgrounds: [pixel count], [sectors + 1] */
    float *scratch;
    size_t *start;
} sphere_fit_t;

static int cmp_float(const void *a, const void *b)
{
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

static size_t sector_of(double dx, double dy, size_t sectors)
{
    size_t q = (size_t)((atan2(dy, dx) + PSEQ_PI) / (2 * PSEQ_PI) * sectors);
    return q >= sectors ? sectors - 1 : q;
}

/* The band around (cx, cy, r): pixels whose centres lie within band_px of
 * the circle, each with its sector (fixed for the round, so that the score
 * is smooth in the candidate) and its deviation from its sector's
 * background in every frame. 0 if too few pixels or sectors remain. */
static int choose_band(sphere_fit_t *s, double cx, double cy, double r)
{
    const double lo = r - s->band_px, hi = r + s->band_px, outer = r + 0.5 * s->band_px;
    size_t sec = (size_t)lround(2 * PSEQ_PI * r / SECTOR_ARC_PX);
    s->sectors = sec < MIN_SECTORS ? MIN_SECTORS : sec > MAX_SECTORS ? MAX_SECTORS : sec;
    s->count = 0;
    if (!(r > s->band_px))
        return 0;
    /* Row by row, only the spans of the annulus (the scans call this often). */
    int y0 = (int)floor(cy - hi), y1 = (int)ceil(cy + hi);
    y0 = y0 < 0 ? 0 : y0;
    y1 = y1 > (int)s->height - 1 ? (int)s->height - 1 : y1;
    for (int y = y0; y <= y1; y++) {
        double dy = y + 0.5 - cy, outer_dx = hi * hi - dy * dy;
        if (outer_dx < 0)
            continue;
        outer_dx = sqrt(outer_dx);
        int x0 = (int)floor(cx - outer_dx - 0.5), x1 = (int)ceil(cx + outer_dx - 0.5);
        x0 = x0 < 0 ? 0 : x0;
        x1 = x1 > (int)s->width - 1 ? (int)s->width - 1 : x1;
        double inner_dx = lo > fabs(dy) ? sqrt(lo * lo - dy * dy) : -1;
        for (int x = x0; x <= x1; x++) {
            double dx = x + 0.5 - cx;
            if (fabs(dx) < inner_dx - 1) {
                x = (int)floor(cx + inner_dx - 1.5); /* skip the disc's inside */
                continue;
            }
            double d = sqrt(dx * dx + dy * dy);
            if (d >= lo && d <= hi) {
                s->pixels[s->count] = (uint32_t)y * s->width + (uint32_t)x;
                s->sector[s->count] = (uint16_t)sector_of(dx, dy, s->sectors);
                s->deviation[s->count] = 0;
                s->count++;
            }
        }
    }
    /* Outer pixels grouped by sector (a counting sort), for the medians. */
    size_t *start = s->start;
    memset(start, 0, (s->sectors + 1) * sizeof *start);
    for (size_t k = 0; k < s->count; k++) {
        uint32_t idx = s->pixels[k];
        double dx = idx % s->width + 0.5 - cx, dy = idx / s->width + 0.5 - cy;
        if (dx * dx + dy * dy >= outer * outer)
            start[s->sector[k] + 1]++;
    }
    for (size_t q = 0; q < s->sectors; q++)
        start[q + 1] += start[q];
    size_t usable = 0;
    for (size_t q = 0; q < s->sectors; q++)
        usable += start[q + 1] - start[q] >= 3;
    if (usable < MIN_SECTORS || s->count < 16 * s->sectors)
        return 0;
    float background[MAX_SECTORS];
    for (size_t f = 0; f < s->frames; f++) {
        const float *plane = s->planes[f];
        size_t fill[MAX_SECTORS];
        memcpy(fill, start, s->sectors * sizeof *fill);
        for (size_t k = 0; k < s->count; k++) {
            uint32_t idx = s->pixels[k];
            double dx = idx % s->width + 0.5 - cx, dy = idx / s->width + 0.5 - cy;
            if (dx * dx + dy * dy >= outer * outer)
                s->scratch[fill[s->sector[k]]++] = plane[idx];
        }
        for (size_t q = 0; q < s->sectors; q++) {
            size_t n = start[q + 1] - start[q];
            if (n < 3) {
                background[q] = NAN; /* the image's edge: the sector says nothing */
                continue;
            }
            qsort(s->scratch + start[q], n, sizeof *s->scratch, cmp_float);
            background[q] = s->scratch[start[q] + n / 2];
        }
        for (size_t k = 0; k < s->count; k++)
            s->deviation[k] += fabsf(plane[s->pixels[k]] - background[s->sector[k]]) / (float)s->frames;
    }
    return 1;
}

/* The fraction of a unit pixel square on the inner side of a straight
 * outline at signed distance `inside` (pixels, positive inside) from the
 * pixel's centre, the outline's normal being (nx, ny): the distribution of
 * the square's points along the normal is the convolution of two boxes of
 * widths |nx| and |ny| (a trapezoid), and this is its integral. */
static double coverage(double inside, double nx, double ny)
{
    double u = fabs(nx), v = fabs(ny);
    if (v > u) {
        double t = u;
        u = v;
        v = t;
    }
    double s = inside, hi = 0.5 * (u + v), mid = 0.5 * (u - v);
    if (s <= -hi)
        return 0;
    if (s >= hi)
        return 1;
    if (v < 1e-9)
        return 0.5 + s / u;
    if (s < -mid)
        return (s + hi) * (s + hi) / (2 * u * v);
    if (s > mid)
        return 1 - (hi - s) * (hi - s) / (2 * u * v);
    return 0.5 + s / u;
}

typedef struct sector_sums {
    double n, f, ff, v, vf, vv, h, hh, fh, vh;
} sector_sums_t;

/* Unexplained variance fraction of the deviations for (cx, cy, r), summed over sectors. */
static double score(void *user, const double *p)
{
    sphere_fit_t *s = user;
    const double cx = p[0], cy = p[1], r = p[2];
    if (!(r > s->band_px))
        return 1e30;
    sector_sums_t acc[MAX_SECTORS];
    memset(acc, 0, s->sectors * sizeof *acc);
    for (size_t k = 0; k < s->count; k++) {
        float v = s->deviation[k];
        if (!isfinite(v))
            continue;
        uint32_t idx = s->pixels[k];
        double dx = idx % s->width + 0.5 - cx, dy = idx / s->width + 0.5 - cy, d = sqrt(dx * dx + dy * dy);
        double f;
        if (s->ramp_px > 0) {
            f = 0.5 + (r - d) / s->ramp_px;
            f = f < 0 ? 0 : f > 1 ? 1 : f;
        } else {
            f = d > 0 ? coverage(r - d, dx / d, dy / d) : 1;
        }
        /* The slope term (see the top). */
        double h = d < r ? f * (r - d) / s->band_px : 0;
        sector_sums_t *a = &acc[s->sector[k]];
        a->n += 1;
        a->f += f;
        a->ff += f * f;
        a->h += h;
        a->hh += h * h;
        a->fh += f * h;
        a->v += v;
        a->vf += v * f;
        a->vh += v * h;
        a->vv += (double)v * v;
    }
    double total = 0;
    size_t used = 0;
    for (size_t q = 0; q < s->sectors; q++) {
        const sector_sums_t *a = &acc[q];
        if (a->n < 8)
            continue;
        double tss = a->vv - a->v * a->v / a->n, sff = a->ff - a->f * a->f / a->n, svf = a->vf - a->v * a->f / a->n;
        if (!(tss > 1e-12 * a->vv))
            continue; /* no structure: says nothing about the outline */
        /* Least squares of v on (f, h, 1), centred: 2×2 normal equations. */
        double shh = a->hh - a->h * a->h / a->n, sfh = a->fh - a->f * a->h / a->n, svh = a->vh - a->v * a->h / a->n;
        double det = sff * shh - sfh * sfh, rss = tss, step;
        if (det > 1e-9 * sff * shh) {
            step = (shh * svf - sfh * svh) / det;
            rss = tss - (svf * step + svh * (sff * svh - sfh * svf) / det);
        } else {
            step = sff > 1e-12 * a->n ? svf / sff : 0;
            rss = tss - svf * step;
        }
        /* The outline is where texture falls going outwards: a sector whose
         * deviation rises there explains nothing (circles inside the disc,
         * where texture grows denser towards the rim, would otherwise fit). */
        if (!(step > 0))
            rss = tss;
        total += rss / tss;
        used++;
    }
    /* A sector that cannot be judged (past the image's edge, no structure)
     * explains nothing: else circles reaching out of the image would win,
     * and one where nothing has structure would fit perfectly. Per sector,
     * so that small circles, with fewer sectors, do not win either. */
    return used ? (total + (double)(s->sectors - used)) / (double)s->sectors : INFINITY;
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

/* Scale i for an outline of radius about r: a small sphere's image, whose
 * outline lies close to the image's edge, gets narrower bands (no narrower
 * than the finest) and ramps in proportion. */
static void set_scale(sphere_fit_t *s, size_t i, double r)
{
    double band = fmin(scales[i].band_px, fmax(scales[SCALE_COUNT - 1].band_px, 0.2 * r));
    s->ramp_px = scales[i].ramp_px * band / scales[i].band_px;
    s->band_px = band;
}

/* Refine (cx, cy, r) from p: scans if `search`, then Nelder–Mead rounds at
 * each scale. Returns the final score (INFINITY if no band could be
 * chosen) and in *before the start's score in the final band. */
static double fit_sphere(sphere_fit_t *s, double p[3], int search, double *before)
{
    double first[3] = { p[0], p[1], p[2] };
    set_scale(s, 0, p[2]);
    if (search) {
        double m = s->width < s->height ? s->width : s->height;
        scan(s, p, 2, 0.2 * m, 0.5 * m, (int)(0.15 * m));
        for (int pass = 0; pass < 2; pass++) {
            scan(s, p, 0, p[0] - 0.08 * m, p[0] + 0.08 * m, (int)(0.08 * m));
            scan(s, p, 1, p[1] - 0.08 * m, p[1] + 0.08 * m, (int)(0.08 * m));
            scan(s, p, 2, p[2] - 8, p[2] + 8, 16);
        }
    }
    double v = INFINITY;
    for (size_t k = 0; k < SCALE_COUNT; k++) {
        set_scale(s, k, p[2]);
        double unit = s->ramp_px > 1 ? s->ramp_px : 1;
        for (int round = 0; round < 8; round++) {
            double start[3] = { p[0], p[1], p[2] };
            if (!choose_band(s, p[0], p[1], p[2])) {
                v = INFINITY;
                break;
            }
            /* Restarts: the simplex can collapse before it reaches the minimum. */
            double step[3] = { 0.5 * unit, 0.5 * unit, 0.5 * unit };
            v = INFINITY;
            for (int restart = 0; restart < 3; restart++) {
                double prev = v;
                v = pseq_nelder_mead(score, s, 3, p, step, 1e-3 * unit, 400);
                step[0] = step[1] = step[2] = 0.25 * unit;
                if (restart > 0 && prev - v < 1e-9 * fabs(v))
                    break;
            }
            double moved = fmax(fabs(p[0] - start[0]), fmax(fabs(p[1] - start[1]), fabs(p[2] - start[2])));
            if (moved < 0.02 * unit)
                break;
        }
        if (!isfinite(v))
            break;
    }
    /* The starting point's score in the final band, for the report. */
    *before = isfinite(v) ? score(s, first) : INFINITY;
    return v;
}

typedef struct sphere_job {
    cal_input_t *in;
    size_t k;
    float **planes; /* [in->frame_count] */
    int search;     /* scan for the sphere whatever the calibration says */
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
    size_t n = (size_t)w * h;
    sphere_fit_t s;
    memset(&s, 0, sizeof s);
    s.width = w;
    s.height = h;
    s.planes = job->planes;
    s.frames = in->frame_count;
    s.pixels = malloc(n * sizeof *s.pixels);
    s.deviation = malloc(n * sizeof *s.deviation);
    s.sector = malloc(n * sizeof *s.sector);
    s.scratch = malloc(n * sizeof *s.scratch);
    s.start = malloc((MAX_SECTORS + 1) * sizeof *s.start);
    const pseq_sphere_view_t *v0 = &c->cal.sphere;
    /* A start is usable when the widest band around it lies in the image:
     * a guess at the image's edge (an import's default, inscribed) is not. */
    double band = scales[SCALE_COUNT - 1].band_px;
    int known = !job->search && v0->radius_px > scales[SCALE_COUNT - 1].band_px &&
                v0->center_px[0] - v0->radius_px - band >= 0 && v0->center_px[1] - v0->radius_px - band >= 0 &&
                v0->center_px[0] + v0->radius_px + band <= w && v0->center_px[1] + v0->radius_px + band <= h;
    double p[3] = { known ? v0->center_px[0] : 0.5 * w, known ? v0->center_px[1] : 0.5 * h,
                    known ? v0->radius_px : 0.45 * (w < h ? w : h) };
    pseq_calibrate_camera_t *res = job->result;
    res->camera = c->id;
    res->before = *v0;
    res->after = *v0;
    res->frames_used = (uint32_t)in->frame_count;
    if (s.pixels && s.deviation && s.sector && s.scratch && s.start) {
        res->score_after = fit_sphere(&s, p, !known, &res->score_before);
        res->after.center_px[0] = p[0];
        res->after.center_px[1] = p[1];
        res->after.radius_px = p[2];
    } else {
        res->score_before = res->score_after = INFINITY;
    }
    free(s.pixels);
    free(s.deviation);
    free(s.sector);
    free(s.scratch);
    free(s.start);
}

static void fit_range(void *user, size_t begin, size_t end, int thread)
{
    (void)thread;
    sphere_job_t *jobs = user;
    for (size_t i = begin; i < end; i++)
        fit_camera(&jobs[i]);
}

pseq_result_t pseq_calibrate_sphere(const char *in_path, const char *out, const pseq_calibrate_options_t *o,
                                    pseq_calibrate_report_t *report, char message[PSEQ_MESSAGE_SIZE])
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
        jobs[n].search = o->search;
        n++;
    }
    if (n == 0) {
        snprintf(message, PSEQ_MESSAGE_SIZE, "%s: no camera %u", in_path, o->camera);
        cal_close(&in);
        return PSEQ_ERR_NOT_FOUND;
    }
    for (size_t j = 0; j < n && !rc; j++)
        rc = load_planes(&jobs[j], message);
    if (!rc)
        pseq_parallel_for(pseq_thread_count(o->threads), n, fit_range, jobs);
    pseq_calibration_t updated[CAL_MAX_CAMERAS];
    for (size_t j = 0; j < n; j++) {
        free_planes(&jobs[j]);
        updated[j] = in.cams[jobs[j].k].cal;
        updated[j].sphere = report->camera[j].after;
        if (!rc && !isfinite(report->camera[j].score_after)) {
            snprintf(message, PSEQ_MESSAGE_SIZE, "%s: camera %u: no outline found near (%.1f, %.1f) r %.1f px",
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
