/* synth.h — synthetic captures for assembly's tests: an analytic world (so
 * the true radiance is known in every direction), seen through the mirror
 * sphere by three rotated cameras, turned into raw frames by an exact inverse
 * of the sensor model that assembly undoes (black level, per-exposure dark
 * offsets, flat field, 8-bit quantization, saturation, highest unsaturated
 * readout). Independent of the capture simulator, so assembly can be tested
 * before and beside it. */
#ifndef SYNTH_H
#define SYNTH_H

#include <stdint.h>

#include "pseq_records.h"

#define SYNTH_EXPOSURES 8

typedef struct synth_options {
    uint32_t size;         /* camera width = height (pixels) */
    uint32_t frames;
    double radius_px;      /* sphere outline radius in the image */
    double center_dx, center_dy; /* sphere centre offset from the image centre (pixels) */
    int perspective;
    double distance_m;     /* perspective camera distance */
    double rim_exclude;
    double align_deg;      /* red turned +align, blue −align about the rig's y axis */
    int dark, flat;        /* fixed-pattern noise in the calibration and the frames */
    int stacks;            /* also write full exposure stacks */
    double speed_m_s;      /* along world +x */
    double yaw_deg_s;      /* rig turning about world +y */
    int backtrack;         /* the second half of the path runs back */
    int still_frames;      /* the first frames stand still */
    double lateral_m;      /* sideways wiggle amplitude (poor 1D path) */
    double frame_us;       /* frame period */
    int no_tracking;       /* leave out tracking (bad input tests) */
    int no_calibration_for; /* camera id (1..3) whose calibration is left out; 0: none */
    int skip_raw_camera;   /* camera id whose raw frame of frame 1 is left out; 0: none */
    int mono;              /* one monochrome camera instead of three */
    int spot;              /* a small bright spot at a known direction (alignment tests) */
    double dyn_range_log10;/* radiance spans 10^this (default 8) */
    double base_log10;     /* ... from 10^this (default 0) */
    double sensitivity;    /* DN per radiance unit and second at gain 1 (default 1) */
    int wrong_alignment;   /* calibration claims the cameras are not rotated */
    int calibration_grow;  /* calibration records this many pixels wider and taller than the frames */
    int tracking_frames;   /* tracking covers only the first this many frames (0: all) */
    int repeat_pixels;     /* every frame repeats frame 0's pixels (fast; benchmarks) */
    int codec;             /* of raw frames: PSEQ_CODEC_ZSTD (default 0 = zstd) or 1 + PSEQ_CODEC_NONE */
} synth_options_t;

void synth_defaults(synth_options_t *o);

/* True radiance of channel c (0 R, 1 G, 2 B) arriving from world direction
 * `dir` (unit). Smooth, positive, from 10^base to 10^(base + dyn_range). */
double synth_radiance(const synth_options_t *o, int c, const double dir[3]);

/* The spot's world direction (unit). */
void synth_spot_direction(double dir[3]);

/* The exposure table: k_j (radiance per DN) of readout j. */
void synth_exposures(const synth_options_t *o, pseq_exposure_t e[SYNTH_EXPOSURES]);

/* Calibration of camera `id` (1 R, 2 G, 3 B) as the file holds it. */
void synth_sphere_view(const synth_options_t *o, pseq_sphere_view_t *v);
void synth_alignment(const synth_options_t *o, int c, double q[4]);

/* The rig's pose at time t (µs). */
void synth_pose(const synth_options_t *o, double t_us, double position[3], double orientation[4]);

/* Write a container. Returns 0 or a pseq code. */
pseq_result_t synth_write(const char *path, const synth_options_t *o);

/* Eq. 3 quantization bound of a raw pixel: half a DN in radiance, k_e/(2·flat). */
double synth_pixel_bound(const synth_options_t *o, int c, uint32_t x, uint32_t y, unsigned exponent);

/* Dark offset and flat gain of camera channel c at pixel i (as written). */
float synth_dark(int c, uint32_t j, size_t i);
float synth_flat(int c, size_t i);

#endif /* SYNTH_H */
