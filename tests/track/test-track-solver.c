/* test-track-solver.c — the bundle adjustment of pseq track
 * (capture/track_solver.cc) against a problem whose answer the test knows:
 * poses and landmark points chosen here, in the solver's own gauge (frame 0
 * at the origin, unturned; the chord from the first to the last frame one
 * unit long), and the bearings they give computed here by the model of
 * spec/tracking.md §4.1, with noise. The solver must find the poses back to
 * within what the noise allows, drop sightings made wrong on purpose, and
 * refuse problems it cannot solve; the bridge across a jump
 * (capture/track_bridge.c) must match a raster's lamps to their true ids. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include <cmocka.h>

#include "capture/track_bridge.h"
#include "capture/track_solver.h"

#define FRAMES 24
#define NEAR 6
#define FAR 2
#define LANDMARKS (NEAR + FAR)
#define SIGMA 1e-3

static uint64_t state = 88172645463325252ull;
static double uniform(void) /* xorshift64: noise independent of the code under test */
{
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    return (double)(state >> 11) / 9007199254740992.0;
}
static double gauss(void)
{
    double u = uniform(), v = uniform();
    return sqrt(-2 * log(u > 1e-300 ? u : 1e-300)) * cos(2 * M_PI * v);
}

/* Rotation about axis (unit) by angle as (w, x, y, z), and v rotated by q⁻¹. */
static void quat(const double axis[3], double angle, double q[4])
{
    q[0] = cos(angle / 2);
    for (int k = 0; k < 3; k++)
        q[k + 1] = sin(angle / 2) * axis[k];
}
static void matrix(const double q[4], double m[3][3])
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    double r[3][3] = { { 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y) },
                       { 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x) },
                       { 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y) } };
    memcpy(m, r, sizeof r);
}

typedef struct truth {
    double p[FRAMES][3], q[FRAMES][4], X[LANDMARKS][4];
    double time_s[FRAMES];
    pseq_tracker_obs_t obs[FRAMES * LANDMARKS];
    size_t n_obs;
} truth_t;

/* The sighting of landmark X from a rig at pos (chords) turned by q:
 * v = Rᵀ(X_xyz − w·pos) − w·o, o a point on a 2.5 cm sphere (in chords of
 * 0.7 m), normalised, plus noise of SIGMA per axis across it. */
static void bearing(const double pos[3], const double q[4], const double X[4], pseq_tracker_obs_t *o)
{
    double R[3][3], w[3], v[3];
    matrix(q, R);
    for (int k = 0; k < 3; k++)
        w[k] = X[k] - X[3] * pos[k];
    for (int k = 0; k < 3; k++)
        v[k] = R[0][k] * w[0] + R[1][k] * w[1] + R[2][k] * w[2];
    double n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; k++)
        o->origin[k] = 0.025 * v[k] / n; /* the metres the solver gets; the model divides by chord_m */
    for (int k = 0; k < 3; k++)
        v[k] -= X[3] * o->origin[k] / 0.7;
    n = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; k++)
        o->direction[k] = v[k] / n + SIGMA * gauss();
    n = sqrt(o->direction[0] * o->direction[0] + o->direction[1] * o->direction[1] +
             o->direction[2] * o->direction[2]);
    for (int k = 0; k < 3; k++)
        o->direction[k] /= n;
}

/* A gently curving path with a roll and a yaw that vary; lamps around it
 * one to two chords away; two lights at infinity. */
/* With `rolling`, sighting k of a frame is made at a time between the frame
 * and a neighbour (a fraction up to ±0.45 of the step), from the pose
 * interpolated there: what the rolling shutter does. */
