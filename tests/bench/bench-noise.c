/* bench-noise.c — noise per sample and per second of the renderer's light
 * sampling (issue 14): relative RMS of a render against a noise-free
 * reference, at equal samples and at equal time, for the single, nearest
 * and reprojected light.
 *
 * Scenes:
 *  - sphere: one diffuse sphere under one probe (traditional IBL), seen by an
 *    orthographic camera. The reference is exact: the bench intersects its
 *    own camera rays with the sphere and integrates albedo/π·∫ L(ω) cos dω by
 *    deterministic quadrature over a grid 3× finer than the probe's texels
 *    (L is what the renderer's light returns; no sampling code is involved).
 *    `--cycles IMG.exr` (tests/bench/bench-noise-cycles.sh makes them: the
 *    same sphere by Blender's Cycles under the same latlong exported, one
 *    per seed) prints each image's relative RMS against the same reference
 *    and their median, so pseq and Cycles are measured in one run;
 *    `--converged IMG.exr` Cycles' converged render (its bias). `--seeds N`:
 *    pseq's sphere renders with seeds 1..N, and their median. The single mode takes no source cones
 *    (one probe at infinity has no parallax), so there is one row.
 *  - demo: the demo's objects and camera (demo/scene.json) under the demo's
 *    volume (`./setup.sh demo` makes it; skipped without it).
 *  - lamp: a diffuse sphere and a floor near a small bright lamp (a light
 *    field with parallax, tests/render/synth.h) captured into a volume.
 * For demo and lamp the reference is a render of REF× the samples with
 * another seed; its own noise (1/REF of the variance) is taken out of the
 * figure: rms = measured / sqrt(1 + 1/REF).
 *
 * Relative RMS = sqrt(Σ (Y − Y_ref)² / Σ Y_ref²) over the pixels that show an
 * object (luminance Y). Equal time scales each mode's figure to the single
 * mode's render time: noise ∝ 1/√samples ∝ 1/√time. Times are CPU time.
 * Usage: bench-noise [--sphere] [--seeds N] [--cycles IMG.exr]... [--converged IMG.exr]...
 *                    [SAMPLES [REF [DEMO_VOLUME]]]
 * (default 64 16 $srcdir/demo/probes.pseq); --sphere: the sphere scenes only. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "libformat/imageio/image_io.h"
#include "render/pseq_env_light.h"
#include "libformat/util/vecmath.h"
#include "render/pseq_render.h"
#include "libformat/util/parallel.h"
#include "synth.h"

#ifndef PSEQ_SRCDIR
#define PSEQ_SRCDIR "."
#endif

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static double luminance(const float *c)
{
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

typedef struct light_setup {
    pseq_env1d_t *e;
    pseq_env_light_t *l;
    double build_s;
} light_setup_t;

static int light_open(light_setup_t *ls, const pseq_env_volume_t *v, int mode, int sources)
{
    pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
    cfg.mode = mode;
    cfg.probe = pseq_env_volume_record(v)->count / 2;
    char msg[256];
    if (pseq_env1d_create(&ls->e, v, &cfg, msg)) {
        fprintf(stderr, "bench-noise: %s\n", msg);
        return 0;
    }
    pseq_env_light_options_t lo = PSEQ_ENV_LIGHT_OPTIONS;
    lo.threads = pseq_cpu_count();
    lo.find_sources = sources;
    double t0 = cpu_now();
    if (pseq_env_light_create(&ls->l, ls->e, &lo)) {
        fprintf(stderr, "bench-noise: could not set up the light\n");
        return 0;
    }
    ls->build_s = cpu_now() - t0;
    return 1;
}

static void light_close(light_setup_t *ls)
{
    pseq_env_light_free(&ls->l);
    pseq_env1d_destroy(&ls->e);
}

/* Render and return the CPU time. */
static double render(const pseq_render_scene_t *s, const pseq_light_t *l, uint32_t spp, uint64_t seed, float *rgba)
{
    pseq_render_options_t o = PSEQ_RENDER_OPTIONS;
    o.samples = spp;
    o.max_depth = 4;
    o.seed = seed;
    o.threads = pseq_cpu_count();
    double t0 = cpu_now();
    if (pseq_render_frame(s, 0, l, &o, rgba)) {
        fprintf(stderr, "bench-noise: render failed\n");
        exit(1);
    }
    return cpu_now() - t0;
}

