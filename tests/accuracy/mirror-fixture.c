/* mirror-fixture.c — the accuracy tests' independent fixture generator and
 * judge (brute-force model: mirror_truth.h). Commands:
 *
 *   render DIR [options]      mirror-ball images DIR/ball_%04d.exr of a rig moving
 *                             along world z, and DIR/track.csv, as another
 *                             renderer would write them for `pseq import`
 *   compare-env IMG...        world-frame latlong probes (e.g. from
 *                             `pseq export exr --volume`) against the analytic
 *                             environment: relative RMSE against the environment
 *                             averaged over each texel by this program, and the
 *                             angular offset of each spot's centroid in texels
 *   truth-at X Y Z OUT.exr    the brute-force radiance arriving at a world point,
 *                             as a latlong image (near field included); with
 *                             --reproject what the paper's method ideally
 *                             returns there: each direction d traced from the
 *                             point of the path (world z axis, within
 *                             [--z0, --z1]) nearest the line P + u·d (Eq. 5)
 *   env1d FILE.pseq X Y Z OUT.exr   what a renderer looks up at a world point
 *                             from the file's probe volume (render/pseq_env.h,
 *                             --mode reprojected|nearest|single), as a latlong
 *                             image, each texel averaged like truth-at's
 *   env3d FILE.pseq X Y Z OUT.exr   the same from the file's probe set
 *                             (render/pseq_env3d.h, environment3D)
 *   rmse A.exr B.exr          relative RMSE of A against B
 *
 * Options: --view orthographic|perspective, --size WxH, --center X,Y,
 * --radius PX, --sphere-radius M, --distance M, --frames N, --z0 M, --z1 M,
 * --roll DEG (roll of the first frame about the path), --roll-step DEG,
 * --env analytic|target|FILE.exr (target: a checker all round, for calibration), --near (lamp and slats), --supersample N,
 * --cone DEG (compare: only directions within DEG of world +z, the camera's
 * side), --max-texels T, --max-rmse E (compare: exit 1 beyond them),
 * --mode M (env1d), --passes N and --pass-spacing M (render: N parallel passes
 * of --frames frames each, pass j at world x = j·M, all from z0 to z1).
 * Images are read and written with the project's image reader (OpenImageIO);
 * no geometry of libpseq is used. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/imageio/image_io.h"
#include "mirror_truth.h"
#include "render/pseq_env.h"
#include "render/pseq_env3d.h"

static const double PI = 3.14159265358979323846;

typedef struct options {
    truth_camera_t cam;
    int frames;
    double z0, z1, roll, roll_step;
    const char *env;
    int near;
    double cone, max_texels, max_rmse;
    uint32_t out_w, out_h;
    const char *mode;
    int reproject;
    int passes;
    double pass_spacing;
    double focus, k;
    int lamp_focus, no_sources;
} options_t;

static int die(const char *fmt, const char *what)
{
    fprintf(stderr, "mirror-fixture: ");
    fprintf(stderr, fmt, what);
    fputc('\n', stderr);
    return 2;
}

/* Options from argv[i..]; positional arguments are collected in pos. */
static int parse(int argc, char **argv, int i, options_t *o, char **pos, int *npos)
{
    memset(o, 0, sizeof *o);
    o->cam.width = o->cam.height = 128;
    o->cam.R = 0.025;
    o->cam.D = 0.35;
    o->cam.supersample = 4;
    o->frames = 11;
    o->z0 = -0.2;
    o->z1 = 0.2;
    o->env = "analytic";
    o->cone = 150;
    o->max_texels = INFINITY;
    o->max_rmse = INFINITY;
    o->out_w = 192;
    o->out_h = 96;
    o->mode = "reprojected";
    o->passes = 1;
    int have_centre = 0, have_radius = 0;
    *npos = 0;
    for (; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--lamp-focus") == 0 || strcmp(a, "--no-sources") == 0) {
            *(a[2] == 'l' ? &o->lamp_focus : &o->no_sources) = 1;
            continue;
        }
        if (strcmp(a, "--near") == 0 || strcmp(a, "--reproject") == 0) {
            *(a[2] == 'n' ? &o->near : &o->reproject) = 1;
            continue;
        }
        if (strncmp(a, "--", 2) != 0) {
            pos[(*npos)++] = argv[i];
            continue;
        }
        if (!v)
            return die("%s needs a value", a);
        i++;
        if (strcmp(a, "--view") == 0)
            o->cam.perspective = strcmp(v, "perspective") == 0;
        else if (strcmp(a, "--size") == 0) {
            if (sscanf(v, "%ux%u", &o->cam.width, &o->cam.height) != 2)
                return die("bad --size %s", v);
            o->out_w = o->cam.width;
            o->out_h = o->cam.height;
        } else if (strcmp(a, "--center") == 0) {
            if (sscanf(v, "%lf,%lf", &o->cam.cx, &o->cam.cy) != 2)
                return die("bad --center %s", v);
            have_centre = 1;
        } else if (strcmp(a, "--radius") == 0) {
            o->cam.r = atof(v);
            have_radius = 1;
        } else if (strcmp(a, "--sphere-radius") == 0)
            o->cam.R = atof(v);
        else if (strcmp(a, "--distance") == 0)
            o->cam.D = atof(v);
        else if (strcmp(a, "--frames") == 0)
            o->frames = atoi(v);
        else if (strcmp(a, "--z0") == 0)
            o->z0 = atof(v);
        else if (strcmp(a, "--z1") == 0)
            o->z1 = atof(v);
        else if (strcmp(a, "--roll") == 0)
            o->roll = atof(v);
        else if (strcmp(a, "--roll-step") == 0)
            o->roll_step = atof(v);
        else if (strcmp(a, "--env") == 0)
            o->env = v;
        else if (strcmp(a, "--supersample") == 0)
            o->cam.supersample = atoi(v);
        else if (strcmp(a, "--cone") == 0)
            o->cone = atof(v);
        else if (strcmp(a, "--max-texels") == 0)
            o->max_texels = atof(v);
        else if (strcmp(a, "--max-rmse") == 0)
            o->max_rmse = atof(v);
        else if (strcmp(a, "--mode") == 0)
            o->mode = v;
        else if (strcmp(a, "--passes") == 0)
            o->passes = atoi(v) > 0 ? atoi(v) : 1;
        else if (strcmp(a, "--focus") == 0)
            o->focus = atof(v);
        else if (strcmp(a, "--k") == 0)
            o->k = atof(v);
        else if (strcmp(a, "--pass-spacing") == 0)
            o->pass_spacing = atof(v);
        else
            return die("unknown option %s", a);
    }
    if (!have_centre) {
        o->cam.cx = o->cam.width / 2.0;
        o->cam.cy = o->cam.height / 2.0;
    }
    if (!have_radius)
        o->cam.r = 0.5 * (o->cam.width < o->cam.height ? o->cam.width : o->cam.height);
    return 0;
}

