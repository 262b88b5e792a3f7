/* calibrate_common.h — what the calibration estimators share (internal):
 * the cameras of a container with the calibration in force for the frames
 * used, radiance planes by Eq. 3, and writing a container whose
 * calibration records are replaced by updated ones. */
#ifndef PSEQ_CALIBRATE_COMMON_H
#define PSEQ_CALIBRATE_COMMON_H

#include <stddef.h>
#include <stdint.h>

#include "calibrate.h"
#include "hdr.h"

#define CAL_MAX_CAMERAS 8

typedef struct cal_camera {
    uint32_t id;
    uint32_t band;           /* PSEQ_BAND_* */
    size_t record;           /* its calibration record (in force at the first frame used) */
    pseq_payload_t payload;
    pseq_calibration_t cal;  /* borrowed from payload */
    pseq_shading_t shading;
} cal_camera_t;

typedef struct cal_input {
    pseq_reader_t *r;
    const char *path;
    size_t camera_count;
    cal_camera_t cams[CAL_MAX_CAMERAS];
    int reference;           /* index of the reference camera (the calibrations' reference_camera) */
    size_t frame_count;
    int64_t *frames;         /* frames every camera has, within the options' range, evenly thinned */
} cal_input_t;

/* Open `path`, its cameras and their calibrations, and choose the frames.
 * `need_frames` 0 accepts a file without raw frames. Errors name the file and
 * the camera or frame. */
pseq_result_t cal_open(const char *path, const pseq_calibrate_options_t *o, int need_frames, cal_input_t *in,
                       char message[PSEQ_MESSAGE_SIZE]);
void cal_close(cal_input_t *in);

/* Radiance (Eq. 3 after shading correction) of camera k at `frame` into
 * plane [height][width]. */
pseq_result_t cal_radiance(cal_input_t *in, size_t k, int64_t frame, float *plane,
                           char message[PSEQ_MESSAGE_SIZE]);

/* Write `out_path` (or replace in->path when NULL): every record of the
 * input, except that the calibration record of each camera in `updated`
 * (matched by camera and valid_from_frame) is replaced, then a provenance
 * record saying `what` was estimated. */
pseq_result_t cal_write(cal_input_t *in, const char *out_path, const pseq_calibration_t *updated, size_t count,
                        const pseq_calibrate_options_t *o, const char *what,
                        char message[PSEQ_MESSAGE_SIZE]);

#endif /* PSEQ_CALIBRATE_COMMON_H */
