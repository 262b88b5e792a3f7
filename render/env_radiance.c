/* env_radiance.c — the lighting volume's radiance: environment1D in its
 * reprojected mode (render/pseq_env.h; the paper's Eq. 5 ray projection with
 * the single-viewpoint offset and trilinear interpolation) over the file's
 * probe volume, placed as recorded (the volume's world frame). */
#include "env_radiance.h"

#include <stdlib.h>
#include <string.h>

#include "libformat/util/message.h"
#include "pseq_env.h"

struct env_radiance {
    pseq_env_volume_t *volume;
    pseq_env1d_t *env;
};

pseq_result_t env_radiance_open(env_radiance_t **out, pseq_reader_t *r, char message[512])
{
    *out = NULL;
    const char *path = pseq_reader_path(r);
    env_radiance_t *l = calloc(1, sizeof *l);
    if (!l) {
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory", path);
    }
    /* A compressed volume cannot be mapped; it is decoded for the lookup. */
    pseq_result_t rc = pseq_env_volume_open(&l->volume, path, 0, PSEQ_ENV_ALLOW_DECODE);
    if (rc) {
        const char *why = *pseq_env_volume_message(l->volume) ? pseq_env_volume_message(l->volume) : pseq_strerror(rc);
        if (strstr(why, path)) /* its messages name the file already */
            pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s", why);
        else
            pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: %s", path, why);
        env_radiance_close(&l);
        return rc;
    }
    pseq_env1d_config_t config = PSEQ_ENV1D_CONFIG;
    config.mode = PSEQ_ENV_REPROJECTED;
    char why[256];
    if ((rc = pseq_env1d_create(&l->env, l->volume, &config, why))) {
        pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: environment1D: %s", path, why);
        env_radiance_close(&l);
        return rc;
    }
    *out = l;
    return PSEQ_OK;
}

void env_radiance_close(env_radiance_t **l)
{
    if (!l || !*l)
        return;
    pseq_env1d_destroy(&(*l)->env);
    pseq_env_volume_close(&(*l)->volume);
    free(*l);
    *l = NULL;
}

pseq_result_t env_radiance_fn(void *user, const double p[3], const double *dirs, size_t n, float *rgb)
{
    /* one point, many directions: the batch lookup in blocks, the point repeated */
    enum { BLOCK = 256 };
    const env_radiance_t *l = user;
    double points[3 * BLOCK];
    for (size_t i = 0; i < BLOCK; i++)
        memcpy(points + 3 * i, p, 3 * sizeof *p);
    for (size_t i = 0; i < n; i += BLOCK)
        pseq_environment1d_batch(l->env, n - i < BLOCK ? n - i : BLOCK, points, dirs + 3 * i, rgb + 3 * i);
    return PSEQ_OK;
}

pseq_result_t pseq_lighting_bake(pseq_reader_t *r, const pseq_lighting_options_t *options, pseq_lighting_t *out,
                                 char message[512])
{
    memset(out, 0, sizeof *out);
    env_radiance_t *l = NULL;
    pseq_result_t rc = env_radiance_open(&l, r, message);
    if (rc)
        return rc;
    pseq_lighting_options_t o = *options;
    o.radiance_from_volume = 1; /* environment1D interpolates the volume's texels */
    char why[PSEQ_MESSAGE_SIZE];
    rc = pseq_lighting_compute(pseq_env_volume_record(l->volume), &o, env_radiance_fn, l, out, why);
    if (rc == PSEQ_ERR_LIMIT) /* the caller's own line */
        pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s", why);
    else if (rc)
        pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: %.400s", pseq_reader_path(r), why);
    env_radiance_close(&l);
    return rc;
}
