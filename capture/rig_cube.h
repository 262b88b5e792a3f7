/* rig_cube.h — the first resampling stage of assembly: the three channels'
 * images become one RGB map of the rig frame, an equi-angular cube map.
 *
 * Every texel's direction (in the reference channel's rig frame) is rotated
 * by each channel's calibrated alignment (the paper's Fig. 6) and looked up
 * in that channel's image: through the mirror sphere for camera frames
 * (orthographic or perspective, libformat's sphere view), or through a
 * mapping for imported probes. Filtering is area-correct: a texel whose
 * footprint covers more than one source pixel along a texel axis is
 * supersampled at one sample per source pixel along it, each sample
 * bilinear, so the texel holds the mean over its footprint. Pixels outside
 * the sphere and inside its unreliable rim are never read.
 *
 * The geometry depends only on calibration, so the weights are computed
 * once into a table and each frame is a sparse matrix–vector product. The
 * blind spot behind the sphere (and any other direction a channel does not
 * see) is filled smoothly from its border (pseq_rig_cube_fill).
 *
 * The cube is internal to assembly and never stored: faces ±x, ±y, ±z, each
 * N×N texels with a one-texel border holding the directions just beyond the
 * edge, so bilinear lookups never cross a face (pseq_rig_cube_sample).
 */
#ifndef PSEQ_RIG_CUBE_H
#define PSEQ_RIG_CUBE_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "pseq_records.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Where one channel's radiance comes from: a float plane of width×height. */
typedef struct pseq_probe_source {
    uint32_t width, height;
    int from_sphere;         /* 1: a camera image of the mirror sphere; 0: an image in `mapping` */
    pseq_sphere_view_t view; /* from_sphere: the calibrated view */
    uint32_t mapping;        /* !from_sphere: PSEQ_MAP_* of the image */
    double alignment[4];     /* calibration's rotation of this channel's rig directions onto the reference's */
    int is_reference;        /* the channel whose rows time the probe (rolling shutter) */
} pseq_probe_source_t;

typedef struct pseq_cube_channel {
    uint32_t *start;         /* [texels + 1] into index/weight */
    uint32_t *index;         /* source pixel y·width + x */
    float *weight;           /* sums to 1 per texel that has data */
    size_t hole_count;       /* texels without data */
    uint32_t *holes;         /* [hole_count] texel indices */
    uint32_t segments;       /* border segments the holes are filled from (0: no holes) */
    uint32_t *segment_start; /* [segments + 1] into segment_texels */
    uint32_t *segment_texels;
    float *hole_weights;     /* [hole_count][segments] */
} pseq_cube_channel_t;

typedef struct pseq_rig_cube {
    uint32_t n;              /* face size N */
    uint32_t side;           /* N + 2 (with the border) */
    size_t texels;           /* 6·side² */
    pseq_cube_channel_t ch[3];
    float *row;              /* [texels] reference channel's source row (pixel-centre units), NaN where unknown; NULL for mapped sources */
    size_t taps;             /* total over channels, for reports */
} pseq_rig_cube_t;

/* Face size for output texels of angular size `texel_rad`: the cube's
 * texels are no larger, with a margin, so the second stage only upsamples. */
uint32_t pseq_rig_cube_size_for(double texel_rad);

/* Build the tables for three channels (R, G, B order) on `threads` threads.
 * PSEQ_ERR_INVALID_ARGUMENT (n outside 4..4096), PSEQ_ERR_OUT_OF_MEMORY.
 * Free with pseq_rig_cube_free. */
pseq_result_t pseq_rig_cube_build(pseq_rig_cube_t *cube, uint32_t n, const pseq_probe_source_t src[3], int threads);
void pseq_rig_cube_free(pseq_rig_cube_t *cube);

/* Texels [t0, t1) of the RGB cube (`out` is [texels][3]) from the three
 * channels' planes. Holes get 0 until pseq_rig_cube_fill. */
void pseq_rig_cube_apply(const pseq_rig_cube_t *cube, const float *const planes[3], size_t t0, size_t t1, float *out);

/* Fill every channel's holes: inverse-square angular-distance weighting of
 * the mean radiance of border segments around the hole (a smooth membrane
 * over the blind spot; the weights are in the table). */
void pseq_rig_cube_fill(const pseq_rig_cube_t *cube, float *out);

/* Direction (unit) of face position (x, y) in texel units, x, y in
 * [-1, N+1] (the border lies outside [0, N]). */
void pseq_rig_cube_direction(uint32_t n, uint32_t face, double x, double y, double dir[3]);

/* ---- Lookups, inline for the per-frame stage ---- */

/* arctan on [-1, 1], error below 2e-6 rad (a minimax odd polynomial). */
static inline float pseq_fast_atan(float t)
{
    float t2 = t * t;
    return t * (0.9999772190f +
                t2 * (-0.3326228258f +
                      t2 * (0.1935403613f + t2 * (-0.1164264419f + t2 * (0.05264730546f + t2 * -0.01171911690f)))));
}

/* Face and position (texel units, in [0, N]) of a non-zero direction. */
static inline void pseq_rig_cube_locate(uint32_t n, const float d[3], uint32_t *face, float *x, float *y)
{
    float ax = fabsf(d[0]), ay = fabsf(d[1]), az = fabsf(d[2]);
    int m, a, b;
    float major;
    if (ax >= ay && ax >= az) {
        m = 0, a = 1, b = 2, major = ax;
    } else if (ay >= az) {
        m = 1, a = 2, b = 0, major = ay;
    } else {
        m = 2, a = 0, b = 1, major = az;
    }
    *face = (uint32_t)(2 * m + (d[m] < 0));
    const float scale = (float)n * 0.63661977236758134f; /* N·2/π */
    *x = pseq_fast_atan(d[a] / major) * scale + 0.5f * (float)n;
    *y = pseq_fast_atan(d[b] / major) * scale + 0.5f * (float)n;
}

/* Index of face texel (i, j), i and j in [-1, N]. */
static inline size_t pseq_rig_cube_texel(const pseq_rig_cube_t *c, uint32_t face, int i, int j)
{
    return (size_t)face * c->side * c->side + (size_t)(j + 1) * c->side + (size_t)(i + 1);
}

/* Bilinear RGB lookup of direction `d` in an RGB cube. */
static inline void pseq_rig_cube_sample(const pseq_rig_cube_t *c, const float *rgb, const float d[3], float out[3])
{
    uint32_t face;
    float x, y;
    pseq_rig_cube_locate(c->n, d, &face, &x, &y);
    float fx = x - 0.5f, fy = y - 0.5f;
    int i = (int)floorf(fx), j = (int)floorf(fy);
    /* Rounding may put a position on the far border line. */
    if (i > (int)c->n - 1)
        i = (int)c->n - 1;
    if (j > (int)c->n - 1)
        j = (int)c->n - 1;
    if (i < -1)
        i = -1;
    if (j < -1)
        j = -1;
    float wx = fx - (float)i, wy = fy - (float)j;
    const float *p00 = rgb + 3 * pseq_rig_cube_texel(c, face, i, j);
    const float *p10 = p00 + 3;
    const float *p01 = p00 + 3 * c->side;
    const float *p11 = p01 + 3;
    float w00 = (1 - wx) * (1 - wy), w10 = wx * (1 - wy), w01 = (1 - wx) * wy, w11 = wx * wy;
    for (int k = 0; k < 3; k++)
        out[k] = w00 * p00[k] + w10 * p10[k] + w01 * p01[k] + w11 * p11[k];
}

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_RIG_CUBE_H */
