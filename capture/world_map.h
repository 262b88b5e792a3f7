/* world_map.h — the second resampling stage of assembly: the rig-frame cube
 * (rig_cube.h) looked up for every texel of the output mapping (latlong or
 * equal-area octahedral, libformat's pseq_mapping), with each direction
 * rotated from the world frame into the rig frame by the tracked pose
 * (section 4.2).
 *
 * Rolling shutter: row y of a camera is exposed at t_ref + (y − y_ref)·row
 * time, and the rig turns meanwhile. A world direction seen by row y was at
 * R(t_y)⁻¹·d in the rig frame; with the body angular velocity ω over the
 * frame, R(t_y)⁻¹·d ≈ d_ref − (t_y − t_ref)·ω × d_ref (first order, a few
 * 1e-6 rad for probe rigs). The row is the reference channel's row stored in
 * the cube. The probe thus shows the world as at t_ref.
 *
 * The cube's texels are no larger than the output's largest
 * (pseq_rig_cube_size_for), so bilinear lookups are a proper resampling
 * here; area filtering happened in the first stage.
 */
#ifndef PSEQ_WORLD_MAP_H
#define PSEQ_WORLD_MAP_H

#include <stddef.h>
#include <stdint.h>

#include "rig_cube.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct pseq_world_map {
    uint32_t mapping, width, height;
    float *dirs;   /* [height·width][3]: texel-centre directions */
} pseq_world_map_t;

/* How the rig moved during one frame. */
typedef struct pseq_frame_motion {
    double rig_to_world[4]; /* orientation at t_ref */
    double omega_rig[3];    /* body angular velocity, rad per µs, rig frame at t_ref */
    double row_time_us;     /* time between rows of the reference camera */
    double ref_row;         /* row (pixel-centre units) that t_ref stands for */
    int rolling;            /* apply the per-row correction */
} pseq_frame_motion_t;

/* Directions for `mapping` (PSEQ_MAP_LATLONG or PSEQ_MAP_OCTAHEDRAL) at
 * width×height. PSEQ_ERR_UNSUPPORTED for other mappings. */
pseq_result_t pseq_world_map_init(pseq_world_map_t *m, uint32_t mapping, uint32_t width, uint32_t height);
void pseq_world_map_free(pseq_world_map_t *m);

/* Largest angular size (radians) of the map's texels (half the larger
 * diagonal angle times √2), for choosing the cube size. */
double pseq_world_map_texel_angle(const pseq_world_map_t *m);

/* Motion over a frame from the poses at its first and last row and at t_ref.
 * Rolling correction is switched on when the rig turns by more than
 * `threshold_rad` between those rows. */
void pseq_frame_motion_from_poses(const double q_first[4], const double q_ref[4], const double q_last[4],
                                  double first_row, double ref_row, double last_row, double row_time_us,
                                  double threshold_rad, pseq_frame_motion_t *motion);

/* Texels [t0, t1) of the output into out[0 .. 3·(t1 − t0)) (RGB floats,
 * texel t0 first) from an RGB cube laid out as pseq_rig_cube_apply writes
 * it. Assembly renders a few thousand texels at a time into a buffer that
 * stays in cache and encodes them from there. */
void pseq_world_map_render(const pseq_world_map_t *m, const pseq_rig_cube_t *cube, const float *cube_rgb,
                           const pseq_frame_motion_t *motion, size_t t0, size_t t1, float *out);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_WORLD_MAP_H */
