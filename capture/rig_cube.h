/* rig_cube.h — the first resampling stage of assembly: the three channels'
 * images become one RGB map of the rig frame, an equi-angular cube map.
 *
 * Every texel's direction (in the reference channel's rig frame) is rotated
 * by each channel's calibrated alignment (the paper's Fig. 6) and looked up
 * in that channel's image: through the mirror sphere for camera frames
 * (orthographic or perspective, libformat's sphere view), or through a
 * mapping for imported probes. Filtering is area-correct: a texel whose
 * footprint spans more source pixels along a texel axis is supersampled at
 * about one sample per source pixel along it, each sample
 * bilinear (a tent two pixels wide, so one sample serves footprints up to
 * 1.5 pixels), so the texel holds the mean over its footprint. Pixels outside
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

/* Texels per slice of the per-frame table (below). */
#define PSEQ_CUBE_SLICE 8

/* One channel's first-stage weights, as a sliced ELLPACK table: texels go
 * in slices of PSEQ_CUBE_SLICE, each texel's taps padded with zero weights
 * to its slice's longest, stored tap by tap across the slice. Applying it is
 * then branch-free gathers (a tap of every texel in the slice at once), not
 * a short loop of unpredictable length per texel. */
typedef struct pseq_cube_channel {
    size_t slices;           /* ceil(texels / PSEQ_CUBE_SLICE) */
    uint32_t *slice_start;   /* [slices + 1] into index/weight, in steps of PSEQ_CUBE_SLICE */
    uint32_t *index;         /* [..][PSEQ_CUBE_SLICE] source pixel y·width + x */
    uint16_t *weight;        /* the same: units of 1/65535, summing to 65535 per texel that has data, 0 in padding */
    size_t hole_count;       /* texels without data */
    uint32_t *holes;         /* [hole_count] texel indices */
    uint32_t segments;       /* border segments the holes are filled from (0: no holes) */
    uint32_t *segment_start; /* [segments + 1] into segment_texels */
    uint32_t *segment_texels;
    uint16_t *hole_weights;  /* [blocks][segments][32 holes], units of 1/65535 (read every frame: half the bytes of floats) */
    uint32_t rows;           /* the source's height */
    uint32_t (*span)[2];     /* [rows]: the pixels [x0, x1) of each source row that the table reads (x0 = x1: none) */
} pseq_cube_channel_t;

typedef struct pseq_rig_cube {
    uint32_t n;              /* face size N */
    uint32_t side;           /* N + 2 (with the border) */
    size_t texels;           /* 6·side² */
    pseq_cube_channel_t ch[3];
    float *row;              /* [texels] reference channel's source row (pixel-centre units), NaN where unknown; NULL for mapped sources */
    size_t taps;             /* total over channels, for reports (without padding) */
} pseq_rig_cube_t;

/* Face size for output texels of angular size at most `texel_rad`: the
 * cube's texels are no larger, so the second stage interpolates at about
 * one cube texel per output texel or finer. */
uint32_t pseq_rig_cube_size_for(double texel_rad);

/* Build the tables for three channels (R, G, B order) on `threads` threads.
 * PSEQ_ERR_INVALID_ARGUMENT (n outside 4..4096), PSEQ_ERR_OUT_OF_MEMORY.
 * Free with pseq_rig_cube_free. */
pseq_result_t pseq_rig_cube_build(pseq_rig_cube_t *cube, uint32_t n, const pseq_probe_source_t src[3], int threads);
void pseq_rig_cube_free(pseq_rig_cube_t *cube);

/* An RGB cube holds PSEQ_CUBE_STRIDE floats per texel: R, G, B and the
 * texel's source row (`row`, or 0), so that a lookup of the colour and of the
 * row timing it is one 16-byte load from one cache line. */
#define PSEQ_CUBE_STRIDE 4

/* Texels [t0, t1) of the RGB cube (`out` is [texels][PSEQ_CUBE_STRIDE])
 * from the three channels' planes; t0 a multiple of PSEQ_CUBE_SLICE, and
 * `out` has room for whole slices (pseq_rig_cube_rgb_floats): the colours
 * of the padding texels past t1 are written too. Holes get 0 until
 * pseq_rig_cube_fill. */
