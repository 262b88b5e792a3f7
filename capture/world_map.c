/* world_map.c — the second resampling stage (see world_map.h). */
#include "world_map.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/util/parallel.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

pseq_result_t pseq_world_map_init(pseq_world_map_t *m, uint32_t mapping, uint32_t width, uint32_t height)
{
    memset(m, 0, sizeof *m);
    if (mapping != PSEQ_MAP_LATLONG && mapping != PSEQ_MAP_OCTAHEDRAL)
        return PSEQ_ERR_UNSUPPORTED;
    if (width == 0 || height == 0)
        return PSEQ_ERR_INVALID_ARGUMENT;
    m->mapping = mapping;
    m->width = width;
    m->height = height;
    m->dirs = malloc((size_t)width * height * 3 * sizeof *m->dirs);
    if (!m->dirs)
        return PSEQ_ERR_OUT_OF_MEMORY;
    for (uint32_t y = 0; y < height; y++)
        for (uint32_t x = 0; x < width; x++) {
            double d[3] = { 0, 0, 1 };
            pseq_mapping_direction(mapping, (x + 0.5) / width, (y + 0.5) / height, d);
            pseq_normalize3(d);
            float *o = m->dirs + 3 * ((size_t)y * width + x);
            o[0] = (float)d[0];
            o[1] = (float)d[1];
            o[2] = (float)d[2];
        }
    return PSEQ_OK;
}

void pseq_world_map_free(pseq_world_map_t *m)
{
    if (!m)
        return;
    free(m->dirs);
    memset(m, 0, sizeof *m);
}

static double angle_between(const double a[3], const double b[3])
{
    double c[3];
    pseq_cross3(a, b, c);
    return atan2(pseq_length3(c), pseq_dot3(a, b));
}

double pseq_world_map_texel_angle(const pseq_world_map_t *m)
{
    double worst = 0;
    for (uint32_t y = 0; y < m->height; y++)
        for (uint32_t x = 0; x < m->width; x++) {
            double c[4][3];
            for (int k = 0; k < 4; k++) {
                c[k][0] = c[k][1] = 0;
                c[k][2] = 1;
                pseq_mapping_direction(m->mapping, (double)(x + (k & 1)) / m->width,
                                       (double)(y + (k >> 1)) / m->height, c[k]);
                pseq_normalize3(c[k]);
            }
            double d = fmax(angle_between(c[0], c[3]), angle_between(c[1], c[2]));
            if (d > worst)
                worst = d;
        }
    return worst / sqrt(2.0);
}

void pseq_frame_motion_from_poses(const double q_first[4], const double q_ref[4], const double q_last[4],
                                  double first_row, double ref_row, double last_row, double row_time_us,
                                  double threshold_rad, pseq_frame_motion_t *mo)
{
    memset(mo, 0, sizeof *mo);
    memcpy(mo->rig_to_world, q_ref, sizeof mo->rig_to_world);
    mo->row_time_us = row_time_us;
    mo->ref_row = ref_row;
    /* Body rotation from the first row's rig frame to the last's. */
    double inv[4], rel[4];
    pseq_quat_conjugate(q_first, inv);
    pseq_quat_mul(inv, q_last, rel);
    if (rel[0] < 0)
        for (int k = 0; k < 4; k++)
            rel[k] = -rel[k];
    double s = sqrt(rel[1] * rel[1] + rel[2] * rel[2] + rel[3] * rel[3]);
    double angle = 2 * atan2(s, rel[0]);
    double dt = (last_row - first_row) * row_time_us;
    if (s > 0 && dt > 0) {
        for (int k = 0; k < 3; k++)
            mo->omega_rig[k] = rel[k + 1] / s * angle / dt;
        mo->rolling = angle > threshold_rad;
    }
}

/* One block of texels, written so that the compiler can vectorize the
 * arithmetic (branch-free face selection); the lookups stay scalar. */
#define BLOCK 64

typedef struct render_ctx {
    const pseq_world_map_t *m;
    const pseq_rig_cube_t *cube;
    const float *rgb;
    float M[9];
    float w[3];
    float row_time, ref_row;
    int rolling;
} render_ctx_t;

/* Face and position in texel units of n directions (not necessarily unit):
 * x = N/2 + (2N/π)·atan(d_a/|d_m|), equi-angular. */
