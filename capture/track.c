/* track.c — `pseq track`: from a session's raw frames to tracking records
 * (spec/tracking.md). Detection and association in C, the bundle adjustment
 * in track_solver.cc, the world anchor (§5) and the output here. */
#include "track.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "pseq_records.h"
#include "calibrate_common.h"
#include "track_bridge.h"
#include "track_solver.h"
#include "libformat/util/message.h"
#include "libformat/util/vecmath.h"
#include "provenance.h"

#define TRACK_MAX_BLOBS 64

void pseq_track_options_default(pseq_track_options_t *o)
{
    memset(o, 0, sizeof *o);
    o->up[1] = 1;
    o->travel_rig[2] = 1;
    o->smooth_m = 0.01;
    o->turn_deg = 2;
    pseq_detect_options_default(&o->detect);
    pseq_associate_options_default(&o->associate);
}

static int by_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

typedef struct frame_data {
    double centre_row, row_time_s; /* the sphere centre's image row and the rolling shutter's row time */
    int64_t frame;
    int64_t time_us;      /* the instant the pose stands for (§1) */
    size_t blob_count;
    pseq_blob_t *blobs;
    uint32_t *landmark;
} frame_data_t;

/* Detection over every frame of the reference camera (§2). */
static pseq_result_t detect_all(cal_input_t *in, const pseq_track_options_t *o, frame_data_t *fd, char *msg)
{
    const cal_camera_t *c = &in->cams[in->reference];
    float *plane = malloc((size_t)c->cal.width * c->cal.height * sizeof *plane);
    if (!plane)
        return PSEQ_ERR_OUT_OF_MEMORY;
    /* A row integrates its exposures one after another; the pose stands for
     * the middle of the integration of the row through the sphere's centre,
     * as assembly takes it (capture/assemble_inputs.c). */
    double window = 0;
    for (uint32_t j = 0; j < c->cal.exposure_count; j++) {
        int seen = 0;
        for (uint32_t k = 0; k < j; k++)
            seen |= c->cal.exposures[k].time_s == c->cal.exposures[j].time_s;
        if (!seen)
            window += c->cal.exposures[j].time_s;
    }
    double ref_row = c->cal.sphere.center_px[1] - 0.5;
    pseq_result_t rc = PSEQ_OK;
    for (size_t f = 0; f < in->frame_count && !rc; f++) {
        fd[f].frame = in->frames[f];
        size_t i;
        if ((rc = pseq_reader_find(in->r, PSEQ_KIND_RAW_FRAME, c->id, in->frames[f], 0, &i))) {
            rc = pseq_say(msg, PSEQ_MESSAGE_SIZE, rc, "%s: frame %lld: no raw frame of camera %u", in->path,
                          (long long)in->frames[f], c->id);
            break;
        }
        pseq_payload_t p;
        pseq_raw_frame_t raw;
        if ((rc = pseq_reader_load(in->r, i, &p))) {
            rc = pseq_say(msg, PSEQ_MESSAGE_SIZE, rc, "%s: frame %lld: raw frame record %zu: %s", in->path,
                          (long long)in->frames[f], i, pseq_reader_message(in->r));
            break;
        }
        if ((rc = pseq_parse_raw_frame(&p, &raw))) {
            pseq_payload_release(in->r, &p);
            rc = pseq_say(msg, PSEQ_MESSAGE_SIZE, rc, "%s: frame %lld: raw frame record %zu: %s", in->path,
                          (long long)in->frames[f], i, pseq_strerror(rc));
            break;
        }
        double row_time = raw.row_time_us;
        int64_t t0 = raw.time_us;
        pseq_payload_release(in->r, &p);
        fd[f].time_us = llround((double)t0 + 0.5 * window * 1e6 + ref_row * row_time);
        fd[f].centre_row = c->cal.sphere.center_px[1];
        fd[f].row_time_s = o->rolling ? row_time * 1e-6 : 0;
        if ((rc = cal_radiance(in, (size_t)in->reference, in->frames[f], plane, msg)))
            break;
        fd[f].blobs = malloc(TRACK_MAX_BLOBS * sizeof *fd[f].blobs);
        fd[f].landmark = malloc(TRACK_MAX_BLOBS * sizeof *fd[f].landmark);
        if (!fd[f].blobs || !fd[f].landmark) {
            rc = PSEQ_ERR_OUT_OF_MEMORY;
            break;
        }
        rc = pseq_detect_blobs(plane, c->cal.width, c->cal.height, &c->cal.sphere, &o->detect, fd[f].blobs,
                               TRACK_MAX_BLOBS, &fd[f].blob_count);
    }
    free(plane);
    return rc;
}

