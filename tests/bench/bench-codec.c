/* bench-codec.c — the rate–distortion table of stored probe volumes
 * (issue 3) on the simulated Fig. 9 sequence.
 *
 * `pseq fig9 --keep` simulates the sequence (100 probes 256×128 of the
 * simulator's noise-free radiance, as a float32 volume). Each setting of
 * `pseq convert` (half floats, the wavelet codec at several error targets,
 * adaptive slice reduction, both) stores the volume; the stored volume is
 * decoded, and diffuse objects along the path (as in Fig. 9) are rendered
 * lit by it through the reprojected environment1D lookup. The render from
 * the float32 volume is the reference; both renders use the same random
 * numbers AND the same light sampling (tables and sources built from the
 * float32 volume, only the radiance coming from the decoded one), so their
 * difference is the image change the stored volume causes, not Monte Carlo
 * noise (two seeds of the same render differ by ~30% at 32 spp here).
 *
 * Columns: stored bytes of the volume record, float32 bytes / stored bytes,
 * relative RMSE ‖x̂ − x‖/‖x‖ of the slices (interpolated along z as
 * environment1D does, for adaptive volumes) and of the rendered image.
 * Usage: bench-codec [--volume FILE] [WxH [SAMPLES [FIG9-OPTIONS...]]]; run from the build
 * folder. FIG9-OPTIONS go to `pseq fig9` (e.g. --probes 20 --probe-size
 * 64x32 --supersample 2 for the small table of tests/export/rate-distortion.sh). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../export/bench_util.h"
#include "../export/fixture.h"
#include "render/pseq_env.h"
#include "render/pseq_env_light.h"
#include "libformat/util/vecmath.h"
#include "pseq_records.h"
#include "render/pseq_render.h"

struct setting {
    const char *name, *options;
};

static const struct setting settings[] = {
    { "half floats", "--volume-pixel half" },
    { "wavelet, error 0.1%", "--volume-codec wavelet --codec-error 0.001" },
    { "wavelet, error 0.3%", "--volume-codec wavelet --codec-error 0.003" },
    { "wavelet, error 1%", "--volume-codec wavelet --codec-error 0.01" },
    { "wavelet, error 3%", "--volume-codec wavelet --codec-error 0.03" },
    { "wavelet, error 10%", "--volume-codec wavelet --codec-error 0.1" },
    { "adaptive 1%", "--adaptive 0.01" },
    { "adaptive 0.3% + wavelet 0.3%", "--adaptive 0.003 --volume-codec wavelet --codec-error 0.003" },
};

/* Stored bytes of the first (coded) volume record and its float32 size. */
static int volume_bytes(const char *path, uint64_t *stored, uint64_t *float32)
{
    pseq_reader_t *r = NULL;
    size_t i;
    pseq_payload_t p;
    int rc = -1;
    if (!pseq_reader_open(&r, path, NULL, 0) &&
        (!pseq_reader_find(r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i) ||
         !pseq_reader_find(r, PSEQ_KIND_VOLUME_CODED, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i)) &&
        !pseq_reader_load(r, i, &p)) {
        pseq_record_info_t e;
        pseq_reader_info(r, i, &e);
        pseq_volume_coded_t c;
        pseq_volume_t v;
        int coded = e.kind == PSEQ_KIND_VOLUME_CODED;
        if (coded ? !pseq_parse_volume_coded(&p, &c) : !pseq_parse_volume(&p, &v)) {
            const pseq_volume_t *g = coded ? &c.volume : &v;
            *stored = e.stored_size;
            *float32 = (uint64_t)g->count * g->width * g->height * g->channels * 4;
            rc = 0;
        }
        pseq_payload_release(r, &p);
    }
    pseq_reader_close(&r);
    return rc;
}

/* A copy of the float volume in `in` at `out` with its non-finite texels
 * set to 0, as the codec stores them: the simulated sequence has a few
 * (one NaN texel in 2.5 million at the default settings), and a render
 * through a NaN texel loses every sample that touches it, which would be
 * counted as the codec's error. *count: texel values replaced. */