static void make_at(truth_t *t, int rolling)
{
    memset(t, 0, sizeof *t);
    double raw[FRAMES][3];
    for (int i = 0; i < FRAMES; i++) {
        double s = (double)i / (FRAMES - 1);
        raw[i][0] = 0.08 * sin(M_PI * s);
        raw[i][1] = 0.03 * sin(2 * M_PI * s);
        raw[i][2] = s + 0.05 * sin(2 * M_PI * s); /* the speed varies */
        t->time_s[i] = 0.04 * i;
    }
    double c = sqrt(raw[FRAMES - 1][0] * raw[FRAMES - 1][0] + raw[FRAMES - 1][1] * raw[FRAMES - 1][1] +
                    raw[FRAMES - 1][2] * raw[FRAMES - 1][2]);
    for (int i = 0; i < FRAMES; i++) {
        for (int k = 0; k < 3; k++)
            t->p[i][k] = raw[i][k] / c;
        double s = (double)i / (FRAMES - 1), roll[4], yaw[4];
        quat((double[3]){ 0, 0, 1 }, 0.1 * sin(2 * M_PI * s), roll);
        quat((double[3]){ 0, 1, 0 }, 0.05 * sin(M_PI * s), yaw);
        /* q = yaw · roll, identity at frame 0 */
        t->q[i][0] = yaw[0] * roll[0] - yaw[1] * roll[1] - yaw[2] * roll[2] - yaw[3] * roll[3];
        t->q[i][1] = yaw[0] * roll[1] + yaw[1] * roll[0] + yaw[2] * roll[3] - yaw[3] * roll[2];
        t->q[i][2] = yaw[0] * roll[2] - yaw[1] * roll[3] + yaw[2] * roll[0] + yaw[3] * roll[1];
        t->q[i][3] = yaw[0] * roll[3] + yaw[1] * roll[2] - yaw[2] * roll[1] + yaw[3] * roll[0];
    }
    static const double lamps[NEAR][3] = { { -1.0, 0.8, 0.3 }, { 1.1, 0.9, -0.2 }, { 0.2, 1.6, 0.9 },
                                           { -0.4, 0.5, 2.0 }, { 0.9, -0.3, 1.4 }, { -1.3, 1.2, 1.1 } };
    for (int l = 0; l < NEAR; l++) {
        double n = sqrt(lamps[l][0] * lamps[l][0] + lamps[l][1] * lamps[l][1] + lamps[l][2] * lamps[l][2] + 1);
        for (int k = 0; k < 3; k++)
            t->X[l][k] = lamps[l][k] / n;
        t->X[l][3] = 1 / n;
    }
    static const double far[FAR][3] = { { -0.6, 0.8, 0 }, { 0.48, 0.6, 0.64 } };
    for (int l = 0; l < FAR; l++)
        memcpy(t->X[NEAR + l], far[l], sizeof far[l]);
    /* Bearings (bearing()), from the pose at the sighting's time. */
    for (int i = 0; i < FRAMES; i++) {
        for (int l = 0; l < LANDMARKS; l++) {
            if (l == 2 && i % 3 == 1)
                continue; /* seen in two frames of three, like a lamp behind a grating */
            pseq_tracker_obs_t *o = &t->obs[t->n_obs++];
            o->frame = (uint32_t)i;
            o->landmark = (uint32_t)l;
            o->sigma_rad = SIGMA;
            double a = rolling ? 0.45 * sin(1.7 * l + i) : 0, q[4], pos[3];
            int j = a > 0 ? i + 1 : i - 1;
            if (j < 0 || j >= FRAMES)
                a = 0, j = i;
            double fa = fabs(a), sgn = t->q[i][0] * t->q[j][0] + t->q[i][1] * t->q[j][1] + t->q[i][2] * t->q[j][2] +
                                                t->q[i][3] * t->q[j][3] < 0 ? -1 : 1, qn = 0;
            for (int k = 0; k < 4; k++)
                q[k] = (1 - fa) * t->q[i][k] + fa * sgn * t->q[j][k], qn += q[k] * q[k];
            for (int k = 0; k < 4; k++)
                q[k] /= sqrt(qn);
            for (int k = 0; k < 3; k++)
                pos[k] = (1 - fa) * t->p[i][k] + fa * t->p[j][k];
            o->dt_s = a * (t->time_s[1] - t->time_s[0]);
            bearing(pos, q, t->X[l], o);
        }
    }
}

static void make(truth_t *t)
{
    make_at(t, 0);
}

static double solve_worst(truth_t *t, double *worst_deg, pseq_tracker_frame_t *est, pseq_tracker_report_t *rep);

