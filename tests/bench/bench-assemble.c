/* bench-assemble.c — assembly throughput: 3 × 512×512 raw frames (8-bit
 * mantissa, 4-bit exponent, zstd as a recorder writes them) into world-frame
 * latlong probes and a volume, in frames per second on one and on every
 * core, against the camera's real-time 25 fps and against a memcpy of the
 * same output bytes measured in the same run. Then peak memory for a short
 * and a four times longer sequence (in child processes): heap and other
 * anonymous memory must not grow with the length. Medians of 3 runs.
 *
 * Run: make bench (or tests/bench/bench-assemble [FRAMES]). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>
#include <pthread.h>

#include "capture/assemble.h"
#include "libformat/util/parallel.h"
#include "pseq_pixel.h"
#include "synth.h"

#define RUNS 3

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int by_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, by_double);
    return v[n / 2];
}

static void make_input(const char *path, uint32_t frames)
{
    synth_options_t o;
    synth_defaults(&o);
    o.size = 512;
    o.radius_px = 240;
    o.frames = frames;
    o.repeat_pixels = 1;
    o.sensitivity = 1000;
    o.dyn_range_log10 = 4;
    o.yaw_deg_s = 5; /* a slowly turning rig: rolling correction on */
    if (synth_write(path, &o)) {
        fprintf(stderr, "bench-assemble: cannot write %s\n", path);
        exit(1);
    }
}

static uint32_t out_width, out_height; /* 0: assembly's default size */

static int run(const char *in, const char *out, int threads, pseq_assemble_report_t *rep)
{
    pseq_assemble_options_t o;
    memset(&o, 0, sizeof o);
    o.width = out_width;
    o.height = out_height;
    o.threads = threads;
    o.overwrite = 1;
    o.sync_never = 1;
    o.no_rolling = 0;
    char message[PSEQ_MESSAGE_SIZE];
    if (pseq_assemble(in, out, &o, rep, message)) {
        fprintf(stderr, "bench-assemble: %s\n", message);
        return -1;
    }
    return 0;
}

/* Peak anonymous memory (heap, stacks; not the mapped input file or the
 * page cache), sampled from /proc while assembly runs. */
static volatile int sampling;
static long peak_anon_kb;

static long anon_kb(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    long kb = 0;
    while (f && fgets(line, sizeof line, f))
        if (sscanf(line, "RssAnon: %ld kB", &kb) == 1)
            break;
    if (f)
        fclose(f);
    return kb;
}

static void *sampler(void *arg)
{
    (void)arg;
    while (sampling) {
        long kb = anon_kb();
        if (kb > peak_anon_kb)
            peak_anon_kb = kb;
        usleep(2000);
    }
    return NULL;
}

static void memory_for(const char *dir, uint32_t frames, long *anon, long *hwm)
{
    char in[256], out[256];
    snprintf(in, sizeof in, "%s/mem-%u.pseq", dir, frames);
    snprintf(out, sizeof out, "%s/mem-%u-out.pseq", dir, frames);
    make_input(in, frames);
    int fds[2];
    if (pipe(fds))
        exit(1);
    pid_t pid = fork();
    if (pid == 0) {
        close(fds[0]);
        sampling = 1;
        pthread_t t;
        pthread_create(&t, NULL, sampler, NULL);
        pseq_assemble_report_t rep;
        int rc = run(in, out, 0, &rep);
        sampling = 0;
        pthread_join(t, NULL);
        struct rusage ru;
        getrusage(RUSAGE_SELF, &ru);
        long v[2] = { peak_anon_kb, ru.ru_maxrss };
        if (write(fds[1], v, sizeof v) != sizeof v)
            rc = -1;
        _exit(rc ? 1 : 0);
    }
    close(fds[1]);
    long v[2] = { 0, 0 };
    if (read(fds[0], v, sizeof v) != sizeof v)
        fprintf(stderr, "bench-assemble: the memory child failed\n");
    close(fds[0]);
    waitpid(pid, NULL, 0);
    *anon = v[0];
    *hwm = v[1];
    unlink(in);
    unlink(out);
}

