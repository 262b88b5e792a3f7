/* track.h — `pseq track`: every frame's pose estimated from the probe
 * images themselves (spec/tracking.md): landmarks detected in the reference
 * camera's image of the sphere (track_detect.c), linked across frames
 * (track_associate.c), a bundle adjustment over Ceres (track_solver.cc),
 * then placed in the world by what the user knows: the first and last
 * positions (two known points), or the path's length. The output is the
 * input with its tracking replaced: tracking records (kind 6) and their
 * uncertainty (kind 15). */
#ifndef PSEQ_TRACK_H
#define PSEQ_TRACK_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"
#include "track_associate.h"
#include "track_detect.h"

typedef struct pseq_track_options {
    int have_start, have_end;
    double start[3], end[3];   /* world positions of the first and last frames' sphere centres */
    double length_m;           /* or the path's length (scale only); 0: not given */
    int sphere_scale;          /* 1: check the scale against the mirror's own parallax (spec/tracking.md §5.1) */
    double sphere_radius_mm;   /* the sphere's known radius (0: the calibration's) */
    double up[3];              /* world up: the first frame's rig +y is taken as level (default 0,1,0) */
    double travel_rig[3];      /* the direction of travel in the rig frame, a first guess (default +z) */
    double smooth_m;           /* σ of the motion prior's change of velocity per frame, metres (0.01) */
    double turn_deg;           /* σ of the turn between frames (2°) */
    double along_axis_deg;     /* σ of a prior that the rig travels along travel_rig (0: none) */
    pseq_detect_options_t detect;
    pseq_associate_options_t associate;
    int rolling;               /* 1: each sighting at its row's time; 0 (default): at the frame's time */
    int threads;
    int overwrite;
    int sync_never;
    const char *command;       /* for provenance */
} pseq_track_options_t;

typedef struct pseq_track_report {
    size_t frames, landmarks, sightings, outliers;
    size_t near_landmarks;         /* of them, at a finite distance */
    size_t turns;                  /* turns between frames the association bridged (spec/tracking.md §3.3) */
    size_t jumps;                  /* jumps bridged by the lamps' solved places (§3.4) */
    double path_m;                 /* the estimated path's length (the sum of its steps), metres */
    double rms_deg;                /* RMS angular residual of the solve */
    double median_sigma_mm, median_sigma_deg; /* per-frame uncertainty, medians over frames */
    int covariance_ok;
    double scale_m;                /* metres per solver unit (the chord, or the path's length) */
    double sphere_unit_m, sphere_unit_sigma_m; /* with sphere_scale: that unit as the mirror's parallax
                                                  fits it (0: no fit), and the σ its information leaves */
    double sigma_scale, prior_sigma_scale; /* the sightings' and the priors' σ per assumed (§4.6) */
} pseq_track_report_t;

void pseq_track_options_default(pseq_track_options_t *o);

/* Track `in` and write `out` (refused if it is `in`). Errors name the file. */
pseq_result_t pseq_track_session(const char *in, const char *out, const pseq_track_options_t *o,
                                 pseq_track_report_t *report, char message[PSEQ_MESSAGE_SIZE]);

#endif /* PSEQ_TRACK_H */
