/* bench-format.c — container throughput (issue 2): write and read back raw
 * frames of 3 cameras × 640×512 (8-bit mantissa + 4-bit exponent), against a
 * plain file copy of the same bytes measured in the same run.
 *
 * Prints MB/s and the ratio to the copy for: writing uncompressed and with
 * zstd levels 1–3 (one core), reading back (decode + checksum), and mapped
 * reading; and zstd-1 writing against the camera's real-time rate
 * (3 × 640×512 × 25 fps × 1.5 bytes ≈ 36.9 MB/s). Medians of several runs.
 *
 * The frames look like the rig's: a mirror-sphere disc with smooth radiance,
 * sensor noise in the low bits, exponents following the brightness, and a
 * dark surround at black level. Usage: bench-format [FRAMES_PER_CAMERA] [RUNS]. */
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <zstd.h>

#include "pseq.h"
#include "pseq_records.h"

#define W 640
#define H 512
#define CAMERAS 3

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

static uint32_t rng = 12345;
static uint32_t next_random(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 17;
    rng ^= rng << 5;
    return rng;
}

/* One frame of one camera: mantissa and packed exponents. */
static void make_frame(int frame, int cam, uint8_t *mant, uint8_t *expo)
{
    uint8_t e8[W];
    double cx = W / 2.0 + 3 * cam, cy = H / 2.0, r = 250;
    for (int y = 0; y < H; y++) {
        for (int x = 0; x < W; x++) {
            double dx = x + 0.5 - cx, dy = y + 0.5 - cy, d = sqrt(dx * dx + dy * dy) / r;
            int noise = (int)(next_random() % 7) - 3;
            if (d > 1) {
                mant[y * W + x] = (uint8_t)(6 + noise / 2);
                e8[x] = 7;
                continue;
            }
            /* log radiance varies smoothly over the sphere, with a bright "window" */
            double lr = 6 * sin(0.02 * x + 0.1 * frame) * cos(0.015 * y) + (dx > 60 && dx < 120 && dy < 0 ? 8 : 0);
            int e = 7 - (int)floor((lr + 6) / 2.5);
            e = e < 0 ? 0 : e > 7 ? 7 : e;
            double m = 128 + 120 * fmod(fabs(lr) / 2.5, 1.0);
            int v = (int)m + noise;
            mant[y * W + x] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
            e8[x] = (uint8_t)e;
        }
        pseq_exponent_pack_row(e8, W, 4, expo + y * (W / 2));
    }
}

struct frames {
    int count; /* frames per camera */
    uint8_t **mant, **expo;
    size_t bytes; /* mantissa + exponent bytes of all frames */
};

static void write_container(const char *path, const struct frames *f, int codec, int level)
{
    pseq_writer_options_t o = PSEQ_WRITER_OPTIONS;
    o.codec = (uint8_t)codec;
    o.zstd_level = level;
    o.sync = PSEQ_SYNC_NEVER; /* the copy is not fsynced either */
    o.flags = PSEQ_WRITE_OVERWRITE;
    pseq_writer_t *w = NULL;
    if (pseq_writer_open(&w, path, NULL, &o)) {
        fprintf(stderr, "bench-format: %s\n", pseq_writer_message(w));
        exit(1);
    }
    for (int i = 0; i < f->count; i++)
        for (int c = 0; c < CAMERAS; c++) {
            int k = i * CAMERAS + c;
            pseq_raw_frame_t fr = { (uint32_t)c, i, 40000LL * i, W, H, 8, 4, 78.125, f->mant[k], f->expo[k] };
            if (pseq_write_raw_frame(w, &fr)) {
                fprintf(stderr, "bench-format: %s\n", pseq_writer_message(w));
                exit(1);
            }
        }
    if (pseq_writer_finish(w)) {
        fprintf(stderr, "bench-format: %s\n", pseq_writer_message(w));
        exit(1);
    }
    pseq_writer_close(&w);
}