/* Relative RMS of img against ref over pixels where both show an object
 * fully (alpha 1), or where mask is set when a mask is given. */
static double relative_rms(const float *img, const float *ref, const unsigned char *mask, size_t pixels)
{
    double num = 0, den = 0;
    for (size_t i = 0; i < pixels; i++) {
        if (mask ? !mask[i] : !(img[4 * i + 3] == 1 && ref[4 * i + 3] == 1))
            continue;
        double y = luminance(img + 4 * i), r = luminance(ref + 4 * i);
        num += (y - r) * (y - r);
        den += r * r;
    }
    return den > 0 ? sqrt(num / den) : NAN;
}

/* ---- the sphere scene's exact reference ---- */
#define SPHERE_PX 64     /* image side */
#define SPHERE_R 0.05    /* metres */
#define SPHERE_VIEW 0.12 /* orthographic view height, metres */

/* albedo/π · ∫ L(ω) max(0, n·ω) dω for the normals at every pixel corner of
 * the orthographic view, by midpoint quadrature on a latitude–longitude grid
 * about +y (rows×2rows cells); pixel values are the mean of their 4 corners
 * (the renderer averages over the pixel). mask: pixels whose whole square
 * lies on the sphere. */
static void sphere_reference(const pseq_env1d_t *e, const double C[3], double albedo, uint32_t rows, float *ref,
                             unsigned char *mask)
{
    uint32_t cols = 2 * rows, n = rows * cols;
    double (*dir)[3] = malloc(sizeof *dir * n);
    double *weight = malloc(sizeof *weight * n);
    if (!dir || !weight)
        exit(1);
    for (uint32_t r = 0; r < rows; r++) {
        double t0 = PSEQ_PI * r / rows, t1 = PSEQ_PI * (r + 1) / rows, tm = 0.5 * (t0 + t1);
        double omega = 2 * PSEQ_PI / cols * (cos(t0) - cos(t1));
        for (uint32_t c = 0; c < cols; c++) {
            double phi = 2 * PSEQ_PI * (c + 0.5) / cols;
            double *d = dir[r * cols + c];
            d[0] = sin(tm) * cos(phi), d[1] = cos(tm), d[2] = sin(tm) * sin(phi);
            float rgb[3];
            pseq_environment1d(e, C, d, rgb);
            weight[r * cols + c] = luminance(rgb) * omega;
        }
    }
    uint32_t side = SPHERE_PX + 1;
    double *corner = malloc(sizeof *corner * side * side);
    if (!corner)
        exit(1);
    double px_m = SPHERE_VIEW / SPHERE_PX;
    for (uint32_t y = 0; y < side; y++)
        for (uint32_t x = 0; x < side; x++) {
            /* camera at +z looking down −z, up +y: image x is +x, image y is −y */
            double a = (x - 0.5 * SPHERE_PX) * px_m, b = (0.5 * SPHERE_PX - y) * px_m;
            double h = SPHERE_R * SPHERE_R - a * a - b * b;
            double sum = 0;
            if (h > 0) {
                double nrm[3] = { a / SPHERE_R, b / SPHERE_R, sqrt(h) / SPHERE_R };
                for (uint32_t i = 0; i < n; i++) {
                    double c = pseq_dot3(nrm, dir[i]);
                    if (c > 0)
                        sum += weight[i] * c;
                }
            }
            corner[y * side + x] = albedo / PSEQ_PI * sum;
        }
    for (uint32_t y = 0; y < SPHERE_PX; y++)
        for (uint32_t x = 0; x < SPHERE_PX; x++) {
            size_t i = (size_t)y * SPHERE_PX + x;
            double a = (x + 0.5 - 0.5 * SPHERE_PX) * px_m, b = (0.5 * SPHERE_PX - y - 0.5) * px_m;
            mask[i] = sqrt(a * a + b * b) + 0.75 * px_m < SPHERE_R;
            double v = 0.25 * (corner[y * side + x] + corner[y * side + x + 1] + corner[(y + 1) * side + x] +
                               corner[(y + 1) * side + x + 1]);
            /* grey: luminance of (v, v, v) is v */
            ref[4 * i] = ref[4 * i + 1] = ref[4 * i + 2] = (float)v;
            ref[4 * i + 3] = 1;
        }
    free(corner);
    free(dir);
    free(weight);
}

