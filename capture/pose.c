/* pose.c — poses between tracking samples: linear position, SLERP orientation
 * (pseq_math.h), with the gap and range policy of pose.h. */
#include "pose.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/util/message.h"
#include "libformat/util/vecmath.h"


static int compare_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* Median of the positive steps of one field (time or frame) over the samples. */
static pseq_result_t median_step(const pseq_tracking_sample_t *s, size_t n, int frames, int64_t *median)
{
    *median = 0;
    int64_t *steps = malloc((n - 1) * sizeof *steps);
    if (!steps)
        return PSEQ_ERR_OUT_OF_MEMORY;
    size_t k = 0;
    for (size_t i = 1; i < n; i++) {
        if (frames && (s[i].frame == PSEQ_NO_FRAME || s[i - 1].frame == PSEQ_NO_FRAME))
            continue;
        int64_t d = frames ? s[i].frame - s[i - 1].frame : s[i].time_us - s[i - 1].time_us;
        if (d > 0)
            steps[k++] = d;
    }
    if (k > 0) {
        qsort(steps, k, sizeof *steps, compare_i64);
        *median = steps[k / 2];
    }
    free(steps);
    return PSEQ_OK;
}

pseq_result_t pseq_pose_policy_default(const pseq_tracking_sample_t *s, size_t n, pseq_pose_policy_t *policy)
{
    if (!policy || (!s && n))
        return PSEQ_ERR_INVALID_ARGUMENT;
    memset(policy, 0, sizeof *policy);
    if (n < 2)
        return PSEQ_OK;
    int64_t dt, df;
    pseq_result_t rc = median_step(s, n, 0, &dt);
    if (!rc)
        rc = median_step(s, n, 1, &df);
    if (rc)
        return rc;
    /* 2.5 steps: a tracker's timing jitters, but a missing sample doubles the step. */
    policy->max_step_us = dt + (3 * dt) / 2;
    policy->max_frame_step = df;
    policy->max_outside_us = dt / 2;
    return PSEQ_OK;
}

static int is_gap(const pseq_tracking_sample_t *a, const pseq_tracking_sample_t *b, const pseq_pose_policy_t *p)
{
    if (p->max_step_us > 0 && b->time_us - a->time_us > p->max_step_us)
        return 1;
    return p->max_frame_step > 0 && a->frame != PSEQ_NO_FRAME && b->frame != PSEQ_NO_FRAME &&
           b->frame - a->frame > p->max_frame_step;
}

pseq_result_t pseq_pose_find_gap(const pseq_tracking_sample_t *s, size_t n, const pseq_pose_policy_t *policy,
                                 size_t start, size_t *index)
{
    if (!policy || !index || (!s && n))
        return PSEQ_ERR_INVALID_ARGUMENT;
    for (size_t i = start > 0 ? start : 1; i < n; i++)
        if (is_gap(&s[i - 1], &s[i], policy)) {
            *index = i;
            return PSEQ_OK;
        }
    return PSEQ_ERR_NOT_FOUND;
}

static void take(const pseq_tracking_sample_t *s, pseq_pose_t *pose)
{
    memcpy(pose->position, s->position, sizeof pose->position);
    memcpy(pose->orientation, s->orientation, sizeof pose->orientation);
    pose->quality = s->quality;
}

/* "frame 12 at 0.480000 s", or just the time for samples without a frame. */
static const char *describe(const pseq_tracking_sample_t *s, char *buf, size_t size)
{
    if (s->frame == PSEQ_NO_FRAME)
        snprintf(buf, size, "%.6f s", (double)s->time_us * 1e-6);
    else
        snprintf(buf, size, "frame %lld at %.6f s", (long long)s->frame, (double)s->time_us * 1e-6);
    return buf;
}

