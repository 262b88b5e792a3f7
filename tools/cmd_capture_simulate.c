/* cmd_capture_simulate.c — `pseq capture simulate OUT`: what the real-time
 * light probe records moving through a synthetic scene, as a container
 * with the true calibration and noise-free ground truth
 * (capture/simulate.h, spec/simulator.md). */
#include <errno.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "cmd_capture.h"
#include "capture/data_path.h"
#include "capture/raw_stream.h"
#include "capture/rig.h"
#include "capture/scene.h"
#include "capture/sim_container.h"
#include "capture/simulate.h"

static const char usage[] =
    "usage: pseq capture simulate [OPTIONS] OUT.pseq\n"
    "       pseq capture simulate --stream [--pace] [OPTIONS] [OUT.pseq] | pseq capture record ...\n"
    "\n"
    "Simulate the real-time light probe (three cameras, a mirror sphere, the\n"
    "paper's HDR sensor) moving along a path through a synthetic scene, and write\n"
    "what it records -- raw mantissa/exponent frames, tracking, the true\n"
    "calibration -- plus the noise-free radiance of every probe as ground truth.\n"
    "The default scene is the paper's Fig. 9 setup (data/sim-scene.json).\n"
    "\n"
    "Scene and rig:\n"
    "  --scene FILE          scene file (spec/sim-scene.md)\n"
    "  --rig FILE            rig file (spec/rig.md); default the paper's rig\n"
    "  --size N|WxH          sensor size (256; the paper's rig has 512)\n"
    "  --view MODEL          orthographic (default) or perspective\n"
    "  --distance M          perspective: camera to sphere centre, metres (0.6)\n"
    "Motion and timing:\n"
    "  --frames N            frames (60)\n"
    "  --length M            path length, metres (the scene's path, 0.7)\n"
    "  --speed M/S           speed instead of --frames (frames follow)\n"
    "  --fps F               frame rate (the sensor's maximum)\n"
    "  --global-shutter      expose all rows at the frame's mid time\n"
    "  --speed-variation A   speed varies by a fraction A (0 <= A < 1) along the path\n"
    "  --roll-deg D          roll about the path, amplitude in degrees\n"
    "  --passes N            N parallel passes over the path (frames divisible by N)\n"
    "  --pass-spacing-mm X   between passes, across the path (horizontal)\n"
    "  --serpentine          passes alternate direction (a serpentine over a plane)\n"
    "  --wobble-mm X, --wobble-deg X  handheld sway of the pose (rms)\n"
    "  --jitter-mm X         tracker position noise (rms per axis)\n"
    "  --jitter-deg X        tracker orientation noise (rms)\n"
    "  --tracking-rate HZ    tracker samples per second (one per frame)\n"
    "Sensor and output:\n"
    "  --supersample S       S x S rays per pixel and truth texel (2)\n"
    "  --no-noise            an ideal sensor: no shot, read or fixed-pattern noise\n"
    "  --seed N              random seed (1); output is the same for a seed\n"
    "  --stacks              also write every readout (exposure stacks)\n"
    "  --truth WHAT          latlong (default), sensor, both or none\n"
    "  --truth-size WxH      latlong truth size (sensor width x width/2)\n"
    "  --threads N           worker threads (all CPUs)\n"
    "  --level N             zstd level of the records (1)\n"
    "  --no-compress         store records uncompressed\n"
    "  --stream              write the raw frames to standard output as the camera\n"
    "                        hosts' stream (spec/raw-stream.md) instead; OUT, if given,\n"
    "                        gets everything else (calibration, tracking, truth)\n"
    "  --pace                with --stream: emit frames at the capture's frame rate\n"
    "  --force               replace OUT if it exists, and remove a stale OUT.partial\n"
    "                        (one no running process holds: left by a killed run)\n"
    CLI_LIMITS_USAGE
    "  -q, --quiet           no progress or summary\n";

typedef struct cli_opts {
    const char *out, *scene, *rig;
    int quiet, force, stream, pace, no_compress;
    long long level;
    uint32_t width, height;
    int view; /* -1: the rig's */
    double distance;
    cli_limits_t limits;
} cli_opts_t;

/* N (a square) or WxH, sides 8 to 8192. */
static int parse_size(const char *text, const char *what, uint32_t *w, uint32_t *h)
{
    long long n;
    if (strchr(text, 'x'))
        return cli_parse_size(text, what, 8, 8192, w, h);
    if (cli_parse_int(text, what, 8, 8192, &n))
        return -1;
    *w = *h = (uint32_t)n;
    return 0;
}

static void progress(void *user, uint32_t done, uint32_t total)
{
    if (!*(const int *)user)
        cli_progress("simulate", done, total);
}