/* Sum of luminance over the mask: the mean ratio of two images says how far
 * apart their expectations are (bias), apart from the noise. */
static double masked_sum(const float *img, const unsigned char *mask, size_t pixels)
{
    double sum = 0;
    for (size_t i = 0; i < pixels; i++)
        if (mask[i])
            sum += luminance(img + 4 * i);
    return sum;
}

static double median(double *x, int n)
{
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && x[j] < x[j - 1]; j--) {
            double t = x[j];
            x[j] = x[j - 1], x[j - 1] = t;
        }
    return n % 2 ? x[n / 2] : 0.5 * (x[n / 2 - 1] + x[n / 2]);
}

/* Another renderer's image of the sphere (RGB(A), SPHERE_PX square) against
 * the reference: its relative RMS (printed with the mean ratio). */
static double compare_image(const char *path, const float *ref, const unsigned char *mask, size_t pixels)
{
    pseq_raster_t r = { 0 };
    char msg[512];
    if (pseq_raster_read(path, 3, 4096, &r, msg)) {
        fprintf(stderr, "bench-noise: %s\n", msg);
        exit(1);
    }
    if ((size_t)r.width * r.height != pixels || r.width != SPHERE_PX) {
        fprintf(stderr, "bench-noise: %s: %ux%u, not the sphere's %dx%d\n", path, r.width, r.height, SPHERE_PX,
                SPHERE_PX);
        exit(1);
    }
    float *img = malloc(sizeof *img * 4 * pixels);
    if (!img)
        exit(1);
    for (size_t i = 0; i < pixels; i++) {
        memcpy(img + 4 * i, r.pixels + 3 * i, 3 * sizeof *img);
        img[4 * i + 3] = 1;
    }
    double rms = relative_rms(img, ref, mask, pixels);
    printf("  %s: relative RMS %.4f, mean ratio %.4f\n", path, rms,
           masked_sum(img, mask, pixels) / masked_sum(ref, mask, pixels));
    free(img);
    pseq_raster_free(&r);
    return rms;
}

/* What the sphere bench compares: seeds of pseq's render, other renderers'
 * images at the same samples (their median printed) and converged ones. */
typedef struct sphere_opts {
    int seeds;
    char *cycles[16], *converged[4];
    int ncycles, nconverged;
} sphere_opts_t;

