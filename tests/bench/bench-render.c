/* bench-render.c — whole renders (issue 6): a scene of diffuse, glossy and
 * mirror objects along the path, lit by a probe volume spatially varying
 * (reprojected) and by one probe (single), at equal samples: the time ratio
 * (target ≤ 1.3×); and the process's peak memory against the volume's size
 * plus the scene's own (target ≤ 1.1× volume + scene), the volume being
 * mapped, not copied. The light's set-up (tables, sources) is timed when
 * first built and when mapped from the light-tables record that first build
 * stored (issue 14: ≤ 1.3× including set-up once stored). The two lights'
 * renders alternate; figures are medians of five runs. The volume is
 * written by a child process so that its making does not count. Times are
 * CPU time. The peak memory of one render is measured in a fresh process
 * (--peak, below); the timing process's own, holding both lights, is
 * printed beside it.
 * Usage: bench-render [PROBES [WIDTHxHEIGHT [SAMPLES]]] (default 160 512x256 64). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "libformat/util/parallel.h"
#include "render/pseq_env_light.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "render/pseq_render.h"
#include "stage_scene.h"
#include "synth.h"

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double peak_mb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss / 1024.0; /* kB on Linux */
}

/* `bench-render --peak FILE`: what one render holds — FILE's volume
 * mapped, one spatially varying light with its tables mapped from FILE's
 * record, one render — printed as a ratio to the volume's pixel bytes. Run
 * as a fresh process (exec'd by main), so that the figure is one render's
 * and nothing of the timing runs' (which hold both lights at once). */
static int one_render_peak(const char *path, int spp)
{
    uint32_t w = 160, h = 120;
    pseq_render_scene_t *scene = stage_scene_new(w, h);
    float *img = malloc(sizeof *img * 4 * w * h);
    double base = peak_mb();
    pseq_env_volume_t *v = NULL;
    pseq_env1d_t *e = NULL;
    pseq_env_light_t *l = NULL;
    pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
    cfg.mode = PSEQ_ENV_REPROJECTED;
    pseq_env_light_options_t lo = PSEQ_ENV_LIGHT_OPTIONS;
    pseq_render_options_t o = PSEQ_RENDER_OPTIONS;
    o.samples = spp;
    o.max_depth = 4;
    o.threads = lo.threads = pseq_cpu_count();
    char msg[256];
    if (!scene || !img || pseq_env_volume_open(&v, path, 0, 0) || pseq_env1d_create(&e, v, &cfg, msg) ||
        pseq_env_light_create(&l, e, &lo) || pseq_render_frame(scene, 0, pseq_env_light_get(l), &o, img)) {
        fprintf(stderr, "bench-render --peak: %s: cannot render\n", path);
        return 1;
    }
    double volume_mb = pseq_env_volume_pixel_bytes(v) / (1024.0 * 1024.0), peak = peak_mb();
    printf("  peak memory, one spatially varying render (tables mapped): %.1f MiB above the scene's %.1f MiB = "
           "%.3fx the volume (target <= 1.1x)%s\n",
           peak - base, base, (peak - base) / volume_mb,
           pseq_env_light_origin(l) == PSEQ_ENV_LIGHT_STORED ? "" : "; the tables were NOT mapped");
    pseq_env_light_free(&l);
    pseq_env1d_destroy(&e);
    pseq_env_volume_close(&v);
    pseq_render_scene_free(&scene);
    free(img);
    return 0;
}