static void solve_and_check(truth_t *t, double max_pos, double max_deg, size_t min_outliers)
{
    pseq_tracker_problem_t pb = { .frame_count = FRAMES, .landmark_count = LANDMARKS, .obs_count = t->n_obs,
                                  .obs = t->obs, .time_s = t->time_s, .travel_rig0 = { 0, 0, 1 }, .chord_m = 0.7 };
    pseq_tracker_frame_t est[FRAMES];
    double lms[LANDMARKS][4];
    pseq_tracker_report_t rep;
    char msg[PSEQ_MESSAGE_SIZE] = "";
    assert_int_equal(pseq_tracker_solve(&pb, est, lms, &rep, msg), PSEQ_OK);
    double worst_p = 0, worst_a = 0;
    for (int i = 0; i < FRAMES; i++) {
        double d2 = 0;
        for (int k = 0; k < 3; k++)
            d2 += (est[i].position[k] - t->p[i][k]) * (est[i].position[k] - t->p[i][k]);
        double dot = fabs(est[i].orientation[0] * t->q[i][0] + est[i].orientation[1] * t->q[i][1] +
                          est[i].orientation[2] * t->q[i][2] + est[i].orientation[3] * t->q[i][3]);
        worst_p = fmax(worst_p, sqrt(d2));
        worst_a = fmax(worst_a, 2 * acos(dot > 1 ? 1 : dot) * 180 / M_PI);
    }
    print_message("worst position error %.5f chords, orientation %.4f°, rms %.2e rad, %zu outliers\n", worst_p,
                  worst_a, rep.final_rms_rad, rep.outliers);
    assert_true(worst_p < max_pos);
    assert_true(worst_a < max_deg);
    assert_true(rep.outliers >= min_outliers);
    assert_true(rep.covariance_ok);
    /* The reported uncertainty is of the size of the errors seen: within a
     * factor of ten of the worst frame's. */
    double sig = sqrt(est[FRAMES / 2].position_cov[0] + est[FRAMES / 2].position_cov[3] +
                      est[FRAMES / 2].position_cov[5]);
    assert_true(sig > worst_p / 30 && sig < worst_p * 10);
}

/* Noise of 1 mrad: the poses come back to a few thousandths of the chord and
 * a tenth of a degree. */
static void test_recovers_poses(void **st)
{
    (void)st;
    static truth_t t;
    make(&t);
    solve_and_check(&t, 0.01, 0.25, 0);
}

/* Sightings made between frames (the rolling shutter) and said so: found
 * back as well as sightings at the frames' times. The same sightings taken
 * as made at the frames' times are worse by far: the interpolation is what
 * does it. */
static void test_rolling_shutter(void **st)
{
    (void)st;
    static truth_t t;
    make_at(&t, 1);
    solve_and_check(&t, 0.015, 0.5, 0); /* each pose now rests partly on its neighbours' sightings */
    pseq_tracker_frame_t est[FRAMES];
    pseq_tracker_report_t rep;
    double with_deg, without_deg;
    double with = solve_worst(&t, &with_deg, est, &rep);
    for (size_t s = 0; s < t.n_obs; s++)
        t.obs[s].dt_s = 0;
    double without = solve_worst(&t, &without_deg, est, &rep);
    print_message("rolling: worst %.5f chords with the sightings' times, %.5f without\n", with, without);
    assert_true(without > 2 * with);
}

/* Three sightings turned by 5° (a wrong association): dropped, and the
 * answer is as good. */
static void test_drops_outliers(void **st)
{
    (void)st;
    static truth_t t;
    make(&t);
    for (size_t s = 5; s < 35; s += 10) {
        pseq_tracker_obs_t *o = &t.obs[s];
        double a = 5 * M_PI / 180, x = o->direction[0], z = o->direction[2];
        o->direction[0] = cos(a) * x + sin(a) * z;
        o->direction[2] = -sin(a) * x + cos(a) * z;
    }
    solve_and_check(&t, 0.01, 0.25, 3);
}

static double solve_worst(truth_t *t, double *worst_deg, pseq_tracker_frame_t *est, pseq_tracker_report_t *rep)
{
    pseq_tracker_problem_t pb = { .frame_count = FRAMES, .landmark_count = LANDMARKS, .obs_count = t->n_obs,
                                  .obs = t->obs, .time_s = t->time_s, .travel_rig0 = { 0, 0, 1 }, .chord_m = 0.7 };
    char msg[PSEQ_MESSAGE_SIZE] = "";
    assert_int_equal(pseq_tracker_solve(&pb, est, NULL, rep, msg), PSEQ_OK);
    double worst = 0;
    *worst_deg = 0;
    for (int i = 0; i < FRAMES; i++) {
        double d2 = 0;
        for (int k = 0; k < 3; k++)
            d2 += (est[i].position[k] - t->p[i][k]) * (est[i].position[k] - t->p[i][k]);
        double dot = fabs(est[i].orientation[0] * t->q[i][0] + est[i].orientation[1] * t->q[i][1] +
                          est[i].orientation[2] * t->q[i][2] + est[i].orientation[3] * t->q[i][3]);
        worst = fmax(worst, sqrt(d2));
        *worst_deg = fmax(*worst_deg, 2 * acos(dot > 1 ? 1 : dot) * 180 / M_PI);
    }
    return worst;
}