void pseq_rig_cube_apply(const pseq_rig_cube_t *cube, const float *const planes[3], size_t t0, size_t t1, float *out);
/* Floats an RGB cube buffer needs: every texel of whole slices. */
static inline size_t pseq_rig_cube_rgb_floats(const pseq_rig_cube_t *c)
{
    return (c->texels + PSEQ_CUBE_SLICE - 1) / PSEQ_CUBE_SLICE * PSEQ_CUBE_SLICE * PSEQ_CUBE_STRIDE;
}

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

/* Where a direction falls on the cube: its face, the face's axes, the
 * gnomonic coordinates t = d_a/|d_m|, d_b/|d_m| and the position in texel
 * units (x, y in [0, N]). */
typedef struct pseq_cube_spot {
    uint32_t face;
    int m, a, b;     /* major axis and the face's two axes */
    float inv_major; /* 1/|d_m| */
    float ta, tb;
    float x, y;
} pseq_cube_spot_t;

static inline void pseq_rig_cube_locate(uint32_t n, const float d[3], pseq_cube_spot_t *s)
{
    float ax = fabsf(d[0]), ay = fabsf(d[1]), az = fabsf(d[2]);
    float major;
    if (ax >= ay && ax >= az) {
        s->m = 0, s->a = 1, s->b = 2, major = ax;
    } else if (ay >= az) {
        s->m = 1, s->a = 2, s->b = 0, major = ay;
    } else {
        s->m = 2, s->a = 0, s->b = 1, major = az;
    }
    s->face = (uint32_t)(2 * s->m + (d[s->m] < 0));
    s->inv_major = 1.0f / major;
    s->ta = d[s->a] * s->inv_major;
    s->tb = d[s->b] * s->inv_major;
    const float scale = (float)n * 0.63661977236758134f; /* N·2/π: equi-angular */
    s->x = pseq_fast_atan(s->ta) * scale + 0.5f * (float)n;
    s->y = pseq_fast_atan(s->tb) * scale + 0.5f * (float)n;
}

/* Index of face texel (i, j), i and j in [-1, N]. */
static inline size_t pseq_rig_cube_texel(const pseq_rig_cube_t *c, uint32_t face, int i, int j)
{
    return (size_t)face * c->side * c->side + (size_t)(j + 1) * c->side + (size_t)(i + 1);
}

/* Bilinear RGB lookup at a face position (texel units; up to one texel of
 * the border beyond [0, N] on either side). */
static inline void pseq_rig_cube_sample_at(const pseq_rig_cube_t *c, const float *rgb, uint32_t face, float x, float y,
                                           float out[3])
{
    float fx = x - 0.5f, fy = y - 0.5f;
    /* floor for fx >= -1, without a libm call. */
    int i = (int)(fx + 1.0f) - 1, j = (int)(fy + 1.0f) - 1;
    const int hi = (int)c->n - 1;
    i = i < -1 ? -1 : i > hi ? hi : i;
    j = j < -1 ? -1 : j > hi ? hi : j;
    float wx = fx - (float)i, wy = fy - (float)j;
    wx = wx < 0 ? 0 : wx > 1 ? 1 : wx;
    wy = wy < 0 ? 0 : wy > 1 ? 1 : wy;
    const float *p00 = rgb + PSEQ_CUBE_STRIDE * pseq_rig_cube_texel(c, face, i, j);
    const float *p10 = p00 + PSEQ_CUBE_STRIDE;
    const float *p01 = p00 + PSEQ_CUBE_STRIDE * c->side;
    const float *p11 = p01 + PSEQ_CUBE_STRIDE;
    float w00 = (1 - wx) * (1 - wy), w10 = wx * (1 - wy), w01 = (1 - wx) * wy, w11 = wx * wy;
    for (int k = 0; k < 3; k++)
        out[k] = w00 * p00[k] + w10 * p10[k] + w01 * p01[k] + w11 * p11[k];
}

/* Bilinear RGB lookup of direction `d` in an RGB cube. */
static inline void pseq_rig_cube_sample(const pseq_rig_cube_t *c, const float *rgb, const float d[3], float out[3])
{
    pseq_cube_spot_t s;
    pseq_rig_cube_locate(c->n, d, &s);
    pseq_rig_cube_sample_at(c, rgb, s.face, s.x, s.y, out);
}

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_RIG_CUBE_H */
