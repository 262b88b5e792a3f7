/* fig_common.h — what `pseq fig9` and `pseq fig7` share: the simulator's
 * scene as a ground-truth light, a probe sequence simulated through the
 * mirror sphere, and the synthetic objects placed along the capture path.
 * The figures' set-up is spec/environment1d.md §8. */
#ifndef PSEQ_TOOLS_FIG_COMMON_H
#define PSEQ_TOOLS_FIG_COMMON_H

#include <limits.h>
#include <stdint.h>

#include "cli.h"
#include "render/pseq_env.h"
#include "render/pseq_env_light.h"
#include "render/pseq_light.h"
#include "render/pseq_render.h"
#include "capture/scene.h"

/* The options both figures take (their usage texts list them); each sets
 * its own defaults first. */
typedef struct fig_options {
    const char *scene, *volume, *output;
    long long probes, supersample, samples, seed, threads;
    uint32_t pw, ph, width, height; /* probe size, render size */
    int quiet;
    cli_limits_t limits;
} fig_options_t;

enum {
    FIG_OPT_SCENE = CLI_OPT_COMMAND, FIG_OPT_VOLUME, FIG_OPT_PROBES, FIG_OPT_PROBE_SIZE, FIG_OPT_SUPERSAMPLE,
    FIG_OPT_SIZE, FIG_OPT_SAMPLES, FIG_OPT_SEED, FIG_OPT_THREADS,
    FIG_OPT_OWN /* a figure's own long-only options number from here */
};
/* Their entries, for a figure's option table (with -h, -q and -o). */
#define FIG_OPTIONS                                                                                                    \
    CLI_OPTION_HELP, { "quiet", no_argument, NULL, 'q' }, { "output", required_argument, NULL, 'o' },               \
        { "scene", required_argument, NULL, FIG_OPT_SCENE }, { "volume", required_argument, NULL, FIG_OPT_VOLUME }, \
        { "probes", required_argument, NULL, FIG_OPT_PROBES },                                                       \
        { "probe-size", required_argument, NULL, FIG_OPT_PROBE_SIZE },                                               \
        { "supersample", required_argument, NULL, FIG_OPT_SUPERSAMPLE },                                             \
        { "size", required_argument, NULL, FIG_OPT_SIZE }, { "samples", required_argument, NULL, FIG_OPT_SAMPLES },  \
        { "seed", required_argument, NULL, FIG_OPT_SEED }, { "threads", required_argument, NULL, FIG_OPT_THREADS },  \
        CLI_LIMITS_OPTIONS

/* `option` (cli_next_option's, from `args`) when it is one of FIG_OPTIONS
 * but -h, or a positional argument (a figure takes none): applied to `o`,
 * 1; -1 after the usage error; 0 for any other. */
int fig_option(int option, const cli_options_t *args, fig_options_t *o);

/* The scene "lit by itself": L(P, d) = pseq_scene_radiance, its emitters
 * sampled by area, direction tables along the capture path for the rest. */
typedef struct fig_truth {
    pseq_dir_tables_t *tables;
    pseq_rect_emitter_t emitters[8];
    pseq_light_t light;
} fig_truth_t;
int fig_truth_light(const pseq_scene_t *scene, int threads, fig_truth_t *t, char message[512]);
void fig_truth_free(fig_truth_t *t);

/* A probe sequence of `scene_path` along its path: the simulator's
 * noise-free latlong probes (the mirror-sphere optics are exact), made into
 * a probe volume at `volume_path`; the simulator's container is kept at
 * `sim_path`. */
typedef struct fig_capture {
    uint32_t frames;          /* probes along the path */
    uint32_t width, height;   /* latlong probe size */
    uint32_t supersample;     /* simulator rays per texel side */
    int threads;
    int quiet;
} fig_capture_t;
int fig_simulate_volume(const char *scene_path, const fig_capture_t *c, const char *sim_path, const char *volume_path,
                        char message[512]);

/* The sequence `o` asks for, simulated with `threads`. */
fig_capture_t fig_capture_of(const fig_options_t *o, int threads);

/* The render options of both figures: `o`'s samples and seed, three path
 * vertices (the objects are diffuse), `threads`. */
pseq_render_options_t fig_render_options(const fig_options_t *o, int threads);

/* The pre-flight check of a figure (cli_preflight): the sequence that
 * fig_simulate_volume makes, unless `c` is NULL (a volume was given) — in
 * memory the float volume (capture/truth_volume.c), on disk the simulator's half
 * latlong truth and the float volume, in `keep` or $TMPDIR — plus the
 * caller's own buffers and files (`output`). CLI_OK, or CLI_FAILED after the line. */
int fig_preflight(const cli_limits_t *limits, const fig_capture_t *c, const char *keep, const char *output,
                  double memory_bytes, double output_bytes);

/* A scratch folder for that sequence and its volume: `keep` as given (and
 * kept), or a new one in $TMPDIR named after `figure`, whose files and
 * folder fig_scratch_remove removes — and, should a signal come first, the
 * signal handler (pseq_temp.h). fig_scratch_make returns 0, or -1 after
 * cli_error (then `dir` is empty). */
typedef struct fig_scratch {
    char dir[PATH_MAX], sim[PATH_MAX], vol[PATH_MAX];
    int keep;
    int tickets[3];
} fig_scratch_t;
int fig_scratch_make(fig_scratch_t *s, const char *figure, const char *keep);
void fig_scratch_remove(fig_scratch_t *s);

/* The probe volume a figure is lit by: `o->volume` as given, or the
 * sequence `cap` of `scene_path` simulated into `scratch` (made by
 * fig_scratch_make for `figure`, in `keep` if given). Opened into *vol,
 * its path in vol_path (PATH_MAX). 0, or -1 after cli_error. */
int fig_open_volume(const fig_options_t *o, const fig_capture_t *cap, const char *scene_path, const char *figure,
                    const char *keep, fig_scratch_t *scratch, char *vol_path, pseq_env_volume_t **vol);

/* The path of the scene as a frame: start, unit direction along, up (+y made
 * perpendicular), side = along × up, length. */
typedef struct fig_frame {
    double start[3], mid[3], along[3], up[3], side[3], length;
} fig_frame_t;
void fig_path_frame(const pseq_scene_t *scene, fig_frame_t *f);
/* mid + a·along + b·up + c·side */
void fig_point(const fig_frame_t *f, double a, double b, double c, double out[3]);

/* The environment1D light of `volume` in `mode`, sampled as pseq render does. */
int fig_volume_light(const pseq_env_volume_t *volume, int mode, int threads, pseq_env1d_t **e,
                     pseq_env_light_t **l, char message[512]);

/* Path of the default simulator scene into buf (PATH_MAX); -1 with message. */
int fig_default_scene(char *buf, char message[512]);

#endif /* PSEQ_TOOLS_FIG_COMMON_H */