/* A light field with stripes along the path and a small bright spot. */
static int write_volume(const char *path, const synth_capture_t *c)
{
    size_t texels = (size_t)c->width * c->height;
    float *px = malloc(texels * 3 * c->count * sizeof *px);
    if (!px)
        return 1;
    for (uint32_t k = 0; k < c->count; k++) {
        double z = synth_probe_z(c, k);
        for (uint32_t y = 0; y < c->height; y++)
            for (uint32_t x = 0; x < c->width; x++) {
                double d[3];
                pseq_mapping_direction(c->mapping, (x + 0.5) / c->width, (y + 0.5) / c->height, d);
                float *p = px + 3 * (k * texels + (size_t)y * c->width + x);
                double stripe = sin(2 * PSEQ_PI * (z + 0.3 * d[2]) / 0.066) > 0 ? 1 : 0.1;
                double spot = pseq_dot3(d, (double[3]){ -0.35, 0.7, 0.6 }) > 0.9997 ? 4000 * stripe : 0;
                for (int i = 0; i < 3; i++)
                    p[i] = (float)(0.3 + 0.7 * (d[1] > 0 ? d[1] : 0) * (1 + 0.1 * i) + spot);
            }
    }
    int rc = synth_write_pixels(path, c, px) != PSEQ_OK;
    free(px);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc == 4 && !strcmp(argv[1], "--peak"))
        return one_render_peak(argv[2], atoi(argv[3]));
    synth_capture_t c;
    synth_capture_default(&c);
    c.count = argc > 1 ? (uint32_t)atoi(argv[1]) : 160;
    c.width = 512, c.height = 256;
    if (argc > 2 && sscanf(argv[2], "%ux%u", &c.width, &c.height) != 2)
        return 2;
    uint32_t spp = argc > 3 ? (uint32_t)atoi(argv[3]) : 64;
    c.pixel_type = PSEQ_PIXEL_HALF;
    c.z_first = -0.35, c.z_last = 0.35;
    char dir[512], path[600];
    snprintf(dir, sizeof dir, "%s/pseq-bench-render-%d", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp", (int)getpid());
    snprintf(path, sizeof path, "%s/volume.pseq", dir);
    if (mkdir(dir, 0700))
        return 1;
    pid_t child = fork();
    if (child == 0)
        _exit(write_volume(path, &c));
    int status = 1;
    waitpid(child, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status)) {
        fprintf(stderr, "bench-render: could not write %s\n", path);
        return 1;
    }
    uint32_t w = 160, h = 120;
    pseq_render_scene_t *scene = stage_scene_new(w, h);
    float *img = malloc(sizeof *img * 4 * w * h);
    double base = peak_mb();
    pseq_env_volume_t *v = NULL;
    if (pseq_env_volume_open(&v, path, 0, 0)) {
        fprintf(stderr, "bench-render: %s\n", pseq_env_volume_message(v));
        return 1;
    }
    double volume_mb = pseq_env_volume_pixel_bytes(v) / (1024.0 * 1024.0);
    int threads = pseq_cpu_count();
    /* pass 0 builds each light from the volume (the first build) and
     * stores both in a copy of the file; pass 1 maps them from that copy,
     * as every later render, frame or farm task does (spec/environment1d.md
     * §7.4). In each pass the two lights' renders alternate, so that the
     * machine's load shifts both alike: each run gives one ratio, and the
     * figures are medians over the runs. */
    enum { RUNS = 5 };
    double setup[2][2], render_s[2][2][RUNS], ratio[2][RUNS], with_setup[2][RUNS], write_s = 0;
    size_t table_bytes = 0;
    char stored[640];
    snprintf(stored, sizeof stored, "%s/stored.pseq", dir);
    pseq_writer_t *wr = NULL;
    pseq_reader_t *r = NULL;
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.sync = PSEQ_SYNC_NEVER;
    if (pseq_reader_open(&r, path, NULL, PSEQ_OPEN_STREAM) || pseq_writer_open(&wr, stored, NULL, &wo)) {
        fprintf(stderr, "bench-render: cannot copy %s\n", path);
        return 1;
    }
    for (size_t i = 0; i < pseq_reader_count(r); i++)
        pseq_writer_copy(wr, r, i);
    pseq_reader_close(&r);
    int from_record = 1;
    pseq_render_options_t o = PSEQ_RENDER_OPTIONS;
    o.samples = spp;
    o.max_depth = 4;
    o.threads = threads;
    for (int pass = 0; pass < 2; pass++) {
        pseq_env_volume_t *pv = v;
        if (pass == 1 && pseq_env_volume_open(&pv, stored, 0, 0)) {
            fprintf(stderr, "bench-render: %s\n", pseq_env_volume_message(pv));
            return 1;
        }
        pseq_env1d_t *e[2] = { NULL, NULL };
        pseq_env_light_t *l[2] = { NULL, NULL };
        for (int mode = 0; mode < 2; mode++) {
            pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
            cfg.mode = mode == 0 ? PSEQ_ENV_SINGLE : PSEQ_ENV_REPROJECTED;
            cfg.probe = c.count / 2;
            char msg[256];
            pseq_env1d_create(&e[mode], pv, &cfg, msg);
            pseq_env_light_options_t lo = PSEQ_ENV_LIGHT_OPTIONS;
            lo.threads = threads;
            double t0 = cpu_now();
            pseq_env_light_create(&l[mode], e[mode], &lo);
            setup[pass][mode] = cpu_now() - t0;
            if (pass == 0) {
                table_bytes = pseq_env_light_bytes(l[mode]);
                t0 = cpu_now();
                pseq_env_light_write(l[mode], wr);
                write_s += cpu_now() - t0;
            } else {
                from_record &= pseq_env_light_origin(l[mode]) == PSEQ_ENV_LIGHT_STORED;
            }
        }
        for (int run = 0; run < RUNS; run++) {
            for (int k = 0; k < 2; k++) {
                int mode = (run + k) % 2; /* alternate which goes first */
                double a = cpu_now();
                pseq_render_frame(scene, 0, pseq_env_light_get(l[mode]), &o, img);
                render_s[pass][mode][run] = cpu_now() - a;
            }
            ratio[pass][run] = render_s[pass][1][run] / render_s[pass][0][run];
            with_setup[pass][run] =
                (render_s[pass][1][run] + setup[pass][1]) / (render_s[pass][0][run] + setup[pass][0]);
        }
        for (int mode = 0; mode < 2; mode++) {
            pseq_env_light_free(&l[mode]);
            pseq_env1d_destroy(&e[mode]);
            qsort(render_s[pass][mode], RUNS, sizeof(double), cmp);
        }
        qsort(ratio[pass], RUNS, sizeof(double), cmp);
        qsort(with_setup[pass], RUNS, sizeof(double), cmp);
        if (pass == 0) {
            double t0 = cpu_now();
            if (pseq_writer_finish(wr)) {
                fprintf(stderr, "bench-render: %s\n", pseq_writer_message(wr));
                return 1;
            }
            write_s += cpu_now() - t0;
            pseq_writer_close(&wr);
            /* the copy maps its own volume: this one's pages leave first,
             * so the peak stays one volume's */
            pseq_env_volume_close(&v);
        } else {
            pseq_env_volume_close(&pv);
        }
    }
    double peak = peak_mb();
    int m = RUNS / 2;
    printf("volume: %u probes %ux%u half, %.1f MiB mapped; render %ux%u, %u samples, %d threads, CPU time, "
           "medians of %d alternating runs\n",
           c.count, c.width, c.height, volume_mb, w, h, spp, threads, RUNS);
    for (int pass = 0; pass < 2; pass++) {
        printf("  %s: light set-up %.4f s single, %.4f s spatially varying; renders %.2f s, %.2f s\n",
               pass ? "tables stored (mapped)" : "first build           ", setup[pass][0], setup[pass][1],
               render_s[pass][0][m], render_s[pass][1][m]);
        printf("    spatially varying vs single probe: %.2fx the render, %.2fx with the light's set-up%s\n",
               ratio[pass][m], with_setup[pass][m], pass ? " (target <= 1.3x)" : "");
    }
    printf("  storing both lights' tables: %.3f s%s\n", write_s,
           from_record ? "" : "; the second pass did NOT map them from the record");
    printf("  peak memory, both lights held for the runs above: %.1f MiB above the scene's %.1f MiB = %.3fx the volume; "
           "tables %.1f MiB\n",
           peak - base, base, (peak - base) / volume_mb, table_bytes / (1024.0 * 1024.0));
    fflush(stdout);
    char samples[32];
    snprintf(samples, sizeof samples, "%u", spp);
    child = fork();
    if (child == 0) {
        execl("/proc/self/exe", "bench-render", "--peak", stored, samples, (char *)NULL);
        _exit(127);
    }
    waitpid(child, &status, 0);
    pseq_env_volume_close(&v);
    pseq_render_scene_free(&scene);
    free(img);
    remove(path);
    remove(stored);
    rmdir(dir);
    return 0;
}
