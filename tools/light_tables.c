/* light_tables.c — `pseq convert IN OUT --light-tables[=SCENE]` and `pseq
 * assemble --light-tables[=SCENE]`: OUT is IN with the light-tables records
 * (spec/format.md §6.11) of a light built once, so that every later render,
 * frame or farm task maps the light's set-up instead of building it
 * (spec/environment1d.md §7.4). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "cli.h"
#include "libformat/util/parallel.h"
#include "light_tables.h"
#include "metadata.h"
#include "render/pseq_env_light.h"
#include "render/scene_file.h"

#define MAX_LIGHTS 64 /* distinct lights of one scene's frames stored at most */

typedef struct lights {
    pseq_env1d_t *e[MAX_LIGHTS];
    pseq_env_light_t *l[MAX_LIGHTS];
    uint64_t key[MAX_LIGHTS];
    size_t count;
} lights_t;

static void lights_free(lights_t *s)
{
    for (size_t i = 0; i < s->count; i++) {
        pseq_env_light_free(&s->l[i]);
        pseq_env1d_destroy(&s->e[i]);
    }
    s->count = 0;
}

/* Keep a light unless one of the same key is kept already (frames of a
 * scene whose light does not change). */
static void lights_add(lights_t *s, pseq_env1d_t *e, pseq_env_light_t *l)
{
    uint64_t k = pseq_env_light_key(l);
    for (size_t i = 0; i < s->count; i++)
        if (s->key[i] == k) {
            pseq_env_light_free(&l);
            pseq_env1d_destroy(&e);
            return;
        }
    s->e[s->count] = e, s->l[s->count] = l, s->key[s->count++] = k;
}

static int kept(const lights_t *s, uint64_t key)
{
    for (size_t i = 0; i < s->count; i++)
        if (s->key[i] == key)
            return 1;
    return 0;
}

/* Copy IN's records but the light-tables records OUT replaces: those for a
 * key written anew, and stale ones (for no volume IN holds). */
static pseq_result_t copy_records(pseq_reader_t *r, pseq_writer_t *w, const lights_t *s, uint64_t *dropped,
                                  const char *in)
{
    size_t n = pseq_reader_count(r);
    for (size_t i = 0; i < n; i++) {
        pseq_record_info_t info;
        pseq_result_t rc = pseq_reader_info(r, i, &info);
        if (rc)
            return rc;
        if (info.kind == PSEQ_KIND_LIGHT_TABLES) {
            pseq_payload_t p;
            pseq_light_tables_t t;
            int drop = 1;
            if (pseq_reader_load(r, i, &p) == PSEQ_OK) {
                if (pseq_parse_light_tables(&p, &t) == PSEQ_OK && !kept(s, t.key)) {
                    size_t v = 0;
                    while (pseq_reader_find(r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, v, &v) == PSEQ_OK) {
                        pseq_record_info_t vi;
                        if (pseq_reader_info(r, v, &vi) == PSEQ_OK && vi.payload_hash == t.volume_hash)
                            drop = 0;
                        v++;
                    }
                }
                pseq_payload_release(r, &p);
            }
            if (drop) {
                ++*dropped;
                continue;
            }
        }
        if ((rc = pseq_writer_copy(w, r, i))) {
            cli_error("%s: record %zu: %s", in, i, pseq_reader_message(r));
            return rc;
        }
    }
    return PSEQ_OK;
}

/* The lights to store: the scene's, frame by frame, or the default light of
 * IN's volume (environment1D reprojected, default tables and sources). */