/* The reported covariance against the errors seen (spec/tracking.md §4.6),
 * in the gauge of two known points: over sessions that differ only in their
 * noise, the RMS position and orientation errors are within a factor of 1.4
 * of what the covariances say (sqrt of the mean trace), and so is the
 * sightings' σ the solver estimates. The truth's frame is the anchor's: its
 * chord is one unit along its own direction and frame 0 is level. */
static void test_covariance_matches_errors(void **st)
{
    (void)st;
    static truth_t t;
    double e2p = 0, e2a = 0, tp = 0, ta = 0, s_sum = 0;
    const int runs = 6;
    for (int run = 0; run < runs; run++) {
        state = 0x9e3779b97f4a7c15ull * (uint64_t)(run + 1);
        make(&t);
        pseq_tracker_problem_t pb = { .frame_count = FRAMES, .landmark_count = LANDMARKS, .obs_count = t.n_obs,
                                      .obs = t.obs, .time_s = t.time_s, .travel_rig0 = { 0, 0, 1 }, .chord_m = 0.7,
                                      .anchor = PSEQ_TRACKER_ANCHOR_POINTS, .anchor_up = { 0, 1, 0 } };
        memcpy(pb.anchor_dir, t.p[FRAMES - 1], sizeof pb.anchor_dir);
        pseq_tracker_frame_t est[FRAMES];
        pseq_tracker_report_t rep;
        char msg[PSEQ_MESSAGE_SIZE] = "";
        assert_int_equal(pseq_tracker_solve(&pb, est, NULL, &rep, msg), PSEQ_OK);
        assert_true(rep.covariance_ok);
        s_sum += rep.sigma_scale;
        for (int i = 0; i < FRAMES; i++) {
            for (int k = 0; k < 3; k++)
                e2p += (est[i].position[k] - t.p[i][k]) * (est[i].position[k] - t.p[i][k]);
            double dot = fabs(est[i].orientation[0] * t.q[i][0] + est[i].orientation[1] * t.q[i][1] +
                              est[i].orientation[2] * t.q[i][2] + est[i].orientation[3] * t.q[i][3]);
            double a = 2 * acos(dot > 1 ? 1 : dot);
            e2a += a * a;
            tp += est[i].position_cov[0] + est[i].position_cov[3] + est[i].position_cov[5];
            ta += est[i].rotation_cov[0] + est[i].rotation_cov[3] + est[i].rotation_cov[5];
        }
        /* the anchor's gauge: the first and last positions are the known ones */
        assert_true(fabs(est[FRAMES - 1].position[0] - t.p[FRAMES - 1][0]) < 1e-9);
        assert_true(est[0].position_cov[0] == 0 && est[FRAMES - 1].position_cov[3] == 0);
        assert_true(est[0].rotation_cov[0] > 0); /* frame 0's orientation is not known */
    }
    double rp = sqrt(e2p / tp), ra = sqrt(e2a / ta);
    print_message("real / reported: position %.3f, orientation %.3f; sightings' σ estimated %.3f × the true\n", rp, ra,
                  s_sum / runs);
    assert_true(rp > 1 / 1.4 && rp < 1.4);
    assert_true(ra > 1 / 1.4 && ra < 1.4);
    assert_true(fabs(s_sum / runs - 1) < 0.1);
}

/* Every sighting of t made again as a mirror sphere of `radius` metres
 * (the chord 0.7 m) makes it: the ray leaves the sphere at the point whose
 * normal bisects the ray and the view from the camera (orthographic, along
 * rig +z), found by iterating on the ray's direction; noise `noise` rad. */
