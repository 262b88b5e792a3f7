/* bench-env3d.c — lookups per second of environment3D over a probe set of
 * two parallel passes against environment1D reprojected over a 1D volume of
 * as many probes, measured in the same run (issue 18: within 2×). Shading
 * points move slowly along the passes (as a renderer visits them) or
 * jump at random; directions are random. CPU time of this process, medians
 * of five runs. Usage: bench-env3d [PROBES-PER-PASS [WIDTHxHEIGHT]]
 * (default 96 256x128, half pixels). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "render/pseq_env.h"
#include "render/pseq_env3d.h"
#include "synth.h"

#define RUNS 5
#define LOOKUPS 400000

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

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, by_value);
    return v[n / 2];
}

/* Points and directions: `walk` moves the point a little each lookup. */
static void make_queries(double *P, double *d, int walk)
{
    uint64_t s = 99;
    double p[3] = { 0, 0, -0.3 };
    for (int i = 0; i < LOOKUPS; i++) {
        if (walk) {
            p[2] += 0.6 / LOOKUPS;
            p[0] = 0.05 * sin(1e-3 * i);
        } else {
            p[0] = 0.2 * synth_uniform(&s) - 0.1, p[1] = 0.1 * synth_uniform(&s) - 0.05;
            p[2] = 0.7 * synth_uniform(&s) - 0.35;
        }
        memcpy(P + 3 * i, p, sizeof p);
        double z = 2 * synth_uniform(&s) - 1, a = 6.283185307179586 * synth_uniform(&s), r = sqrt(1 - z * z);
        d[3 * i] = r * cos(a), d[3 * i + 1] = r * sin(a), d[3 * i + 2] = z;
    }
}

int main(int argc, char **argv)
{
    synth_field_t f;
    synth_field_default(&f);
    synth_capture_t c;
    synth_capture_default(&c);
    c.count = argc > 1 ? (uint32_t)atoi(argv[1]) : 96;
    c.width = 256, c.height = 128;
    if (argc > 2 && sscanf(argv[2], "%ux%u", &c.width, &c.height) != 2)
        return 2;
    c.pixel_type = PSEQ_PIXEL_HALF;
    c.z_first = -0.35, c.z_last = 0.35;
    char set[4096], vol[4096];
    const char *tmp = getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp";
    snprintf(set, sizeof set, "%s/pseq-bench-env3d-%d-set.pseq", tmp, (int)getpid());
    snprintf(vol, sizeof vol, "%s/pseq-bench-env3d-%d-1d.pseq", tmp, (int)getpid());
    c.origin[0] = -0.05;
    pseq_result_t rc = synth_write_passes(set, &f, &c, 2, 0.1, 1);
    c.origin[0] = 0;
    c.count *= 2;
    if (!rc)
        rc = synth_write_passes(vol, &f, &c, 1, 0, 0);
    if (rc) {
        fprintf(stderr, "bench-env3d: writing the fixtures: %s\n", pseq_strerror(rc));
        return 1;
    }
    pseq_env_volume_t *v = NULL;
    pseq_env1d_t *e1 = NULL;
    pseq_env3d_t *e3 = NULL;
    pseq_env1d_config_t c1 = PSEQ_ENV1D_CONFIG;
    pseq_env3d_config_t c3 = PSEQ_ENV3D_CONFIG;
    char why[256];
    if (pseq_env_volume_open(&v, vol, 0, 0) || pseq_env1d_create(&e1, v, &c1, why) ||
        pseq_env3d_open(&e3, set, 0, 0, &c3)) {
        fprintf(stderr, "bench-env3d: %s\n", e3 ? pseq_env3d_message(e3) : pseq_env_volume_message(v));
        return 1;
    }
    double *P = malloc(sizeof *P * 3 * LOOKUPS), *d = malloc(sizeof *d * 3 * LOOKUPS);
    if (!P || !d)
        return 1;
    printf("probe set: 2 passes of %u probes, %ux%u half; 1D volume: %u probes; %d lookups, median of %d runs\n",
           c.count / 2, c.width, c.height, c.count, LOOKUPS, RUNS);
    for (int walk = 1; walk >= 0; walk--) {
        make_queries(P, d, walk);
        double t1[RUNS], t3[RUNS], ratio[RUNS];
        float rgb[3], sink = 0;
        for (int r = 0; r < RUNS; r++) {
            double t = cpu_now();
            for (int i = 0; i < LOOKUPS; i++) {
                pseq_environment1d(e1, P + 3 * i, d + 3 * i, rgb);
                sink += rgb[0];
            }
            t1[r] = cpu_now() - t;
            t = cpu_now();
            for (int i = 0; i < LOOKUPS; i++) {
                pseq_environment3d(e3, P + 3 * i, d + 3 * i, rgb);
                sink += rgb[0];
            }
            t3[r] = cpu_now() - t;
            ratio[r] = t3[r] / t1[r];
        }
        printf("%-6s points: environment1D reprojected %.2f M lookups/s, environment3D %.2f M lookups/s: "
               "time ratio %.2f (target <= 2)%s\n",
               walk ? "moving" : "random", LOOKUPS / median(t1, RUNS) * 1e-6, LOOKUPS / median(t3, RUNS) * 1e-6,
               median(ratio, RUNS), sink == 12345 ? " " : "");
    }
    free(P);
    free(d);
    pseq_env3d_close(&e3);
    pseq_env1d_destroy(&e1);
    pseq_env_volume_close(&v);
    unlink(set);
    unlink(vol);
    return 0;
}
