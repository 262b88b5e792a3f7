/* env_light.c — environment1D as a sampled light (pseq_env_light.h).
 *
 * Tables sit at evenly spaced positions z_j on the capture axis and tabulate
 * L(A_j, d) = environment1D(A_j, d) at the axis points A_j, so in the
 * reprojected mode each already carries the single-viewpoint correction and
 * the parallax of near sources; a shading point uses the two tables around
 * its own axial position, blended linearly (spec/environment1d.md §7). Off
 * the axis the true light shifts with parallax, so a small share of the
 * path-wide mean table keeps every direction that is bright anywhere along
 * the path reachable; BSDF sampling and MIS cover the rest. */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "env_internal.h"
#include "pseq_env_light.h"
#include "libformat/util/vecmath.h"

struct pseq_env_light {
    const pseq_env1d_t *e;
    pseq_dir_tables_t *tables;
    pseq_source_sampler_t sampler;
    pseq_point_source_t sources[PSEQ_LIGHT_MAX_SOURCES];
    pseq_light_t light;
    int searched;            /* sources were looked for (not given, not the single mode) */
    int known;               /* the caller gave the sources */
    int other_lookup;        /* radiance from another lookup (a probe set's), not environment1D */
    uint64_t key;            /* of the light-tables record (env_light_store.c) */
    int origin;              /* PSEQ_ENV_LIGHT_BUILT etc. */
    pseq_payload_t stored;   /* the record mapped, when origin is PSEQ_ENV_LIGHT_STORED */
};

/* The stored sources are read as pseq_point_source_t in place. */
_Static_assert(sizeof(pseq_point_source_t) == sizeof(pseq_light_source_t), "source layout");
_Static_assert(offsetof(pseq_point_source_t, radius_rad) == offsetof(pseq_light_source_t, radius_rad),
               "source layout");
_Static_assert(offsetof(pseq_point_source_t, power) == offsetof(pseq_light_source_t, power), "source layout");

static void viewpoint(const void *ctx, const double P[3], const double X[3], double V[3])
{
    pseq_env1d_apparent_viewpoint(ctx, P, X, V);
}

static void radiance(const void *ctx, const double P[3], const double d[3], float rgb[3])
{
    pseq_environment1d(ctx, P, d, rgb);
}

static void radiance_batch(const void *ctx, size_t n, const double *P, const double *d, float *rgb)
{
    pseq_environment1d_batch(ctx, n, P, d, rgb);
}

