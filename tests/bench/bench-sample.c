/* bench-sample.c — bilinear lookups by direction (pseq_image_lookup) per
 * second for latlong and octahedral images, as a ratio against a plain
 * bilinear lookup by (u, v) on the same image measured in the same run.
 * Medians of 7 runs of 2^20 lookups each, for a cache-resident and a large
 * image. Run with `make bench`. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "pseq_image.h"
#include "libformat/util/vecmath.h"

#define N (1u << 20)
#define RUNS 7

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static uint64_t rng = 12345;
static double uniform(void)
{
    rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
    return (rng >> 11) * (1.0 / 9007199254740992.0);
}

/* The baseline: what any texture lookup does, clamped, no mapping. */
static inline void plain_bilinear(const float *px, uint32_t w, uint32_t h, double u, double v,
                                  float out[3])
{
    double fx = u * w - 0.5, fy = v * h - 0.5;
    double flx = floor(fx), fly = floor(fy);
    long x0 = (long)flx, y0 = (long)fly, x1 = x0 + 1, y1 = y0 + 1;
    float tx = (float)(fx - flx), ty = (float)(fy - fly);
    x0 = x0 < 0 ? 0 : x0, y0 = y0 < 0 ? 0 : y0;
    x1 = x1 >= (long)w ? (long)w - 1 : x1, y1 = y1 >= (long)h ? (long)h - 1 : y1;
    const float *a = px + ((size_t)y0 * w + x0) * 3, *b = px + ((size_t)y0 * w + x1) * 3;
    const float *c = px + ((size_t)y1 * w + x0) * 3, *d = px + ((size_t)y1 * w + x1) * 3;
    for (int k = 0; k < 3; k++)
        out[k] = (1 - ty) * ((1 - tx) * a[k] + tx * b[k]) + ty * ((1 - tx) * c[k] + tx * d[k]);
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v)
{
    qsort(v, RUNS, sizeof *v, cmp);
    return v[RUNS / 2];
}

/* One scenario: a latlong W×H and an octahedral image of about the same
 * pixel count, random directions (and random (u, v) for the baseline). */
static void run(uint32_t LW, uint32_t LH, const double *dirs, const double *uv)
{
    uint32_t OW = (uint32_t)sqrt((double)LW * LH);
    float *ll = malloc(sizeof(float) * LW * LH * 3), *oc = malloc(sizeof(float) * OW * OW * 3);
    if (!ll || !oc)
        exit(1);
    for (size_t i = 0; i < (size_t)LW * LH * 3; i++)
        ll[i] = (float)uniform();
    for (size_t i = 0; i < (size_t)OW * OW * 3; i++)
        oc[i] = (float)uniform();
    pseq_image_t lat = { PSEQ_MAP_LATLONG, NULL, LW, LH, 3, 0, 0, ll, NULL, NULL, NULL };
    pseq_image_t oct = { PSEQ_MAP_OCTAHEDRAL, NULL, OW, OW, 3, 0, 0, oc, NULL, NULL, NULL };
    double t_plain[RUNS], t_uv[RUNS], t_lat[RUNS], t_oct[RUNS];
    volatile float sink = 0;
    for (int r = 0; r < RUNS; r++) {
        float acc = 0, out[3];
        double t0 = now_s();
        for (uint32_t i = 0; i < N; i++) {
            plain_bilinear(ll, LW, LH, uv[2 * i], uv[2 * i + 1], out);
            acc += out[0];
        }
        double t1 = now_s();
        for (uint32_t i = 0; i < N; i++) {
            pseq_image_lookup_uv(&lat, uv[2 * i], uv[2 * i + 1], out);
            acc += out[1];
        }
        double t2 = now_s();
        for (uint32_t i = 0; i < N; i++) {
            pseq_image_lookup(&lat, dirs + 3 * i, out);
            acc += out[2];
        }
        double t3 = now_s();
        for (uint32_t i = 0; i < N; i++) {
            pseq_image_lookup(&oct, dirs + 3 * i, out);
            acc += out[0];
        }
        double t4 = now_s();
        t_plain[r] = t1 - t0, t_uv[r] = t2 - t1, t_lat[r] = t3 - t2, t_oct[r] = t4 - t3;
        sink += acc;
    }
    double base = N / median(t_plain);
    char name[3][64];
    snprintf(name[0], sizeof name[0], "pseq_image_lookup_uv, latlong %ux%u", LW, LH);
    snprintf(name[1], sizeof name[1], "pseq_image_lookup, latlong %ux%u", LW, LH);
    snprintf(name[2], sizeof name[2], "pseq_image_lookup, octahedral %ux%u", OW, OW);
    printf("  plain bilinear by (u,v), latlong %ux%u (baseline) %7.2f M/s   1.00\n", LW, LH, base / 1e6);
    double *times[3] = { t_uv, t_lat, t_oct };
    for (int k = 0; k < 3; k++) {
        double rate = N / median(times[k]);
        printf("  %-48s %7.2f M/s   %.2f of baseline\n", name[k], rate / 1e6, rate / base);
    }
    free(ll), free(oc);
}

int main(void)
{
    double *dirs = malloc(sizeof(double) * 3 * N), *uv = malloc(sizeof(double) * 2 * N);
    if (!dirs || !uv)
        return 1;
    for (uint32_t i = 0; i < N; i++) {
        double z = 2 * uniform() - 1, p = 2 * PSEQ_PI * uniform(), r = sqrt(1 - z * z);
        dirs[3 * i] = r * cos(p), dirs[3 * i + 1] = r * sin(p), dirs[3 * i + 2] = z;
        uv[2 * i] = uniform(), uv[2 * i + 1] = uniform();
    }
    printf("bench-sample: %u random lookups per run, median of %d runs, RGB float images\n", N, RUNS);
    printf(" cache-resident images (computation):\n");
    run(128, 64, dirs, uv);
    printf(" large images, random access (memory):\n");
    run(2048, 1024, dirs, uv);
    free(dirs), free(uv);
    return 0;
}