static int sanitized_copy(const char *in, const char *out, size_t *count)
{
    pseq_reader_t *r = NULL;
    pseq_writer_t *w = NULL;
    pseq_payload_t p;
    pseq_volume_t v;
    size_t i;
    int rc = -1;
    *count = 0;
    if (pseq_reader_open(&r, in, NULL, 0) ||
        pseq_reader_find(r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i) || pseq_reader_load(r, i, &p)) {
        pseq_reader_close(&r);
        return -1;
    }
    if (!pseq_parse_volume(&p, &v) && v.pixel_type == PSEQ_PIXEL_FLOAT) {
        size_t n = (size_t)v.count * v.width * v.height * v.channels;
        float *px = malloc(n * sizeof(float));
        pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
        wo.codec = PSEQ_CODEC_NONE;
        wo.flags = PSEQ_WRITE_OVERWRITE;
        if (px) {
            memcpy(px, v.pixels, n * sizeof(float));
            for (size_t k = 0; k < n; k++)
                if (!isfinite(px[k])) {
                    px[k] = 0;
                    ++*count;
                }
            v.pixels = px;
            if (!pseq_writer_open(&w, out, NULL, &wo) && !pseq_write_volume(w, &v, PSEQ_CODEC_NONE) &&
                !pseq_writer_finish(w))
                rc = 0;
            pseq_writer_close(&w);
            free(px);
        }
    }
    pseq_payload_release(r, &p);
    pseq_reader_close(&r);
    return rc;
}

/* ‖x̂ − x‖/‖x‖ over the slices of the float32 volume `a`, x̂ the float
 * volume `b` interpolated along z at a's slice positions. */
static double slice_error(const pseq_volume_t *a, const pseq_volume_t *b)
{
    size_t n = (size_t)a->width * a->height * a->channels;
    double e = 0, s = 0;
    uint32_t m = 0;
    for (uint32_t k = 0; k < a->count; k++) {
        while (m + 1 < b->count && b->entries[m + 1].z <= a->entries[k].z)
            m++;
        uint32_t q = m + 1 < b->count ? m + 1 : m;
        double t = q == m ? 0 : (a->entries[k].z - b->entries[m].z) / (b->entries[q].z - b->entries[m].z);
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        const float *x = (const float *)a->pixels + k * n, *y0 = (const float *)b->pixels + m * n,
                    *y1 = (const float *)b->pixels + q * n;
        for (size_t v = 0; v < n; v++) {
            double d = (1 - t) * y0[v] + t * y1[v] - x[v];
            e += d * d;
            s += (double)x[v] * x[v];
        }
    }
    return s > 0 ? sqrt(e / s) : NAN;
}

/* mid + a·along + b·up + c·side of the path. */
struct frame {
    double mid[3], along[3], up[3], side[3], length;
};

static void at(const struct frame *f, double a, double b, double c, double out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = f->mid[i] + a * f->along[i] + b * f->up[i] + c * f->side[i];
}

/* Diffuse objects within a few centimetres of the path, where a 1-D light
 * field holds (the paper's §5.4): a stage under it, a sphere, a cylinder;
 * the camera looks across the path from above. */
static int objects(const pseq_volume_t *v, uint32_t w, uint32_t h, pseq_render_scene_t **out)
{
    struct frame f;
    const double *p0 = v->entries[0].position, *p1 = v->entries[v->count - 1].position;
    double world_up[3] = { 0, 1, 0 };
    for (int i = 0; i < 3; i++) {
        f.mid[i] = 0.5 * (p0[i] + p1[i]);
        f.along[i] = p1[i] - p0[i];
    }
    f.length = pseq_normalize3(f.along);
    double k = pseq_dot3(world_up, f.along);
    for (int i = 0; i < 3; i++)
        f.up[i] = world_up[i] - k * f.along[i];
    pseq_normalize3(f.up);
    pseq_cross3(f.along, f.up, f.side);
    pseq_render_scene_t *s = NULL;
    if (pseq_render_scene_new(&s))
        return -1;
    pseq_material_t grey = { PSEQ_MATERIAL_DIFFUSE, { 0.7f, 0.7f, 0.7f }, 0 };
    uint32_t m;
    int rc = pseq_render_scene_add_material(s, &grey, &m) != 0;
    pseq_shape_t stage = { .type = PSEQ_SHAPE_RECTANGLE };
    at(&f, 0, -0.05, 0, stage.center);
    for (int i = 0; i < 3; i++) {
        stage.half_u[i] = 0.08 * f.side[i];
        stage.half_v[i] = 0.45 * f.length * f.along[i];
    }
    rc |= pseq_render_scene_add_object(s, &stage, NULL, m, NULL, 0, NULL) != 0;
    pseq_shape_t ball = { .type = PSEQ_SHAPE_SPHERE, .radius = 0.035 };
    at(&f, -0.15 * f.length, -0.015, 0.005, ball.center);
    rc |= pseq_render_scene_add_object(s, &ball, NULL, m, NULL, 0, NULL) != 0;
    pseq_shape_t can = { .type = PSEQ_SHAPE_CYLINDER, .radius = 0.025, .height = 0.07, .caps = 1 };
    at(&f, 0.18 * f.length, -0.05, -0.015, can.center);
    memcpy(can.axis, f.up, sizeof can.axis);
    rc |= pseq_render_scene_add_object(s, &can, NULL, m, NULL, 0, NULL) != 0;
    pseq_camera_desc_t cam = { PSEQ_CAMERA_PERSPECTIVE, { 0 }, { 0 }, { 0 }, 55, 0, w, h };
    at(&f, 0, 0.12, -0.4, cam.position);
    at(&f, 0, -0.03, 0, cam.look_at);
    memcpy(cam.up, f.up, sizeof cam.up);
    rc |= pseq_render_scene_set_camera(s, &cam) != 0;
    if (rc)
        pseq_render_scene_free(&s);
    *out = s;
    return rc ? -1 : 0;
}

