/* cmd_fig7.c — `pseq fig7`: the paper's Fig. 7 against its Fig. 1. A
 * diffuse sphere moves along the capture path of the simulator's scene and
 * is rendered frame by frame lit by one probe per frame (the one nearest the
 * object: traditional IBL, §5.1) and spatially varying (reprojected
 * environment1D, §5.3–5.4), and lit by the scene itself for reference. The
 * flicker figure is the mean frame-to-frame change of the object's mean
 * radiance over its mean (spec/environment1d.md §8). */
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli.h"
#include "fig_common.h"
#include "image_sheet.h"
#include "libformat/util/parallel.h"
#include "capture/plot.h"
#include "render/render_output.h"

static const char usage[] =
    "usage: pseq fig7 [OPTIONS]\n"
    "\n"
    "The paper's Fig. 7 against Fig. 1: a diffuse sphere moving along the\n"
    "capture path of the simulator's scene, rendered per frame lit by one probe\n"
    "(the one nearest the sphere) and lit spatially varying (reprojected), with\n"
    "the scene itself as reference. Prints the flicker figure of each: the mean\n"
    "frame-to-frame change of the sphere's mean radiance, over its mean.\n"
    "\n"
    "  --scene FILE          simulator scene (default: data/sim-scene.json)\n"
    "  --volume FILE         take the probe volume from FILE instead of simulating\n"
    "  --probes N            probes to simulate (200)\n"
    "  --probe-size WxH      latlong size of each probe (256x128)\n"
    "  --supersample S       simulator rays per probe texel side (4)\n"
    "  --frames N            animation frames (48)\n"
    "  --size WxH            render size (96x72)\n"
    "  --samples N           samples per pixel (64)\n"
    "  --seed N, --threads N as pseq render\n"
    "  -o, --output FILE.png brightness plot (fig7.png); FILE-frames.png a sheet of frames\n"
    "  --table               also print each frame's mean radiance, three ways\n"
    CLI_LIMITS_USAGE
    "  -q, --quiet           print only the figures\n";

typedef struct fig7_options {
    fig_options_t fig;
    long long frames;
    int table;
} fig7_options_t;

static int parse(int argc, char **argv, fig7_options_t *o)
{
    enum { OPT_FRAMES = FIG_OPT_OWN, OPT_TABLE };
    static const struct option options[] = { FIG_OPTIONS, { "frames", required_argument, NULL, OPT_FRAMES },
                                             { "table", no_argument, NULL, OPT_TABLE }, CLI_OPTIONS_END };
    memset(o, 0, sizeof *o);
    fig_options_t *f = &o->fig;
    f->probes = 200, f->pw = 256, f->ph = 128, f->supersample = 4, f->width = 96, f->height = 72;
    f->samples = 64, f->seed = 1, f->output = "fig7.png";
    o->frames = 48;
    cli_options_t args = CLI_OPTIONS(argc, argv, options);
    int opt;
    while ((opt = cli_next_option(&args)) != -1) {
        if (opt == 'h') {
            fputs(usage, stdout);
            return 1;
        }
        if (opt == OPT_TABLE)
            o->table = 1;
        else if (opt == OPT_FRAMES ? cli_parse_int(args.value, args.name, 2, 100000, &o->frames) != 0
                                   : fig_option(opt, &args, f) != 1)
            return CLI_USAGE;
    }
    return 0;
}

/* A sphere centred on the path, moved along it from 0.4 to 0.4 of its
 * length either side of the middle; the camera looks across the path and
 * follows it, so the sphere fills the same pixels in every frame. */