/* The command line, for provenance. */
static void join_args(int argc, char **argv, char *buf, size_t size)
{
    size_t used = (size_t)snprintf(buf, size, "pseq capture");
    for (int i = 0; i < argc && used < size; i++)
        used += (size_t)snprintf(buf + used, size - used, " %s", argv[i]);
}

enum {
    OPT_FORCE = CLI_OPT_COMMAND, OPT_NO_NOISE, OPT_GLOBAL_SHUTTER, OPT_STACKS, OPT_STREAM, OPT_PACE,
    OPT_NO_COMPRESS, OPT_SCENE, OPT_RIG, OPT_SIZE, OPT_TRUTH_SIZE, OPT_VIEW, OPT_TRUTH, OPT_DISTANCE, OPT_FRAMES,
    OPT_LENGTH, OPT_SPEED, OPT_FPS, OPT_SPEED_VARIATION, OPT_ROLL_DEG, OPT_JITTER_MM, OPT_JITTER_DEG,
    OPT_TRACKING_RATE, OPT_SUPERSAMPLE, OPT_SEED, OPT_THREADS, OPT_LEVEL, OPT_PASSES, OPT_PASS_SPACING_MM,
    OPT_SERPENTINE, OPT_WOBBLE_MM, OPT_WOBBLE_DEG
};

static const struct option options[] = {
    CLI_OPTION_HELP,
    { "quiet", no_argument, NULL, 'q' },
    { "force", no_argument, NULL, OPT_FORCE },
    { "no-noise", no_argument, NULL, OPT_NO_NOISE },
    { "global-shutter", no_argument, NULL, OPT_GLOBAL_SHUTTER },
    { "stacks", no_argument, NULL, OPT_STACKS },
    { "stream", no_argument, NULL, OPT_STREAM },
    { "pace", no_argument, NULL, OPT_PACE },
    { "no-compress", no_argument, NULL, OPT_NO_COMPRESS },
    { "scene", required_argument, NULL, OPT_SCENE },
    { "rig", required_argument, NULL, OPT_RIG },
    { "size", required_argument, NULL, OPT_SIZE },
    { "truth-size", required_argument, NULL, OPT_TRUTH_SIZE },
    { "view", required_argument, NULL, OPT_VIEW },
    { "truth", required_argument, NULL, OPT_TRUTH },
    { "distance", required_argument, NULL, OPT_DISTANCE },
    { "frames", required_argument, NULL, OPT_FRAMES },
    { "length", required_argument, NULL, OPT_LENGTH },
    { "speed", required_argument, NULL, OPT_SPEED },
    { "fps", required_argument, NULL, OPT_FPS },
    { "speed-variation", required_argument, NULL, OPT_SPEED_VARIATION },
    { "roll-deg", required_argument, NULL, OPT_ROLL_DEG },
    { "passes", required_argument, NULL, OPT_PASSES },
    { "pass-spacing-mm", required_argument, NULL, OPT_PASS_SPACING_MM },
    { "serpentine", no_argument, NULL, OPT_SERPENTINE },
    { "wobble-mm", required_argument, NULL, OPT_WOBBLE_MM },
    { "wobble-deg", required_argument, NULL, OPT_WOBBLE_DEG },
    { "jitter-mm", required_argument, NULL, OPT_JITTER_MM },
    { "jitter-deg", required_argument, NULL, OPT_JITTER_DEG },
    { "tracking-rate", required_argument, NULL, OPT_TRACKING_RATE },
    { "supersample", required_argument, NULL, OPT_SUPERSAMPLE },
    { "seed", required_argument, NULL, OPT_SEED },
    { "threads", required_argument, NULL, OPT_THREADS },
    { "level", required_argument, NULL, OPT_LEVEL },
    CLI_LIMITS_OPTIONS,
    CLI_OPTIONS_END
};