/* The environment the options name; a file is kept in *img. */
static int load_env(const options_t *o, truth_env_t *e, pseq_raster_t *img)
{
    memset(e, 0, sizeof *e);
    memset(img, 0, sizeof *img);
    if (strcmp(o->env, "analytic") == 0)
        return 0;
    if (strcmp(o->env, "target") == 0) {
        e->target = 1;
        return 0;
    }
    char why[512];
    if (pseq_raster_read(o->env, 3, 16384, img, why)) {
        fprintf(stderr, "mirror-fixture: %s\n", why);
        return 1;
    }
    e->latlong = img->pixels;
    e->width = img->width;
    e->height = img->height;
    return 0;
}

static int write_image(const char *path, float *px, uint32_t w, uint32_t h)
{
    pseq_raster_t img = { w, h, 3, px };
    char why[512];
    if (pseq_raster_write(path, &img, PSEQ_RASTER_FLOAT, why)) {
        fprintf(stderr, "mirror-fixture: %s\n", why);
        return 1;
    }
    return 0;
}

/* Frame k's pose: along world z from z0 to z1, rolled about the path; pass
 * k / frames at x = pass · pass_spacing. */
static void pose(const options_t *o, int k, double pos[3], double q[4])
{
    int pass = k / o->frames;
    k %= o->frames;
    double s = o->frames > 1 ? (double)k / (o->frames - 1) : 0;
    pos[0] = pass * o->pass_spacing;
    pos[1] = 0;
    pos[2] = o->z0 + s * (o->z1 - o->z0);
    double roll = (o->roll + k * o->roll_step) * PI / 180;
    q[0] = cos(roll / 2);
    q[1] = 0;
    q[2] = 0;
    q[3] = sin(roll / 2);
}