pseq_result_t pseq_pose_at(const pseq_tracking_sample_t *s, size_t n, int64_t t, const pseq_pose_policy_t *policy,
                           pseq_pose_t *pose, char message[PSEQ_MESSAGE_SIZE])
{
    if (!s || n == 0 || !policy || !pose) {
        pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_OK, "no tracking samples");
        return PSEQ_ERR_INVALID_ARGUMENT;
    }
    char a[64], b[64];
    double ts = (double)t * 1e-6;
    if (t < s[0].time_us) {
        if (s[0].time_us - t > policy->max_outside_us) {
            pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_OK, "time %.6f s is before the tracked range (first sample: %s)", ts, describe(&s[0], a, sizeof a));
            return PSEQ_ERR_NOT_FOUND;
        }
        take(&s[0], pose);
        return PSEQ_OK;
    }
    if (t >= s[n - 1].time_us) {
        if (t - s[n - 1].time_us > policy->max_outside_us) {
            pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_OK, "time %.6f s is after the tracked range (last sample: %s)", ts,
                describe(&s[n - 1], a, sizeof a));
            return PSEQ_ERR_NOT_FOUND;
        }
        take(&s[n - 1], pose);
        return PSEQ_OK;
    }
    /* s[lo].time_us <= t < s[hi].time_us */
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        if (s[mid].time_us <= t)
            lo = mid;
        else
            hi = mid;
    }
    if (t == s[lo].time_us) {
        take(&s[lo], pose);
        return PSEQ_OK;
    }
    if (is_gap(&s[lo], &s[hi], policy)) {
        pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_OK, "time %.6f s lies in a tracking gap between %s and %s", ts, describe(&s[lo], a, sizeof a),
            describe(&s[hi], b, sizeof b));
        return PSEQ_ERR_NOT_FOUND;
    }
    double u = (double)(t - s[lo].time_us) / (double)(s[hi].time_us - s[lo].time_us);
    for (int k = 0; k < 3; k++)
        pose->position[k] = s[lo].position[k] + u * (s[hi].position[k] - s[lo].position[k]);
    pseq_quat_slerp(s[lo].orientation, s[hi].orientation, u, pose->orientation);
    pose->quality = s[lo].quality + u * (s[hi].quality - s[lo].quality);
    /* Samples from a container were never checked by the CSV reader. */
    for (int k = 0; k < 3; k++)
        if (!isfinite(pose->position[k])) {
            pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_OK, "time %.6f s: the position interpolated between %s and %s is not finite", ts,
                describe(&s[lo], a, sizeof a), describe(&s[hi], b, sizeof b));
            return PSEQ_ERR_CORRUPT;
        }
    return PSEQ_OK;
}

static int compare_time(const void *a, const void *b)
{
    const pseq_tracking_sample_t *x = a, *y = b;
    return (x->time_us > y->time_us) - (x->time_us < y->time_us);
}

pseq_result_t pseq_track_load(pseq_reader_t *r, pseq_track_t *track, char message[PSEQ_MESSAGE_SIZE])
{
    if (!r || !track)
        return PSEQ_ERR_INVALID_ARGUMENT;
    memset(track, 0, sizeof *track);
    size_t records = pseq_reader_count_matching(r, PSEQ_KIND_TRACKING, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME);
    if (records == 0) {
        pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_OK, "%s: no tracking records", pseq_reader_path(r));
        return PSEQ_ERR_NOT_FOUND;
    }
    size_t cap = 0, i = 0;
    pseq_result_t rc = PSEQ_OK;
    while (pseq_reader_find(r, PSEQ_KIND_TRACKING, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, i, &i) == PSEQ_OK) {
        pseq_payload_t p;
        pseq_tracking_t t;
        if ((rc = pseq_reader_load(r, i, &p))) {
            pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_OK, "%s: tracking record %zu: %s", pseq_reader_path(r), i, pseq_reader_message(r));
            break;
        }
        if ((rc = pseq_parse_tracking(&p, &t))) {
            pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_OK, "%s: tracking record %zu: %s", pseq_reader_path(r), i, pseq_strerror(rc));
            pseq_payload_release(r, &p);
            break;
        }
        if (track->count + t.count > cap) {
            size_t grown = (track->count + t.count) * 2;
            pseq_tracking_sample_t *more = realloc(track->samples, grown * sizeof *more);
            if (!more) {
                pseq_payload_release(r, &p);
                rc = PSEQ_ERR_OUT_OF_MEMORY;
                pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_OK, "%s: out of memory for tracking", pseq_reader_path(r));
                break;
            }
            track->samples = more;
            cap = grown;
        }
        memcpy(track->samples + track->count, t.samples, t.count * sizeof *t.samples);
        track->count += t.count;
        pseq_payload_release(r, &p);
        i++;
    }
    if (!rc) {
        qsort(track->samples, track->count, sizeof *track->samples, compare_time);
        for (size_t k = 1; k < track->count; k++)
            if (track->samples[k].time_us == track->samples[k - 1].time_us) {
                pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_OK, "%s: two tracking samples at %.6f s", pseq_reader_path(r),
                    (double)track->samples[k].time_us * 1e-6);
                rc = PSEQ_ERR_CORRUPT;
                break;
            }
    }
    if (rc)
        pseq_track_free(track);
    return rc;
}

void pseq_track_free(pseq_track_t *track)
{
    if (!track)
        return;
    free(track->samples);
    memset(track, 0, sizeof *track);
}
