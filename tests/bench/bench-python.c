/* bench-python.c — 10^6 environment1D lookups from Python (probeseq's env1d,
 * one vectorised call) against the same lookups in C (pseq_environment1d in
 * a loop), bench-env1d's coherent case: 96 probes 512×256 half, a point
 * sweeping the path 3 cm off the axis, uniform directions. Target: Python
 * within 1.5× of C. CPU time, medians of five runs, in one run of this
 * program (the machine may be shared). Usage: bench-python. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "../export/bench_util.h"
#include "render/pseq_env.h"
#include "synth.h"

#define LOOKUPS (1u << 20)
#define RUNS 5

static double cpu_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(void)
{
    char dir[] = "/tmp/pseq-bench-python-XXXXXX", volume[64], rows[64], command[1024];
    if (!mkdtemp(dir)) {
        perror("bench-python");
        return 1;
    }
    snprintf(volume, sizeof volume, "%s/volume.pseq", dir);
    snprintf(rows, sizeof rows, "%s/rows.bin", dir);
    synth_capture_t c;
    synth_field_t field;
    synth_capture_default(&c);
    synth_field_default(&field);
    c.count = 96, c.width = 512, c.height = 256, c.pixel_type = PSEQ_PIXEL_HALF;
    c.z_first = -0.35, c.z_last = 0.35;
    double *P = malloc(sizeof *P * 3 * LOOKUPS), *d = malloc(sizeof *d * 3 * LOOKUPS);
    float *rgb = malloc(sizeof *rgb * 3 * LOOKUPS);
    FILE *out = NULL;
    if (!P || !d || !rgb || synth_write_volume(volume, &field, &c) || !(out = fopen(rows, "wb"))) {
        fprintf(stderr, "bench-python: cannot set up %s\n", dir);
        return 1;
    }
    uint64_t seed = 42;
    for (size_t i = 0; i < LOOKUPS; i++) {
        double z = 2 * synth_uniform(&seed) - 1, a = 2 * M_PI * synth_uniform(&seed), r = sqrt(1 - z * z);
        double row[6] = { 0.03, -0.01, -0.3 + 0.6 * (double)i / LOOKUPS, r * cos(a), z, r * sin(a) };
        memcpy(P + 3 * i, row, sizeof row / 2);
        memcpy(d + 3 * i, row + 3, sizeof row / 2);
        fwrite(row, sizeof row, 1, out);
    }
    if (fclose(out)) {
        perror(rows);
        return 1;
    }
    pseq_env_volume_t *v = NULL;
    pseq_env1d_t *e = NULL;
    pseq_env1d_config_t config = PSEQ_ENV1D_CONFIG;
    char message[256];
    if (pseq_env_volume_open(&v, volume, 0, 0) || pseq_env1d_create(&e, v, &config, message)) {
        fprintf(stderr, "bench-python: %s\n", pseq_env_volume_message(v));
        return 1;
    }
    double t_c[RUNS], sink = 0;
    for (int run = 0; run < RUNS; run++) {
        double t0 = cpu_now();
        for (size_t i = 0; i < LOOKUPS; i++)
            pseq_environment1d(e, P + 3 * i, d + 3 * i, rgb + 3 * i);
        t_c[run] = cpu_now() - t0;
        sink += rgb[0];
    }
    double c_time = bench_median(t_c, RUNS);
    snprintf(command, sizeof command,
             "PYTHONPATH='%s/tools/python' PROBESEQ_LIBRARY_PATH='%s/.libs:%s/tools/python/.libs' "
             "%s '%s/tests/bench/bench_python.py' '%s' '%s' %d",
             PSEQ_SRCDIR, PSEQ_BUILDDIR, PSEQ_BUILDDIR, PYTHON3, PSEQ_SRCDIR, volume, rows, RUNS);
    FILE *py = popen(command, "r");
    double t_py = NAN;
    if (!py || fscanf(py, "%lf", &t_py) != 1 || pclose(py) != 0) {
        fprintf(stderr, "bench-python: %s failed\n", command);
        return 1;
    }
    printf("environment1D reprojected, coherent P, %u lookups (96 probes 512x256 half), CPU time, medians of %d\n",
           LOOKUPS, RUNS);
    printf("  C, pseq_environment1d per lookup   %7.1f ms  %6.2f M lookups/s   1.00\n", 1e3 * c_time,
           LOOKUPS / c_time / 1e6);
    printf("  Python, probeseq env1d (one call)  %7.1f ms  %6.2f M lookups/s   %.2fx the C time (target <= 1.5x)\n",
           1e3 * t_py, LOOKUPS / t_py / 1e6, t_py / c_time);
    if (sink == 12345.678)
        printf(" ");
    free(P), free(d), free(rgb);
    pseq_env1d_destroy(&e);
    pseq_env_volume_close(&v);
    remove(volume), remove(rows), rmdir(dir);
    return 0;
}