static void mirror_bearings(truth_t *t, double radius, double noise)
{
    for (size_t s = 0; s < t->n_obs; s++) {
        pseq_tracker_obs_t *o = &t->obs[s];
        const double *X = t->X[o->landmark], *p = t->p[o->frame];
        double R[3][3], w[3], c[3], d[3] = { 0, 0, 1 };
        matrix(t->q[o->frame], R);
        for (int k = 0; k < 3; k++)
            w[k] = X[k] - X[3] * p[k];
        for (int k = 0; k < 3; k++)
            c[k] = R[0][k] * w[0] + R[1][k] * w[1] + R[2][k] * w[2];
        double cn = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        for (int k = 0; k < 3; k++)
            d[k] = c[k] / cn;
        for (int it = 0; it < 50; it++) {
            double nrm[3] = { d[0], d[1], d[2] - 1 }, nn = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
            for (int k = 0; k < 3; k++)
                o->origin[k] = radius * nrm[k] / nn;
            double v[3], n = 0;
            for (int k = 0; k < 3; k++)
                v[k] = c[k] - X[3] * o->origin[k] / 0.7, n += v[k] * v[k];
            for (int k = 0; k < 3; k++)
                d[k] = v[k] / sqrt(n);
        }
        double n = 0;
        for (int k = 0; k < 3; k++)
            o->direction[k] = d[k] + noise * gauss(), n += o->direction[k] * o->direction[k];
        for (int k = 0; k < 3; k++)
            o->direction[k] /= sqrt(n);
        o->sigma_rad = noise;
    }
}

/* The sphere's check of the scale (§5.1). The mirror's parallax (the
 * origins' spread, over the landmarks' distances) is what fixes it: on the
 * rig's 2.5 cm sphere with bearings good to 1 mrad (and no error of the
 * model) it fixes the scale to no better than a tenth (measured: 29 %), in
 * agreement with the fit; on a 0.3 m sphere with bearings
 * good to 10 µrad the fit finds the true scale, from a given scale 7 %
 * off, within 3 of the σ it reports. */
static void test_sphere_scale_check(void **st)
{
    (void)st;
    static truth_t t;
    state = 88172645463325252ull;
    make(&t);
    mirror_bearings(&t, 0.025, SIGMA);
    pseq_tracker_problem_t pb = { .frame_count = FRAMES, .landmark_count = LANDMARKS, .obs_count = t.n_obs,
                                  .obs = t.obs, .time_s = t.time_s, .travel_rig0 = { 0, 0, 1 }, .chord_m = 0.7,
                                  .anchor = PSEQ_TRACKER_ANCHOR_POINTS, .anchor_up = { 0, 1, 0 }, .fit_scale = 1 };
    memcpy(pb.anchor_dir, t.p[FRAMES - 1], sizeof pb.anchor_dir);
    pseq_tracker_frame_t est[FRAMES];
    pseq_tracker_report_t rep;
    char msg[PSEQ_MESSAGE_SIZE] = "";
    assert_int_equal(pseq_tracker_solve(&pb, est, NULL, &rep, msg), PSEQ_OK);
    print_message("2.5 cm sphere, 1 mrad: fitted %.4g m per chord (true 0.7) ± %.3g\n", rep.unit_fit_m,
                  rep.unit_sigma_m);
    assert_true(rep.unit_sigma_m > 0.1 * pb.chord_m); /* measured: 0.2 m, 29 % */
    assert_true(fabs(rep.unit_fit_m - 0.7) < 3 * rep.unit_sigma_m);
    mirror_bearings(&t, 0.3, 1e-5);
    pb.chord_m = 0.65;
    assert_int_equal(pseq_tracker_solve(&pb, est, NULL, &rep, msg), PSEQ_OK);
    print_message("0.3 m sphere, 10 µrad: fitted %.4f m per chord (true 0.7) ± %.4f\n", rep.unit_fit_m, rep.unit_sigma_m);
    assert_true(rep.unit_sigma_m > 0 && rep.unit_sigma_m < 0.1);
    assert_true(fabs(rep.unit_fit_m - 0.7) < 3 * rep.unit_sigma_m);
    assert_true(fabs(rep.unit_fit_m - 0.7) < 0.5 * 0.05); /* moved at least half-way from the guess */
}