/* The angle (radians) between sighting s and where landmark X would be seen
 * from the sighting's frame as solved (track_solver.h's bearing model). */
static double sighting_error(const pseq_tracker_obs_t *s, const pseq_tracker_frame_t *f, const double X[4],
                             double chord_m)
{
    double world[3], rig[3], qc[4];
    for (int k = 0; k < 3; k++)
        world[k] = X[k] - X[3] * f->position[k];
    pseq_quat_conjugate(f->orientation, qc);
    pseq_quat_rotate(qc, world, rig);
    for (int k = 0; k < 3; k++)
        rig[k] -= X[3] * s->origin[k] / chord_m;
    if (!(pseq_normalize3(rig) > 0))
        return M_PI;
    double c = pseq_dot3(rig, s->direction);
    return acos(c > 1 ? 1 : c < -1 ? -1 : c);
}

/* Landmark l becomes into[l] (into[l] ≤ l, into[into[l]] = into[l]), and
 * the ids left are numbered 0, 1, … in order. 0 when out of memory (nothing
 * changed). */
static int renumber(pseq_tracker_obs_t *obs, size_t n_obs, size_t count, const uint32_t *into)
{
    uint32_t *id = malloc((count ? count : 1) * sizeof *id), next = 0;
    if (!id)
        return 0;
    for (size_t l = 0; l < count; l++)
        id[l] = into[l] == l ? next++ : id[into[l]];
    for (size_t s = 0; s < n_obs; s++)
        obs[s].landmark = id[obs[s].landmark];
    free(id);
    return 1;
}

/* §3.4: every jump the association marked, bridged where the lamps' solved
 * places on its two sides match (track_bridge.c): the second side's lamps
 * take the first side's ids, and the jump becomes a break in the motion
 * (turned: no prior across it, positions started from the lamps, §4.4).
 * Returns how many were bridged; *count is the landmarks left. */
static size_t bridge_jumps(pseq_tracker_problem_t *pb, pseq_tracker_obs_t *obs, const uint8_t *motion,
                           uint8_t *turned, size_t *count)
{
    size_t F = pb->frame_count, bridged = 0, from = 0;
    for (size_t f = 1; f < F; f++) {
        if (motion[f] != PSEQ_ASSOCIATE_JUMP)
            continue;
        size_t to = f + 1;
        while (to < F && motion[to] != PSEQ_ASSOCIATE_JUMP)
            to++;
        if (pseq_bridge_jump(pb, obs, from, f, to)) {
            turned[f] = 1;
            bridged++;
        }
        from = f;
    }
    if (!bridged)
        return 0;
    /* the second sides' old lamp ids are now unused: number the rest again */
    uint32_t *into = malloc((*count ? *count : 1) * sizeof *into);
    uint8_t *used = calloc(*count ? *count : 1, 1);
    if (into && used) {
        for (size_t s = 0; s < pb->obs_count; s++)
            used[obs[s].landmark] = 1;
        uint32_t last = 0;
        for (size_t l = 0; l < *count; l++)
            into[l] = used[l] ? (uint32_t)(last = (uint32_t)l) : last;
        size_t left = 0;
        for (size_t l = 0; l < *count; l++)
            left += used[l];
        if (renumber(obs, pb->obs_count, *count, into))
            *count = left;
    }
    free(into), free(used);
    pb->landmark_count = *count;
    return bridged;
}

/* §3.2: a landmark lost and found again under a new id (a lamp behind the
 * bars of a grating, or one that left the usable disc for a while) is the
 * same point in the solution: merge a landmark into an earlier one that no
 * frame saw together with it when the earlier one's solved point explains its
 * sightings, RMS within 3σ. Returns how many were merged; ids are renumbered. */