struct lit {
    pseq_env_volume_t *volume;
    pseq_env1d_t *env;
};

static int open_lit(const char *path, struct lit *l)
{
    pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
    char msg[256];
    memset(l, 0, sizeof *l);
    if (pseq_env_volume_open(&l->volume, path, 0, PSEQ_ENV_ALLOW_DECODE) ||
        pseq_env1d_create(&l->env, l->volume, &cfg, msg)) {
        fprintf(stderr, "bench-codec: %s: %s\n", path, pseq_env_volume_message(l->volume));
        return -1;
    }
    return 0;
}

static void close_lit(struct lit *l)
{
    pseq_env1d_destroy(&l->env);
    pseq_env_volume_close(&l->volume);
}

static int run(const char *fmt, const char *a, const char *b, const char *c, const char *d)
{
    char cmd[16384];
    snprintf(cmd, sizeof cmd, fmt, a, b, c, d);
    int st = bench_run(cmd, NULL);
    if (st)
        fprintf(stderr, "bench-codec: failed: %s\n", cmd);
    return st;
}

/* The temporary folder goes on every exit, failures included. */
static char *work_dir;

static void remove_work_dir(void)
{
    if (work_dir) {
        char cmd[8192];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", work_dir);
        bench_run(cmd, NULL);
        free(work_dir);
        work_dir = NULL;
    }
}