static void bench_sphere(const pseq_env_volume_t *v, const char *what, uint32_t spp, const sphere_opts_t *so)
{
    const pseq_volume_t *rec = pseq_env_volume_record(v);
    pseq_render_scene_t *s = NULL;
    pseq_render_scene_new(&s);
    pseq_material_t white = { PSEQ_MATERIAL_DIFFUSE, { 0.75f, 0.75f, 0.75f }, 0 };
    uint32_t id;
    pseq_render_scene_add_material(s, &white, &id);
    double mid = 0.5 * (rec->entries[0].z + rec->entries[rec->count - 1].z);
    double C[3];
    for (int i = 0; i < 3; i++)
        C[i] = rec->axis_origin[i] + mid * rec->axis_direction[i];
    pseq_shape_t ball = { 0 };
    ball.type = PSEQ_SHAPE_SPHERE;
    memcpy(ball.center, C, sizeof C);
    ball.radius = SPHERE_R;
    pseq_render_scene_add_object(s, &ball, NULL, id, NULL, 0, NULL);
    pseq_camera_desc_t cam = { PSEQ_CAMERA_ORTHOGRAPHIC, { C[0], C[1], C[2] + 1 }, { C[0], C[1], C[2] }, { 0, 1, 0 },
                               0, SPHERE_VIEW, SPHERE_PX, SPHERE_PX };
    pseq_render_scene_set_camera(s, &cam);
    size_t pixels = (size_t)SPHERE_PX * SPHERE_PX;
    float *img = malloc(sizeof *img * 4 * pixels), *ref = malloc(sizeof *ref * 4 * pixels);
    unsigned char *mask = malloc(pixels);
    if (!img || !ref || !mask)
        exit(1);
    printf("sphere (%s): one diffuse sphere, single probe, exact reference by quadrature; %u samples\n", what, spp);
    light_setup_t ls = { 0 };
    if (!light_open(&ls, v, PSEQ_ENV_SINGLE, 1))
        exit(1);
    sphere_reference(ls.e, C, white.color[0], 3 * rec->height, ref, mask);
    double noise[16], t = 0;
    int seeds = so->seeds < 1 ? 1 : so->seeds > 16 ? 16 : so->seeds;
    printf("  pseq render, single, seed 1..%d: relative RMS", seeds);
    for (int k = 0; k < seeds; k++) {
        t += render(s, pseq_env_light_get(ls.l), spp, 1 + k, img);
        noise[k] = relative_rms(img, ref, mask, pixels);
        printf(" %.4f", noise[k]);
    }
    printf("\n  pseq render, single: relative RMS %.4f (median)   render %.2f s, light set-up %.2f s\n",
           median(noise, seeds), t / seeds, ls.build_s);
    /* the reference's own error and the estimator's bias: a converged
     * render should come out near 0, its mean ratio near 1 */
    float *conv = malloc(sizeof *conv * 4 * pixels);
    if (!conv)
        exit(1);
    render(s, pseq_env_light_get(ls.l), spp * 64, 2, conv);
    printf("  (check of the reference: a %u-sample render is %.4f from it, mean ratio %.4f)\n", spp * 64,
           relative_rms(conv, ref, mask, pixels), masked_sum(conv, mask, pixels) / masked_sum(ref, mask, pixels));
    free(conv);
    light_close(&ls);
    double other[16];
    for (int i = 0; i < so->ncycles; i++)
        other[i] = compare_image(so->cycles[i], ref, mask, pixels);
    if (so->ncycles)
        printf("  Cycles, %d seeds: relative RMS %.4f (median); pseq / Cycles %.3f\n", so->ncycles,
               median(other, so->ncycles), median(noise, seeds) / median(other, so->ncycles));
    for (int i = 0; i < so->nconverged; i++)
        compare_image(so->converged[i], ref, mask, pixels);
    free(img), free(ref), free(mask);
    pseq_render_scene_free(&s);
}

/* ---- demo and lamp scenes, against a converged render ---- */
static void bench_modes(const char *name, const pseq_env_volume_t *v, const pseq_render_scene_t *s, uint32_t w,
                        uint32_t h, uint32_t spp, uint32_t ref_factor)
{
    static const int modes[3] = { PSEQ_ENV_SINGLE, PSEQ_ENV_NEAREST, PSEQ_ENV_REPROJECTED };
    size_t pixels = (size_t)w * h;
    float *img = malloc(sizeof *img * 4 * pixels), *ref = malloc(sizeof *ref * 4 * pixels);
    if (!img || !ref)
        exit(1);
    printf("%s: %ux%u, %u samples against %u (noise of the reference removed)\n", name, w, h, spp,
           spp * ref_factor);
    printf("  %-12s %-8s %10s %9s %10s %12s\n", "mode", "sources", "rel. RMS", "render s", "set-up s",
           "RMS @ time");
    double t_single = 0;
    for (int m = 0; m < 3; m++)
        for (int sources = 1; sources >= 0; sources--) {
            light_setup_t ls = { 0 };
            if (!light_open(&ls, v, modes[m], sources))
                exit(1);
            const pseq_light_t *l = pseq_env_light_get(ls.l);
            if (sources)
                render(s, l, spp * ref_factor, 7777, ref);
            double t = render(s, l, spp, 1, img);
            if (m == 0 && sources)
                t_single = t;
            double noise = relative_rms(img, ref, NULL, pixels) / sqrt(1 + 1.0 / ref_factor);
            printf("  %-12s %-8s %10.4f %9.2f %10.2f %12.4f\n", pseq_env_mode_name(modes[m]), sources ? "on" : "off",
                   noise, t, ls.build_s, noise * sqrt(t / t_single));
            light_close(&ls);
        }
    free(img), free(ref);
}