static int cmd_render(const options_t *o, const char *dir)
{
    truth_env_t e;
    pseq_raster_t img;
    if (load_env(o, &e, &img))
        return 1;
    truth_near_t n;
    truth_near_default(&n);
    n.on = o->near;
    char path[4096];
    snprintf(path, sizeof path, "%s/track.csv", dir);
    FILE *csv = fopen(path, "w");
    if (!csv) {
        fprintf(stderr, "mirror-fixture: %s: cannot write\n", path);
        return 1;
    }
    fprintf(csv, "frame,time,x,y,z,qw,qx,qy,qz\n");
    float *px = malloc((size_t)o->cam.width * o->cam.height * 3 * sizeof *px);
    int rc = px ? 0 : 1;
    for (int k = 0; k < o->frames * o->passes && !rc; k++) {
        double pos[3], q[4];
        pose(o, k, pos, q);
        fprintf(csv, "%d,%.6f,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", k, k / 25.0, pos[0], pos[1], pos[2], q[0],
                q[1], q[2], q[3]);
        truth_render(&o->cam, &e, &n, pos, q, px);
        snprintf(path, sizeof path, "%s/ball_%04d.exr", dir, k);
        rc = write_image(path, px, o->cam.width, o->cam.height);
    }
    if (fclose(csv))
        rc = 1;
    free(px);
    pseq_raster_free(&img);
    return rc;
}

/* World direction of latlong position (u, v) (spec/conventions.md §4.1). */
static void latlong_dir(double u, double v, double d[3])
{
    double lam = PI * (1 - 2 * u), phi = PI * (0.5 - v);
    d[0] = sin(lam) * cos(phi);
    d[1] = sin(phi);
    d[2] = cos(lam) * cos(phi);
}

/* Where the ray from `at` along d is looked up by the paper's method: the
 * point of the path (the world z axis, z in [z0, z1]) nearest its line. */
static void reprojected_origin(const double at[3], const double d[3], double z0, double z1, double o[3])
{
    double across = d[0] * d[0] + d[1] * d[1], z = at[2];
    if (across > 1e-12)
        z = at[2] - (at[0] * d[0] + at[1] * d[1]) / across * d[2];
    o[0] = o[1] = 0;
    o[2] = z < z0 ? z0 : z > z1 ? z1 : z;
}

/* The environment (or, with a point, everything arriving there; with
 * `reproject` at the path point reprojected_origin gives) averaged over each
 * texel of a W×H latlong, area-weighted, 6×6 samples a texel. */