int main(int argc, char **argv)
{
    const char *given = NULL; /* --volume FILE: a float volume instead of fig9's */
    if (argc > 2 && !strcmp(argv[1], "--volume")) {
        given = argv[2];
        argv += 2;
        argc -= 2;
    }
    uint32_t w = 160, h = 120, spp = argc > 2 ? (uint32_t)atoi(argv[2]) : 32;
    if (argc > 1 && sscanf(argv[1], "%ux%u", &w, &h) != 2)
        return 2;
    char *dir = fixture_tmpdir(), cwd[4096], pseq[4200], volume[4200], coded[4200], decoded[4200], raw[4200];
    if (!dir || !getcwd(cwd, sizeof cwd))
        return 1;
    work_dir = dir;
    atexit(remove_work_dir);
    /* The tool: $PSEQ (as make check sets it), else ./pseq. */
    const char *tool = getenv("PSEQ");
    if (tool && *tool)
        snprintf(pseq, sizeof pseq, "%s", tool);
    else
        snprintf(pseq, sizeof pseq, "%s/pseq", cwd);
    if (!given && run("'%s' help | grep -q '^  fig9 '%s%s%s", pseq, "", "", "")) {
        printf("bench-codec: skipped: needs %s with its fig9 command (run from the build folder, or set PSEQ)\n", pseq);
        return 0;
    }
    snprintf(raw, sizeof raw, "%s/volume.pseq", dir);
    snprintf(volume, sizeof volume, "%s/reference.pseq", dir);
    snprintf(coded, sizeof coded, "%s/coded.pseq", dir);
    snprintf(decoded, sizeof decoded, "%s/decoded.pseq", dir);
    /* The sequence only: fig9's own render is made as small as it goes. */
    char extra[4096] = "";
    for (int i = 3; i < argc; i++) {
        size_t used = strlen(extra);
        snprintf(extra + used, sizeof extra - used, " '%s'", argv[i]);
    }
    if (!given && run("'%s' fig9 --keep '%s' -o '%s/fig9.png' --size 8x6 --samples 1 -q%s >/dev/null", pseq, dir, dir,
                      extra))
        return 1;
    size_t non_finite;
    if (sanitized_copy(given ? given : raw, volume, &non_finite)) {
        fprintf(stderr, "bench-codec: %s: no float probe volume\n", given ? given : raw);
        return 1;
    }
    struct lit ref;
    pseq_render_scene_t *scene = NULL;
    pseq_env_light_t *sampling = NULL;
    pseq_env_light_options_t lo = PSEQ_ENV_LIGHT_OPTIONS;
    lo.threads = 2;
    if (open_lit(volume, &ref) || objects(pseq_env_volume_record(ref.volume), w, h, &scene) ||
        pseq_env_light_create(&sampling, ref.env, &lo))
        return 1;
    const pseq_volume_t *orig = pseq_env_volume_record(ref.volume);
    pseq_render_options_t ro = PSEQ_RENDER_OPTIONS;
    ro.samples = spp;
    ro.threads = 2;
    size_t px = (size_t)w * h;
    float *base = malloc(px * 4 * sizeof(float)), *img = malloc(px * 4 * sizeof(float));
    float *rgb0 = malloc(px * 3 * sizeof(float)), *rgb1 = malloc(px * 3 * sizeof(float));
    if (!base || !img || !rgb0 || !rgb1 || pseq_render_frame(scene, 0, pseq_env_light_get(sampling), &ro, base))
        return 1;
    for (size_t i = 0; i < px; i++)
        memcpy(rgb0 + 3 * i, base + 4 * i, 3 * sizeof(float));
    uint64_t stored, f32;
    if (volume_bytes(volume, &stored, &f32))
        return 1;
    printf("rate-distortion of stored probe volumes: simulated Fig. 9 sequence (%u probes %ux%u, float32 %.1f MB), "
           "renders %ux%u at %u spp\n",
           orig->count, orig->width, orig->height, f32 / 1e6, w, h, spp);
    printf("(the reference: %zu non-finite texel values of the %s set to 0, as the codec stores them)\n", non_finite,
           given ? given : "simulated volume");
    printf("%-30s %11s %8s %13s %13s\n", "setting", "bytes", "ratio", "slice error", "render error");
    printf("%-30s %11llu %8.1f %13s %13s\n", "float32 (reference)", (unsigned long long)stored, (double)f32 / stored,
           "0", "0");
    for (size_t k = 0; k < sizeof settings / sizeof settings[0]; k++) {
        struct lit dec;
        if (run("'%s' convert -q -f '%s' '%s' %s", pseq, volume, coded, settings[k].options) ||
            run("'%s' convert -q -f '%s' '%s' --volume-codec none --volume-pixel float%s", pseq, coded, decoded, "") ||
            volume_bytes(coded, &stored, &f32) || open_lit(decoded, &dec))
            return 1;
        /* The same sampling as the reference; only the radiance differs. */
        pseq_light_t light = *pseq_env_light_get(sampling);
        light.ctx = dec.env;
        if (pseq_render_frame(scene, 0, &light, &ro, img))
            return 1;
        for (size_t i = 0; i < px; i++)
            memcpy(rgb1 + 3 * i, img + 4 * i, 3 * sizeof(float));
        double se = slice_error(orig, pseq_env_volume_record(dec.volume));
        double re = fixture_rel_rmse(rgb1, rgb0, px * 3);
        printf("%-30s %11llu %8.1f %13.5f %13.5f\n", settings[k].name, (unsigned long long)stored,
               (double)f32 / stored, se, re);
        close_lit(&dec);
    }
    printf("ratio: float32 volume bytes / stored bytes; errors: relative RMSE against the float32 volume (slices "
           "interpolated along z) and against its render with the same samples\n");
    pseq_env_light_free(&sampling);
    pseq_render_scene_free(&scene);
    close_lit(&ref);
    free(base);
    free(img);
    free(rgb0);
    free(rgb1);
    return 0;
}
