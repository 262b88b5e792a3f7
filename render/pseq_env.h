/* pseq_env.h — light from a probe volume: the paper's environment1D(point,
 * direction) as a drop-in replacement for environment(direction) (section
 * 5.3–5.4), in three modes, over a volume record mapped in place.
 *
 * The derivation of every step of the lookup is in spec/environment1d.md; the
 * mirror-sphere single-viewpoint offset it uses is spec/mirror-sphere.md §3.
 *
 * Ownership and threads: a pseq_env_volume_t owns its reader and borrows the
 * volume's pixels from the mapped file; everything handed out by it is
 * borrowed until pseq_env_volume_close. An opened volume and a created
 * pseq_env1d_t are immutable: every lookup is thread-safe, allocates nothing
 * and takes no lock.
 */
#ifndef PSEQ_ENV_H
#define PSEQ_ENV_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"
#include "pseq_records.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct pseq_env_volume pseq_env_volume_t;

/* pseq_env_volume_open flags. */
#define PSEQ_ENV_ALLOW_DECODE 0x1u /* a zstd-compressed volume is decoded into memory
                                      instead of being refused (it cannot be mapped) */

/* Open the container at `path` and its `which`-th probe volume record (0: the
 * first). The volume is mapped, not copied: PSEQ_ERR_UNSUPPORTED if it is
 * compressed (unless PSEQ_ENV_ALLOW_DECODE), PSEQ_ERR_NOT_FOUND if the file
 * holds no volume, PSEQ_ERR_UNSUPPORTED for a mapping other than latlong or
 * octahedral or channels other than 3. On failure *v is still set (unless
 * memory ran out) so pseq_env_volume_message names the problem; close it in
 * every case. */
pseq_result_t pseq_env_volume_open(pseq_env_volume_t **v, const char *path, uint32_t which,
                                   uint32_t flags);
void pseq_env_volume_close(pseq_env_volume_t **v);
/* The message behind the last error ("" if none). Borrowed. */
const char *pseq_env_volume_message(const pseq_env_volume_t *v);
/* The parsed record: pointers into the mapped file. Borrowed. */
const pseq_volume_t *pseq_env_volume_record(const pseq_env_volume_t *v);
/* The volume record's stored payload checksum (XXH3-64, spec/format.md §3):
 * an identity of the volume read without hashing its pixels. */
uint64_t pseq_env_volume_payload_hash(const pseq_env_volume_t *v);
/* 1 when the pixels are used in place in the mapped file, 0 when decoded. */
int pseq_env_volume_is_mapped(const pseq_env_volume_t *v);
/* Bytes of the volume's pixels (count × slice bytes). */
uint64_t pseq_env_volume_pixel_bytes(const pseq_env_volume_t *v);

/* Plain environment(direction) of one probe (slice k < count): bilinear over
 * the slice's mapping, `dir` in the volume's world frame (non-zero, need not
 * be unit). The baseline every mode builds on. */
void pseq_env_volume_environment(const pseq_env_volume_t *v, uint32_t k, const double dir[3],
                                 float rgb[3]);

/* The single-viewpoint offset σ(d) of slice k (spec/environment1d.md §3): the
 * ray that probe k saw leaving the sphere in world direction `dir` (unit)
 * crosses the probe's optical axis σ metres from the sphere centre, towards
 * the camera. */
double pseq_env_volume_offset(const pseq_env_volume_t *v, uint32_t k, const double dir[3]);

/* ---- environment1D ---- */
enum {
    PSEQ_ENV_SINGLE = 0,     /* one probe for every point: traditional IBL (5.1) */
    PSEQ_ENV_NEAREST = 1,    /* the probe nearest the point's projection on the axis (naive, 5.4) */
    PSEQ_ENV_REPROJECTED = 2, /* ray projection (Eq. 5) + viewpoint offset + trilinear (5.3–5.4) */
    PSEQ_ENV_DEPTH = 3        /* reprojected along the ray to where the query ray meets a depth
                                 proxy estimated from parallax (spec/depth-proxy.md) */
};
/* "single", "nearest", "reprojected", "depth"; NULL if unknown. */
const char *pseq_env_mode_name(int mode);
/* PSEQ_ERR_UNSUPPORTED if `name` is none of the above. */
pseq_result_t pseq_env_mode_from_name(const char *name, int *mode);

