/* world_map.c — the second resampling stage (see world_map.h). */
#include "world_map.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pseq_mapping.h"
#include "pseq_math.h"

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

void pseq_world_map_render(const pseq_world_map_t *m, const pseq_rig_cube_t *cube, const float *cube_rgb,
                           const pseq_frame_motion_t *mo, size_t t0, size_t t1, float *out)
{
    /* World → rig at t_ref. */
    double inv[4], rot[9];
    pseq_quat_conjugate(mo->rig_to_world, inv);
    pseq_quat_to_matrix(inv, rot);
    float M[9];
    for (int k = 0; k < 9; k++)
        M[k] = (float)rot[k];
    const int rolling = mo->rolling && cube->row;
    const float w0 = (float)mo->omega_rig[0], w1 = (float)mo->omega_rig[1], w2 = (float)mo->omega_rig[2];
    const float row_time = (float)mo->row_time_us, ref_row = (float)mo->ref_row;
    for (size_t t = t0; t < t1; t++) {
        const float *dw = m->dirs + 3 * t;
        float d[3] = { M[0] * dw[0] + M[1] * dw[1] + M[2] * dw[2], M[3] * dw[0] + M[4] * dw[1] + M[5] * dw[2],
                       M[6] * dw[0] + M[7] * dw[1] + M[8] * dw[2] };
        if (rolling) {
            uint32_t face;
            float x, y;
            pseq_rig_cube_locate(cube->n, d, &face, &x, &y);
            int i = (int)x, j = (int)y;
            if (i > (int)cube->n - 1)
                i = (int)cube->n - 1;
            if (j > (int)cube->n - 1)
                j = (int)cube->n - 1;
            float row = cube->row[pseq_rig_cube_texel(cube, face, i, j)];
            if (row == row) { /* not NaN: the direction was seen by a row */
                float dt = (row - ref_row) * row_time;
                float c0 = w1 * d[2] - w2 * d[1], c1 = w2 * d[0] - w0 * d[2], c2 = w0 * d[1] - w1 * d[0];
                d[0] -= dt * c0;
                d[1] -= dt * c1;
                d[2] -= dt * c2;
            }
        }
        pseq_rig_cube_sample(cube, cube_rgb, d, out + 3 * t);
    }
}
