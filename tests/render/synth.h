/* synth.h — a synthetic light field for render tests and benchmarks, and a
 * probe volume captured from it by brute-force ray tracing of a mirror
 * sphere (independent of libformat's sphere-view formulas).
 *
 * The field: the inside of a square tube |x| < h, |y| < h, infinite along z,
 * whose four walls are textured with smooth patterns that vary along z.
 * Radiance is constant along rays (a true light field), so the radiance
 * arriving at P from d is the wall texture where the ray P + t·d, t > 0,
 * leaves the tube. */
#ifndef PSEQ_TESTS_SYNTH_H
#define PSEQ_TESTS_SYNTH_H

#include <stdint.h>

#include "pseq.h"
#include "pseq_records.h"

typedef struct synth_field {
    double half;       /* tube half width, metres */
    double period_z;   /* pattern period along z */
    double contrast;   /* 0..1 */
    double spot[3];    /* optional bright spot on a wall (a "projector" lens): centre, */
    double spot_radius;/* radius (0: none), */
    float spot_rgb[3]; /* and radiance */
    /* optional bars in front of the spot (a projector's grating): the plane
     * (Y − spot)·bars_normal = bars_distance, bars along bars_along (unit,
     * in the plane), period bars_period (0: none), half open. A ray to the
     * spot crossing a bar sees the bar (radiance bars_rgb); the walls beyond
     * the plane are lit by the spot's centre through the gaps, their
     * radiance times 1 + bars_gain. */
    double bars_normal[3], bars_along[3], bars_distance, bars_period, bars_gain;
    float bars_rgb;
} synth_field_t;

/* A default field: half 0.5 m, period 0.25 m, contrast 0.6, no spot. */
void synth_field_default(synth_field_t *f);

/* Radiance arriving at P from direction d (need not be unit). */
void synth_radiance(const synth_field_t *f, const double P[3], const double d[3], float rgb[3]);

typedef struct synth_capture {
    uint32_t count;          /* probes */
    double z_first, z_last;  /* along the axis */
    double origin[3], axis[3];
    uint32_t mapping, width, height, pixel_type;
    double radius_m;         /* mirror sphere */
    uint32_t viewing;        /* PSEQ_VIEW_* */
    double distance_m;       /* perspective */
    double orientation[4];   /* rig → world for every probe */
} synth_capture_t;

/* 64 probes over z in [-0.4, 0.4] on the z axis, latlong 128×64 float,
 * R = 2.5 cm orthographic, camera on the +z side (identity orientation). */
void synth_capture_default(synth_capture_t *c);

/* The reflection point s (rig frame, sphere centre at the origin) whose
 * mirror reflection of the camera's ray leaves in rig direction d, found by
 * bisection on the sphere; r receives the exact reflected direction. */
void synth_mirror_point(const synth_capture_t *c, const double d[3], double s[3], double r[3]);

/* Position of probe k along the axis, and its sphere centre. */
double synth_probe_z(const synth_capture_t *c, uint32_t k);
void synth_probe_center(const synth_capture_t *c, uint32_t k, double C[3]);

/* Capture the field: pixels [count][height][width][3] floats, each texel the
 * radiance the sphere of probe k reflects into that texel's direction. */
pseq_result_t synth_capture_pixels(const synth_field_t *f, const synth_capture_t *c, float *pixels);

/* Write float pixels [count][height][width][3] as the probe volume of a new
 * container at `path` (overwritten), encoded as c->pixel_type. */
pseq_result_t synth_write_pixels(const char *path, const synth_capture_t *c, const float *pixels);

/* Capture the field into a container at `path` (overwritten) holding one
 * probe volume: each texel of each slice is the radiance reflected by the
 * sphere into that direction. Returns PSEQ_OK or a libpseq code. */
pseq_result_t synth_write_volume(const char *path, const synth_field_t *f, const synth_capture_t *c);

/* `passes` parallel passes of c->count probes each, pass j displaced by
 * j·spacing_m along world x and by j/passes of a step along the axis (so
 * that every z differs), each probe captured where it is; written ordered
 * by z as a 1D volume (probe_set 0: what pseq assemble makes of such a
 * path) or as a probe set (1, spec/format.md §6.12). */
pseq_result_t synth_write_passes(const char *path, const synth_field_t *f, const synth_capture_t *c, uint32_t passes,
                                 double spacing_m, int probe_set);
/* The field and capture of the compact-source tests: the default field
 * with a bright sphere (radius 8 mm, radiance 20000) at (0.2, 0.3, 0.15),
 * 48 probes of 256×128. */
void synth_spot_default(synth_field_t *f, synth_capture_t *c);

/* Uniform [0,1) from a 64-bit state (xorshift*). */
double synth_uniform(uint64_t *state);

#endif /* PSEQ_TESTS_SYNTH_H */
