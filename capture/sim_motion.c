/* sim_motion.c — the simulated rig's path, pose and tracking (see
 * sim_motion.h; spec/simulator.md §3). */
#include "sim_motion.h"

#include <math.h>
#include <string.h>

#include "libformat/util/vecmath.h"
#include "libformat/util/rng.h"

#define TAG_TRACKING 0x545241434bull /* "TRACK" */
#define TAG_WOBBLE 0x574f42424c45ull  /* "WOBBLE" */

void sim_motion_init(sim_motion_t *m, const double start[3], const double end[3], double t0_s, double duration_s,
                     double speed_variation, double roll_deg)
{
    memset(m, 0, sizeof *m);
    for (int k = 0; k < 3; k++) {
        m->start[k] = start[k];
        m->direction[k] = end[k] - start[k];
    }
    m->length_m = pseq_normalize3(m->direction);
    if (m->length_m == 0) { /* standing still: look along world +z */
        m->direction[2] = 1;
    }
    m->t0_s = t0_s;
    m->duration_s = duration_s;
    m->speed_variation = speed_variation;
    m->speed_period_s = duration_s > 0 ? duration_s / 2 : 1;
    m->roll_rad = roll_deg * PSEQ_PI / 180;
    m->roll_period_s = duration_s > 0 ? duration_s : 1;

    /* Rig +z onto the path direction by the shortest rotation, then a turn
     * about the path bringing rig +y as close to world +y as it goes. */
    static const double z[3] = { 0, 0, 1 }, y[3] = { 0, 1, 0 };
    const double *u = m->direction;
    double axis[3], q1[4];
    pseq_cross3(z, u, axis);
    double s = pseq_normalize3(axis), c = pseq_dot3(z, u);
    if (s < 1e-12) {
        static const double x[3] = { 1, 0, 0 };
        pseq_quat_from_axis_angle(x, c > 0 ? 0 : PSEQ_PI, q1);
    } else {
        pseq_quat_from_axis_angle(axis, atan2(s, c), q1);
    }
    double up[3] = { y[0], y[1], y[2] };
    if (fabs(pseq_dot3(up, u)) > 0.999) { /* a vertical path: keep rig +y towards world −z */
        up[1] = 0;
        up[2] = -1;
    }
    double k = pseq_dot3(up, u), want[3], have[3], cr[3];
    for (int i = 0; i < 3; i++)
        want[i] = up[i] - k * u[i];
    pseq_normalize3(want);
    pseq_quat_rotate(q1, y, have);
    pseq_cross3(have, want, cr);
    double q2[4];
    pseq_quat_from_axis_angle(u, atan2(pseq_dot3(u, cr), pseq_dot3(have, want)), q2);
    pseq_quat_mul(q2, q1, m->base);
    pseq_quat_normalize(m->base);
}

void sim_motion_freeform(sim_motion_t *m, uint32_t frames, uint32_t passes, double spacing_m, int serpentine,
                         double wobble_m, double wobble_deg, uint64_t seed)
{
    if (passes < 1)
        passes = 1;
    m->passes = passes;
    m->frames_per_pass = frames / passes;
    m->frame_s = frames > 1 ? m->duration_s / (frames - 1) : 0;
    m->pass_spacing_m = spacing_m;
    m->serpentine = serpentine;
    static const double x[3] = { 1, 0, 0 };
    pseq_quat_rotate(m->base, x, m->lateral); /* rig +x at the start: horizontal, across the path */
    pseq_normalize3(m->lateral);
    /* each pass spans its own frames: the speed profile and roll repeat per pass */
    double pass_s = m->frames_per_pass > 1 ? (m->frames_per_pass - 1) * m->frame_s : 0;
    if (passes > 1) {
        m->duration_s = pass_s;
        m->speed_period_s = pass_s > 0 ? pass_s / 2 : 1;
        m->roll_period_s = pass_s > 0 ? pass_s : 1;
    }
    m->wobble_m = wobble_m;
    m->wobble_rad = wobble_deg * PSEQ_PI / 180;
    /* a hand's sway: periods of 0.4 to 2 s, phases at random */
    rng_t r = rng_stream(rng_key(seed, TAG_WOBBLE, 0, 0));
    for (int k = 0; k < 12; k++) {
        m->wobble_freq[k] = 2 * PSEQ_PI / (0.4 + 1.6 * rng_uniform(&r));
        m->wobble_phase[k] = 2 * PSEQ_PI * rng_uniform(&r);
    }
}