static pseq_render_scene_t *demo_scene(uint32_t w, uint32_t h)
{
    /* demo/scene.json, at a smaller size */
    pseq_render_scene_t *s = NULL;
    pseq_render_scene_new(&s);
    pseq_material_t mats[3] = { { PSEQ_MATERIAL_DIFFUSE, { 0.75f, 0.75f, 0.75f }, 0 },
                                { PSEQ_MATERIAL_MIRROR, { 0.9f, 0.9f, 0.9f }, 0 },
                                { PSEQ_MATERIAL_GLOSSY, { 1.0f, 0.78f, 0.35f }, 0.2f } };
    uint32_t id[3];
    for (int i = 0; i < 3; i++)
        pseq_render_scene_add_material(s, &mats[i], &id[i]);
    pseq_shape_t o = { 0 };
    o.type = PSEQ_SHAPE_SPHERE, o.center[1] = -0.05, o.center[2] = -0.2, o.radius = 0.05;
    pseq_render_scene_add_object(s, &o, NULL, id[0], NULL, 0, NULL);
    memset(&o, 0, sizeof o);
    o.type = PSEQ_SHAPE_CYLINDER, o.center[1] = -0.1, o.center[2] = -0.06, o.radius = 0.04, o.height = 0.1;
    o.axis[1] = 1, o.caps = 1;
    pseq_render_scene_add_object(s, &o, NULL, id[0], NULL, 0, NULL);
    memset(&o, 0, sizeof o);
    o.type = PSEQ_SHAPE_BOX, o.half_size[0] = o.half_size[1] = o.half_size[2] = 0.04;
    double c = cos(PSEQ_PI / 6), sn = sin(PSEQ_PI / 6);
    double box[12] = { c, 0, sn, 0.0, 0, 1, 0, -0.05, -sn, 0, c, 0.07 };
    pseq_render_scene_add_object(s, &o, box, id[2], NULL, 0, NULL);
    memset(&o, 0, sizeof o);
    o.type = PSEQ_SHAPE_SPHERE, o.center[1] = -0.05, o.center[2] = 0.26, o.radius = 0.05;
    pseq_render_scene_add_object(s, &o, NULL, id[1], NULL, 0, NULL);
    pseq_camera_desc_t cam = { PSEQ_CAMERA_PERSPECTIVE, { 0.3, 0.06, -0.36 }, { 0, -0.06, 0.02 }, { 0, 1, 0 }, 45, 0,
                               w, h };
    pseq_render_scene_set_camera(s, &cam);
    return s;
}

/* A lamp 2 cm across, 0.25 m from the objects, 3000× the walls' radiance. */
static void lamp_field(synth_field_t *f)
{
    synth_field_default(f);
    f->spot[0] = 0.2, f->spot[1] = 0.3, f->spot[2] = 0.05;
    f->spot_radius = 0.01;
    f->spot_rgb[0] = f->spot_rgb[1] = f->spot_rgb[2] = 3000;
}

static pseq_render_scene_t *lamp_scene(uint32_t w, uint32_t h)
{
    pseq_render_scene_t *s = NULL;
    pseq_render_scene_new(&s);
    pseq_material_t white = { PSEQ_MATERIAL_DIFFUSE, { 0.7f, 0.7f, 0.7f }, 0 };
    uint32_t id;
    pseq_render_scene_add_material(s, &white, &id);
    pseq_shape_t o = { 0 };
    o.type = PSEQ_SHAPE_RECTANGLE, o.center[1] = -0.1, o.half_u[0] = 0.2, o.half_v[2] = 0.3;
    pseq_render_scene_add_object(s, &o, NULL, id, NULL, 0, NULL);
    for (int k = 0; k < 2; k++) {
        memset(&o, 0, sizeof o);
        o.type = PSEQ_SHAPE_SPHERE, o.center[1] = -0.05, o.center[2] = -0.12 + 0.24 * k, o.radius = 0.05;
        pseq_render_scene_add_object(s, &o, NULL, id, NULL, 0, NULL);
    }
    pseq_camera_desc_t cam = { PSEQ_CAMERA_PERSPECTIVE, { 0.35, 0.12, 0 }, { 0, -0.07, 0 }, { 0, 1, 0 }, 60, 0, w, h };
    pseq_render_scene_set_camera(s, &cam);
    return s;
}

