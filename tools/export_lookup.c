/* export_lookup.c — the lighting volume's radiance: environment1D in its
 * reprojected mode (render/pseq_env.h; the paper's Eq. 5 ray projection with
 * the single-viewpoint offset and trilinear interpolation) over the file's
 * probe volume, placed as recorded (the volume's world frame). */
#include "export_lookup.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pseq_env.h"

struct export_lookup {
    pseq_env_volume_t *volume;
    pseq_env1d_t *env;
};

pseq_result_t export_lookup_open(export_lookup_t **out, pseq_reader_t *r, char message[512])
{
    *out = NULL;
    const char *path = pseq_reader_path(r);
    export_lookup_t *l = calloc(1, sizeof *l);
    if (!l) {
        snprintf(message, 512, "%s: out of memory", path);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    /* A compressed volume cannot be mapped; it is decoded for the lookup. */
    pseq_result_t rc = pseq_env_volume_open(&l->volume, path, 0, PSEQ_ENV_ALLOW_DECODE);
    if (rc) {
        const char *why = *pseq_env_volume_message(l->volume) ? pseq_env_volume_message(l->volume) : pseq_strerror(rc);
        if (strstr(why, path)) /* its messages name the file already */
            snprintf(message, 512, "%s", why);
        else
            snprintf(message, 512, "%s: %s", path, why);
        export_lookup_close(&l);
        return rc;
    }
    pseq_env1d_config_t config = PSEQ_ENV1D_CONFIG;
    config.mode = PSEQ_ENV_REPROJECTED;
    char why[256];
    if ((rc = pseq_env1d_create(&l->env, l->volume, &config, why))) {
        snprintf(message, 512, "%s: environment1D: %s", path, why);
        export_lookup_close(&l);
        return rc;
    }
    *out = l;
    return PSEQ_OK;
}

void export_lookup_close(export_lookup_t **l)
{
    if (!l || !*l)
        return;
    pseq_env1d_destroy(&(*l)->env);
    pseq_env_volume_close(&(*l)->volume);
    free(*l);
    *l = NULL;
}

pseq_result_t export_lookup_radiance(void *user, const double p[3], const double *dirs, size_t n, float *rgb)
{
    /* one point, many directions: the batch lookup in blocks, the point repeated */
    enum { BLOCK = 256 };
    const export_lookup_t *l = user;
    double points[3 * BLOCK];
    for (size_t i = 0; i < BLOCK; i++)
        memcpy(points + 3 * i, p, 3 * sizeof *p);
    for (size_t i = 0; i < n; i += BLOCK)
        pseq_environment1d_batch(l->env, n - i < BLOCK ? n - i : BLOCK, points, dirs + 3 * i, rgb + 3 * i);
    return PSEQ_OK;
}