static int parse(int argc, char **argv, cli_opts_t *c, pseq_sim_options_t *o)
{
    cli_options_t args = CLI_OPTIONS(argc, argv, options);
    int opt;
    while ((opt = cli_next_option(&args)) != -1) {
        const char *v = args.value, *a = args.name;
        long long n;
        double x;
        int bad = 0;
        switch (opt) {
        case 'h':
            fputs(usage, stdout);
            return 1;
        case 'q': c->quiet = 1; break;
        case OPT_FORCE: c->force = 1; break;
        case OPT_NO_NOISE: o->noise = 0; break;
        case OPT_GLOBAL_SHUTTER: o->rolling_shutter = 0; break;
        case OPT_STACKS: o->stacks = 1; break;
        case OPT_STREAM: c->stream = 1; break;
        case OPT_PACE: c->pace = 1; break;
        case OPT_NO_COMPRESS: c->no_compress = 1; break;
        case CLI_ARGUMENT:
            if (c->out)
                return cli_usage_error("one OUT file only ('%s' and '%s')", c->out, v);
            c->out = v;
            break;
        case OPT_SCENE: c->scene = v; break;
        case OPT_RIG: c->rig = v; break;
        case OPT_SIZE: bad = parse_size(v, a, &c->width, &c->height); break;
        case OPT_TRUTH_SIZE: bad = parse_size(v, a, &o->truth_width, &o->truth_height); break;
        case OPT_VIEW:
            if (strcmp(v, "orthographic") == 0)
                c->view = PSEQ_VIEW_ORTHOGRAPHIC;
            else if (strcmp(v, "perspective") == 0)
                c->view = PSEQ_VIEW_PERSPECTIVE;
            else
                return cli_usage_error("--view: '%s' is not orthographic or perspective", v);
            break;
        case OPT_TRUTH: {
            int l = strcmp(v, "latlong") == 0, s = strcmp(v, "sensor") == 0, b = strcmp(v, "both") == 0;
            if (!l && !s && !b && strcmp(v, "none") != 0)
                return cli_usage_error("--truth: '%s' is not latlong, sensor, both or none", v);
            o->truth_latlong = l || b;
            o->truth_sensor = s || b;
            break;
        }
        case OPT_DISTANCE: bad = cli_parse_double(v, a, 1e-3, 1e3, &c->distance); break;
        case OPT_FRAMES: bad = cli_parse_int(v, a, 1, 10000000, &n) || ((o->frames = (uint32_t)n), 0); break;
        case OPT_LENGTH: bad = cli_parse_double(v, a, 1e-6, 1e6, &o->length_m); break;
        case OPT_SPEED: bad = cli_parse_double(v, a, 1e-9, 1e6, &o->speed_m_s) || ((o->frames = 0), 0); break;
        case OPT_FPS: bad = cli_parse_double(v, a, 1e-3, 1e6, &o->fps); break;
        case OPT_SPEED_VARIATION: bad = cli_parse_double(v, a, 0, 0.99, &o->speed_variation); break;
        case OPT_ROLL_DEG: bad = cli_parse_double(v, a, -180, 180, &o->roll_deg); break;
        case OPT_PASSES: bad = cli_parse_int(v, a, 1, 1000, &n) || ((o->passes = (uint32_t)n), 0); break;
        case OPT_PASS_SPACING_MM:
            bad = cli_parse_double(v, a, -1e6, 1e6, &x) || ((o->pass_spacing_m = x * 1e-3), 0);
            break;
        case OPT_SERPENTINE: o->serpentine = 1; break;
        case OPT_WOBBLE_MM: bad = cli_parse_double(v, a, 0, 1000, &x) || ((o->wobble_m = x * 1e-3), 0); break;
        case OPT_WOBBLE_DEG: bad = cli_parse_double(v, a, 0, 90, &o->wobble_deg); break;
        case OPT_JITTER_MM: bad = cli_parse_double(v, a, 0, 1e6, &x) || ((o->jitter_m = x * 1e-3), 0); break;
        case OPT_JITTER_DEG: bad = cli_parse_double(v, a, 0, 180, &o->jitter_deg); break;
        case OPT_TRACKING_RATE: bad = cli_parse_double(v, a, 1e-3, 1e5, &o->tracking_rate_hz); break;
        case OPT_SUPERSAMPLE: bad = cli_parse_int(v, a, 1, 16, &n) || ((o->supersample = (uint32_t)n), 0); break;
        case OPT_SEED: bad = cli_parse_int(v, a, 0, INT64_MAX, &n) || ((o->seed = (uint64_t)n), 0); break;
        case OPT_THREADS: bad = cli_parse_int(v, a, 1, 64, &n) || ((o->threads = (uint32_t)n), 0); break;
        case OPT_LEVEL: bad = cli_parse_int(v, a, 1, 19, &c->level); break;
        default: /* --max-memory, --yes; or cli_next_option's usage error */
            bad = cli_limits_option(opt, v, &c->limits) != 1;
        }
        if (bad)
            return CLI_USAGE;
    }
    if (!c->out && !c->stream)
        return cli_usage_error("no OUT file given");
    if (c->pace && !c->stream)
        return cli_usage_error("--pace goes with --stream");
    if (c->stream && isatty(STDOUT_FILENO))
        return cli_usage_error("--stream writes binary frames: redirect standard output to a file or a pipe");
    return 0;
}

/* --stream: each raw frame to standard output, optionally at the capture's
 * own pace (frame f leaves at start + f·T_f). */
typedef struct stream_state {
    double frame_s;
    int pace;
    struct timespec start;
} stream_state_t;