/* The baseline: copy a file holding the same bytes, read() and write() in 4 MiB pieces. */
static void copy_file(const char *from, const char *to)
{
    static uint8_t buf[4u << 20];
    int in = open(from, O_RDONLY), out = open(to, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || out < 0) {
        perror("bench-format: copy");
        exit(1);
    }
    ssize_t n;
    while ((n = read(in, buf, sizeof buf)) > 0)
        if (write(out, buf, (size_t)n) != n) {
            perror("bench-format: copy");
            exit(1);
        }
    close(in);
    close(out);
}

static uint64_t read_back(const char *path, int mapped)
{
    pseq_reader_t *r = NULL;
    if (pseq_reader_open(&r, path, NULL, 0)) {
        fprintf(stderr, "bench-format: %s\n", pseq_reader_message(r));
        exit(1);
    }
    static uint8_t buf[W * H * 2];
    uint64_t sum = 0;
    for (size_t i = 0; i < pseq_reader_count(r); i++) {
        if (mapped) {
            const void *data;
            size_t size;
            if (pseq_reader_map(r, i, &data, &size))
                exit(1);
            const uint64_t *q = data; /* touch every byte */
            for (size_t k = 0; k < size / 8; k++)
                sum += q[k];
        } else {
            pseq_record_info_t info;
            pseq_reader_info(r, i, &info);
            if (pseq_reader_read(r, i, buf, sizeof buf)) {
                fprintf(stderr, "bench-format: %s\n", pseq_reader_message(r));
                exit(1);
            }
            sum += buf[info.raw_size / 2];
        }
    }
    pseq_reader_close(&r);
    return sum;
}