static int fig7_scene(const fig_frame_t *f, int64_t frames, uint32_t w, uint32_t h, pseq_render_scene_t **out,
                      pseq_camera_desc_t *cam0)
{
    pseq_render_scene_t *s = NULL;
    if (pseq_render_scene_new(&s))
        return -1;
    pseq_material_t white = { PSEQ_MATERIAL_DIFFUSE, { 0.75f, 0.75f, 0.75f }, 0 };
    uint32_t m;
    int rc = pseq_render_scene_add_material(s, &white, &m) != 0;
    double L = f->length > 0 ? f->length : 0.7;
    pseq_shape_t ball = { 0 };
    ball.type = PSEQ_SHAPE_SPHERE;
    ball.radius = 0.04;
    fig_point(f, 0, 0, 0, ball.center);
    pseq_motion_key_t keys[2] = { { 0, { 0 } }, { frames - 1, { 0 } } };
    for (int i = 0; i < 3; i++) {
        keys[0].translate[i] = -0.4 * L * f->along[i];
        keys[1].translate[i] = 0.4 * L * f->along[i];
    }
    rc |= pseq_render_scene_add_object(s, &ball, NULL, m, keys, 2, NULL) != 0;
    pseq_camera_desc_t cam = { PSEQ_CAMERA_PERSPECTIVE, { 0 }, { 0 }, { 0 }, 30, 0, w, h };
    fig_point(f, 0, 0.06, -0.3, cam.position);
    fig_point(f, 0, 0, 0, cam.look_at);
    memcpy(cam.up, f->up, sizeof cam.up);
    rc |= pseq_render_scene_set_camera(s, &cam) != 0;
    if (rc) {
        pseq_render_scene_free(&s);
        return -1;
    }
    *cam0 = cam;
    *out = s;
    return 0;
}

/* Move the camera with the object (the scene's camera is the frame-0 one
 * shifted by the object's motion). */
static void follow(pseq_render_scene_t *s, const pseq_camera_desc_t *cam0, const fig_frame_t *f, int64_t frame,
                   int64_t frames)
{
    double a = frames > 1 ? -0.4 + 0.8 * (double)frame / (double)(frames - 1) : 0;
    double L = f->length > 0 ? f->length : 0.7;
    pseq_camera_desc_t c = *cam0;
    for (int i = 0; i < 3; i++) {
        c.position[i] += a * L * f->along[i];
        c.look_at[i] += a * L * f->along[i];
    }
    pseq_render_scene_set_camera(s, &c);
}

/* The object's mean radiance (luminance) over the pixels it covers. */
static double object_mean(const float *rgba, size_t n)
{
    double sum = 0, cover = 0;
    for (size_t i = 0; i < n; i++) {
        sum += 0.2126 * rgba[4 * i] + 0.7152 * rgba[4 * i + 1] + 0.0722 * rgba[4 * i + 2];
        cover += rgba[4 * i + 3];
    }
    return cover > 0 ? sum / cover : 0;
}

static double flicker(const double *m, int64_t n)
{
    double change = 0, mean = 0;
    for (int64_t i = 0; i < n; i++)
        mean += m[i] / n;
    for (int64_t i = 1; i < n; i++)
        change += fabs(m[i] - m[i - 1]) / (n - 1);
    return mean > 0 ? change / mean : 0;
}

