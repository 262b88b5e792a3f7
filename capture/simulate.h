/* simulate.h — the capture simulator: what the real-time light probe rig
 * (rig.h) records while it moves along a path through a synthetic scene
 * (scene.h). Frame by frame it produces each camera's raw frame (mantissa
 * and exponent planes after the on-sensor and host selections), optionally
 * the full exposure stacks, the noise-free truth, and the tracker's samples;
 * sim_container.c and the raw-stream writer turn that into files.
 * Model and outputs: spec/simulator.md.
 *
 * Deterministic: every random draw is a function of (seed, what, where),
 * so the output does not depend on the number of threads.
 */
#ifndef PSEQ_SIMULATE_H
#define PSEQ_SIMULATE_H

#include <stdint.h>

#include "pseq_records.h"
#include "rig.h"
#include "scene.h"
#include "sensor_model.h"
#include "sim_motion.h"

typedef struct pseq_sim_options {
    uint32_t frames;           /* number of frames; 0: from the path length and speed_m_s */
    double length_m;           /* path length; 0: the scene's path */
    double speed_m_s;          /* with frames == 0 */
    double fps;                /* frame rate; 0: the sensor's maximum (rolling schedule) */
    uint32_t supersample;      /* s: s×s rays per pixel and truth texel (>= 1) */
    int noise;                 /* shot, read and fixed-pattern noise (0: ideal sensor, no FPN) */
    uint64_t seed;
    uint32_t threads;          /* 0: one per usable CPU (pseq_cpu_count) */
    int rolling_shutter;       /* rows exposed one time slot apart (0: all rows at the frame's mid time) */
    double jitter_m, jitter_deg;  /* tracker noise */
    double speed_variation;    /* 0 <= a < 1 */
    double roll_deg;           /* roll amplitude about the path */
    uint32_t passes;           /* free-form paths (spec/simulator.md §3.1): parallel passes over the
                                  path (0 or 1: one), each frames/passes frames */
    double pass_spacing_m;     /* between passes, across the path (horizontal) */
    int serpentine;            /* passes alternate direction */
    double wobble_m, wobble_deg; /* handheld sway of the true pose (rms per axis; rms angle) */
    double tracking_rate_hz;   /* 0: one sample per frame at its mid time */
    int stacks;                /* also keep every readout (exposure stacks) */
    int truth_latlong;         /* RGB latlong truth per frame, world frame */
    int truth_sensor;          /* per-camera truth in the camera's image */
    uint32_t truth_width, truth_height; /* latlong size; 0: sensor width × width/2 */
    /* Asked by pseq_sim_create with the estimate for the whole run (its
     * planes, the threads' buffers, and the container at `output` with every
     * frame uncompressed) before any plane is allocated; refusing makes it
     * return PSEQ_ERR_LIMIT with the line. May be NULL. */
    pseq_preflight_fn preflight;
    void *preflight_user;
    const char *output;        /* for the estimate; NULL: no container (a stream) */
} pseq_sim_options_t;

/* Defaults: 60 frames along the scene's path, supersample 2, noise on,
 * seed 1, rolling shutter on, latlong truth on, one tracking sample per
 * frame, all threads. */
void pseq_sim_options_default(pseq_sim_options_t *o);

typedef struct pseq_sim pseq_sim_t;

/* Everything of one camera that holds for the whole sequence. */
typedef struct pseq_sim_camera {
    pseq_camera_t camera;           /* the camera record */
    pseq_calibration_t calibration; /* true calibration; planes owned by the simulator */
} pseq_sim_camera_t;

/* One frame's output; buffers owned by the simulator, valid until the next
 * pseq_sim_frame or pseq_sim_free. */
typedef struct pseq_sim_frame {
    int64_t frame;
    pseq_raw_frame_t raw[PSEQ_RIG_MAX_CAMERAS];
    pseq_exposure_stack_t stack[PSEQ_RIG_MAX_CAMERAS]; /* when options.stacks */
    pseq_probe_t truth_sensor[PSEQ_RIG_MAX_CAMERAS];   /* when options.truth_sensor */
    pseq_probe_t truth_latlong;                        /* when options.truth_latlong */
    size_t tracking_count;
    const pseq_tracking_sample_t *tracking;            /* the tracker's samples in this frame's span */
    double position[3], orientation[4], along_m;       /* true pose at the frame's mid time */
} pseq_sim_frame_t;

/* Prepare a simulation (fixed pattern, timing, motion). The rig's sensor
 * must have at most 8 bits (8-bit mantissas). Errors: invalid options or
 * rig (PSEQ_ERR_INVALID_ARGUMENT, `message` says which), out of memory. */
pseq_result_t pseq_sim_create(const pseq_rig_t *rig, const pseq_scene_t *scene, const pseq_sim_options_t *options,
                              pseq_sim_t **sim, char message[512]);
void pseq_sim_free(pseq_sim_t **sim);

uint32_t pseq_sim_frame_count(const pseq_sim_t *sim);
uint32_t pseq_sim_camera_count(const pseq_sim_t *sim);
const pseq_sim_camera_t *pseq_sim_camera(const pseq_sim_t *sim, uint32_t i);
/* Frame time and row time slot actually used, seconds. */
double pseq_sim_frame_time(const pseq_sim_t *sim);
const pseq_sensor_timing_t *pseq_sim_timing(const pseq_sim_t *sim);
const sim_motion_t *pseq_sim_motion(const pseq_sim_t *sim);
const pseq_sim_options_t *pseq_sim_options(const pseq_sim_t *sim);
const pseq_rig_t *pseq_sim_rig(const pseq_sim_t *sim);
const pseq_scene_t *pseq_sim_scene(const pseq_sim_t *sim);
/* Size of the latlong truth (0 × 0 when not made). */
void pseq_sim_truth_size(const pseq_sim_t *sim, uint32_t *width, uint32_t *height);

/* Simulate frame f (< frame count) on the configured threads. */
pseq_result_t pseq_sim_frame(pseq_sim_t *sim, uint32_t f, pseq_sim_frame_t **out);

#endif /* PSEQ_SIMULATE_H */
