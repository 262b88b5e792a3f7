/* cmd_fig9.c — `pseq fig9`: the paper's Fig. 9 with numbers. Synthetic
 * diffuse objects along the capture path of the simulator's scene (a
 * projector throwing stripes) are rendered three ways with the same samples:
 * lit by the scene itself (ground truth), and by the simulated probe
 * sequence through naive nearest-probe and reprojected environment1D
 * lookups. Prints each method's relative RMSE against the truth and writes a
 * side-by-side sheet with error heat maps (spec/environment1d.md §8). */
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
#include "libformat/util/vecmath.h"
#include "render/render_output.h"

static const char usage[] =
    "usage: pseq fig9 [OPTIONS]\n"
    "\n"
    "The paper's Fig. 9: diffuse objects along the capture path of the\n"
    "simulator's scene, rendered lit by the scene itself (ground truth), by the\n"
    "naive nearest probe and by reprojected environment1D lookups from the\n"
    "simulated probe sequence. Prints each method's relative RMSE against the\n"
    "ground truth and writes a side-by-side PNG with error heat maps.\n"
    "\n"
    "  --scene FILE          simulator scene (default: data/sim-scene.json)\n"
    "  --volume FILE         take the probe volume from FILE (e.g. pseq assemble's)\n"
    "                        instead of simulating the sequence\n"
    "  --probes N            probes to simulate along the path (200)\n"
    "  --probe-size WxH      latlong size of each probe (256x128)\n"
    "  --supersample S       simulator rays per probe texel side (4)\n"
    "  --size WxH            render size (240x120)\n"
    "  --samples N           samples per pixel, the same for all three (1024)\n"
    "  --seed N              random seed (1)\n"
    "  --threads N           threads (0: all processors)\n"
    "  --keep DIR            keep the simulated containers in DIR\n"
    "  --depth               also render with the depth mode (spec/depth-proxy.md)\n"
    "  -o, --output FILE.png the sheet (fig9.png); FILE-truth.exr, -nearest.exr and\n"
    "                        -reprojected.exr (-depth.exr) hold the renders\n"
    CLI_LIMITS_USAGE
    "  -q, --quiet           print only the figures\n";

typedef struct fig9_options {
    fig_options_t fig;
    const char *keep;
    int depth; /* --depth: a fourth render, in the depth mode */
} fig9_options_t;

static int parse(int argc, char **argv, fig9_options_t *o)
{
    enum { OPT_KEEP = FIG_OPT_OWN, OPT_DEPTH };
    static const struct option options[] = { FIG_OPTIONS, { "keep", required_argument, NULL, OPT_KEEP },
                                             { "depth", no_argument, NULL, OPT_DEPTH }, CLI_OPTIONS_END };
    memset(o, 0, sizeof *o);
    /* 200 probes over the 70 cm path (3.5 mm apart): the stripes' edges are
     * about that wide on the path, and interpolating in z across wider gaps
     * blurs them (spec/environment1d.md §8). The simulator integrates the lamp
     * densely whatever the supersampling, so 4x4 rays suffice for the rest. */
    fig_options_t *f = &o->fig;
    f->probes = 200, f->pw = 256, f->ph = 128, f->supersample = 4, f->width = 240, f->height = 120;
    f->samples = 1024, f->seed = 1, f->output = "fig9.png";
    cli_options_t args = CLI_OPTIONS(argc, argv, options);
    int opt;
    while ((opt = cli_next_option(&args)) != -1) {
        if (opt == 'h') {
            fputs(usage, stdout);
            return 1;
        }
        if (opt == OPT_KEEP)
            o->keep = args.value;
        else if (opt == OPT_DEPTH)
            o->depth = 1;
        else if (fig_option(opt, &args, f) != 1)
            return CLI_USAGE;
    }
    return 0;
}

/* Diffuse objects placed along the path: a stage just under it, a sphere,
 * a cylinder and a box on it, all within 2–3 cm of the axis, where the
 * paper's 1-D light field holds (§5.2, §5.4: no variation across the path at
 * the scale of the objects; 12 cm off it, the light of the near projector
 * would already be 10% off, spec/environment1d.md §8); the camera looks
 * across the path. Sizes in metres, scaled by S. */
