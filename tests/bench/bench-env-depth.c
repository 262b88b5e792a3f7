/* bench-env-depth.c — the depth mode's lookups per second against the
 * reprojected mode's, measured in the same run on the same points and
 * directions (spec/depth-proxy.md; issue 18's target: within 2x of
 * reprojected), and the time the proxy takes to estimate. Points sweep the
 * path slowly 3 cm off the axis (as a renderer visits them) and at random
 * within 10 cm of it. CPU time of this process (the machine may be shared);
 * medians of five runs. Usage: bench-env-depth [PROBES [WIDTHxHEIGHT]]
 * (default 200 256x128, fig9's probes). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include <unistd.h>

#include "render/pseq_env.h"
#include "synth.h"

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int by_value(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median5(double *v)
{
    qsort(v, 5, sizeof *v, by_value);
    return v[2];
}

int main(int argc, char **argv)
{
    synth_field_t f;
    synth_field_default(&f);
    synth_capture_t c;
    synth_capture_default(&c);
    c.count = 200;
    c.z_first = -0.35, c.z_last = 0.35;
    c.width = 256, c.height = 128;
    c.pixel_type = PSEQ_PIXEL_HALF;
    if (argc > 1)
        c.count = (uint32_t)atoi(argv[1]);
    if (argc > 2 && sscanf(argv[2], "%ux%u", &c.width, &c.height) != 2)
        return 2;
    char path[] = "/tmp/bench-env-depth-XXXXXX";
    int fd = mkstemp(path);
    if (fd < 0)
        return 1;
    close(fd);
    pseq_env_volume_t *v = NULL;
    if (synth_write_volume(path, &f, &c) || pseq_env_volume_open(&v, path, 0, 0)) {
        fprintf(stderr, "bench-env-depth: cannot write or open %s\n", path);
        unlink(path);
        return 1;
    }
    unlink(path);
    pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
    pseq_env1d_t *rep = NULL, *dep = NULL;
    char msg[256];
    pseq_env1d_create(&rep, v, &cfg, msg);
    cfg.mode = PSEQ_ENV_DEPTH;
    double t0 = cpu_now();
    if (pseq_env1d_create(&dep, v, &cfg, msg)) {
        fprintf(stderr, "bench-env-depth: %s\n", msg);
        return 1;
    }
    double t_build = cpu_now() - t0;
    enum { N = 1 << 19 };
    double *dirs = malloc(3 * N * sizeof *dirs), *coherent = malloc(3 * N * sizeof *coherent),
           *scattered = malloc(3 * N * sizeof *scattered);
    uint64_t seed = 42;
    for (size_t i = 0; i < N; i++) {
        double z = 2 * synth_uniform(&seed) - 1, a = 2 * M_PI * synth_uniform(&seed), r = sqrt(1 - z * z);
        dirs[3 * i] = r * cos(a), dirs[3 * i + 1] = z, dirs[3 * i + 2] = r * sin(a);
        coherent[3 * i] = 0.03, coherent[3 * i + 1] = -0.01, coherent[3 * i + 2] = -0.3 + 0.6 * (double)i / N;
        scattered[3 * i] = 0.2 * (synth_uniform(&seed) - 0.5);
        scattered[3 * i + 1] = 0.2 * (synth_uniform(&seed) - 0.5);
        scattered[3 * i + 2] = 0.6 * (synth_uniform(&seed) - 0.5);
    }
    double t[4][5], sink = 0;
    const pseq_env1d_t *e[2] = { rep, dep };
    const double *pts[2] = { coherent, scattered };
    for (int run = 0; run < 5; run++)
        for (int m = 0; m < 4; m++) {
            const pseq_env1d_t *l = e[m % 2];
            const double *P = pts[m / 2];
            float rgb[3];
            double s = cpu_now();
            for (size_t i = 0; i < N; i++) {
                pseq_environment1d(l, P + 3 * i, dirs + 3 * i, rgb);
                sink += rgb[0];
            }
            t[m][run] = cpu_now() - s;
        }
    double rc = N / median5(t[0]), dc = N / median5(t[1]), rs = N / median5(t[2]), ds = N / median5(t[3]);
    printf("volume: %u probes %ux%u half; %d lookups, medians of 5 runs, CPU time (checksum %.3g)\n", c.count, c.width,
           c.height, N, sink);
    printf("  depth proxy estimate                 %7.2f s\n", t_build);
    printf("  reprojected, coherent P   %7.2f M lookups/s   1.00\n", rc / 1e6);
    printf("  depth, coherent P         %7.2f M lookups/s   %.2fx slower (target <= 2x)\n", dc / 1e6, rc / dc);
    printf("  reprojected, random P     %7.2f M lookups/s   1.00\n", rs / 1e6);
    printf("  depth, random P           %7.2f M lookups/s   %.2fx slower (target <= 2x)\n", ds / 1e6, rs / ds);
    pseq_env1d_destroy(&dep);
    pseq_env1d_destroy(&rep);
    pseq_env_volume_close(&v);
    free(dirs);
    free(coherent);
    free(scattered);
    return 0;
}