int cmd_fig7(int argc, char **argv)
{
    fig7_options_t o;
    int rc = parse(argc, argv, &o);
    if (rc)
        return rc == 1 ? CLI_OK : rc;
    if (cli_check_output(o.fig.output, 1))
        return CLI_FAILED;
    char msg[512], scene_path[PATH_MAX], vol_path[PATH_MAX];
    fig_scratch_t scratch = { .dir = "" };
    if (o.fig.scene)
        snprintf(scene_path, sizeof scene_path, "%s", o.fig.scene);
    else if (fig_default_scene(scene_path, msg)) {
        cli_error("%s", msg);
        return CLI_FAILED;
    }
    char sheet[PATH_MAX];
    sibling_path(o.fig.output, "-frames", ".png", sheet, sizeof sheet);
    const char *ins[] = { scene_path, o.fig.volume }, *outs[] = { o.fig.output, sheet };
    if ((rc = cli_check_distinct_all(ins, 2, outs, 2)) != CLI_OK)
        return rc;
    cli_remove_stale_temps(o.fig.output);
    cli_remove_stale_temps(sheet);
    int threads = o.fig.threads > 0 ? (int)o.fig.threads : pseq_cpu_count();
    /* Pre-flight: the render and the twelve panels kept for the sheet (RGB
     * floats), and the sheet as 8-bit RGB. */
    fig_capture_t cap = fig_capture_of(&o.fig, threads);
    double pixels = (double)o.fig.width * o.fig.height;
    if (fig_preflight(&o.fig.limits, o.fig.volume ? NULL : &cap, NULL, o.fig.output,
                      pixels * (4 + 12 * 3) * sizeof(float), pixels * 12 * 3))
        return CLI_FAILED;
    pseq_scene_t *scene = NULL;
    if (pseq_scene_load(scene_path, &scene, msg)) {
        cli_error("%s", msg);
        return CLI_FAILED;
    }
    rc = CLI_FAILED;
    pseq_env_volume_t *vol = NULL;
    pseq_render_scene_t *rs = NULL;
    pseq_env1d_t *rep = NULL;
    pseq_env_light_t *rep_light = NULL;
    fig_truth_t truth;
    memset(&truth, 0, sizeof truth);
    int64_t frames = o.frames;
    size_t n = (size_t)o.fig.width * o.fig.height;
    double *mean[3] = { calloc((size_t)frames, sizeof(double)), calloc((size_t)frames, sizeof(double)),
                        calloc((size_t)frames, sizeof(double)) };
    float *img = malloc(sizeof(float) * 4 * n), *keep = calloc((size_t)12 * 3 * n, sizeof(float));
    if (!mean[0] || !mean[1] || !mean[2] || !img || !keep) {
        cli_error("out of memory");
        goto done;
    }
    if (fig_open_volume(&o.fig, &cap, scene_path, "fig7", NULL, &scratch, vol_path, &vol))
        goto done;
    fig_frame_t f;
    fig_path_frame(scene, &f);
    pseq_camera_desc_t cam0;
    if (fig7_scene(&f, frames, (uint32_t)o.fig.width, (uint32_t)o.fig.height, &rs, &cam0)) {
        cli_error("%s: cannot place the sphere on its path", scene_path);
        goto done;
    }
    if (fig_truth_light(scene, threads, &truth, msg) ||
        fig_volume_light(vol, PSEQ_ENV_REPROJECTED, threads, &rep, &rep_light, msg)) {
        cli_error("%s: %s", scene_path, msg);
        goto done;
    }
    pseq_render_options_t ro = fig_render_options(&o.fig, threads);
    for (int64_t fr = 0; fr < frames; fr++) {
        if (!o.fig.quiet)
            cli_progress("frames", (uint64_t)fr, (uint64_t)frames);
        follow(rs, &cam0, &f, fr, frames);
        /* one probe per frame: the one nearest the sphere's centre (Fig. 7) */
        double lo[3], hi[3];
        pseq_render_scene_object_bounds(rs, 0, fr, lo, hi);
        pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
        cfg.mode = PSEQ_ENV_SINGLE;
        cfg.probe_by_point = 1;
        for (int i = 0; i < 3; i++)
            cfg.point[i] = 0.5 * (lo[i] + hi[i]);
        pseq_env1d_t *single = NULL;
        pseq_env_light_t *single_light = NULL;
        char m2[256];
        pseq_env_light_options_t lo_opt = PSEQ_ENV_LIGHT_OPTIONS;
        lo_opt.threads = threads;
        /* the sources do not move: triangulated once, with the reprojected light */
        lo_opt.known_sources = pseq_env_light_get(rep_light)->sources;
        lo_opt.known_source_count = pseq_env_light_get(rep_light)->source_count;
        if (pseq_env1d_create(&single, vol, &cfg, m2) || pseq_env_light_create(&single_light, single, &lo_opt)) {
            cli_error("%s: light: cannot make the single-probe light", vol_path);
            pseq_env1d_destroy(&single);
            goto done;
        }
        const pseq_light_t *lights[3] = { pseq_env_light_get(single_light), pseq_env_light_get(rep_light),
                                          &truth.light };
        for (int k = 0; k < 3; k++) {
            pseq_result_t r = pseq_render_frame(rs, fr, lights[k], &ro, img);
            if (r) {
                cli_error("frame %lld: %s", (long long)fr, pseq_strerror(r));
                pseq_env_light_free(&single_light);
                pseq_env1d_destroy(&single);
                goto done;
            }
            mean[k][fr] = object_mean(img, n);
            /* keep four frames for the sheet: round(s·(frames − 1)/3) */
            for (int slot = 0; slot < 4; slot++)
                if (fr == (slot * (frames - 1) + 1) / 3)
                    for (size_t i = 0; i < n; i++)
                        tonemap_rgb(img + 4 * i, 1.5, TONEMAP_FILMIC, keep + 3 * (((size_t)k * 4 + slot) * n + i));
        }
        pseq_env_light_free(&single_light);
        pseq_env1d_destroy(&single);
    }
    if (!o.fig.quiet)
        cli_progress_done();
    double fl[3] = { flicker(mean[0], frames), flicker(mean[1], frames), flicker(mean[2], frames) };
    double dev[2] = { 0, 0 }, tm = 0;
    for (int64_t i = 0; i < frames; i++) {
        tm += mean[2][i] / frames;
        for (int k = 0; k < 2; k++)
            dev[k] += (mean[k][i] - mean[2][i]) * (mean[k][i] - mean[2][i]) / frames;
    }
    printf("Fig. 7 vs Fig. 1: a sphere moving along the path, %lld frames, %ux%u, %lld samples\n",
           (long long)frames, o.fig.width, o.fig.height, o.fig.samples);
    printf("flicker (mean frame-to-frame change of its mean radiance, over the mean):\n");
    printf("  one probe per frame (Fig. 7)   %.4f   off the truth by %.4f rms\n", fl[0], tm > 0 ? sqrt(dev[0]) / tm : 0);
    printf("  spatially varying (Fig. 1)     %.4f   off the truth by %.4f rms\n", fl[1], tm > 0 ? sqrt(dev[1]) / tm : 0);
    printf("  the scene itself (truth)       %.4f\n", fl[2]);
    if (o.table) {
        printf("frame  one-probe  spatially-varying  truth\n");
        for (int64_t i = 0; i < frames; i++)
            printf("%5lld  %9.5f  %17.5f  %.5f\n", (long long)i, mean[0][i], mean[1][i], mean[2][i]);
    }
    /* the brightness curves, drawn with cairo */
    double *x = malloc(sizeof(double) * (size_t)frames);
    if (!x) {
        cli_error("out of memory");
        goto done;
    }
    for (int64_t i = 0; i < frames; i++)
        x[i] = (double)i;
    double ymax = 0;
    for (int k = 0; k < 3; k++)
        for (int64_t i = 0; i < frames; i++)
            ymax = fmax(ymax, mean[k][i]);
    char l0[96], l1[96], l2[96];
    snprintf(l0, sizeof l0, "one probe per frame (Fig. 7): flicker %.3f", fl[0]);
    snprintf(l1, sizeof l1, "spatially varying (Fig. 1): flicker %.3f", fl[1]);
    snprintf(l2, sizeof l2, "the scene itself: flicker %.3f", fl[2]);
    plot_series_t series[3] = { { l0, x, mean[0], (size_t)frames, { 0.85, 0.2, 0.1 }, 1.5, 0 },
                                { l1, x, mean[1], (size_t)frames, { 0.1, 0.35, 0.85 }, 1.5, 0 },
                                { l2, x, mean[2], (size_t)frames, { 0.1, 0.1, 0.1 }, 1.0, 1 } };
    plot_t p = { "Fig. 7 vs Fig. 1: the moving sphere's mean radiance",
                 "one probe per frame flickers; spatially varying light follows the scene",
                 { "frame", 0, (double)(frames - 1), 0, 0 },
                 /* headroom above the curves for the legend (top right) */
                 { "mean radiance of the sphere", 0, ymax * 1.45 + 1e-9, 0, 0 },
                 series,
                 3,
                 0,
                 0 };
    pseq_result_t pr = plot_write(&p, o.fig.output, NULL, msg);
    free(x);
    if (pr) {
        cli_error("%s", msg);
        goto done;
    }
    sheet_cell_t cells[12];
    static const char *const rows[3] = { "one probe (Fig. 7)", "spatially varying (Fig. 1)", "truth" };
    char labels[12][64];
    for (int k = 0; k < 3; k++)
        for (int s = 0; s < 4; s++) {
            snprintf(labels[k * 4 + s], sizeof labels[0], "%s, frame %lld", rows[k],
                     (long long)((s * (frames - 1) + 1) / 3));
            cells[k * 4 + s].rgb = keep + 3 * ((size_t)(k * 4 + s) * n);
            cells[k * 4 + s].label = labels[k * 4 + s];
        }
    if (sheet_write(sheet, "Fig. 7 vs Fig. 1: frames of the moving sphere", cells, 4, 3, (uint32_t)o.fig.width,
                    (uint32_t)o.fig.height, msg)) {
        cli_error("%s", msg);
        goto done;
    }
    if (!o.fig.quiet)
        printf("wrote %s and %s\n", o.fig.output, sheet);
    rc = CLI_OK;
done:
    for (int k = 0; k < 3; k++)
        free(mean[k]);
    free(img);
    free(keep);
    pseq_env_light_free(&rep_light);
    pseq_env1d_destroy(&rep);
    fig_truth_free(&truth);
    pseq_render_scene_free(&rs);
    pseq_env_volume_close(&vol);
    pseq_scene_free(&scene);
    fig_scratch_remove(&scratch);
    return rc;
}