/* Where a volume sits in the scene: x_scene = translate + scale·R(rotate)·x_volume. */
typedef struct pseq_placement {
    double translate[3];
    double rotate[4]; /* unit quaternion (w,x,y,z) */
    double scale;     /* > 0 */
} pseq_placement_t;
#define PSEQ_PLACEMENT_IDENTITY { { 0, 0, 0 }, { 1, 0, 0, 0 }, 1.0 }

typedef struct pseq_env1d_config {
    size_t size;            /* sizeof(pseq_env1d_config_t) */
    int mode;               /* PSEQ_ENV_* */
    int probe_by_point;     /* single mode: 0 uses `probe`, 1 the probe nearest `point` */
    uint32_t probe;         /* single mode: slice index */
    double point[3];        /* single mode: a scene point */
    pseq_placement_t placement;
    float intensity;        /* radiance multiplier (1: the file's units) */
} pseq_env1d_config_t;
#define PSEQ_ENV1D_CONFIG { sizeof(pseq_env1d_config_t), PSEQ_ENV_REPROJECTED, 0, 0, { 0, 0, 0 }, \
                            PSEQ_PLACEMENT_IDENTITY, 1.0f }

/* A lookup: a volume, a mode and a placement. */
typedef struct pseq_env1d pseq_env1d_t;

/* Create a lookup over `v` (borrowed: keep it open while the lookup lives).
 * PSEQ_ERR_INVALID_ARGUMENT (with *message, 256 bytes, saying which field)
 * for an unknown mode, a probe index out of range, a non-unit rotation or a
 * scale ≤ 0. */
pseq_result_t pseq_env1d_create(pseq_env1d_t **e, const pseq_env_volume_t *v,
                                const pseq_env1d_config_t *config, char message[256]);
void pseq_env1d_destroy(pseq_env1d_t **e);
const pseq_env1d_config_t *pseq_env1d_config(const pseq_env1d_t *e);
const pseq_env_volume_t *pseq_env1d_volume(const pseq_env1d_t *e);

/* environment1D(P, d): the radiance arriving at scene point P from scene
 * direction d (towards where the light comes from; non-zero, need not be
 * unit), in the configured mode. Thread-safe, allocation-free. */
void pseq_environment1d(const pseq_env1d_t *e, const double P[3], const double d[3], float rgb[3]);
/* environment1D for n points at once: rgb[3i..3i+2] = environment1D(P[3i..],
 * d[3i..]) bit for bit, faster for many points (the texels of the next
 * points are fetched while the current ones are blended; SIMD blend chosen
 * at run time). Caller allocates all three arrays (n×3 each). Thread-safe,
 * allocation-free. */
void pseq_environment1d_batch(const pseq_env1d_t *e, size_t n, const double *P /* n×3 */,
                              const double *d /* n×3 */, float *rgb /* n×3 */);

/* The depth mode (spec/depth-proxy.md §3): the distance t from P along d
 * (scene units, d need not be unit) to the point Q where the ray meets the
 * lookup's depth proxy, INFINITY where the proxy is far (no parallax seen)
 * or the mode is not `depth`. */
double pseq_env1d_proxy_distance(const pseq_env1d_t *e, const double P[3], const double d[3]);

/* The probe the single mode uses, or for the nearest mode the one nearest P. */
uint32_t pseq_env1d_probe_at(const pseq_env1d_t *e, const double P[3]);

/* Capture axis in scene space: origin (z = 0), unit direction, and the
 * volume's z range [z_first, z_last] in scene metres along it. */
void pseq_env1d_axis(const pseq_env1d_t *e, double origin[3], double direction[3], double *z_first,
                     double *z_last);

/* Where environment1D shows a small light source at scene point X to a
 * point P: the scene point V (on the capture axis) from which the lookup's
 * data sees X, so that the source appears in direction X − V from P. For
 * the reprojected mode V is the axis point whose own view of X is what the
 * lookup from P returns along that direction (the fixed point of
 * spec/environment1d.md §7); for nearest and single, the virtual viewpoint
 * of the slice used. Sampling uses it to aim at sources with parallax. */
void pseq_env1d_apparent_viewpoint(const pseq_env1d_t *e, const double P[3], const double X[3], double V[3]);

/* Eq. 5: the axial coordinate of the point of the line P + u·d closest to the
 * capture axis (all in the volume's frame; d unit). When d is parallel to the
 * axis every point is equally close and P's own coordinate is returned. */
double pseq_ray_axis_projection(const double origin[3], const double axis[3], const double P[3],
                                const double d[3]);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_ENV_H */