static void resample_truth(const truth_env_t *e, const truth_near_t *n, const double *at, const options_t *reproject,
                           uint32_t w, uint32_t h, float *out)
{
    const int S = 6;
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            double sum[3] = { 0, 0, 0 }, wsum = 0;
            for (int j = 0; j < S; j++)
                for (int i = 0; i < S; i++) {
                    double u = (x + (i + 0.5) / S) / w, v = (y + (j + 0.5) / S) / h, d[3], rgb[3];
                    latlong_dir(u, v, d);
                    double wt = cos(PI * (0.5 - v));
                    double from[3];
                    if (at && reproject)
                        reprojected_origin(at, d, reproject->z0, reproject->z1, from);
                    if (at)
                        truth_trace(e, n, reproject ? from : at, d, rgb);
                    else
                        truth_env(e, d, rgb);
                    for (int c = 0; c < 3; c++)
                        sum[c] += wt * rgb[c];
                    wsum += wt;
                }
            for (int c = 0; c < 3; c++)
                out[((size_t)y * w + x) * 3 + c] = (float)(sum[c] / wsum);
        }
}

static double angle_between(const double a[3], const double b[3])
{
    double c[3] = { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
    return atan2(sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

/* Offset (texels of latlong row height) of spot k's centroid in the image. */
static double spot_offset(const pseq_raster_t *img, int k)
{
    double a[3], acc[3] = { 0, 0, 0 };
    truth_spot_direction(k, a);
    double window = 3.5 * TRUTH_SPOT_SIGMA_DEG * PI / 180;
    for (uint32_t y = 0; y < img->height; y++)
        for (uint32_t x = 0; x < img->width; x++) {
            double u = (x + 0.5) / img->width, v = (y + 0.5) / img->height, d[3], base[3];
            latlong_dir(u, v, d);
            if (angle_between(a, d) > window)
                continue;
            truth_env_base(d, base);
            double excess = img->pixels[((size_t)y * img->width + x) * 3] - base[0];
            double wt = excess * cos(PI * (0.5 - v)); /* × texel solid angle, up to a constant */
            for (int c = 0; c < 3; c++)
                acc[c] += wt * d[c];
        }
    return angle_between(a, acc) / (PI / img->height);
}

static int cmd_compare_env(const options_t *o, char **files, int count)
{
    truth_env_t e;
    pseq_raster_t envimg;
    if (load_env(o, &e, &envimg))
        return 1;
    double worst_rmse = 0, worst_texels = 0, sum_texels = 0;
    int spots_measured = 0;
    float *want = NULL;
    uint32_t ww = 0, wh = 0;
    double cone = o->cone * PI / 180, up[3] = { 0, 0, 1 };
    for (int f = 0; f < count; f++) {
        pseq_raster_t img;
        char why[512];
        if (pseq_raster_read(files[f], 3, 16384, &img, why)) {
            fprintf(stderr, "mirror-fixture: %s\n", why);
            free(want);
            return 1;
        }
        if (!want || ww != img.width || wh != img.height) {
            free(want);
            ww = img.width;
            wh = img.height;
            want = malloc((size_t)ww * wh * 3 * sizeof *want);
            resample_truth(&e, NULL, NULL, NULL, ww, wh, want);
        }
        double num = 0, den = 0;
        for (uint32_t y = 0; y < wh; y++)
            for (uint32_t x = 0; x < ww; x++) {
                double d[3];
                latlong_dir((x + 0.5) / ww, (y + 0.5) / wh, d);
                if (angle_between(up, d) > cone)
                    continue;
                double wt = cos(PI * (0.5 - (y + 0.5) / wh));
                for (int c = 0; c < 3; c++) {
                    size_t i = ((size_t)y * ww + x) * 3 + c;
                    num += wt * (img.pixels[i] - want[i]) * (img.pixels[i] - want[i]);
                    den += wt * want[i] * want[i];
                }
            }
        double rmse = sqrt(num / den), worst_spot = 0;
        if (!e.latlong)
            for (int k = 0; k < TRUTH_SPOTS; k++) {
                double s = spot_offset(&img, k);
                if (getenv("MIRROR_FIXTURE_VERBOSE"))
                    printf("%s: spot %d: %.4f texels\n", files[f], k, s);
                worst_spot = fmax(worst_spot, s);
                sum_texels += s;
                spots_measured++;
            }
        worst_rmse = fmax(worst_rmse, rmse);
        worst_texels = fmax(worst_texels, worst_spot);
        pseq_raster_free(&img);
    }
    free(want);
    pseq_raster_free(&envimg);
    printf("images %d: relative RMSE (max) %.5f", count, worst_rmse);
    if (spots_measured)
        printf(", spot centroid offset max %.4f mean %.4f texels", worst_texels, sum_texels / spots_measured);
    printf("\n");
    return worst_rmse > o->max_rmse || worst_texels > o->max_texels;
}

static int cmd_truth_at(const options_t *o, char **pos)
{
    truth_env_t e;
    pseq_raster_t envimg;
    if (load_env(o, &e, &envimg))
        return 1;
    truth_near_t n;
    truth_near_default(&n);
    n.on = o->near;
    double at[3] = { atof(pos[0]), atof(pos[1]), atof(pos[2]) };
    float *px = malloc((size_t)o->out_w * o->out_h * 3 * sizeof *px);
    if (!px)
        return 1;
    resample_truth(&e, &n, at, o->reproject ? o : NULL, o->out_w, o->out_h, px);
    int rc = write_image(pos[3], px, o->out_w, o->out_h);
    free(px);
    pseq_raster_free(&envimg);
    return rc;
}

typedef void (*lookup_fn)(const void *ctx, const double P[3], const double d[3], float rgb[3]);

static void lookup_1d(const void *ctx, const double P[3], const double d[3], float rgb[3])
{
    pseq_environment1d(ctx, P, d, rgb);
}

static void lookup_3d(const void *ctx, const double P[3], const double d[3], float rgb[3])
{
    pseq_environment3d(ctx, P, d, rgb);
}

static int sample_lookup(const options_t *o, char **pos, lookup_fn lookup, const void *env);

static int cmd_env1d(const options_t *o, char **pos)
{
    pseq_env_volume_t *vol = NULL;
    pseq_env1d_t *env = NULL;
    pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
    char why[256] = "";
    if (pseq_env_volume_open(&vol, pos[0], 0, 0) || pseq_env_mode_from_name(o->mode, &cfg.mode) ||
        pseq_env1d_create(&env, vol, &cfg, why)) {
        fprintf(stderr, "mirror-fixture: %s: %s%s\n", pos[0], vol ? pseq_env_volume_message(vol) : "", why);
        pseq_env_volume_close(&vol);
        return 1;
    }
    int rc = sample_lookup(o, pos, lookup_1d, env);
    pseq_env1d_destroy(&env);
    pseq_env_volume_close(&vol);
    return rc;
}

static int cmd_env3d(const options_t *o, char **pos)
{
    pseq_env3d_t *env = NULL;
    pseq_env3d_config_t cfg = PSEQ_ENV3D_CONFIG;
    cfg.focus_m = o->focus;
    pseq_env3d_source_t lamp;
    if (o->lamp_focus) { /* the near field's lamp as the lookup's source proxy */
        truth_near_t n;
        truth_near_default(&n);
        memcpy(lamp.position, n.lamp_centre, sizeof lamp.position);
        lamp.radius_m = n.lamp_radius;
        cfg.sources = &lamp;
        cfg.source_count = 1;
    }
    if (o->k > 0)
        cfg.k = (uint32_t)o->k;
    cfg.find_sources = !o->no_sources;
    if (pseq_env3d_open(&env, pos[0], 0, 0, &cfg)) {
        fprintf(stderr, "mirror-fixture: %s\n", pseq_env3d_message(env));
        pseq_env3d_close(&env);
        return 1;
    }
    size_t ns;
    const pseq_env3d_source_t *src = pseq_env3d_sources(env, &ns);
    for (size_t k = 0; getenv("MIRROR_FIXTURE_VERBOSE") && k < ns; k++)
        printf("source %zu: (%.4f, %.4f, %.4f) radius %.4f m\n", k, src[k].position[0], src[k].position[1],
               src[k].position[2], src[k].radius_m);
    int rc = sample_lookup(o, pos, lookup_3d, env);
    pseq_env3d_close(&env);
    return rc;
}

/* What `lookup` returns at the point pos[1..3], into the latlong pos[4]. */
static int sample_lookup(const options_t *o, char **pos, lookup_fn lookup, const void *env)
{
    double at[3] = { atof(pos[1]), atof(pos[2]), atof(pos[3]) };
    uint32_t w = o->out_w, h = o->out_h;
    float *px = malloc((size_t)w * h * 3 * sizeof *px);
    const int S = 6; /* as resample_truth */
    for (uint32_t y = 0; px && y < h; y++)
        for (uint32_t x = 0; x < w; x++) {
            double sum[3] = { 0, 0, 0 }, wsum = 0;
            for (int j = 0; j < S; j++)
                for (int i = 0; i < S; i++) {
                    double u = (x + (i + 0.5) / S) / w, v = (y + (j + 0.5) / S) / h, d[3];
                    float rgb[3];
                    latlong_dir(u, v, d);
                    double wt = cos(PI * (0.5 - v));
                    lookup(env, at, d, rgb);
                    for (int c = 0; c < 3; c++)
                        sum[c] += wt * rgb[c];
                    wsum += wt;
                }
            for (int c = 0; c < 3; c++)
                px[((size_t)y * w + x) * 3 + c] = (float)(sum[c] / wsum);
        }
    int rc = px ? write_image(pos[4], px, w, h) : 1;
    free(px);
    return rc;
}

static int cmd_rmse(const options_t *o, char **pos)
{
    pseq_raster_t a, b;
    char why[512];
    if (pseq_raster_read(pos[0], 3, 16384, &a, why) || pseq_raster_read(pos[1], 3, 16384, &b, why)) {
        fprintf(stderr, "mirror-fixture: %s\n", why);
        return 1;
    }
    if (a.width != b.width || a.height != b.height) {
        fprintf(stderr, "mirror-fixture: %s and %s differ in size\n", pos[0], pos[1]);
        return 1;
    }
    double num = 0, den = 0;
    for (uint32_t y = 0; y < a.height; y++) {
        double wt = cos(PI * (0.5 - (y + 0.5) / a.height));
        for (size_t i = (size_t)y * a.width * 3; i < (size_t)(y + 1) * a.width * 3; i++) {
            num += wt * (a.pixels[i] - b.pixels[i]) * (a.pixels[i] - b.pixels[i]);
            den += wt * b.pixels[i] * b.pixels[i];
        }
    }
    double e = sqrt(num / den);
    printf("relative RMSE %.5f\n", e);
    pseq_raster_free(&a);
    pseq_raster_free(&b);
    return e > o->max_rmse;
}

int main(int argc, char **argv)
{
    if (argc < 2)
        return die("%s", "usage: mirror-fixture render|compare-env|truth-at|rmse ...");
    options_t o;
    char **pos = calloc((size_t)argc, sizeof *pos);
    int npos = 0, rc;
    if (!pos || (rc = parse(argc, argv, 2, &o, pos, &npos))) {
        free(pos);
        return 2;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "render") == 0 && npos == 1)
        rc = cmd_render(&o, pos[0]);
    else if (strcmp(cmd, "compare-env") == 0 && npos >= 1)
        rc = cmd_compare_env(&o, pos, npos);
    else if (strcmp(cmd, "truth-at") == 0 && npos == 4)
        rc = cmd_truth_at(&o, pos);
    else if (strcmp(cmd, "env1d") == 0 && npos == 5)
        rc = cmd_env1d(&o, pos);
    else if (strcmp(cmd, "env3d") == 0 && npos == 5)
        rc = cmd_env3d(&o, pos);
    else if (strcmp(cmd, "rmse") == 0 && npos == 2)
        rc = cmd_rmse(&o, pos);
    else
        rc = die("bad command line for %s", cmd);
    free(pos);
    return rc;
}
