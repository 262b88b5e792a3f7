/* pose.h — the rig's pose at any instant from a time-ordered list of
 * tracking samples: position interpolated linearly, orientation by SLERP
 * (pseq_math.h). Gaps and times outside the tracked range follow an explicit
 * policy instead of being silently bridged or extrapolated.
 *
 * Samples are the container's pseq_tracking_sample_t, so the same calls work
 * on tracking records read from a file and on a parsed CSV. */
#ifndef PSEQ_POSE_H
#define PSEQ_POSE_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"
#include "pseq_records.h"

#ifdef __cplusplus
extern "C" {
#endif


typedef struct pseq_pose {
    double position[3];    /* rig origin (sphere centre), world metres */
    double orientation[4]; /* unit quaternion (w,x,y,z): rig → world */
    double quality;        /* tracker quality, interpolated like the position */
} pseq_pose_t;

/* When a pose may be given.
 *  - Between two consecutive samples whose time step exceeds max_step_us, or
 *    whose frame numbers (both known) step by more than max_frame_step, lies a
 *    gap: no pose is interpolated across it.
 *  - A time at most max_outside_us before the first sample or after the last
 *    takes that end sample's pose (held, never extrapolated); further out
 *    there is no pose. */
typedef struct pseq_pose_policy {
    int64_t max_step_us;    /* 0: time steps never make a gap */
    int64_t max_frame_step; /* 0: frame numbers never make a gap */
    int64_t max_outside_us; /* 0: only times inside the range */
} pseq_pose_policy_t;

/* The default policy for a set of samples: a gap is a time step over 2.5×
 * the median step or a frame step over the median frame step; times up to
 * half a median step outside the range are held. With fewer than two samples
 * every field is 0. Returns PSEQ_ERR_INVALID_ARGUMENT for NULL arguments, or
 * PSEQ_ERR_OUT_OF_MEMORY. */
pseq_result_t pseq_pose_policy_default(const pseq_tracking_sample_t *samples, size_t count,
                                       pseq_pose_policy_t *policy);

/* The first gap at or after sample `start` under `policy`: *index is the
 * sample that follows the gap (samples[*index-1] → samples[*index]).
 * PSEQ_ERR_NOT_FOUND if there is none. */
pseq_result_t pseq_pose_find_gap(const pseq_tracking_sample_t *samples, size_t count,
                                 const pseq_pose_policy_t *policy, size_t start, size_t *index);

/* The pose at `time_us`. `samples` must be in strictly increasing time.
 * O(log count). Returns PSEQ_OK, or PSEQ_ERR_NOT_FOUND when the time lies in
 * a gap or outside the range the policy allows, with the reason (times and
 * sample frames) in `message` if it is not NULL; PSEQ_ERR_INVALID_ARGUMENT
 * for no samples. */
pseq_result_t pseq_pose_at(const pseq_tracking_sample_t *samples, size_t count, int64_t time_us,
                           const pseq_pose_policy_t *policy, pseq_pose_t *pose,
                           char message[PSEQ_MESSAGE_SIZE]);

/* A list of samples owned by the caller: free with pseq_track_free. */
typedef struct pseq_track {
    size_t count;
    pseq_tracking_sample_t *samples; /* malloc'd, strictly increasing time */
} pseq_track_t;

/* Every tracking sample of a container, merged from all its tracking records
 * into one list in time order. PSEQ_ERR_NOT_FOUND if it has none;
 * PSEQ_ERR_CORRUPT (message says where) if two samples share a time. */
pseq_result_t pseq_track_load(pseq_reader_t *r, pseq_track_t *track, char message[PSEQ_MESSAGE_SIZE]);

/* Free the samples and zero the struct; accepts NULL. */
void pseq_track_free(pseq_track_t *track);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_POSE_H */
