/* sim_motion.c — the simulated rig's path, pose and tracking (see
 * sim_motion.h; spec/simulator.md §3). */
#include "sim_motion.h"

#include <math.h>
#include <string.h>

#include "libformat/util/vecmath.h"
#include "libformat/util/rng.h"

#define TAG_TRACKING 0x545241434bull /* "TRACK" */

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
    if (m->duration_s > 0)
        along = m->length_m * travelled(m, tau) / travelled(m, m->duration_s);
    if (position)
        for (int k = 0; k < 3; k++)
            position[k] = m->start[k] + along * m->direction[k];
    if (orientation) {
        double roll = m->roll_rad * sin(2 * PSEQ_PI * tau / m->roll_period_s), qr[4];
        pseq_quat_from_axis_angle(m->direction, roll, qr);
        pseq_quat_mul(qr, m->base, orientation);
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
