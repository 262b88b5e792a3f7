/* sim_motion.h — how the simulated rig moves: along a straight path with
 * its optical axis (rig +z) along the direction of travel (paper §5.3),
 * optionally with a varying speed and a roll about the path, and what an
 * imperfect tracker reports of it (jitter). spec/simulator.md §3. */
#ifndef PSEQ_SIM_MOTION_H
#define PSEQ_SIM_MOTION_H

#include <stdint.h>

#include "pseq_records.h"

typedef struct sim_motion {
    double start[3];        /* sphere centre at t0 */
    double direction[3];    /* unit, along the path */
    double length_m;        /* covered between t0 and t0 + duration */
    double t0_s, duration_s;
    double base[4];         /* rig → world without roll: rig +z along the path, rig +y towards world up */
    double speed_variation; /* a: speed ∝ 1 + a·sin(2πτ/period), 0 <= a < 1 */
    double speed_period_s;
    double roll_rad;        /* roll(τ) = roll_rad · sin(2πτ/roll_period) */
    double roll_period_s;
    /* Free-form paths (spec/simulator.md §3.1): the line is covered `passes`
     * times, pass j displaced by j·pass_spacing_m along `lateral` (rig +x at
     * the start, horizontal), each pass taking frames_per_pass frames of
     * frame_s; serpentine passes alternate direction. Handheld wobble: a
     * smooth seeded displacement (wobble_m per axis) and rotation (wobble_rad)
     * added to the pose. */
    uint32_t passes, frames_per_pass;
    double frame_s, pass_spacing_m, lateral[3];
    int serpentine;
    double wobble_m, wobble_rad;
    double wobble_phase[12], wobble_freq[12]; /* per component: 2 sines (rad, rad/s) */
} sim_motion_t;

/* Set up a motion from `start` to `end` over [t0, t0 + duration]. */
void sim_motion_init(sim_motion_t *m, const double start[3], const double end[3], double t0_s, double duration_s,
                     double speed_variation, double roll_deg);

/* Make `m` (set up by sim_motion_init over `frames` frames) a free-form
 * path: `passes` (>= 1, dividing frames) parallel passes `spacing_m` apart,
 * serpentine or all in one direction, and handheld wobble of `wobble_m`
 * (per axis) and `wobble_deg`, drawn from `seed`. The length and duration
 * are each pass's. */
void sim_motion_freeform(sim_motion_t *m, uint32_t frames, uint32_t passes, double spacing_m, int serpentine,
                         double wobble_m, double wobble_deg, uint64_t seed);

/* The true pose at time t (seconds): sphere centre, rig → world quaternion,
 * and distance travelled along the path (any of them may be NULL). */
void sim_motion_pose(const sim_motion_t *m, double t_s, double position[3], double orientation[4], double *along_m);

/* A tracker's measurement of the pose at t: the truth plus Gaussian jitter
 * of `jitter_m` per axis and a rotation of `jitter_deg` rms about a random
 * axis, drawn from (seed, sample index). quality = 1/(1 + jitter_m/1 mm +
 * jitter_deg/0.1°). */
void sim_motion_track(const sim_motion_t *m, double t_s, double jitter_m, double jitter_deg, uint64_t seed,
                      uint64_t index, pseq_tracking_sample_t *sample);

#endif /* PSEQ_SIM_MOTION_H */
