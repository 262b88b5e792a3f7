/* rig.h — the whole real-time light probe rig (paper §3, Fig. 2): the
 * sensor configuration shared by its three cameras, each camera's band,
 * sensitivity, rotation about the sphere centre and sphere position in the
 * image, and the mirror sphere. Read from a rig file (JSON, spec/rig.md) by
 * `pseq plan` and `pseq capture simulate`; the paper's rig is the default. */
#ifndef PSEQ_RIG_H
#define PSEQ_RIG_H

#include "pseq_records.h"
#include "sensor_model.h"

#define PSEQ_RIG_MAX_CAMERAS 4

typedef struct pseq_rig_camera {
    char name[32];
    uint32_t band;            /* PSEQ_BAND_* */
    double sensitivity;       /* DN per radiance unit per second at gain 1 */
    double rotation[4];       /* unit quaternion (w,x,y,z): camera frame → rig (= reference) frame,
                                 a rotation about the sphere centre */
    double center_offset_px[2]; /* sphere centre in the image − image centre, at the sensor's width */
} pseq_rig_camera_t;

typedef struct pseq_rig {
    char name[64];
    pseq_sensor_config_t sensor;  /* the rig's cameras */
    pseq_sensor_config_t compare; /* Fig. 5's comparison set */
    uint32_t camera_count;
    pseq_rig_camera_t cameras[PSEQ_RIG_MAX_CAMERAS];
    uint32_t reference_camera;    /* index into cameras: the channel others align to */
    double sphere_radius_m;       /* 2.5 cm: "a mirror sphere of 5 cm diameter" (§5.2) */
    uint32_t viewing;             /* PSEQ_VIEW_* */
    double distance_m;            /* perspective: camera centre to sphere centre */
    double sphere_fill;           /* sphere outline radius / (min(W, H)/2) */
    double rim_exclude;           /* calibration's unreliable rim fraction */
} pseq_rig_t;

/* The paper's rig: the paper's sensor, DSLR-like comparison, R/G/B cameras
 * with red and blue rotated ±5° about the rig's y axis (Fig. 2), a 2.5 cm
 * sphere seen orthographically, filling 92% of the image height. */
void pseq_rig_paper(pseq_rig_t *rig);

/* Read a rig file: starts from pseq_rig_paper and overrides what the file
 * gives (spec/rig.md). Errors: PSEQ_ERR_IO, PSEQ_ERR_CORRUPT (JSON, unknown
 * key, bad value, an invalid configuration), with `message` (512) naming
 * the file and key. */
pseq_result_t pseq_rig_load(const char *path, pseq_rig_t *rig, char message[512]);
pseq_result_t pseq_rig_parse(const char *json_text, const char *name, pseq_rig_t *rig, char message[512]);

/* Check the whole rig (sensor, comparison set, cameras, sphere). */
pseq_result_t pseq_rig_validate(const pseq_rig_t *rig, char message[512]);

/* Change the sensor's image size, scaling the cameras' centre offsets. */
void pseq_rig_set_size(pseq_rig_t *rig, uint32_t width, uint32_t height);

/* The sphere view of camera `i` (calibration's): centre and radius in
 * pixels, physical radius, viewing model, distance, rim exclusion. */
void pseq_rig_sphere_view(const pseq_rig_t *rig, uint32_t i, pseq_sphere_view_t *view);

#endif /* PSEQ_RIG_H */
