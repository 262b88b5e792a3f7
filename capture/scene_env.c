/* scene_env.c — the scene's distant environment: bilinear latlong lookups
 * and the order-2 spherical-harmonic irradiance diffuse surfaces reflect
 * (spec/sim-scene.md §3.1, §4). */
#include <math.h>

#include "pseq_image.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "scene_internal.h"

/* Real spherical harmonics Y_lm, l ≤ 2, of a unit vector (Ramamoorthi &
 * Hanrahan 2001, eq. 3), and the clamped-cosine factors Â_l. */
static void sh_basis(const double d[3], double y[9])
{
    double x = d[0], yy = d[1], z = d[2];
    y[0] = 0.282094791773878;
    y[1] = 0.488602511902920 * yy;
    y[2] = 0.488602511902920 * z;
    y[3] = 0.488602511902920 * x;
    y[4] = 1.092548430592079 * x * yy;
    y[5] = 1.092548430592079 * yy * z;
    y[6] = 0.315391565252520 * (3 * z * z - 1);
    y[7] = 1.092548430592079 * x * z;
    y[8] = 0.546274215296040 * (x * x - yy * yy);
}

static const double cosine_lobe[9] = { PSEQ_PI,
                                       2 * PSEQ_PI / 3, 2 * PSEQ_PI / 3, 2 * PSEQ_PI / 3,
                                       PSEQ_PI / 4, PSEQ_PI / 4, PSEQ_PI / 4, PSEQ_PI / 4, PSEQ_PI / 4 };

/* World direction → map direction: R_y(−rotate)·d. */
static void to_map(const scene_environment_t *env, const double d[3], double m[3])
{
    m[0] = d[0] * env->cos_rot + d[2] * env->sin_rot;
    m[1] = d[1];
    m[2] = -d[0] * env->sin_rot + d[2] * env->cos_rot;
}

static void from_map(const scene_environment_t *env, const double m[3], double d[3])
{
    d[0] = m[0] * env->cos_rot - m[2] * env->sin_rot;
    d[1] = m[1];
    d[2] = m[0] * env->sin_rot + m[2] * env->cos_rot;
}

void scene_env_lookup(const scene_environment_t *env, const double d[3], float rgb[3])
{
    if (env->width == 0) {
        rgb[0] = env->color[0];
        rgb[1] = env->color[1];
        rgb[2] = env->color[2];
        return;
    }
    /* libformat's one bilinear lookup (spec/conventions.md §6): pixel
     * centres at ((x+0.5)/W, (y+0.5)/H), wrapping round the sphere. */
    const pseq_image_t img = { PSEQ_MAP_LATLONG, NULL, env->width, env->height, 3, 0, 0, env->pixels, NULL,
                               NULL, NULL };
    double m[3];
    to_map(env, d, m);
    pseq_image_lookup(&img, m, rgb);
}

void scene_env_irradiance(const scene_environment_t *env, const double n[3], float rgb[3])
{
    double y[9];
    sh_basis(n, y);
    for (int c = 0; c < 3; c++) {
        double e = 0;
        for (int k = 0; k < 9; k++)
            e += env->sh[k][c] * y[k];
        rgb[c] = (float)(e > 0 ? e : 0);
    }
}

void scene_env_project_sh(scene_environment_t *env)
{
    double acc[9][3] = { { 0 } };
    if (env->width == 0) {
        /* Only L_00 of a constant is non-zero: c·∫Y_00 dω = c·4π·Y_00. */
        for (int c = 0; c < 3; c++)
            acc[0][c] = env->color[c] * 4 * PSEQ_PI * 0.282094791773878;
    } else {
        for (uint32_t py = 0; py < env->height; py++) {
            /* Latlong texels of a row share their solid angle. */
            double dw = pseq_mapping_texel_solid_angle(PSEQ_MAP_LATLONG, env->width, env->height, 0, py);
            for (uint32_t px = 0; px < env->width; px++) {
                double m[3], d[3], y[9];
                pseq_mapping_direction(PSEQ_MAP_LATLONG, (px + 0.5) / env->width, (py + 0.5) / env->height, m);
                from_map(env, m, d);
                sh_basis(d, y);
                const float *p = env->pixels + 3 * ((size_t)py * env->width + px);
                for (int k = 0; k < 9; k++)
                    for (int c = 0; c < 3; c++)
                        acc[k][c] += p[c] * y[k] * dw;
            }
        }
    }
    for (int k = 0; k < 9; k++)
        for (int c = 0; c < 3; c++)
            env->sh[k][c] = cosine_lobe[k] * acc[k][c];
}
