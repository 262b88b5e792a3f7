/* track_solver.h — the bundle adjustment behind `pseq track`: every frame's
 * pose and every landmark's position from the directions in which the probes
 * see the landmarks (spec/tracking.md §4). C interface to a C++ shim over
 * Ceres Solver (track_solver.cc); without Ceres (configure found none) the
 * solve returns PSEQ_ERR_UNSUPPORTED and says what to install.
 *
 * Units: the solve fixes the gauge itself — frame 0 at the origin with the
 * identity orientation, and the chord from the first to the last frame one
 * unit long — so its results are a similarity transform away from the
 * world; the caller anchors them (track.c). Landmarks are homogeneous points
 * (x, y, z, w) on the unit 3-sphere, so lamps in the room (w > 0) and
 * distant lights (w = 0) are one kind of parameter. */
#ifndef PSEQ_TRACK_SOLVER_H
#define PSEQ_TRACK_SOLVER_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One sighting of a landmark by one frame, in that frame's rig coordinates. */
typedef struct pseq_tracker_obs {
    uint32_t frame;       /* index into the frames, 0..frame_count-1 */
    uint32_t landmark;    /* 0..landmark_count-1 */
    double origin[3];     /* where the ray leaves the sphere (metres, rig frame): the mirror's parallax */
    double direction[3];  /* unit direction the ray travels to the landmark (rig frame) */
    double sigma_rad;     /* its angular standard deviation */
    double dt_s;          /* when it was seen, from the frame's time (the rolling shutter's row): the pose
                             is interpolated towards the neighbouring frame on that side (§4.1) */
} pseq_tracker_obs_t;

/* How the solution is placed before it is returned (spec/tracking.md §4.3,
 * §5), and so the gauge its covariances are in. */
enum {
    PSEQ_TRACKER_ANCHOR_NONE = 0,   /* frame 0's rig frame; the chord from the first to the last frame one unit */
    PSEQ_TRACKER_ANCHOR_POINTS = 1, /* two known points: the chord one unit along anchor_dir (the frame of the
                                       output), frame 0's rig +y level in the plane of anchor_dir and anchor_up */
    PSEQ_TRACKER_ANCHOR_LENGTH = 2, /* frame 0's rig frame; the path's length (sum of steps) one unit */
};

typedef struct pseq_tracker_problem {
    size_t frame_count, landmark_count, obs_count;
    const pseq_tracker_obs_t *obs;
    const double *time_s;       /* [frame_count] each frame's time (increasing) */
    double travel_rig0[3];      /* initial guess: the direction of travel in frame 0's rig frame */
    double chord_m;             /* the chord's length in metres (for origin offsets in solver units); > 0 */
    double smooth_accel;        /* weight of the motion prior: σ of the position's second difference
                                   per frame, in chords (0: none) */
    double smooth_turn_rad;     /* σ of the orientation's change between frames (0: none) */
    double along_axis_rad;      /* σ of the angle between the velocity and the rig axis travel_rig0
                                   (0: no such prior; spec/tracking.md §4.2) */
    int anchor;                 /* PSEQ_TRACKER_ANCHOR_* */
    double anchor_dir[3];       /* ANCHOR_POINTS: unit direction from the first to the last position */
    double anchor_up[3];        /* ANCHOR_POINTS: up, not along anchor_dir */
    int fit_scale;              /* 1: also check the scale against the mirror's own parallax (the origins,
                                   in metres from the sphere's known radius: §5.1); the poses returned are
                                   those at chord_m */
    const uint8_t *turned;      /* [frame_count] or NULL: 1 at frame i when the rig turned between frames
                                   i − 1 and i faster than the priors allow (a pass change: the
                                   association's §3.3): no motion, turn or heading prior and no
                                   rolling-shutter interpolation across it, and the first guess of the
                                   positions walks each frame's heading (§4.4) */
    int max_iterations;         /* 0: 200 */
    int threads;                /* 0: 1 */
} pseq_tracker_problem_t;

typedef struct pseq_tracker_frame {
    double position[3];       /* solver units, in the anchor's frame */
    double orientation[4];    /* unit quaternion (w, x, y, z), rig → anchor's frame */
    double position_cov[6];   /* xx xy xz yy yz zz, solver units² */
    double rotation_cov[6];   /* of the rotation vector of a small left (solver-frame) turn, rad² */
    double rms_rad;           /* RMS angular residual of its sightings after the solve */
    uint32_t sightings;       /* sightings it kept (outliers dropped) */
} pseq_tracker_frame_t;

typedef struct pseq_tracker_report {
    int iterations;
    double initial_rms_rad, final_rms_rad; /* over every kept sighting */
    size_t outliers;                       /* sightings dropped between the passes */
    int covariance_ok;                     /* 0: the covariances could not be computed (left 0) */
    double unit_m;                         /* metres per solver unit: chord_m */
    double unit_sigma_m, unit_fit_m;       /* fit_scale: the σ the mirror's parallax alone leaves on it,
                                              and its value fitted from that parallax (0: not found) */
    double sigma_scale, prior_sigma_scale; /* the sightings' and the priors' σ as their residuals show
                                              them, per assumed σ (variance components, §4.6) */
} pseq_tracker_report_t;

/* Solve. `frames` receives frame_count poses, `landmarks` (may be NULL)
 * landmark_count homogeneous points. PSEQ_ERR_INVALID_ARGUMENT for an
 * unusable problem (fewer than 2 frames, a sighting naming no frame or
 * landmark); PSEQ_ERR_UNSUPPORTED without Ceres; PSEQ_ERR_FAILED (any C++
 * exception, or no convergence) with `message`. */
pseq_result_t pseq_tracker_solve(const pseq_tracker_problem_t *problem, pseq_tracker_frame_t *frames,
                                 double (*landmarks)[4], pseq_tracker_report_t *report,
                                 char message[PSEQ_MESSAGE_SIZE]);

/* The rotation q (unit quaternion) that best takes the unit vectors
 * from[0..n) to to[0..n) (Kabsch's SVD solution of Wahba's problem). 0 when
 * n < 2 or without Ceres (and Eigen). */
int pseq_tracker_rotation(const double (*from)[3], const double (*to)[3], size_t n, double q[4]);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_TRACK_SOLVER_H */
