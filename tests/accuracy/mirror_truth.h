/* mirror_truth.h — an independent brute-force model of a mirror-ball rig,
 * written from first principles for the accuracy tests: a camera
 * (orthographic or pinhole) looking at a mirror sphere, each ray intersected
 * with the sphere, reflected about the normal and traced into a scene of a
 * distant environment and a near field (a small lamp and slats). Nothing
 * here calls libpseq's mapping, sphere-view or geometry code; the only
 * convention shared with it is the latlong orientation of spec/conventions.md
 * §4.1 (OpenEXR's envmap), which is what makes an environment file mean the
 * same directions to both. */
#ifndef MIRROR_TRUTH_H
#define MIRROR_TRUTH_H

#include <stdint.h>

/* A distant environment: analytic (a smooth gradient with sharp spots of
 * known direction, for centroids) or a latlong image. */
typedef struct truth_env {
    const float *latlong; /* NULL: analytic; else [h][w][3] */
    uint32_t width, height;
    int target;           /* analytic: a calibration target instead of the spots, fine
                             structure all round (a checker of 5° cells on the gradient)
                             but for a smooth cap of TRUTH_TARGET_CAP_DEG around −z */
} truth_env_t;
#define TRUTH_TARGET_CAP_DEG 6.0

#define TRUTH_SPOTS 14
/* Spot k of the analytic environment: unit world direction. */
void truth_spot_direction(int k, double d[3]);
#define TRUTH_SPOT_SIGMA_DEG 4.0
#define TRUTH_SPOT_PEAK 8.0

/* The analytic environment's smooth part alone (spots excluded). */
void truth_env_base(const double d[3], double rgb[3]);
/* Radiance arriving from world direction d (unit). */
void truth_env(const truth_env_t *e, const double d[3], double rgb[3]);

/* The near field: a small spherical lamp and a row of opaque black slats
 * (boxes along x), both at fixed world places beside the path. */
typedef struct truth_near {
    int on;
    double lamp_centre[3], lamp_radius, lamp_radiance;
    double slat_y0, slat_y1;          /* slats: boxes x ∈ [−0.5, 0.5], y ∈ [y0, y1] */
    double slat_z0, slat_pitch, slat_width; /* z ∈ [z0 + k·pitch, z0 + k·pitch + width], k = 0..count−1 */
    int slat_count;
} truth_near_t;
void truth_near_default(truth_near_t *n);

/* Radiance along the world ray o + t·d, t > 0 (d unit): the nearest near-field
 * object it hits, else the environment. */
void truth_trace(const truth_env_t *e, const truth_near_t *n, const double o[3], const double d[3], double rgb[3]);

/* A camera looking along the rig's −z at a mirror sphere of radius R centred
 * at the rig origin; the sphere centre images at (cx, cy) (pixels, x right,
 * y down) and its outline (perspective: the limb) with radius r pixels. */
typedef struct truth_camera {
    int perspective;     /* 0 orthographic, 1 a pinhole at distance D on +z */
    double R, D;
    double cx, cy, r;
    uint32_t width, height;
    int supersample;     /* n: n×n stratified samples per pixel */
} truth_camera_t;

/* The ray camera point (px, py) sees, in the rig frame: returns 1 and the
 * reflection (origin on the sphere, unit direction), or 0 and the camera ray
 * itself when it passes the sphere. */
int truth_camera_ray(const truth_camera_t *c, double px, double py, double origin[3], double dir[3]);

/* One image of the rig at world position `pos` with rig → world rotation q
 * (w, x, y, z): RGB floats [height][width][3] into `out`. */
void truth_render(const truth_camera_t *c, const truth_env_t *e, const truth_near_t *n, const double pos[3],
                  const double q[4], float *out);

/* Rotate v by the unit quaternion q (w, x, y, z). */
void truth_rotate(const double q[4], const double v[3], double out[3]);

#endif