int main(int argc, char **argv)
{
    uint32_t frames = argc > 1 ? (uint32_t)atoi(argv[1]) : 100;
    char dir[] = "/tmp/pseq-bench-assemble-XXXXXX";
    if (!mkdtemp(dir))
        return 1;
    char in[256], out[256];
    snprintf(in, sizeof in, "%s/in.pseq", dir);
    snprintf(out, sizeof out, "%s/out.pseq", dir);
    make_input(in, frames);
    int cores = pseq_cpu_count();
    printf("assembling %u frames of 3 × 512×512 (zstd raw frames) on %d core(s), %d runs each\n", frames, cores, RUNS);

    /* Assembly's default size (as many texels as the sphere has pixels),
     * then the usual 2:1 latlong of the camera's width. */
    static const uint32_t sizes[2][2] = { { 0, 0 }, { 512, 256 } };
    for (int z = 0; z < 2; z++) {
        out_width = sizes[z][0];
        out_height = sizes[z][1];
        double fps1[RUNS], fpsn[RUNS], copy_fps[RUNS];
        pseq_assemble_report_t rep;
        for (int k = 0; k < RUNS; k++) {
            if (run(in, out, 1, &rep))
                return 1;
            fps1[k] = rep.frames / (rep.frame_seconds - rep.table_seconds);
            if (run(in, out, cores, &rep))
                return 1;
            fpsn[k] = rep.frames / (rep.frame_seconds - rep.table_seconds);
            /* The baseline: memcpy of the bytes assembly writes per frame (a
             * probe and a volume slice), in the same run. */
            size_t bytes = 2 * pseq_pixel_bytes(rep.pixel_type, 3, (uint64_t)rep.width * rep.height);
            uint8_t *a = malloc(bytes), *b = malloc(bytes);
            memset(a, 1, bytes);
            memset(b, 2, bytes);
            double t0 = now_s();
            for (uint32_t f = 0; f < frames; f++) {
                memcpy(f & 1 ? a : b, f & 1 ? b : a, bytes);
                a[f % bytes] ^= b[(f * 7) % bytes];
            }
            double t = now_s() - t0;
            copy_fps[k] = frames / t;
            free(a);
            free(b);
        }
        double m1 = median(fps1, RUNS), mn = median(fpsn, RUNS), mc = median(copy_fps, RUNS);
        printf("output: %s %ux%u %s%s, cube %u², %.1f M table weights (built in %.2f s, once per calibration)\n",
               rep.mapping == 1 ? "latlong" : "octahedral", rep.width, rep.height, pseq_pixel_type_name(rep.pixel_type),
               z == 0 ? " (default size)" : "", rep.cube_size, rep.taps / 1e6, rep.table_seconds);
        printf("  1 thread:   %8.1f frames/s  = %6.2f × real time (25 fps)\n", m1, m1 / 25);
        printf("  %d threads:  %8.1f frames/s  = %6.2f × real time (25 fps), %.2f × one thread\n", cores, mn, mn / 25,
               mn / m1);
        printf("  memcpy of the same output bytes: %.1f frames/s; assembly runs at %.4f × memcpy\n", mc, mn / mc);
    }
    out_width = out_height = 0;

    long anon_short, hwm_short, anon_long, hwm_long;
    uint32_t n_short = 24, n_long = 96;
    memory_for(dir, n_short, &anon_short, &hwm_short);
    memory_for(dir, n_long, &anon_long, &hwm_long);
    printf("peak anonymous memory: %u frames %.1f MB, %u frames %.1f MB (ratio %.2f); peak RSS with the mapped "
           "input: %.1f MB, %.1f MB\n",
           n_short, anon_short / 1024.0, n_long, anon_long / 1024.0, anon_short ? (double)anon_long / anon_short : 0,
           hwm_short / 1024.0, hwm_long / 1024.0);
    unlink(in);
    unlink(out);
    rmdir(dir);
    return 0;
}