#define S 0.5
static int fig9_scene(const fig_frame_t *f, uint32_t w, uint32_t h, pseq_render_scene_t **out)
{
    pseq_render_scene_t *s = NULL;
    if (pseq_render_scene_new(&s))
        return -1;
    pseq_material_t white = { PSEQ_MATERIAL_DIFFUSE, { 0.75f, 0.75f, 0.75f }, 0 };
    uint32_t m;
    int rc = pseq_render_scene_add_material(s, &white, &m) != 0;
    double L = f->length > 0 ? f->length : 0.7, floor_b = -0.045 * S;
    pseq_shape_t stage = { 0 };
    stage.type = PSEQ_SHAPE_RECTANGLE;
    fig_point(f, 0, floor_b, 0, stage.center);
    for (int i = 0; i < 3; i++) {
        stage.half_u[i] = 0.09 * S * f->side[i];
        stage.half_v[i] = 0.47 * L * f->along[i];
    }
    rc |= pseq_render_scene_add_object(s, &stage, NULL, m, NULL, 0, NULL) != 0;
    pseq_shape_t ball = { 0 };
    ball.type = PSEQ_SHAPE_SPHERE;
    ball.radius = 0.04 * S;
    fig_point(f, -0.2 * L, floor_b + ball.radius, 0, ball.center);
    rc |= pseq_render_scene_add_object(s, &ball, NULL, m, NULL, 0, NULL) != 0;
    pseq_shape_t cyl = { 0 };
    cyl.type = PSEQ_SHAPE_CYLINDER;
    fig_point(f, 0.22 * L, floor_b, -0.01 * S, cyl.center);
    memcpy(cyl.axis, f->up, sizeof cyl.axis);
    cyl.radius = 0.03 * S;
    cyl.height = 0.08 * S;
    cyl.caps = 1;
    rc |= pseq_render_scene_add_object(s, &cyl, NULL, m, NULL, 0, NULL) != 0;
    pseq_shape_t box = { 0 };
    box.type = PSEQ_SHAPE_BOX;
    box.half_size[0] = box.half_size[1] = box.half_size[2] = 0.025 * S;
    double c[3], axis[3] = { f->up[0], f->up[1], f->up[2] }, q[4], r[9], t[12];
    fig_point(f, 0.02 * L, floor_b + 0.025 * S, 0.03 * S, c);
    pseq_quat_from_axis_angle(axis, 0.5, q);
    pseq_quat_to_matrix(q, r);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            t[4 * i + j] = r[3 * i + j];
        t[4 * i + 3] = c[i];
    }
    rc |= pseq_render_scene_add_object(s, &box, t, m, NULL, 0, NULL) != 0;
    /* above and beside the path, far enough for the whole row of objects
     * (they sit at ±0.22 of the path's length) to be in view */
    pseq_camera_desc_t cam = { PSEQ_CAMERA_PERSPECTIVE, { 0 }, { 0 }, { 0 }, 34, 0, w, h };
    fig_point(f, 0, 0.29 * L, -0.43 * L, cam.position);
    fig_point(f, 0, -0.03, 0, cam.look_at);
    memcpy(cam.up, f->up, sizeof cam.up);
    rc |= pseq_render_scene_set_camera(s, &cam) != 0;
    if (rc) {
        pseq_render_scene_free(&s);
        return -1;
    }
    *out = s;
    return 0;
}
#undef S

typedef struct progress_ctx {
    const char *label;
    int quiet;
} progress_ctx_t;

static void progress(void *user, uint64_t done, uint64_t total)
{
    progress_ctx_t *p = user;
    if (!p->quiet)
        cli_progress(p->label, done, total);
}

static int render_one(const pseq_render_scene_t *s, const pseq_light_t *l, const pseq_render_options_t *base,
                      const char *label, int quiet, float *rgba)
{
    pseq_render_options_t o = *base;
    progress_ctx_t p = { label, quiet };
    o.progress = progress;
    o.progress_user = &p;
    pseq_result_t rc = pseq_render_frame(s, 0, l, &o, rgba);
    if (!quiet)
        cli_progress_done();
    if (rc)
        cli_error("rendering %s: %s", label, pseq_strerror(rc));
    return rc ? -1 : 0;
}