int main(int argc, char **argv)
{
    int per_camera = argc > 1 ? atoi(argv[1]) : 50;
    int runs = argc > 2 ? atoi(argv[2]) : 5;
    if (per_camera < 1 || runs < 1) {
        fprintf(stderr, "usage: bench-format [FRAMES_PER_CAMERA] [RUNS]\n");
        return 2;
    }
    struct frames f = { per_camera, NULL, NULL, 0 };
    int total = per_camera * CAMERAS;
    f.mant = calloc((size_t)total, sizeof *f.mant);
    f.expo = calloc((size_t)total, sizeof *f.expo);
    for (int k = 0; k < total; k++) {
        f.mant[k] = malloc(W * H);
        f.expo[k] = malloc(W * H / 2);
        make_frame(k / CAMERAS, k % CAMERAS, f.mant[k], f.expo[k]);
    }
    f.bytes = (size_t)total * (W * H + W * H / 2);

    const char *tmp = getenv("TMPDIR");
    char dirbuf[512];
    snprintf(dirbuf, sizeof dirbuf, "%s/pseq-bench-XXXXXX", tmp && *tmp ? tmp : "/tmp");
    char *d = mkdtemp(dirbuf);
    if (!d) {
        perror("mkdtemp");
        return 1;
    }
    char raw[600], copy[600], cont[600];
    snprintf(raw, sizeof raw, "%s/raw.bin", d);
    snprintf(copy, sizeof copy, "%s/copy.bin", d);
    snprintf(cont, sizeof cont, "%s/frames.pseq", d);
    FILE *rf = fopen(raw, "wb");
    for (int k = 0; k < total; k++) {
        fwrite(f.mant[k], 1, W * H, rf);
        fwrite(f.expo[k], 1, W * H / 2, rf);
    }
    fclose(rf);

    double mb = (double)f.bytes / 1e6;
    double realtime = CAMERAS * W * H * 1.5 * 25 / 1e6;
    printf("bench-format: %d frames of %d cameras, %dx%d, mantissa + 4-bit exponent, %.1f MB a pass, "
           "median of %d runs\n", per_camera, CAMERAS, W, H, mb, runs);

    double *t = calloc((size_t)runs, sizeof *t);
    for (int i = 0; i < runs; i++) {
        unlink(copy);
        double t0 = now();
        copy_file(raw, copy);
        t[i] = now() - t0;
    }
    double copy_mbs = mb / median(t, runs);
    printf("  %-28s %9.1f MB/s  (baseline)\n", "plain file copy", copy_mbs);

    /* zstd's own speed on the same planes, in memory: the ceiling for the writer. */
    {
        size_t cap = ZSTD_compressBound(W * H);
        uint8_t *dst = malloc(cap);
        ZSTD_CCtx *z = ZSTD_createCCtx();
        ZSTD_CCtx_setParameter(z, ZSTD_c_compressionLevel, 1);
        for (int i = 0; i < runs; i++) {
            double t0 = now();
            for (int k = 0; k < total; k++) {
                ZSTD_compress2(z, dst, cap, f.mant[k], W * H);
                ZSTD_compress2(z, dst, cap, f.expo[k], W * H / 2);
            }
            t[i] = now() - t0;
        }
        double zmbs = mb / median(t, runs);
        printf("  %-28s %9.1f MB/s  %5.2fx copy   (in memory, no file: the codec's ceiling)\n", "ZSTD_compress2 level 1",
               zmbs, zmbs / copy_mbs);
        ZSTD_freeCCtx(z);
        free(dst);
    }

    struct { const char *name; int codec, level; } modes[] = {
        { "write, uncompressed", PSEQ_CODEC_NONE, 0 },
        { "write, zstd -1", PSEQ_CODEC_ZSTD, 1 },
        { "write, zstd -2", PSEQ_CODEC_ZSTD, 2 },
        { "write, zstd -3", PSEQ_CODEC_ZSTD, 3 },
        { "write, zstd --fast=3", PSEQ_CODEC_ZSTD, -3 }, /* the recorder's default */
    };
    double zstd1 = 0, fast3 = 0;
    for (size_t m = 0; m < sizeof modes / sizeof modes[0]; m++) {
        for (int i = 0; i < runs; i++) {
            unlink(cont); /* as for the copy: freeing the old file's pages is not timed */
            double t0 = now();
            write_container(cont, &f, modes[m].codec, modes[m].level);
            t[i] = now() - t0;
        }
        double mbs = mb / median(t, runs);
        FILE *cf = fopen(cont, "rb");
        fseek(cf, 0, SEEK_END);
        double ratio = (double)f.bytes / (double)ftell(cf);
        fclose(cf);
        printf("  %-28s %9.1f MB/s  %5.2fx copy   compression %.2f:1\n", modes[m].name, mbs, mbs / copy_mbs, ratio);
        if (modes[m].level == -3)
            fast3 = mbs;
        if (modes[m].codec == PSEQ_CODEC_ZSTD && modes[m].level == 1) {
            zstd1 = mbs;
            /* leave a zstd-1 file for the decode measurement */
            for (int i = 0; i < runs; i++) {
                double t0 = now();
                read_back(cont, 0);
                t[i] = now() - t0;
            }
            double rmbs = mb / median(t, runs);
            printf("  %-28s %9.1f MB/s  %5.2fx copy\n", "read back, zstd -1", rmbs, rmbs / copy_mbs);
        }
    }
    /* the last loop iteration wrote a compressed file; write uncompressed for reading */
    write_container(cont, &f, PSEQ_CODEC_NONE, 0);
    for (int i = 0; i < runs; i++) {
        double t0 = now();
        read_back(cont, 0);
        t[i] = now() - t0;
    }
    double rmbs = mb / median(t, runs);
    printf("  %-28s %9.1f MB/s  %5.2fx copy\n", "read back, uncompressed", rmbs, rmbs / copy_mbs);
    for (int i = 0; i < runs; i++) {
        double t0 = now();
        read_back(cont, 1);
        t[i] = now() - t0;
    }
    double mmbs = mb / median(t, runs);
    printf("  %-28s %9.1f MB/s  %5.2fx copy\n", "mapped read, uncompressed", mmbs, mmbs / copy_mbs);
    printf("  zstd -1 writing against the camera's real-time rate (%.1f MB/s): %.1fx (target >= 20x)\n", realtime,
           zstd1 / realtime);
    printf("  zstd --fast=3 writing against the real-time rate: %.1fx\n", fast3 / realtime);

    unlink(raw);
    unlink(copy);
    unlink(cont);
    rmdir(d);
    for (int k = 0; k < total; k++) {
        free(f.mant[k]);
        free(f.expo[k]);
    }
    free(f.mant);
    free(f.expo);
    free(t);
    return 0;
}