/* Component k (0..5) of the wobble at time t: two sines, unit RMS. */
static double wobble(const sim_motion_t *m, int k, double t)
{
    return sin(m->wobble_freq[2 * k] * t + m->wobble_phase[2 * k]) +
           sin(m->wobble_freq[2 * k + 1] * t + m->wobble_phase[2 * k + 1]);
}

/* Distance along the path at τ = t − t0 before normalisation: the integral
 * of v0·(1 + a·sin(2πτ/P)). */
static double travelled(const sim_motion_t *m, double tau)
{
    double p = m->speed_period_s, w = 2 * PSEQ_PI / p;
    return tau - m->speed_variation / w * (cos(w * tau) - 1);
}

void sim_motion_pose(const sim_motion_t *m, double t_s, double position[3], double orientation[4], double *along_m)
{
    double tau = t_s - m->t0_s, along = 0;
    uint32_t pass = 0;
    if (m->passes > 1 && m->frame_s > 0) {
        /* §3.1: pass j holds frames j·F/N … (j+1)·F/N − 1; it changes half a
         * frame after its last frame's mid time */
        double span = m->frames_per_pass * m->frame_s, j = floor((tau + 0.5 * m->frame_s) / span);
        pass = j < 0 ? 0 : j >= m->passes ? m->passes - 1 : (uint32_t)j;
        tau -= pass * span;
    }
    int back = m->serpentine && (pass & 1);
    if (m->duration_s > 0)
        along = m->length_m * travelled(m, tau) / travelled(m, m->duration_s);
    if (back)
        along = m->length_m - along;
    if (position)
        for (int k = 0; k < 3; k++)
            position[k] = m->start[k] + along * m->direction[k] + pass * m->pass_spacing_m * m->lateral[k] +
                          (m->wobble_m > 0 ? m->wobble_m * wobble(m, k, t_s) : 0);
    if (orientation) {
        double roll = m->roll_rad * sin(2 * PSEQ_PI * tau / m->roll_period_s), qr[4], q[4];
        pseq_quat_from_axis_angle(m->direction, roll, qr);
        pseq_quat_mul(qr, m->base, q);
        if (back) { /* facing the way back: a half turn about world up */
            static const double up[3] = { 0, 1, 0 };
            double turn[4];
            pseq_quat_from_axis_angle(up, PSEQ_PI, turn);
            pseq_quat_mul(turn, q, q);
        }
        if (m->wobble_rad > 0) {
            double axis[3] = { wobble(m, 3, t_s), wobble(m, 4, t_s), wobble(m, 5, t_s) }, qw[4];
            double angle = m->wobble_rad * pseq_normalize3(axis) / sqrt(3.0); /* RMS wobble_rad */
            if (angle > 0) {
                pseq_quat_from_axis_angle(axis, angle, qw);
                pseq_quat_mul(qw, q, q);
            }
        }
        memcpy(orientation, q, sizeof q);
        pseq_quat_normalize(orientation);
    }
    if (along_m)
        *along_m = along;
}

void sim_motion_track(const sim_motion_t *m, double t_s, double jitter_m, double jitter_deg, uint64_t seed,
                      uint64_t index, pseq_tracking_sample_t *s)
{
    sim_motion_pose(m, t_s, s->position, s->orientation, NULL);
    s->time_us = (int64_t)llround(t_s * 1e6);
    s->quality = 1.0 / (1.0 + jitter_m / 1e-3 + jitter_deg / 0.1);
    if (jitter_m <= 0 && jitter_deg <= 0)
        return;
    rng_t r = rng_stream(rng_key(seed, TAG_TRACKING, index, 0));
    for (int k = 0; k < 3; k++)
        s->position[k] += jitter_m * rng_normal(&r);
    double axis[3], q[4];
    for (int k = 0; k < 3; k++) /* one statement per draw: initializer order is unspecified in C */
        axis[k] = rng_normal(&r);
    if (pseq_normalize3(axis) > 0) {
        pseq_quat_from_axis_angle(axis, jitter_deg * PSEQ_PI / 180 * rng_normal(&r), q);
        pseq_quat_mul(q, s->orientation, s->orientation);
        pseq_quat_normalize(s->orientation);
    }
}