int cmd_fig9(int argc, char **argv)
{
    fig9_options_t o;
    int rc = parse(argc, argv, &o);
    if (rc)
        return rc == 1 ? CLI_OK : rc;
    char kept[PATH_MAX];
    snprintf(kept, sizeof kept, "%.4000s/sequence.pseq", o.keep ? o.keep : ".");
    if (cli_check_output(o.fig.output, 1) || (o.keep && cli_check_output(kept, 1)))
        return CLI_FAILED;
    char msg[512], scene_path[PATH_MAX], vol_path[PATH_MAX];
    fig_scratch_t scratch = { .dir = "" };
    if (o.fig.scene)
        snprintf(scene_path, sizeof scene_path, "%s", o.fig.scene);
    else if (fig_default_scene(scene_path, msg)) {
        cli_error("%s", msg);
        return CLI_FAILED;
    }
    const char *names[4] = { "-truth", "-nearest", "-reprojected", "-depth" };
    int nimg = o.depth ? 4 : 3; /* truth and the methods */
    {
        char exr[4][PATH_MAX];
        const char *ins[] = { scene_path, o.fig.volume }, *outs[] = { o.fig.output, exr[0], exr[1], exr[2], exr[3] };
        for (int i = 0; i < nimg; i++)
            sibling_path(o.fig.output, names[i], ".exr", exr[i], sizeof exr[i]);
        if ((rc = cli_check_distinct_all(ins, 2, outs, nimg + 1)) != CLI_OK)
            return rc;
        for (int i = 0; i < nimg + 1; i++)
            cli_remove_stale_temps(outs[i]);
    }
    int threads = o.fig.threads > 0 ? (int)o.fig.threads : pseq_cpu_count();
    /* Pre-flight: three RGBA renders and the sheet's five RGB panels;
     * their EXR files and the PNG. */
    fig_capture_t cap = fig_capture_of(&o.fig, threads);
    double pixels = (double)o.fig.width * o.fig.height;
    if (fig_preflight(&o.fig.limits, o.fig.volume ? NULL : &cap, o.keep, o.fig.output,
                      pixels * (nimg * 4 + (2 * nimg - 1) * 3) * sizeof(float),
                      pixels * (nimg * 4 * sizeof(float) + (2 * nimg - 1) * 3)))
        return CLI_FAILED;
    pseq_scene_t *scene = NULL;
    if (pseq_scene_load(scene_path, &scene, msg)) {
        cli_error("%s", msg);
        return CLI_FAILED;
    }
    rc = CLI_FAILED;
    pseq_env_volume_t *vol = NULL;
    pseq_render_scene_t *rs = NULL;
    fig_truth_t truth;
    memset(&truth, 0, sizeof truth);
    float *img[4] = { NULL, NULL, NULL, NULL };
    /* the probe sequence */
    if (fig_open_volume(&o.fig, &cap, scene_path, "fig9", o.keep, &scratch, vol_path, &vol))
        goto done;
    fig_frame_t f;
    fig_path_frame(scene, &f);
    if (fig9_scene(&f, (uint32_t)o.fig.width, (uint32_t)o.fig.height, &rs)) {
        cli_error("%s: cannot place the objects along its path", scene_path);
        goto done;
    }
    if (fig_truth_light(scene, threads, &truth, msg)) {
        cli_error("%s: %s", scene_path, msg);
        goto done;
    }
    size_t n = (size_t)o.fig.width * o.fig.height;
    for (int i = 0; i < nimg; i++)
        if (!(img[i] = malloc(sizeof(float) * 4 * n))) {
            cli_error("out of memory");
            goto done;
        }
    pseq_render_options_t ro = fig_render_options(&o.fig, threads);
    if (render_one(rs, &truth.light, &ro, "ground truth", o.fig.quiet, img[0]))
        goto done;
    static const int modes[3] = { PSEQ_ENV_NEAREST, PSEQ_ENV_REPROJECTED, PSEQ_ENV_DEPTH };
    for (int k = 0; k < nimg - 1; k++) {
        pseq_env1d_t *e = NULL;
        pseq_env_light_t *l = NULL;
        if (fig_volume_light(vol, modes[k], threads, &e, &l, msg)) {
            cli_error("%s: %s", vol_path, msg);
            goto done;
        }
        int bad = render_one(rs, pseq_env_light_get(l), &ro, pseq_env_mode_name(modes[k]), o.fig.quiet, img[1 + k]);
        pseq_env_light_free(&l);
        pseq_env1d_destroy(&e);
        if (bad)
            goto done;
    }
    double err_near = relative_rmse(img[1], img[0], n), err_rep = relative_rmse(img[2], img[0], n);
    const pseq_volume_t *v = pseq_env_volume_record(vol);
    printf("Fig. 9: %s, %u probes %ux%u, %ux%u pixels, %lld samples\n", scene_path, v->count, v->width,
           v->height, o.fig.width, o.fig.height, o.fig.samples);
    printf("relative RMSE against the ground truth:\n");
    printf("  nearest      %.4f\n", err_near);
    printf("  reprojected  %.4f  (%.2f of nearest)\n", err_rep, err_near > 0 ? err_rep / err_near : 0);
    double err_depth = o.depth ? relative_rmse(img[3], img[0], n) : 0;
    if (o.depth)
        printf("  depth        %.4f  (%.2f of reprojected)\n", err_depth, err_rep > 0 ? err_depth / err_rep : 0);
    /* files: the renders and the sheet */
    for (int i = 0; i < nimg; i++) {
        char exr[PATH_MAX];
        sibling_path(o.fig.output, names[i], ".exr", exr, sizeof exr);
        if (write_render(exr, NULL, img[i], o.fig.width, o.fig.height, 0, TONEMAP_FILMIC, NULL, 0, msg)) {
            cli_error("%s", msg);
            goto done;
        }
    }
    /* tone-mapped renders on top, error heat maps below: |method − truth|
     * per pixel over the truth's mean radiance, full red at 50% */
    double mean = 0;
    size_t covered = 0;
    for (size_t i = 0; i < n; i++)
        if (img[0][4 * i + 3] > 0) {
            mean += (img[0][4 * i] + img[0][4 * i + 1] + img[0][4 * i + 2]) / 3;
            covered++;
        }
    mean = covered ? mean / covered : 1;
    double exposure = mean > 0 ? log2(0.18 / mean) : 0;
    /* panels: the renders, then the methods' error maps */
    float *disp = malloc(sizeof(float) * 3 * n * (2 * nimg - 1));
    if (!disp) {
        cli_error("out of memory");
        goto done;
    }
    for (int k = 0; k < nimg; k++)
        for (size_t i = 0; i < n; i++)
            tonemap_rgb(img[k] + 4 * i, exposure, TONEMAP_FILMIC, disp + 3 * (k * n + i));
    for (int k = 0; k < nimg - 1; k++)
        for (size_t i = 0; i < n; i++) {
            double e = 0;
            for (int c = 0; c < 3; c++) {
                double d = img[1 + k][4 * i + c] - img[0][4 * i + c];
                e += d * d;
            }
            heat_rgb(sqrt(e / 3) / mean, 0.5, disp + 3 * ((nimg + k) * n + i));
        }
    char l1[96], l2[96], l3[96], title[256];
    snprintf(l1, sizeof l1, "error: nearest, RMSE %.1f%%", 100 * err_near);
    snprintf(l2, sizeof l2, "error: reprojected, RMSE %.1f%%", 100 * err_rep);
    snprintf(l3, sizeof l3, "error: depth, RMSE %.1f%%", 100 * err_depth);
    snprintf(title, sizeof title, "Fig. 9: %u probes, %lld spp; heat: |error| / mean radiance, red = 50%%", v->count,
             o.fig.samples);
    sheet_cell_t cells3[6] = { { disp, "ground truth (the scene itself)" },
                               { disp + 3 * n, "naive nearest probe" },
                               { disp + 6 * n, "reprojected environment1D" },
                               { NULL, NULL },
                               { disp + 9 * n, l1 },
                               { disp + 12 * n, l2 } };
    sheet_cell_t cells4[8] = { { disp, "ground truth (the scene itself)" },
                               { disp + 3 * n, "naive nearest probe" },
                               { disp + 6 * n, "reprojected environment1D" },
                               { disp + 9 * n, "depth proxy" },
                               { NULL, NULL },
                               { disp + 12 * n, l1 },
                               { disp + 15 * n, l2 },
                               { disp + 18 * n, l3 } };
    pseq_result_t wr = sheet_write(o.fig.output, title, o.depth ? cells4 : cells3, nimg, 2, o.fig.width,
                                   o.fig.height, msg);
    free(disp);
    if (wr) {
        cli_error("%s", msg);
        goto done;
    }
    if (!o.fig.quiet)
        printf("wrote %s and its %d renders (EXR)\n", o.fig.output, nimg);
    rc = CLI_OK;
done:
    for (int i = 0; i < 4; i++)
        free(img[i]);
    fig_truth_free(&truth);
    pseq_render_scene_free(&rs);
    pseq_env_volume_close(&vol);
    pseq_scene_free(&scene);
    fig_scratch_remove(&scratch);
    return rc;
}