static size_t merge_landmarks(pseq_tracker_obs_t *obs, size_t n_obs, size_t frames, const pseq_tracker_frame_t *est,
                              double (*X)[4], size_t count, double chord_m)
{
    if (count < 2)
        return 0;
    uint32_t *into = malloc(count * sizeof *into);
    uint8_t *seen = calloc(count * frames, 1);
    if (!into || !seen) {
        free(into), free(seen);
        return 0;
    }
    for (size_t s = 0; s < n_obs; s++)
        seen[obs[s].landmark * frames + obs[s].frame] = 1;
    size_t merged = 0;
    for (size_t b = 0; b < count; b++) {
        into[b] = (uint32_t)b;
        for (size_t a = 0; a < b && into[b] == b; a++) {
            if (into[a] != a)
                continue;
            int together = 0;
            for (size_t f = 0; f < frames && !together; f++)
                together = seen[a * frames + f] && seen[b * frames + f];
            if (together)
                continue;
            double sum = 0;
            size_t n = 0;
            for (size_t s = 0; s < n_obs; s++)
                if (obs[s].landmark == b) {
                    double e = sighting_error(&obs[s], &est[obs[s].frame], X[a], chord_m) / obs[s].sigma_rad;
                    sum += e * e;
                    n++;
                }
            if (n && sqrt(sum / (double)n) < 3) {
                into[b] = (uint32_t)a;
                merged++;
                for (size_t f = 0; f < frames; f++)
                    seen[a * frames + f] |= seen[b * frames + f];
            }
        }
    }
    if (merged && !renumber(obs, n_obs, count, into))
        merged = 0;
    free(into), free(seen);
    return merged;
}

/* §4.7: the poses on the two sides of a cut between frames i and i + 1 are
 * tied together by the sightings only through landmarks seen on both sides
 * (first seen at or before i, last after i); with fewer than two, only the
 * motion priors join them, and the solve (and its covariance, which takes
 * the priors at their word) says nothing about how the pieces lie: a pass
 * change the association does not follow. The cut with the fewest such
 * landmarks: *frame its i, the return value their count. */
static size_t weakest_cut(const pseq_tracker_obs_t *obs, size_t n_obs, size_t frames, size_t landmarks,
                          size_t *frame)
{
    size_t *first = malloc((landmarks ? landmarks : 1) * sizeof *first);
    size_t *last = malloc((landmarks ? landmarks : 1) * sizeof *last);
    size_t best = SIZE_MAX;
    *frame = 0;
    if (!first || !last) {
        free(first), free(last);
        return SIZE_MAX;
    }
    for (size_t l = 0; l < landmarks; l++)
        first[l] = SIZE_MAX, last[l] = 0;
    for (size_t s = 0; s < n_obs; s++) {
        size_t l = obs[s].landmark, f = obs[s].frame;
        first[l] = f < first[l] ? f : first[l];
        last[l] = f > last[l] ? f : last[l];
    }
    for (size_t i = 0; i + 1 < frames; i++) {
        size_t n = 0;
        for (size_t l = 0; l < landmarks; l++)
            n += first[l] <= i && last[l] > i;
        if (n < best)
            best = n, *frame = i;
    }
    free(first), free(last);
    return best;
}

/* §3.4: at a jump (between frames f − 1 and f), how many lamps
 * (pseq_lamp_flags) are seen on both sides; SIZE_MAX when out of memory. */
static size_t lamps_across(const pseq_tracker_obs_t *obs, size_t n_obs, const pseq_tracker_frame_t *est,
                           size_t landmarks, size_t f)
{
    uint8_t *lamp = malloc(landmarks ? landmarks : 1), *side = calloc(landmarks ? landmarks : 1, 1);
    size_t n = SIZE_MAX;
    if (lamp && side && pseq_lamp_flags(obs, n_obs, est, landmarks, lamp)) {
        for (size_t s = 0; s < n_obs; s++)
            side[obs[s].landmark] |= obs[s].frame < f ? 1 : 2;
        n = 0;
        for (size_t l = 0; l < landmarks; l++)
            n += lamp[l] && side[l] == 3;
    }
    free(lamp), free(side);
    return n;
}

/* Write OUT: every record of IN but its tracking (kinds 6 and 15), then the
 * estimated tracking, its uncertainty and a provenance record (§6). */