pseq_result_t pseq_env_light_create(pseq_env_light_t **out, const pseq_env1d_t *e, const pseq_env_light_options_t *o)
{
    *out = NULL;
    if (!e || !o || o->size < sizeof *o || o->max_tables < 1 || o->subsamples < 1 || o->threads < 1 ||
        o->global_weight >= 1)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_env_light_t *l = calloc(1, sizeof *l);
    if (!l)
        return PSEQ_ERR_OUT_OF_MEMORY;
    const pseq_env1d_config_t *cfg = pseq_env1d_config(e);
    const pseq_volume_t *vol = pseq_env_volume_record(pseq_env1d_volume(e));
    pseq_dir_tables_options_t t = PSEQ_DIR_TABLES_OPTIONS;
    pseq_env1d_axis(e, t.origin, t.axis, &t.z_first, &t.z_last);
    t.count = cfg->mode == PSEQ_ENV_SINGLE || vol->count < 2 ? 1 : vol->count < o->max_tables ? vol->count
                                                                                                : o->max_tables;
    /* cells of half a texel where the budget allows (latlong volumes of up
     * to 256 rows), so that a cell's density follows the bilinear lookup's
     * detail within each texel, not its mean over 2×2 texels (issue 14, on
     * one probe at 64 samples: relative RMS 0.045 → 0.027, and 0.030 → 0.017
     * with a small lamp); else about as fine as the volume's texels.
     * subsamples² taps per cell either way. */
    uint32_t rows = o->table_rows, coarse = rows;
    if (!rows) {
        double latlong_rows = vol->mapping == PSEQ_MAP_LATLONG ? vol->height : 0.63 * vol->height;
        coarse = (uint32_t)(latlong_rows / o->subsamples);
        coarse = coarse < 8 ? 8 : coarse > 256 ? 256 : coarse;
        int fine = vol->mapping == PSEQ_MAP_LATLONG && vol->height <= 256 && 2 * vol->height > coarse;
        rows = fine ? 2 * vol->height : coarse;
    }
    /* the tables stay within 5% of the volume's pixels (at least 2 MiB), so
     * the mapped volume remains nearly all a render holds: the fine cells go
     * first, then positions (not below 16), then coarser cells */
    double budget = fmax(2.0 * (1 << 20), 0.05 * (double)pseq_env_volume_pixel_bytes(pseq_env1d_volume(e)));
    for (;;) {
        double bytes = 4.0 * (2.0 * rows * rows + rows) * (t.count + 1);
        if (bytes <= budget)
            break;
        if (rows > coarse)
            rows = coarse;
        else if (t.count > 16)
            t.count = t.count / 2 > 16 ? t.count / 2 : 16;
        else if (rows > 8)
            rows /= 2;
        else
            break;
    }
    t.nv = rows;
    t.nu = 2 * rows;
    t.subsamples = o->subsamples;
    static const double up[3] = { 0, 1, 0 };
    pseq_quat_rotate(cfg->placement.rotate, up, t.pole);
    t.global_weight = o->global_weight >= 0 ? o->global_weight : cfg->mode == PSEQ_ENV_SINGLE ? 0.0 : 0.1;
    t.threads = o->threads;
    t.radiance_batch = o->radiance ? NULL : radiance_batch;
    pseq_radiance_fn fn = o->radiance ? o->radiance : radiance;
    const void *ctx = o->radiance ? o->radiance_ctx : (const void *)e;
    l->e = e;
    l->other_lookup = o->radiance != NULL;
    /* one probe at infinity has no parallax: its table holds exactly what
     * every point sees, and the cones would only take samples from it */
    int with_sources = o->find_sources && cfg->mode != PSEQ_ENV_SINGLE;
    l->known = with_sources && o->known_sources;
    l->searched = with_sources && !l->known;
    l->key = env_light_key(e, &t, l->searched);
    /* the tables and sources a light-tables record of the volume's file
     * holds for exactly this volume and these options (spec/format.md §6.11) */
    pseq_light_tables_t rec;
    int stale = 0;
    size_t n = 0;
    pseq_result_t rc;
    /* a record holds environment1D's tables, not another lookup's (a probe set's) */
    if (o->use_stored && !l->other_lookup && !l->known &&
        env_light_find_stored(e, &t, l->searched, l->key, &l->stored, &rec, &stale)) {
        if ((rc = pseq_dir_tables_from_record(&l->tables, &rec, fn, ctx))) {
            env_light_release(e, &l->stored);
            free(l);
            return rc;
        }
        l->origin = PSEQ_ENV_LIGHT_STORED;
        n = rec.source_count;
        memcpy(l->sources, rec.sources, n * sizeof *l->sources);
    } else {
        l->origin = stale ? PSEQ_ENV_LIGHT_REBUILT : PSEQ_ENV_LIGHT_BUILT;
        if ((rc = pseq_dir_tables_build(&l->tables, &t, fn, ctx))) {
            free(l);
            return rc;
        }
    }
    l->light.radiance = fn;
    l->light.ctx = ctx;
    l->light.radiance_batch = t.radiance_batch;
    l->light.tables = l->tables;
    if (with_sources) {
        if (l->known) {
            n = o->known_source_count < PSEQ_LIGHT_MAX_SOURCES ? o->known_source_count : PSEQ_LIGHT_MAX_SOURCES;
            memcpy(l->sources, o->known_sources, n * sizeof *l->sources);
        } else if (l->origin != PSEQ_ENV_LIGHT_STORED &&
                   (rc = pseq_env1d_find_sources(e, l->sources, PSEQ_LIGHT_MAX_SOURCES, &n))) {
            pseq_env_light_free(&l);
            return rc;
        }
        /* the most the cones take at a point; each point gives them what its
         * tables miss of the sources' power (light.c, cone_shares) */
        l->light.sources = l->sources;
        l->light.source_count = n;
        l->light.source_share = n ? 0.7 : 0;
        l->light.viewpoint = viewpoint;
        l->light.viewpoint_ctx = e;
        env_blob_sampler(e, &l->sampler);
        l->light.source_sampler = &l->sampler;
    }
    *out = l;
    return PSEQ_OK;
}

void pseq_env_light_free(pseq_env_light_t **l)
{
    if (l && *l) {
        pseq_dir_tables_free(&(*l)->tables);
        if ((*l)->origin == PSEQ_ENV_LIGHT_STORED)
            env_light_release((*l)->e, &(*l)->stored);
        free(*l);
        *l = NULL;
    }
}

int pseq_env_light_origin(const pseq_env_light_t *l)
{
    return l->origin;
}

uint64_t pseq_env_light_key(const pseq_env_light_t *l)
{
    return l->key;
}

pseq_result_t pseq_env_light_write(const pseq_env_light_t *l, pseq_writer_t *w)
{
    if (!l || !w || l->known || l->other_lookup)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_light_tables_t rec;
    memset(&rec, 0, sizeof rec);
    pseq_dir_tables_describe(l->tables, &rec);
    rec.version = ENV_LIGHT_TABLES_VERSION;
    rec.flags = l->searched ? PSEQ_LIGHT_TABLES_SOURCES_SEARCHED : 0;
    rec.volume_hash = pseq_env_volume_payload_hash(pseq_env1d_volume(l->e));
    rec.key = l->key;
    rec.source_count = (uint32_t)l->light.source_count;
    rec.sources = (const pseq_light_source_t *)(const void *)l->sources;
    return pseq_write_light_tables(w, &rec);
}

const pseq_light_t *pseq_env_light_get(const pseq_env_light_t *l)
{
    return &l->light;
}

size_t pseq_env_light_bytes(const pseq_env_light_t *l)
{
    return pseq_dir_tables_bytes(l->tables);
}
