/* fig_common.c — see fig_common.h. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "capture/data_path.h"
#include "fig_common.h"
#include "libformat/util/vecmath.h"
#include "pseq_temp.h"
#include "signals.h"
#include "capture/rig.h"
#include "capture/sim_container.h"
#include "capture/simulate.h"
#include "capture/truth_volume.h"

int fig_option(int option, const cli_options_t *args, fig_options_t *o)
{
    const char *a = args->name, *v = args->value;
    int bad = 0;
    switch (option) {
    case 'q': o->quiet = 1; break;
    case 'o': o->output = v; break;
    case FIG_OPT_SCENE: o->scene = v; break;
    case FIG_OPT_VOLUME: o->volume = v; break;
    case FIG_OPT_PROBES: bad = cli_parse_int(v, a, 2, 100000, &o->probes); break;
    case FIG_OPT_PROBE_SIZE: bad = cli_parse_size(v, a, 1, 16384, &o->pw, &o->ph); break;
    case FIG_OPT_SUPERSAMPLE: bad = cli_parse_int(v, a, 1, 16, &o->supersample); break;
    case FIG_OPT_SIZE: bad = cli_parse_size(v, a, 1, 16384, &o->width, &o->height); break;
    case FIG_OPT_SAMPLES: bad = cli_parse_int(v, a, 1, 1 << 20, &o->samples); break;
    case FIG_OPT_SEED: bad = cli_parse_int(v, a, 0, 1ll << 53, &o->seed); break;
    case FIG_OPT_THREADS: bad = cli_parse_int(v, a, 0, 4096, &o->threads); break;
    case CLI_ARGUMENT: return cli_usage_error("unexpected argument '%s'", v), -1;
    default: return cli_limits_option(option, v, &o->limits);
    }
    return bad ? -1 : 1;
}

fig_capture_t fig_capture_of(const fig_options_t *o, int threads)
{
    fig_capture_t c = { (uint32_t)o->probes, o->pw, o->ph, (uint32_t)o->supersample, threads, o->quiet };
    return c;
}

int fig_open_volume(const fig_options_t *o, const fig_capture_t *cap, const char *scene_path, const char *figure,
                    const char *keep, fig_scratch_t *scratch, char *vol_path, pseq_env_volume_t **vol)
{
    char msg[512];
    if (o->volume) {
        snprintf(vol_path, PATH_MAX, "%s", o->volume);
    } else {
        if (fig_scratch_make(scratch, figure, keep))
            return -1;
        snprintf(vol_path, PATH_MAX, "%s", scratch->vol);
        if (fig_simulate_volume(scene_path, cap, scratch->sim, vol_path, msg)) {
            cli_error("%s", msg);
            return -1;
        }
    }
    if (pseq_env_volume_open(vol, vol_path, 0, PSEQ_ENV_ALLOW_DECODE)) {
        cli_error("%s", pseq_env_volume_message(*vol));
        return -1;
    }
    return 0;
}

pseq_render_options_t fig_render_options(const fig_options_t *o, int threads)
{
    pseq_render_options_t ro = PSEQ_RENDER_OPTIONS;
    ro.samples = (uint32_t)o->samples;
    ro.max_depth = 3;
    ro.seed = (uint64_t)o->seed;
    ro.threads = threads;
    return ro;
}

static void scene_radiance(const void *ctx, const double P[3], const double d[3], float rgb[3])
{
    pseq_scene_radiance(ctx, P, d, rgb);
}

void fig_path_frame(const pseq_scene_t *scene, fig_frame_t *f)
{
    double end[3];
    pseq_scene_path(scene, f->start, end);
    for (int i = 0; i < 3; i++) {
        f->along[i] = end[i] - f->start[i];
        f->mid[i] = 0.5 * (end[i] + f->start[i]);
    }
    f->length = pseq_normalize3(f->along);
    if (!(f->length > 0))
        f->along[0] = 0, f->along[1] = 0, f->along[2] = 1;
    double y[3] = { 0, 1, 0 }, k = pseq_dot3(y, f->along);
    for (int i = 0; i < 3; i++)
        f->up[i] = y[i] - k * f->along[i];
    if (!(pseq_normalize3(f->up) > 0))
        f->up[0] = 1, f->up[1] = 0, f->up[2] = 0;
    pseq_cross3(f->along, f->up, f->side);
}

void fig_point(const fig_frame_t *f, double a, double b, double c, double out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = f->mid[i] + a * f->along[i] + b * f->up[i] + c * f->side[i];
}

int fig_truth_light(const pseq_scene_t *scene, int threads, fig_truth_t *t, char message[512])
{
    memset(t, 0, sizeof *t);
    fig_frame_t f;
    fig_path_frame(scene, &f);
    pseq_dir_tables_options_t o = PSEQ_DIR_TABLES_OPTIONS;
    memcpy(o.origin, f.mid, sizeof o.origin);
    memcpy(o.axis, f.along, sizeof o.axis);
    o.z_first = -f.length / 2;
    o.z_last = f.length / 2;
    o.count = f.length > 0 ? 32 : 1;
    o.nu = 256;
    o.nv = 128;
    o.global_weight = 0.1;
    o.threads = threads;
    memcpy(o.pole, f.up, sizeof o.pole);
    if (pseq_dir_tables_build(&t->tables, &o, scene_radiance, scene)) {
        snprintf(message, 512, "ground truth: cannot tabulate the scene's light");
        return -1;
    }
    size_t n = pseq_scene_emitter_count(scene);
    if (n > 8)
        n = 8;
    for (size_t i = 0; i < n; i++) {
        pseq_scene_emitter_t e;
        pseq_scene_get_emitter(scene, i, &e);
        memcpy(t->emitters[i].center, e.center, sizeof e.center);
        memcpy(t->emitters[i].half_u, e.half_u, sizeof e.half_u);
        memcpy(t->emitters[i].half_v, e.half_v, sizeof e.half_v);
        memcpy(t->emitters[i].normal, e.normal, sizeof e.normal);
        memcpy(t->emitters[i].radiance, e.radiance, sizeof e.radiance);
    }
    t->light.radiance = scene_radiance;
    t->light.ctx = scene;
    t->light.tables = t->tables;
    t->light.emitters = t->emitters;
    t->light.emitter_count = n;
    t->light.emitter_share = 0.5;
    return 0;
}

void fig_truth_free(fig_truth_t *t)
{
    pseq_dir_tables_free(&t->tables);
}

typedef struct sim_progress {
    int quiet;
} sim_progress_t;

static void sim_progress(void *user, uint32_t done, uint32_t total)
{
    if (!((sim_progress_t *)user)->quiet)
        cli_progress("simulating", done, total);
}

int fig_simulate_volume(const char *scene_path, const fig_capture_t *c, const char *sim_path, const char *volume_path,
                        char message[512])
{
    pseq_rig_t rig;
    pseq_rig_paper(&rig);
    /* the raw camera frames are a by-product here: keep them small */
    pseq_rig_set_size(&rig, 32, 32);
    pseq_scene_t *scene = NULL;
    if (pseq_scene_load(scene_path, &scene, message))
        return -1;
    pseq_sim_options_t o;
    pseq_sim_options_default(&o);
    o.frames = c->frames;
    o.supersample = c->supersample;
    o.noise = 0;
    o.truth_latlong = 1;
    o.truth_width = c->width;
    o.truth_height = c->height;
    o.threads = (uint32_t)c->threads;
    pseq_sim_t *sim = NULL;
    int rc = -1;
    if (!pseq_sim_create(&rig, scene, &o, &sim, message)) {
        sim_progress_t p = { c->quiet };
        pseq_sim_output_t out = { .scene_path = scene_path, .command = "pseq fig9/fig7: simulated probe sequence",
                                  .zstd_level = 1, .overwrite = 1, .progress = sim_progress, .user = &p };
        if (!pseq_sim_write_container(sim, sim_path, &out, message))
            rc = truth_volume_write(sim_path, volume_path, message) ? -1 : 0;
        if (!c->quiet)
            cli_progress_done();
    }
    pseq_sim_free(&sim);
    pseq_scene_free(&scene);
    return rc;
}

