/* calibrate.h — `pseq calibrate`: estimating a real rig's calibration from
 * its own captures, for what assembly needs and a rig cannot be told:
 *
 *  - the mirror sphere's centre and radius in each camera's image, from the
 *    images (calibrate_sphere.c);
 *  - each channel's rotation onto the reference channel, from the data
 *    itself, by maximising the agreement of its radiance with the
 *    reference's over the sphere of directions (calibrate_rotation.c);
 *  - the dark offsets per pixel and exposure, and the flat field, from
 *    calibration captures: frames with no light (exposure stacks), and frames
 *    of a uniform field (calibrate_darkflat.c).
 *
 * Each estimator starts from the calibration records in the file (their
 * exposure tables are needed to turn readouts into radiance; their sphere and
 * rotation are the starting guess) and writes a container with the updated
 * records in their place, every other record copied; the output appears
 * only when complete, and without OUT the input is replaced only then.
 */
#ifndef PSEQ_CALIBRATE_H
#define PSEQ_CALIBRATE_H

#include <stdint.h>

#include "pseq_records.h"

#ifdef __cplusplus
extern "C" {
#endif


typedef struct pseq_calibrate_options {
    int64_t first_frame, last_frame; /* frames to use; PSEQ_ANY_FRAME for every frame */
    uint32_t max_frames;             /* at most this many, evenly spread (0: 8) */
    uint32_t camera;                 /* sphere: one camera, or PSEQ_ANY_CAMERA for all */
    int threads;                     /* 0: every core */
    int dry_run;                     /* estimate and report, write nothing */
    int search;                      /* sphere: ignore the calibration's centre and radius, scan for them */
    int overwrite;                   /* an existing OUT may be replaced */
    int sync_never;
    const char *dark_path;           /* dark-flat: captures with no light (with exposure stacks) */
    const char *flat_path;           /* dark-flat: captures of a uniform field */
    const char *command;             /* for provenance */
} pseq_calibrate_options_t;

/* One camera's result, for reports. */
typedef struct pseq_calibrate_camera {
    uint32_t camera;
    pseq_sphere_view_t before, after;  /* sphere */
    double alignment_before[4], alignment_after[4];
    double score_before, score_after;  /* the estimator's objective (lower is better) */
    double dark_rms_change_dn;         /* dark-flat: RMS change of the dark offsets */
    double flat_rms_change;            /* dark-flat: RMS change of the flat field */
    uint32_t frames_used;
} pseq_calibrate_camera_t;

typedef struct pseq_calibrate_report {
    uint32_t cameras;
    pseq_calibrate_camera_t camera[8];
    uint32_t reference_camera;
} pseq_calibrate_report_t;

pseq_result_t pseq_calibrate_sphere(const char *in, const char *out, const pseq_calibrate_options_t *options,
                                    pseq_calibrate_report_t *report, char message[PSEQ_MESSAGE_SIZE]);
pseq_result_t pseq_calibrate_rotation(const char *in, const char *out, const pseq_calibrate_options_t *options,
                                      pseq_calibrate_report_t *report, char message[PSEQ_MESSAGE_SIZE]);
pseq_result_t pseq_calibrate_darkflat(const char *in, const char *out, const pseq_calibrate_options_t *options,
                                      pseq_calibrate_report_t *report, char message[PSEQ_MESSAGE_SIZE]);

/* Defaults: every frame, at most 8 of them, every camera, all cores. */
void pseq_calibrate_options_default(pseq_calibrate_options_t *o);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_CALIBRATE_H */