static pseq_result_t write_out(cal_input_t *in, const char *out, const pseq_track_options_t *o,
                               const pseq_tracking_sample_t *samples, const pseq_tracking_uncertainty_t *unc,
                               size_t count, char *msg)
{
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.flags = o->overwrite ? PSEQ_WRITE_OVERWRITE : 0;
    wo.sync = o->sync_never ? PSEQ_SYNC_NEVER : PSEQ_SYNC_AT_CLOSE;
    pseq_writer_t *w = NULL;
    pseq_result_t rc = pseq_writer_open(&w, out, NULL, &wo);
    size_t n = pseq_reader_count(in->r);
    int input_damaged = 0;
    for (size_t i = 0; i < n && !rc; i++) {
        pseq_record_info_t info;
        pseq_reader_info(in->r, i, &info);
        if (info.kind == PSEQ_KIND_TRACKING || info.kind == PSEQ_KIND_TRACKING_UNCERTAINTY)
            continue;
        rc = pseq_writer_copy(w, in->r, i);
        input_damaged = rc && !*pseq_writer_message(w);
    }
    if (!rc)
        rc = pseq_write_tracking(w, samples, count);
    if (!rc)
        rc = pseq_write_tracking_uncertainty(w, unc, count);
    if (!rc) {
        char opts[256];
        snprintf(opts, sizeof opts,
                 "anchor=%s smooth_m=%g turn_deg=%g along_axis_deg=%g threshold=%g gate_deg=%g sphere_scale=%d "
                 "sphere_radius_mm=%g",
                 o->have_start && o->have_end ? "start,end" : "length", o->smooth_m, o->turn_deg, o->along_axis_deg,
                 o->detect.threshold, o->associate.gate_deg, o->sphere_scale, o->sphere_radius_mm);
        rc = capture_write_provenance(w, "pseq track", o->command, opts, in->path);
    }
    if (!rc)
        rc = pseq_writer_finish(w);
    if (rc && input_damaged)
        pseq_say(msg, PSEQ_MESSAGE_SIZE, rc, "%s: %s", in->path, pseq_reader_message(in->r));
    else if (rc)
        pseq_say(msg, PSEQ_MESSAGE_SIZE, rc, "%s: %s", out, *pseq_writer_message(w) ? pseq_writer_message(w) : pseq_strerror(rc));
    pseq_writer_close(&w);
    return rc;
}