static inline void project_block(size_t n, float N, const float *dx, const float *dy, const float *dz, int *face,
                                 float *px, float *py)
{
    const float scale = N * 0.63661977236758134f; /* N·2/π */
    for (size_t k = 0; k < n; k++) {
        float ax = fabsf(dx[k]), ay = fabsf(dy[k]), az = fabsf(dz[k]);
        int isx = ax >= ay && ax >= az, isy = !isx && ay >= az;
        float major = isx ? ax : isy ? ay : az;
        float dm = isx ? dx[k] : isy ? dy[k] : dz[k];
        float da = isx ? dy[k] : isy ? dz[k] : dx[k];
        float db = isx ? dz[k] : isy ? dx[k] : dy[k];
        face[k] = 2 * (isx ? 0 : isy ? 1 : 2) + (dm < 0);
        float inv = 1.0f / major;
        px[k] = pseq_fast_atan(da * inv) * scale + 0.5f * N;
        py[k] = pseq_fast_atan(db * inv) * scale + 0.5f * N;
    }
}

PSEQ_VECTOR_KERNEL
static void render_block(const render_ctx_t *c, size_t t0, size_t n, float *o)
{
    float dx[BLOCK], dy[BLOCK], dz[BLOCK], px[BLOCK], py[BLOCK];
    int face[BLOCK];
    const float *M = c->M;
    const float *dirs = c->m->dirs + 3 * t0;
    const pseq_rig_cube_t *cube = c->cube;
    const float N = (float)cube->n;
    for (size_t k = 0; k < n; k++) {
        float a = dirs[3 * k], b = dirs[3 * k + 1], e = dirs[3 * k + 2];
        dx[k] = M[0] * a + M[1] * b + M[2] * e;
        dy[k] = M[3] * a + M[4] * b + M[5] * e;
        dz[k] = M[6] * a + M[7] * b + M[8] * e;
    }
    project_block(n, N, dx, dy, dz, face, px, py);
    const int side = (int)cube->side, hi = (int)cube->n - 1;
    if (c->rolling) {
        float dt[BLOCK];
        int at[BLOCK];
        for (size_t k = 0; k < n; k++) { /* the texel holding the direction */
            int i = (int)px[k], j = (int)py[k];
            i = i > hi ? hi : i;
            j = j > hi ? hi : j;
            at[k] = (int)pseq_rig_cube_texel(cube, (uint32_t)face[k], i, j);
        }
        const float *rgb = c->rgb;
        for (size_t k = 0; k < n; k++)
            dt[k] = rgb[PSEQ_CUBE_STRIDE * (size_t)at[k] + 3];
        /* NaN: no row saw this direction (the filled blind spot). */
        size_t k = 0;
#if defined(__SSE2__)
        for (; k + 4 <= n; k += 4) {
            __m128 row = _mm_loadu_ps(dt + k);
            __m128 v = _mm_mul_ps(_mm_sub_ps(row, _mm_set1_ps(c->ref_row)), _mm_set1_ps(c->row_time));
            _mm_storeu_ps(dt + k, _mm_and_ps(v, _mm_cmpeq_ps(row, row)));
        }
#endif
        for (; k < n; k++)
            dt[k] = dt[k] == dt[k] ? (dt[k] - c->ref_row) * c->row_time : 0.0f;
        /* The row's own direction: d − dt·(ω × d), first order in the
         * rotation (world_map.h), then projected again. */
        for (k = 0; k < n; k++) {
            float ex = -dt[k] * (c->w[1] * dz[k] - c->w[2] * dy[k]);
            float ey = -dt[k] * (c->w[2] * dx[k] - c->w[0] * dz[k]);
            float ez = -dt[k] * (c->w[0] * dy[k] - c->w[1] * dx[k]);
            dx[k] += ex;
            dy[k] += ey;
            dz[k] += ez;
        }
        project_block(n, N, dx, dy, dz, face, px, py);
    }
    /* Bilinear lookups (pseq_rig_cube_sample_at): first every texel's
     * corner and weights (branch-free, in vector lanes), then the loads: a
     * texel's RGB and pad are one 16-byte load, so a lookup is four loads
     * and four multiply-adds. */
    int at[BLOCK];
    float wx[BLOCK], wy[BLOCK];
    size_t k = 0;
#if defined(__SSE2__)
    { /* four at a time in SSE2 (GCC will not if-convert these clamps); the
       * texel index (pseq_rig_cube_texel) is exact in floats (below 2^24) */
        const __m128 half = _mm_set1_ps(0.5f), one = _mm_set1_ps(1.0f), zero = _mm_setzero_ps();
        const __m128 lo = _mm_set1_ps(-1.0f), top = _mm_set1_ps((float)hi), fside = _mm_set1_ps((float)side);
        const __m128 fface = _mm_set1_ps((float)side * (float)side);
        for (; k + 4 <= n; k += 4) {
            __m128 fx = _mm_sub_ps(_mm_loadu_ps(px + k), half), fy = _mm_sub_ps(_mm_loadu_ps(py + k), half);
            /* floor for fx >= -1, then clamped to [-1, N − 1] */
            __m128 i = _mm_sub_ps(_mm_cvtepi32_ps(_mm_cvttps_epi32(_mm_add_ps(fx, one))), one);
            __m128 j = _mm_sub_ps(_mm_cvtepi32_ps(_mm_cvttps_epi32(_mm_add_ps(fy, one))), one);
            i = _mm_min_ps(_mm_max_ps(i, lo), top);
            j = _mm_min_ps(_mm_max_ps(j, lo), top);
            _mm_storeu_ps(wx + k, _mm_min_ps(_mm_max_ps(_mm_sub_ps(fx, i), zero), one));
            _mm_storeu_ps(wy + k, _mm_min_ps(_mm_max_ps(_mm_sub_ps(fy, j), zero), one));
            __m128 f = _mm_cvtepi32_ps(_mm_loadu_si128((const __m128i *)(const void *)(face + k)));
            __m128 t = _mm_add_ps(_mm_add_ps(_mm_mul_ps(f, fface), _mm_mul_ps(_mm_add_ps(j, one), fside)),
                                  _mm_add_ps(i, one));
            _mm_storeu_si128((__m128i *)(void *)(at + k), _mm_cvtps_epi32(t));
        }
    }
#endif
    for (; k < n; k++) {
        float fx = px[k] - 0.5f, fy = py[k] - 0.5f;
        int i = (int)(fx + 1.0f) - 1, j = (int)(fy + 1.0f) - 1; /* floor for fx >= -1 */
        i = i < -1 ? -1 : i > hi ? hi : i;
        j = j < -1 ? -1 : j > hi ? hi : j;
        float u = fx - (float)i, v = fy - (float)j;
        wx[k] = u < 0 ? 0 : u > 1 ? 1 : u;
        wy[k] = v < 0 ? 0 : v > 1 ? 1 : v;
        at[k] = (int)pseq_rig_cube_texel(cube, (uint32_t)face[k], i, j);
    }
    const float *rgb = c->rgb;
    for (k = 0; k < n; k++) {
#if defined(__SSE2__)
        const float *p00 = rgb + PSEQ_CUBE_STRIDE * (size_t)at[k];
        const float *p01 = p00 + PSEQ_CUBE_STRIDE * (size_t)side;
        float ux = wx[k], uy = wy[k];
        __m128 v = _mm_mul_ps(_mm_loadu_ps(p00), _mm_set1_ps((1 - ux) * (1 - uy)));
        v = _mm_add_ps(v, _mm_mul_ps(_mm_loadu_ps(p00 + PSEQ_CUBE_STRIDE), _mm_set1_ps(ux * (1 - uy))));
        v = _mm_add_ps(v, _mm_mul_ps(_mm_loadu_ps(p01), _mm_set1_ps((1 - ux) * uy)));
        v = _mm_add_ps(v, _mm_mul_ps(_mm_loadu_ps(p01 + PSEQ_CUBE_STRIDE), _mm_set1_ps(ux * uy)));
        float r[4];
        _mm_storeu_ps(r, v);
        o[3 * k] = r[0], o[3 * k + 1] = r[1], o[3 * k + 2] = r[2];
#else
        (void)at, (void)wx, (void)wy;
        pseq_rig_cube_sample_at(cube, rgb, (uint32_t)face[k], px[k], py[k], o + 3 * k);
#endif
    }
}

void pseq_world_map_render(const pseq_world_map_t *m, const pseq_rig_cube_t *cube, const float *cube_rgb,
                           const pseq_frame_motion_t *mo, size_t t0, size_t t1, float *out)
{
    render_ctx_t c;
    c.m = m;
    c.cube = cube;
    c.rgb = cube_rgb;
    /* World → rig at t_ref. */
    double inv[4], rot[9];
    pseq_quat_conjugate(mo->rig_to_world, inv);
    pseq_quat_to_matrix(inv, rot);
    for (int k = 0; k < 9; k++)
        c.M[k] = (float)rot[k];
    c.rolling = mo->rolling && cube->row;
    for (int k = 0; k < 3; k++)
        c.w[k] = (float)mo->omega_rig[k];
    c.row_time = (float)mo->row_time_us;
    c.ref_row = (float)mo->ref_row;
    for (size_t t = t0; t < t1; t += BLOCK)
        render_block(&c, t, t1 - t < BLOCK ? t1 - t : BLOCK, out + 3 * (t - t0));
}
