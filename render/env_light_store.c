/* env_light_store.c — finding the light-tables record (spec/format.md
 * §6.11) that holds an environment light's set-up, so that a render maps
 * the tables instead of building them (spec/environment1d.md §7.3).
 *
 * A record is used only when it was made from this very volume (its
 * payload hash) for these very options: the key hashes everything the
 * tables and sources are a function of besides the pixels — the builder's
 * version, the lookup's mode, probe, placement and intensity, whether
 * sources were looked for, and the resolved table options. Any other record
 * is stale: it is never used, and the caller is told so. */
#include <string.h>

#include "env_internal.h"
#include "libformat/util/vecmath.h"
#include "pseq_records.h"

/* Doubles hold every integer here exactly, so the key is one array. */
uint64_t env_light_key(const pseq_env1d_t *e, const pseq_dir_tables_options_t *t, int sources)
{
    const pseq_env1d_config_t *c = pseq_env1d_config(e);
    double k[40], axis[3];
    size_t n = 0;
    memcpy(axis, t->axis, sizeof axis);
    pseq_normalize3(axis); /* as the builder stores it */
    k[n++] = ENV_LIGHT_TABLES_VERSION;
    k[n++] = c->mode;
    k[n++] = c->mode == PSEQ_ENV_SINGLE ? pseq_env1d_probe_at(e, t->origin) : 0;
    for (int i = 0; i < 3; i++)
        k[n++] = c->placement.translate[i];
    for (int i = 0; i < 4; i++)
        k[n++] = c->placement.rotate[i];
    k[n++] = c->placement.scale;
    k[n++] = c->intensity;
    k[n++] = sources;
    for (int i = 0; i < 3; i++) {
        k[n++] = t->origin[i];
        k[n++] = axis[i];
        k[n++] = t->pole[i];
    }
    k[n++] = t->z_first;
    k[n++] = t->z_last;
    k[n++] = t->count;
    k[n++] = t->nu;
    k[n++] = t->nv;
    k[n++] = t->subsamples;
    k[n++] = t->global_weight;
    return pseq_hash64(k, n * sizeof *k);
}

/* The record's own fields against the options, bit for bit: a matching key
 * with other fields is a forged or colliding record. */
static int fields_match(const pseq_light_tables_t *r, const pseq_dir_tables_options_t *t, int sources)
{
    double axis[3];
    memcpy(axis, t->axis, sizeof axis);
    pseq_normalize3(axis);
    return r->count == t->count && r->nu == t->nu && r->nv == t->nv && r->subsamples == t->subsamples &&
           memcmp(r->origin, t->origin, sizeof r->origin) == 0 && memcmp(r->axis, axis, sizeof axis) == 0 &&
           memcmp(r->pole, t->pole, sizeof r->pole) == 0 && r->z_first == t->z_first && r->z_last == t->z_last &&
           r->global_weight == t->global_weight && r->source_count <= PSEQ_LIGHT_MAX_SOURCES &&
           !!(r->flags & PSEQ_LIGHT_TABLES_SOURCES_SEARCHED) == !!sources && (sources || r->source_count == 0);
}

int env_light_find_stored(const pseq_env1d_t *e, const pseq_dir_tables_options_t *t, int sources, uint64_t key,
                          pseq_payload_t *payload, pseq_light_tables_t *rec, int *stale)
{
    const pseq_env_volume_t *v = pseq_env1d_volume(e);
    pseq_reader_t *r = v->reader;
    *stale = 0;
    if (!r)
        return 0;
    size_t i = 0;
    /* the records are neither per camera nor per frame: an exact search (O(log n)) */
    while (pseq_reader_find(r, PSEQ_KIND_LIGHT_TABLES, PSEQ_NO_CAMERA, PSEQ_NO_FRAME, i, &i) == PSEQ_OK) {
        pseq_payload_t p;
        memset(&p, 0, sizeof p);
        /* load verifies the payload hash; parse_any the layout and every
         * number (CDFs included), before anything is trusted */
        if (pseq_reader_load(r, i, &p) == PSEQ_OK) {
            if (pseq_parse_any(PSEQ_KIND_LIGHT_TABLES, &p, NULL) == PSEQ_OK &&
                pseq_parse_light_tables(&p, rec) == PSEQ_OK && rec->version == ENV_LIGHT_TABLES_VERSION &&
                rec->volume_hash == v->payload_hash && rec->key == key && fields_match(rec, t, sources)) {
                *payload = p;
                return 1;
            }
            pseq_payload_release(r, &p);
        }
        *stale = 1;
        i++;
    }
    return 0;
}

void env_light_release(const pseq_env1d_t *e, pseq_payload_t *payload)
{
    pseq_payload_release(pseq_env1d_volume(e)->reader, payload);
}