static void test_refuses(void **st)
{
    (void)st;
    static truth_t t;
    make(&t);
    pseq_tracker_frame_t est[FRAMES];
    char msg[PSEQ_MESSAGE_SIZE];
    pseq_tracker_problem_t pb = { .frame_count = 1, .landmark_count = LANDMARKS, .obs_count = t.n_obs,
                                  .obs = t.obs, .time_s = t.time_s, .chord_m = 0.7 };
    assert_int_equal(pseq_tracker_solve(&pb, est, NULL, NULL, msg), PSEQ_ERR_INVALID_ARGUMENT);
    pb.frame_count = FRAMES;
    t.obs[3].landmark = LANDMARKS; /* names no landmark */
    assert_int_equal(pseq_tracker_solve(&pb, est, NULL, NULL, msg), PSEQ_ERR_INVALID_ARGUMENT);
    assert_true(strlen(msg) > 0);
}

/* A raster (spec/tracking.md §3.4): the first half of the frames along z,
 * the second half along z again 0.15 chords to the side, started over; the
 * second half's lamps under new ids (as the association gives them after a
 * jump), the distant lights under their own. With `other_room`, the second
 * half's lamps are other points, which no similarity maps onto the first's. */
static void make_raster(truth_t *t, int other_room, uint32_t *true_id)
{
    make(t); /* the landmarks */
    t->n_obs = 0;
    int half = FRAMES / 2;
    for (int i = 0; i < FRAMES; i++) {
        int side = i >= half, j = i - side * half;
        double pos[3] = { 0.15 * side, 0.02 * sin(j), 0.8 * j / (half - 1) }, q[4];
        quat((double[3]){ 0, 0, 1 }, 0.05 * sin(0.7 * i), q);
        for (int l = 0; l < LANDMARKS; l++) {
            double X[4];
            memcpy(X, t->X[l], sizeof X);
            if (side && other_room && l < NEAR) {
                double moved[3] = { X[0] / X[3] + 0.3 * sin(3.0 * l), X[1] / X[3] + 0.4 * cos(2.0 * l),
                                    X[2] / X[3] + 0.2 * l },
                       n = sqrt(moved[0] * moved[0] + moved[1] * moved[1] + moved[2] * moved[2] + 1);
                for (int k = 0; k < 3; k++)
                    X[k] = moved[k] / n;
                X[3] = 1 / n;
            }
            pseq_tracker_obs_t *o = &t->obs[t->n_obs];
            o->frame = (uint32_t)i;
            o->landmark = (uint32_t)(side && l < NEAR ? LANDMARKS + l : l);
            o->sigma_rad = SIGMA;
            true_id[t->n_obs++] = (uint32_t)l;
            bearing(pos, q, X, o);
        }
    }
}

/* The bridge matches every lamp of the second half to the first's, and
 * renames their sightings to the true ids; another room is not matched,
 * and nothing is renamed. */
static void test_bridges_a_raster(void **st)
{
    (void)st;
    static truth_t t;
    static uint32_t true_id[FRAMES * LANDMARKS];
    for (int other = 0; other < 2; other++) {
        make_raster(&t, other, true_id);
        pseq_tracker_problem_t pb = { .frame_count = FRAMES, .landmark_count = LANDMARKS + NEAR,
                                      .obs_count = t.n_obs, .obs = t.obs, .time_s = t.time_s,
                                      .travel_rig0 = { 0, 0, 1 }, .chord_m = 0.7 };
        static pseq_tracker_obs_t before[FRAMES * LANDMARKS];
        memcpy(before, t.obs, sizeof before);
        size_t matched = pseq_bridge_jump(&pb, t.obs, 0, FRAMES / 2, FRAMES);
        print_message("%s: %zu lamps matched\n", other ? "another room" : "the same room", matched);
        if (!other) {
            assert_int_equal(matched, NEAR);
            for (size_t s = 0; s < t.n_obs; s++)
                assert_int_equal(t.obs[s].landmark, true_id[s]);
        } else {
            assert_int_equal(matched, 0);
            assert_memory_equal(t.obs, before, t.n_obs * sizeof *t.obs);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_recovers_poses),
        cmocka_unit_test(test_drops_outliers),
        cmocka_unit_test(test_rolling_shutter),
        cmocka_unit_test(test_covariance_matches_errors),
        cmocka_unit_test(test_sphere_scale_check),
        cmocka_unit_test(test_refuses),
        cmocka_unit_test(test_bridges_a_raster),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