static pseq_result_t stream_frame(void *user, const pseq_raw_frame_t *f, uint32_t band, char *message)
{
    stream_state_t *st = user;
    if (st->pace) {
        double at = st->start.tv_sec + 1e-9 * st->start.tv_nsec + f->frame * st->frame_s;
        struct timespec t = { (time_t)at, (long)((at - (time_t)at) * 1e9) };
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &t, NULL) == EINTR)
            ;
    }
    pseq_result_t rc = pseq_raw_stream_write(STDOUT_FILENO, f, band);
    if (rc)
        snprintf(message, 512, "standard output: frame %lld of camera %u: %s", (long long)f->frame, f->camera,
                 errno == EPIPE ? "the reader went away" : strerror(errno));
    return rc;
}

int cmd_capture_simulate(int argc, char **argv)
{
    cli_opts_t c = { 0 };
    c.view = -1;
    c.width = c.height = 0;
    pseq_sim_options_t o;
    pseq_sim_options_default(&o);
    int rc = parse(argc, argv, &c, &o);
    if (rc)
        return rc == 1 ? CLI_OK : rc;
    if (c.out && cli_check_output(c.out, c.force))
        return CLI_FAILED;

    char msg[512], scene_path[4096];
    pseq_rig_t rig;
    if (c.rig) {
        if (pseq_rig_load(c.rig, &rig, msg)) {
            cli_error("%s", msg);
            return CLI_FAILED;
        }
    } else {
        pseq_rig_paper(&rig);
    }
    if (c.width)
        pseq_rig_set_size(&rig, c.width, c.height);
    else if (!c.rig)
        pseq_rig_set_size(&rig, 256, 256); /* the simulator's default: seconds, not minutes */
    if (c.view >= 0)
        rig.viewing = (uint32_t)c.view;
    if (c.distance > 0)
        rig.distance_m = c.distance;

    if (c.scene) {
        snprintf(scene_path, sizeof scene_path, "%s", c.scene);
    } else if (!pseq_data_file("sim-scene.json", scene_path, sizeof scene_path)) {
        cli_error("%s: the default scene is not there (set PSEQ_DATA_DIR or give --scene)", scene_path);
        return CLI_FAILED;
    }
    const char *ins[] = { scene_path, c.rig }, *outs[] = { c.out };
    int distinct = cli_check_distinct_all(ins, 2, outs, 1);
    if (distinct != CLI_OK)
        return distinct;
    if (c.out && cli_check_partial(c.out, c.force, CLI_STALE_DERIVED) != CLI_OK)
        return CLI_FAILED;
    pseq_scene_t *scene = NULL;
    if (pseq_scene_load(scene_path, &scene, msg)) {
        cli_error("%s", msg);
        return CLI_FAILED;
    }
    pseq_sim_t *sim = NULL;
    o.preflight = cli_preflight_check;
    o.preflight_user = &c.limits;
    o.output = c.out;
    pseq_result_t res = pseq_sim_create(&rig, scene, &o, &sim, msg);
    if (res) {
        pseq_scene_free(&scene);
        if (res == PSEQ_ERR_INVALID_ARGUMENT)
            return cli_usage_error("%s", msg);
        cli_error("%s", msg);
        return CLI_FAILED;
    }
    char command[4096];
    join_args(argc, argv, command, sizeof command);
    pseq_sim_output_t out = { .scene_path = scene_path, .rig_path = c.rig, .command = command,
                              .zstd_level = (int)c.level, .overwrite = c.force, .no_compress = c.no_compress,
                              .progress = progress, .user = &c.quiet };
    stream_state_t st = { pseq_sim_frame_time(sim), c.pace, { 0, 0 } };
    if (c.stream) {
        signal(SIGPIPE, SIG_IGN); /* a reader that goes away is an error to report, not a death */
        clock_gettime(CLOCK_MONOTONIC, &st.start);
        out.raw_frame = stream_frame;
        out.raw_user = &st;
    }
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    res = pseq_sim_write_container(sim, c.out, &out, msg);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    if (!c.quiet)
        cli_progress_done();
    if (res) {
        cli_error("%s", msg);
    } else if (!c.quiet) {
        double secs = (t1.tv_sec - t0.tv_sec) + 1e-9 * (t1.tv_nsec - t0.tv_nsec);
        uint32_t frames = pseq_sim_frame_count(sim);
        fprintf(stderr, "%s: %u frames of %u x %ux%u in %.2f s (%.1f frames/s), %.4g fps capture, %.4g m\n",
                c.out ? c.out : "standard output",
                frames, rig.camera_count, rig.sensor.width, rig.sensor.height, secs, frames / secs,
                1.0 / pseq_sim_frame_time(sim), pseq_sim_motion(sim)->length_m);
    }
    pseq_sim_free(&sim);
    pseq_scene_free(&scene);
    return res ? CLI_FAILED : CLI_OK;
}