int fig_volume_light(const pseq_env_volume_t *volume, int mode, int threads, pseq_env1d_t **e, pseq_env_light_t **l,
                     char message[512])
{
    pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
    cfg.mode = mode;
    char msg[256];
    if (pseq_env1d_create(e, volume, &cfg, msg)) {
        snprintf(message, 512, "light: %s", msg);
        return -1;
    }
    pseq_env_light_options_t lo = PSEQ_ENV_LIGHT_OPTIONS;
    lo.threads = threads;
    if (pseq_env_light_create(l, *e, &lo)) {
        snprintf(message, 512, "light: cannot build its sampling tables");
        pseq_env1d_destroy(e);
        return -1;
    }
    return 0;
}

int fig_default_scene(char *buf, char message[512])
{
    if (!pseq_data_file("sim-scene.json", buf, PATH_MAX)) {
        snprintf(message, 512, "%.400s: the default scene is not there (set PSEQ_DATA_DIR or give --scene)", buf);
        return -1;
    }
    return 0;
}

int fig_preflight(const cli_limits_t *limits, const fig_capture_t *c, const char *keep, const char *output,
                  double memory_bytes, double output_bytes)
{
    char sim_path[PATH_MAX];
    pseq_estimate_t e = { memory_bytes, output_bytes, output };
    if (c) {
        double texels = (double)c->width * c->height;
        snprintf(sim_path, sizeof sim_path, "%.4000s/sequence.pseq",
                 keep ? keep : getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
        e.memory_bytes += texels * 3 * sizeof(float) * ((double)c->frames + 1);
        e.output_bytes += texels * 3 * (2 + sizeof(float)) * (double)c->frames;
        e.output = sim_path;
    }
    return cli_preflight(limits, &e);
}

int fig_scratch_make(fig_scratch_t *s, const char *figure, const char *keep)
{
    memset(s, 0, sizeof *s);
    s->keep = keep != NULL;
    for (int i = 0; i < 3; i++)
        s->tickets[i] = -1;
    if (keep) {
        snprintf(s->dir, sizeof s->dir, "%s", keep);
    } else {
        snprintf(s->dir, sizeof s->dir, "%s/pseq-%s-XXXXXX", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp", figure);
        /* the folder's name is known once it exists: no signal between
         * making it and registering it (it would be left behind) */
        sigset_t was;
        signals_hold(&was);
        if (!mkdtemp(s->dir)) {
            signals_release(&was);
            cli_error("%s: cannot make a temporary folder", s->dir);
            s->dir[0] = 0;
            return -1;
        }
        snprintf(s->sim, sizeof s->sim, "%.4000s/sequence.pseq", s->dir);
        snprintf(s->vol, sizeof s->vol, "%.4000s/volume.pseq", s->dir);
        const char *paths[3] = { s->dir, s->sim, s->vol };
        for (int i = 0; i < 3; i++)
            s->tickets[i] = pseq_temp_register(paths[i]);
        signals_release(&was);
        return 0;
    }
    snprintf(s->sim, sizeof s->sim, "%.4000s/sequence.pseq", s->dir);
    snprintf(s->vol, sizeof s->vol, "%.4000s/volume.pseq", s->dir);
    return 0;
}

void fig_scratch_remove(fig_scratch_t *s)
{
    if (!s->dir[0] || s->keep)
        return;
    remove(s->sim);
    remove(s->vol);
    rmdir(s->dir);
    for (int i = 0; i < 3; i++)
        pseq_temp_forget(s->tickets[i]);
    s->dir[0] = 0;
}