pseq_result_t pseq_track_session(const char *in_path, const char *out, const pseq_track_options_t *o,
                                 pseq_track_report_t *report, char message[PSEQ_MESSAGE_SIZE])
{
    pseq_track_report_t rep;
    memset(&rep, 0, sizeof rep);
    message[0] = 0;
    int points = o->have_start && o->have_end;
    double chord_m = 0, e[3] = { 0, 0, 0 };
    if (points) {
        for (int k = 0; k < 3; k++)
            e[k] = o->end[k] - o->start[k];
        chord_m = pseq_normalize3(e);
        if (!(chord_m > 0))
            return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT, "the first and last positions are the same point");
    } else if (o->length_m > 0)
        chord_m = o->length_m;
    else
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_INVALID_ARGUMENT,
                        "the scale is unknown: give the first and last positions, or the path's length (the sphere's "
                        "radius does not fix it: spec/tracking.md §5.1)");

    pseq_calibrate_options_t co;
    pseq_calibrate_options_default(&co);
    co.max_frames = UINT32_MAX;
    cal_input_t in;
    pseq_result_t rc = cal_open(in_path, &co, 1, &in, message);
    if (rc) {
        cal_close(&in);
        return rc;
    }
    size_t F = in.frame_count;
    double radius_m = in.cams[in.reference].cal.sphere.radius_m;
    double radius_ratio = o->sphere_radius_mm > 0 && radius_m > 0 ? 1e-3 * o->sphere_radius_mm / radius_m : 1;
    frame_data_t *fd = calloc(F, sizeof *fd);
    pseq_tracker_obs_t *obs = NULL;
    pseq_tracker_frame_t *est = calloc(F, sizeof *est);
    double *time_s = calloc(F, sizeof *time_s), (*lms)[4] = NULL;
    pseq_tracking_sample_t *samples = calloc(F, sizeof *samples);
    pseq_tracking_uncertainty_t *unc = calloc(F, sizeof *unc);
    const pseq_blob_t **bl = calloc(F, sizeof *bl);
    size_t *counts = calloc(F, sizeof *counts);
    uint32_t **ids = calloc(F, sizeof *ids);
    double *sig_mm = calloc(F, sizeof *sig_mm), *sig_deg = calloc(F, sizeof *sig_deg);
    uint8_t *motion = calloc(F ? F : 1, 1), *turned = calloc(F ? F : 1, 1);
    if (!fd || !est || !time_s || !samples || !unc || !bl || !counts || !ids || !sig_mm || !sig_deg || !motion ||
        !turned) {
        rc = PSEQ_ERR_OUT_OF_MEMORY;
        goto done;
    }
    if (F < 2) {
        rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "%s: tracking needs at least two frames", in_path);
        goto done;
    }
    if ((rc = detect_all(&in, o, fd, message)))
        goto done;
    for (size_t f = 0; f < F; f++) {
        bl[f] = fd[f].blobs;
        counts[f] = fd[f].blob_count;
        ids[f] = fd[f].landmark;
        time_s[f] = (double)(fd[f].time_us - fd[0].time_us) * 1e-6;
        rep.sightings += fd[f].blob_count;
    }
    if ((rc = pseq_associate(bl, counts, F, &o->associate, ids, &rep.landmarks, motion)))
        goto done;
    for (size_t f = 0; f < F; f++)
        rep.turns += turned[f] = motion[f] == PSEQ_ASSOCIATE_TURN;
    {
        /* Nothing to solve without a landmark seen twice (§4). */
        size_t *per = calloc(rep.landmarks ? rep.landmarks : 1, sizeof *per), usable = 0;
        if (!per) {
            rc = PSEQ_ERR_OUT_OF_MEMORY;
            goto done;
        }
        for (size_t f = 0; f < F; f++)
            for (size_t b = 0; b < fd[f].blob_count; b++)
                usable += ++per[ids[f][b]] == 2;
        free(per);
        if (!usable) {
            rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND,
                          "%s: no landmark seen in two frames (%zu bright regions in all; a lower --threshold?)",
                          in_path, rep.sightings);
            goto done;
        }
    }
    obs = calloc(rep.sightings ? rep.sightings : 1, sizeof *obs);
    lms = calloc(rep.landmarks ? rep.landmarks : 1, sizeof *lms);
    if (!obs || !lms) {
        rc = PSEQ_ERR_OUT_OF_MEMORY;
        goto done;
    }
    size_t m = 0;
    for (size_t f = 0; f < F; f++)
        for (size_t b = 0; b < fd[f].blob_count; b++) {
            pseq_tracker_obs_t *s = &obs[m++];
            s->frame = (uint32_t)f;
            s->landmark = ids[f][b];
            /* The origins are where the rays leave the sphere, metres from its
             * centre: a known radius other than the calibration's scales them. */
            for (int k = 0; k < 3; k++)
                s->origin[k] = fd[f].blobs[b].origin[k] * radius_ratio;
            memcpy(s->direction, fd[f].blobs[b].direction, sizeof s->direction);
            s->sigma_rad = fd[f].blobs[b].sigma_rad;
            /* blob rows are pixel-centre coordinates, as the centre's */
            s->dt_s = (fd[f].blobs[b].row - fd[f].centre_row) * fd[f].row_time_s;
        }
    pseq_tracker_problem_t pb = {
        .frame_count = F, .landmark_count = rep.landmarks, .obs_count = m, .obs = obs, .time_s = time_s,
        .chord_m = chord_m, .smooth_accel = o->smooth_m / chord_m, .smooth_turn_rad = o->turn_deg * M_PI / 180,
        .along_axis_rad = o->along_axis_deg * M_PI / 180,
        .anchor = points ? PSEQ_TRACKER_ANCHOR_POINTS : PSEQ_TRACKER_ANCHOR_LENGTH,
        .fit_scale = o->sphere_scale,
        .turned = turned,
        .threads = o->threads,
    };
    memcpy(pb.travel_rig0, o->travel_rig, sizeof pb.travel_rig0);
    memcpy(pb.anchor_dir, e, sizeof pb.anchor_dir);
    memcpy(pb.anchor_up, o->up, sizeof pb.anchor_up);
    rep.jumps = bridge_jumps(&pb, obs, motion, turned, &rep.landmarks);
    pseq_tracker_report_t tr;
    char why[PSEQ_MESSAGE_SIZE];
    for (int round = 0; round < 3; round++) {
        if ((rc = pseq_tracker_solve(&pb, est, lms, &tr, why))) {
            rc = pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: %s", in_path, why);
            goto done;
        }
        size_t merged = merge_landmarks(obs, m, F, est, lms, rep.landmarks, chord_m);
        if (!merged)
            break;
        rep.landmarks -= merged;
        pb.landmark_count = rep.landmarks;
    }
    for (size_t f = 1; f < F; f++) {
        if (motion[f] != PSEQ_ASSOCIATE_JUMP)
            continue;
        size_t tie = lamps_across(obs, m, est, rep.landmarks, f);
        if (tie == SIZE_MAX) {
            rc = PSEQ_ERR_OUT_OF_MEMORY;
            goto done;
        }
        if (tie < 2) {
            rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND,
                          "%s: at frame %lld the lamps jump across the image, and %zu lamp%s seen both before and "
                          "after it (fewer than two): the rig moved further between two frames than the "
                          "association follows, and the lamps on its two sides do not match (a pass that starts "
                          "over elsewhere? spec/tracking.md §3.4); not tracked",
                          in_path, (long long)fd[f].frame, tie, tie == 1 ? " is" : "s are");
            goto done;
        }
    }
    {
        size_t cut, tie = weakest_cut(obs, m, F, rep.landmarks, &cut);
        if (tie < 2) {
            rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND,
                          "%s: %zu landmark%s seen both up to frame %lld and after it (fewer than two): the sightings do "
                          "not tie the two parts of the path together, only the motion priors do (a pass change? "
                          "spec/tracking.md §4.7); not tracked",
                          in_path, tie, tie == 1 ? "" : "s", (long long)fd[cut].frame);
            goto done;
        }
    }
    rep.outliers = tr.outliers;
    rep.rms_deg = tr.final_rms_rad * 180 / M_PI;
    rep.covariance_ok = tr.covariance_ok;
    rep.frames = F;
    for (size_t l = 0; l < rep.landmarks; l++)
        rep.near_landmarks += lms[l][3] > 1e-3;

    /* The world anchor (§5): the solver has turned the solution into the
     * world's axes (two known points) or left it in frame 0's rig frame;
     * here the scale and the start. */
    double scale, start[3] = { 0, 0, 0 };
    if (o->have_start)
        memcpy(start, o->start, sizeof start);
    rep.sphere_unit_m = o->sphere_scale ? tr.unit_fit_m : 0;
    rep.sphere_unit_sigma_m = o->sphere_scale ? tr.unit_sigma_m : 0;
    rep.sigma_scale = tr.sigma_scale;
    rep.prior_sigma_scale = tr.prior_sigma_scale;
    scale = chord_m;
    rep.scale_m = scale;
    for (size_t f = 0; f < F; f++) {
        pseq_tracking_sample_t *s = &samples[f];
        s->frame = fd[f].frame;
        s->time_us = fd[f].time_us;
        for (int k = 0; k < 3; k++)
            s->position[k] = start[k] + scale * est[f].position[k];
        memcpy(s->orientation, est[f].orientation, sizeof s->orientation);
        pseq_quat_normalize(s->orientation);
        pseq_tracking_uncertainty_t *u = &unc[f];
        u->frame = s->frame;
        u->time_us = s->time_us;
        for (int k = 0; k < 6; k++) {
            u->position_cov[k] = scale * scale * est[f].position_cov[k];
            u->rotation_cov[k] = est[f].rotation_cov[k];
        }
        u->rms_rad = est[f].rms_rad;
        u->sightings = est[f].sightings;
        sig_mm[f] = 1e3 * sqrt(fmax(0, u->position_cov[0] + u->position_cov[3] + u->position_cov[5]));
        sig_deg[f] = 180 / M_PI * sqrt(fmax(0, u->rotation_cov[0] + u->rotation_cov[3] + u->rotation_cov[5]));
        /* As the simulator's tracker (spec/simulator.md §3). */
        s->quality = 1 / (1 + sig_mm[f] / 1 + sig_deg[f] / 0.1);
        if (f)
            rep.path_m += scale * pseq_length3((double[3]){ est[f].position[0] - est[f - 1].position[0],
                                                            est[f].position[1] - est[f - 1].position[1],
                                                            est[f].position[2] - est[f - 1].position[2] });
    }
    qsort(sig_mm, F, sizeof *sig_mm, by_double);
    qsort(sig_deg, F, sizeof *sig_deg, by_double);
    rep.median_sigma_mm = sig_mm[F / 2];
    rep.median_sigma_deg = sig_deg[F / 2];
    if (out)
        rc = write_out(&in, out, o, samples, unc, F, message);
done:
    if (rc == PSEQ_ERR_OUT_OF_MEMORY && !*message)
        pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: out of memory", in_path);
    if (fd)
        for (size_t f = 0; f < F; f++)
            free(fd[f].blobs), free(fd[f].landmark);
    free(fd), free(obs), free(est), free(time_s), free(lms), free(samples), free(unc), free(bl), free(counts);
    free(ids), free(sig_mm), free(sig_deg), free(motion), free(turned);
    cal_close(&in);
    if (report)
        *report = rep;
    return rc;
}