static int make_lights(const char *in, const char *scene, pseq_env_volume_t *v, lights_t *s, scene_file_t *sf)
{
    int threads = pseq_cpu_count();
    char msg[512];
    if (!scene) {
        pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
        pseq_env_light_options_t lo = PSEQ_ENV_LIGHT_OPTIONS;
        lo.threads = threads;
        lo.use_stored = 0;
        pseq_env1d_t *e = NULL;
        pseq_env_light_t *l = NULL;
        if (pseq_env1d_create(&e, v, &cfg, msg) || pseq_env_light_create(&l, e, &lo)) {
            cli_error("%s: light: %s", in, e ? "out of memory" : msg);
            pseq_env1d_destroy(&e);
            return -1;
        }
        lights_add(s, e, l);
        return 0;
    }
    if (scene_file_load(scene, NULL, sf, msg)) {
        cli_error("%s", msg);
        return -1;
    }
    if (pseq_env_volume_payload_hash(sf->volume) != pseq_env_volume_payload_hash(v)) {
        cli_error("%s: its light's volume is not the volume of %s", scene, in);
        return -1;
    }
    for (int64_t f = sf->frame_first; f <= sf->frame_last; f++) {
        pseq_env1d_t *e = NULL;
        pseq_env_light_t *l = NULL;
        if (s->count == MAX_LIGHTS) {
            cli_error("%s: more than %d distinct lights over its frames", scene, MAX_LIGHTS);
            return -1;
        }
        if (scene_file_frame_light(sf, f, threads, &e, &l, msg)) {
            cli_error("%s", msg);
            return -1;
        }
        lights_add(s, e, l);
    }
    return 0;
}

int light_tables_convert(const char *in, const char *out, const char *scene, uint32_t flags, int quiet,
                         const char *tool, int argc, char **argv)
{
    pseq_env_volume_t *v = NULL;
    pseq_reader_t *r = NULL;
    pseq_writer_t *w = NULL;
    scene_file_t sf;
    memset(&sf, 0, sizeof sf);
    lights_t s = { .count = 0 };
    int rc = CLI_FAILED;
    if (pseq_env_volume_open(&v, in, 0, PSEQ_ENV_ALLOW_DECODE)) {
        cli_error("%s: %s", in, pseq_env_volume_message(v));
        goto done;
    }
    if (pseq_reader_open(&r, in, NULL, PSEQ_OPEN_STREAM)) {
        cli_error("%s: %s", in, pseq_reader_message(r));
        goto done;
    }
    /* OUT is opened first: an unwritable one fails before the build */
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.flags = flags;
    if (pseq_writer_open(&w, out, NULL, &wo)) {
        cli_error("%s: %s", out, w ? pseq_writer_message(w) : "out of memory");
        goto done;
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    if (make_lights(in, scene, v, &s, &sf))
        goto done;
    clock_gettime(CLOCK_MONOTONIC, &t1);
    uint64_t dropped = 0;
    if (copy_records(r, w, &s, &dropped, in))
        goto done;
    uint64_t tables_from = pseq_writer_bytes(w);
    for (size_t i = 0; i < s.count; i++)
        if (pseq_env_light_write(s.l[i], w)) {
            cli_error("%s: %s", out, pseq_writer_message(w));
            goto done;
        }
    uint64_t tables_bytes = pseq_writer_bytes(w) - tables_from;
    if ((tool && metadata_write_provenance(w, tool, "pseq", argc, argv, in)) || pseq_writer_finish(w)) {
        cli_error("%s: %s", out, pseq_writer_message(w));
        goto done;
    }
    if (!quiet)
        printf("%s: %llu records copied (%llu stale or replaced light-tables records left out), %zu light-tables "
               "record%s, %.1f MiB, built in %.2f s\n",
               out, (unsigned long long)pseq_reader_count(r) - dropped, (unsigned long long)dropped, s.count,
               s.count == 1 ? "" : "s", tables_bytes / (1024.0 * 1024.0),
               (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec));
    rc = CLI_OK;
done:
    pseq_writer_close(&w); /* an unfinished OUT.partial goes with it */
    lights_free(&s);
    if (scene)
        scene_file_free(&sf);
    pseq_reader_close(&r);
    pseq_env_volume_close(&v);
    return rc;
}
