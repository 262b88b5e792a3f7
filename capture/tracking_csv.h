/* tracking_csv.h — the tracking interchange file of DESIGN.md ("Conventions"):
 * CSV with the header line `frame,time,x,y,z,qw,qx,qy,qz` (an optional tenth
 * column `quality` in 0..1), one sample per line: the tracker's frame number,
 * time in seconds, the rig's position in world metres and the unit quaternion
 * rotating rig coordinates into world coordinates.
 *
 * The parser is strict: every problem is an error naming the file and line —
 * garbage, missing or extra columns, non-finite numbers, quaternions that are
 * not unit length, frames or times that do not increase, and (unless allowed)
 * gaps under pseq_pose_policy_default (pose.h). */
#ifndef PSEQ_TRACKING_CSV_H
#define PSEQ_TRACKING_CSV_H

#include <stddef.h>

#include "pose.h"

#ifdef __cplusplus
extern "C" {
#endif


typedef struct pseq_tracking_csv_options {
    int allow_gaps;          /* accept gaps; pseq_pose_at refuses times inside them */
    double unit_tolerance;   /* largest | |q| − 1 | accepted (then normalised); 0: 1e-3 */
    size_t max_samples;      /* more lines are an error (checked before growing); 0: 2^24 */
    size_t max_bytes;        /* larger files are refused before reading; 0: 2 GiB */
} pseq_tracking_csv_options_t;
#define PSEQ_TRACKING_CSV_OPTIONS { 0, 0.0, 0, 0 }

/* Parse `size` bytes of CSV text (need not be NUL-terminated); `name` is the
 * file name used in messages. `options` may be NULL. On success *track owns
 * the samples (pseq_track_free); on failure it is empty and `message` reads
 * "NAME:LINE: problem". Returns PSEQ_OK, PSEQ_ERR_CORRUPT (bad content),
 * PSEQ_ERR_LIMIT or PSEQ_ERR_OUT_OF_MEMORY. */
pseq_result_t pseq_tracking_csv_parse(const char *name, const char *text, size_t size,
                                      const pseq_tracking_csv_options_t *options, pseq_track_t *track,
                                      char message[PSEQ_MESSAGE_SIZE]);

/* Read and parse the file at `path`; PSEQ_ERR_IO if it cannot be read. */
pseq_result_t pseq_tracking_csv_read(const char *path, const pseq_tracking_csv_options_t *options,
                                     pseq_track_t *track, char message[PSEQ_MESSAGE_SIZE]);

/* Write samples as tracking CSV (with the quality column), through a
 * temporary name and a rename so the file appears only when complete.
 * Samples without a frame number are written with their index. */
pseq_result_t pseq_tracking_csv_write(const char *path, const pseq_tracking_sample_t *samples, size_t count,
                                      char message[PSEQ_MESSAGE_SIZE]);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_TRACKING_CSV_H */