int main(int argc, char **argv)
{
    sphere_opts_t so = { .seeds = 1 };
    int sphere_only = 0, a = 1;
    for (; a < argc && argv[a][0] == '-' && argv[a][1] == '-'; a++) {
        if (strcmp(argv[a], "--sphere") == 0)
            sphere_only = 1;
        else if (strcmp(argv[a], "--seeds") == 0 && a + 1 < argc)
            so.seeds = atoi(argv[++a]);
        else if (strcmp(argv[a], "--cycles") == 0 && a + 1 < argc && so.ncycles < 16)
            so.cycles[so.ncycles++] = argv[++a];
        else if (strcmp(argv[a], "--converged") == 0 && a + 1 < argc && so.nconverged < 4)
            so.converged[so.nconverged++] = argv[++a];
        else {
            fprintf(stderr, "usage: bench-noise [--sphere] [--seeds N] [--cycles IMG.exr]... [--converged IMG.exr]... "
                            "[SAMPLES [REF [DEMO_VOLUME]]]\n");
            return 2;
        }
    }
    argc -= a - 1, argv += a - 1;
    uint32_t spp = argc > 1 ? (uint32_t)atoi(argv[1]) : 64, ref = argc > 2 ? (uint32_t)atoi(argv[2]) : 16;
    const char *demo = argc > 3 ? argv[3] : PSEQ_SRCDIR "/demo/probes.pseq";
    if (spp < 1 || ref < 1)
        return 2;
    char dir[512], path[600];
    snprintf(dir, sizeof dir, "%s/pseq-bench-noise-%d", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp", (int)getpid());
    snprintf(path, sizeof path, "%s/lamp.pseq", dir);
    if (mkdir(dir, 0700))
        return 1;
    synth_field_t f;
    lamp_field(&f);
    synth_capture_t c;
    synth_capture_default(&c);
    c.count = 96, c.width = 256, c.height = 128;
    if (synth_write_volume(path, &f, &c)) {
        fprintf(stderr, "bench-noise: could not write %s\n", path);
        return 1;
    }
    pseq_env_volume_t *lamp = NULL, *dv = NULL;
    if (pseq_env_volume_open(&lamp, path, 0, 0)) {
        fprintf(stderr, "bench-noise: %s\n", pseq_env_volume_message(lamp));
        return 1;
    }
    int have_demo = access(demo, R_OK) == 0 && pseq_env_volume_open(&dv, demo, 0, 0) == PSEQ_OK;
    setvbuf(stdout, NULL, _IOLBF, 0); /* rows as they come, also into a pipe */
    printf("bench-noise: CPU times, %d threads\n", pseq_cpu_count());
    if (have_demo)
        bench_sphere(dv, "the demo's volume", spp, &so);
    else if (so.ncycles || so.nconverged) {
        fprintf(stderr, "bench-noise: --cycles needs the demo volume %s\n", demo);
        return 1;
    } else
        printf("(no %s: run ./setup.sh demo for the demo scene)\n", demo);
    sphere_opts_t lamp_opts = { .seeds = so.seeds };
    bench_sphere(lamp, "the lamp volume", spp, &lamp_opts);
    if (have_demo && !sphere_only) {
        pseq_render_scene_t *s = demo_scene(160, 100);
        bench_modes("demo", dv, s, 160, 100, spp, ref);
        pseq_render_scene_free(&s);
    }
    if (!sphere_only) {
        pseq_render_scene_t *s = lamp_scene(128, 96);
        bench_modes("lamp", lamp, s, 128, 96, spp, ref);
        pseq_render_scene_free(&s);
    }
    pseq_env_volume_close(&dv);
    pseq_env_volume_close(&lamp);
    remove(path);
    rmdir(dir);
    return 0;
}
