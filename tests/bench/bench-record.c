/* bench-record.c — sustained ingest of `pseq capture record` (the recorder
 * loop of capture/recorder.c: read from a pipe, decode, compress, append,
 * flush per frame set), on one thread and on every core
 * (capture/record_pipeline.c), against the real-time rate of the paper's
 * rig: 3 cameras × 640×512 at 25 frame sets per second.
 *
 * The frames are sensor-like: a real HDR environment (the test data's
 * studio latlong) seen in an orthographic mirror ball, exposed at 8 times
 * 2 µs·4.07^j, with shot and read noise, each pixel keeping its highest
 * unsaturated exposure (mantissa 8 bits, exponent 4 bits). A child process
 * feeds the stream through a pipe as fast as it can. Prints medians of
 * several runs per zstd level, one thread and every core alternating, and
 * the ratio to real time (target ≥ 20× at level 1 by wall clock); then
 * where one thread's time goes, each step timed alone in memory. */
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <time.h>
#include <fcntl.h>
#include <unistd.h>

#include <zstd.h>

#include "libformat/imageio/image_io.h"
#include "libformat/util/parallel.h"
#include "pseq.h"
#include "libformat/util/vecmath.h"
#include "capture/raw_stream.h"
#include "capture/recorder.h"

#define W 640
#define H 512
#define CAMERAS 3
#define DISTINCT 6       /* distinct frame sets, cycled */
#define SETS_PER_RUN 150 /* 6 s of real time per run */
#define RUNS 3
#define REAL_TIME_FPS 25.0

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + t.tv_nsec * 1e-9;
}

static double cpu_s(void)
{
    struct rusage u;
    getrusage(RUSAGE_SELF, &u);
    return (double)u.ru_utime.tv_sec + u.ru_utime.tv_usec * 1e-6 + (double)u.ru_stime.tv_sec + u.ru_stime.tv_usec * 1e-6;
}

static uint32_t rng = 12345;
static double uniform(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 17;
    rng ^= rng << 5;
    return (rng + 0.5) / 4294967296.0;
}
static double gauss(void)
{
    return sqrt(-2 * log(uniform())) * cos(2 * PSEQ_PI * uniform());
}

/* Radiance of channel c seen at pixel (x, y) of the mirror ball, env turned by `turn` radians. */
static double ball_radiance(const pseq_raster_t *env, int x, int y, int c, double turn)
{
    double u = (x + 0.5 - W / 2.0) / (H / 2.0), v = -(y + 0.5 - H / 2.0) / (H / 2.0);
    double r2 = u * u + v * v;
    if (r2 >= 1)
        return 0.02; /* the rig's dark surroundings */
    /* Orthographic view along -z: reflect d = (0,0,-1) about the normal n = (u, v, sqrt(1-r²)). */
    double n[3] = { u, v, sqrt(1 - r2) }, d[3] = { 0, 0, -1 };
    double k = 2 * pseq_dot3(d, n), dir[3] = { d[0] - k * n[0], d[1] - k * n[1], d[2] - k * n[2] };
    double phi = atan2(dir[0], -dir[2]) + turn, theta = acos(fmax(-1, fmin(1, dir[1])));
    double s = phi / (2 * PSEQ_PI) + 0.5;
    s -= floor(s);
    uint32_t ex = (uint32_t)(s * env->width) % env->width;
    uint32_t ey = (uint32_t)(theta / PSEQ_PI * env->height);
    if (ey >= env->height)
        ey = env->height - 1;
    return env->pixels[((size_t)ey * env->width + ex) * env->channels + (uint32_t)c];
}

/* One camera's planes: the highest unsaturated of 8 exposures (the paper's selection). */
static void expose(const pseq_raster_t *env, int camera, double turn, uint8_t *mantissa, uint8_t *exponent)
{
    const double scale = 4e6; /* DN per radiance unit per second */
    uint8_t row[W];
    for (int y = 0; y < H; y++) {
        for (int x = 0; x < W; x++) {
            double L = ball_radiance(env, x, y, camera, turn);
            int best = 0;
            double m = 255;
            for (int j = 7; j >= 0; j--) {
                double t = 2e-6 * pow(4.07, j);
                double v = L * scale * t;
                v += gauss() * sqrt(v / 40 + 0.25); /* shot noise (40 e-/DN) and read noise */
                if (v < 250 || j == 0) {
                    best = j;
                    m = v;
                    break;
                }
            }
            mantissa[(size_t)y * W + x] = (uint8_t)(m < 0 ? 0 : m > 255 ? 255 : lround(m));
            row[x] = (uint8_t)best;
        }
        pseq_exponent_pack_row(row, W, 4, exponent + (size_t)y * (W / 2));
    }
}

struct result {
    double wall, cpu;
    uint64_t bytes_out, bytes_in;
};

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The feeding child: SETS_PER_RUN frame sets, numbered in order. */
static void feed(int fd, uint8_t *planes[DISTINCT][CAMERAS])
{
    signal(SIGPIPE, SIG_IGN);
    for (int s = 0; s < SETS_PER_RUN; s++)
        for (int c = 0; c < CAMERAS; c++) {
            uint8_t *p = planes[s % DISTINCT][c];
            pseq_raw_frame_t f = { (uint32_t)c, s, (int64_t)s * 40000, W, H, 8, 4, 9.6, p, p + W * H };
            if (pseq_raw_stream_write(fd, &f, PSEQ_BAND_RED + (uint32_t)c))
                _exit(1);
        }
    _exit(0);
}

static int run_once(const char *dir, int codec, int level, int threads, uint8_t *planes[DISTINCT][CAMERAS],
                    struct result *res)
{
    char path[512];
    snprintf(path, sizeof path, "%s/bench.pseq", dir);
    int fds[2];
    if (pipe(fds))
        return 1;
    pid_t child = fork();
    if (child == 0) {
        close(fds[0]);
        feed(fds[1], planes);
    }
    close(fds[1]);
    double t0 = now_s(), c0 = cpu_s();
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.codec = (uint8_t)codec;
    wo.zstd_level = level;
    wo.sync = PSEQ_SYNC_NEVER; /* the final fsync of a long capture is not ingest */
    pseq_writer_t *w = NULL;
    pseq_recorder_t *rec = NULL;
    pseq_recorder_options_t ro = PSEQ_RECORDER_OPTIONS;
    ro.threads = threads;
    int bad = pseq_writer_open(&w, path, NULL, &wo) || pseq_recorder_open(&rec, w, &ro, NULL, NULL) ||
              pseq_recorder_run(rec, fds[0], NULL, NULL, NULL);
    double t1 = now_s(), c1 = cpu_s();
    pseq_recorder_stats_t st;
    pseq_recorder_stats(rec, &st);
    if (!bad && (st.frames != SETS_PER_RUN * CAMERAS || st.frame_sets != SETS_PER_RUN || st.errors)) {
        fprintf(stderr, "bench-record: %llu frames, %llu sets, %llu errors\n", (unsigned long long)st.frames,
                (unsigned long long)st.frame_sets, (unsigned long long)st.errors);
        bad = 1;
    }
    res->wall = t1 - t0;
    res->cpu = c1 - c0;
    res->bytes_in = st.bytes_in;
    res->bytes_out = pseq_writer_bytes(w);
    if (!bad)
        bad = pseq_writer_finish(w);
    pseq_recorder_close(&rec);
    pseq_writer_close(&w);
    close(fds[0]);
    int status;
    waitpid(child, &status, 0);
    unlink(path);
    return bad || !WIFEXITED(status) || WEXITSTATUS(status);
}

/* Baseline in the same run: zstd alone compressing the same planes in memory,
 * CPU seconds per frame set (what the recorder cannot beat at that level). */
static double zstd_alone_cpu(int level, uint8_t *planes[DISTINCT][CAMERAS])
{
    size_t n = W * H + W / 2 * H, cap = ZSTD_compressBound(n);
    uint8_t *out = malloc(cap);
    ZSTD_CCtx *z = ZSTD_createCCtx();
    ZSTD_CCtx_setParameter(z, ZSTD_c_compressionLevel, level);
    double c0 = cpu_s();
    int sets = 40;
    for (int s = 0; s < sets; s++)
        for (int c = 0; c < CAMERAS; c++)
            if (ZSTD_isError(ZSTD_compress2(z, out, cap, planes[s % DISTINCT][c], n)))
                sets = 0;
    double per_set = (cpu_s() - c0) / sets;
    ZSTD_freeCCtx(z);
    free(out);
    return per_set;
}

/* Where one thread's time goes per frame set, each step alone (CPU ms):
 * the pipe (a reader that only reads the child's stream), parsing with its
 * checksums (the decoder over the stream in memory) and the checksums alone,
 * staging (the recorder stages 640x512 frames where they were read: no
 * copy; "(copy)" is what a copy out of the decoder's buffer would cost),
 * compression (and the hash of what it made), and appending the compressed
 * records with a flush per set. */
struct steps {
    double pipe, parse, checksum, stage, copy, compress, append;
};

static void time_steps(const char *dir, int level, uint8_t *planes[DISTINCT][CAMERAS], struct steps *t)
{
    memset(t, 0, sizeof *t);
    const size_t n = W * H + W / 2 * H, fb = pseq_raw_stream_frame_bytes(W, H, 4);
    /* The pipe. */
    int fds[2];
    if (pipe(fds) == 0) {
        pid_t child = fork();
        if (child == 0) {
            close(fds[0]);
            feed(fds[1], planes);
        }
        close(fds[1]);
#ifdef F_SETPIPE_SZ
        (void)fcntl(fds[0], F_SETPIPE_SZ, 1 << 20);
#endif
        static uint8_t sink[1 << 20];
        double c0 = cpu_s();
        while (read(fds[0], sink, sizeof sink) > 0) {
        }
        t->pipe = (cpu_s() - c0) / SETS_PER_RUN;
        close(fds[0]);
        waitpid(child, NULL, 0);
    }
    /* Parse and checksums: the decoder over DISTINCT sets in memory, fed as the recorder feeds it. */
    uint8_t *stream = malloc(DISTINCT * CAMERAS * fb);
    for (int k = 0; k < DISTINCT * CAMERAS; k++) {
        uint8_t *p = planes[k / CAMERAS][k % CAMERAS];
        pseq_raw_frame_t f = { (uint32_t)(k % CAMERAS), k / CAMERAS, 0, W, H, 8, 4, 9.6, p, p + W * H };
        pseq_raw_stream_encode(&f, PSEQ_BAND_RED + (uint32_t)(k % CAMERAS), stream + (size_t)k * fb, fb);
    }
    const int rounds = 10;
    pseq_raw_decoder_t *d = NULL;
    pseq_raw_decoder_open(&d, NULL);
    double c0 = cpu_s();
    size_t frames = 0;
    for (int r = 0; r < rounds; r++) {
        size_t at = 0, total = DISTINCT * CAMERAS * fb;
        for (;;) {
            pseq_raw_event_t ev;
            int type = pseq_raw_decoder_next(d, &ev);
            frames += type == PSEQ_RAW_FRAME;
            if (type != PSEQ_RAW_NEED_MORE)
                continue;
            if (at == total)
                break;
            uint8_t *space;
            size_t room;
            pseq_raw_decoder_space(d, &space, &room);
            size_t take = total - at < room ? total - at : room;
            memcpy(space, stream + at, take); /* what read() does out of the pipe, counted under "pipe" */
            pseq_raw_decoder_commit(d, take);
            at += take;
        }
    }
    double fed = cpu_s() - c0;
    /* Less the copies into the decoder's buffer (in the recorder, read() makes them: "pipe"). */
    uint8_t *scratch = malloc(fb);
    c0 = cpu_s();
    for (int r = 0; r < rounds; r++)
        for (int k = 0; k < DISTINCT * CAMERAS; k++) {
            memcpy(scratch, stream + (size_t)k * fb, fb);
            __asm__ __volatile__("" : : "r"(scratch) : "memory");
        }
    double copies = cpu_s() - c0;
    free(scratch);
    t->parse = (fed - copies) / ((double)frames / CAMERAS);
    pseq_raw_decoder_close(&d);
    uint64_t sum = 0;
    c0 = cpu_s();
    for (int r = 0; r < rounds; r++)
        for (int k = 0; k < DISTINCT * CAMERAS; k++)
            sum += pseq_hash64(planes[k / CAMERAS][k % CAMERAS], n);
    t->checksum = (cpu_s() - c0) / (rounds * DISTINCT) + (double)(sum & 1) * 1e-30;
    free(stream);
    /* Copy, compress, append: with the recorder's encoder. */
    char path[512];
    snprintf(path, sizeof path, "%s/steps.pseq", dir);
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.zstd_level = level;
    wo.sync = PSEQ_SYNC_NEVER;
    pseq_writer_t *w = NULL;
    pseq_encoded_t *e[DISTINCT * CAMERAS] = { 0 };
    if (pseq_writer_open(&w, path, NULL, &wo) == PSEQ_OK) {
        for (int k = 0; k < DISTINCT * CAMERAS; k++)
            pseq_encoded_open(&e[k], w);
        double copy = 0, stage = 0, comp = 0;
        uint8_t *wire = malloc(DISTINCT * CAMERAS * fb);
        for (int r = 0; r < 3; r++)
            for (int k = 0; k < DISTINCT * CAMERAS; k++) {
                uint8_t *p = planes[k / CAMERAS][k % CAMERAS], *at = wire + (size_t)k * fb;
                pseq_raw_frame_t f = { (uint32_t)(k % CAMERAS), k / CAMERAS, 0, W, H, 8, 4, 9.6, p, p + W * H };
                double a = cpu_s();
                pseq_stage_raw_frame(e[k], &f);
                double b = cpu_s();
                memcpy(at + PSEQ_RAW_HEADER_SIZE, p, n); /* as the decoder holds it (not timed) */
                f.mantissa = at + PSEQ_RAW_HEADER_SIZE;
                f.exponent = f.mantissa + W * H;
                double c = cpu_s();
                pseq_stage_raw_frame_in_place(e[k], &f, at);
                double c2 = cpu_s();
                pseq_encoded_compress(e[k]);
                copy += b - a;
                stage += c2 - c;
                comp += cpu_s() - c2;
            }
        free(wire);
        t->copy = copy / (3 * DISTINCT);
        t->stage = stage / (3 * DISTINCT);
        t->compress = comp / (3 * DISTINCT);
        c0 = cpu_s();
        for (int set = 0; set < SETS_PER_RUN; set++) {
            for (int c = 0; c < CAMERAS; c++)
                pseq_writer_append_encoded(w, e[(set % DISTINCT) * CAMERAS + c]);
            pseq_writer_flush(w);
        }
        t->append = (cpu_s() - c0) / SETS_PER_RUN;
        for (int k = 0; k < DISTINCT * CAMERAS; k++)
            pseq_encoded_close(&e[k]);
    }
    pseq_writer_close(&w); /* unfinished: the .partial is removed */
}

int main(int argc, char **argv)
{
    /* bench-record [--stream FILE] [ENV.exr]: --stream writes the workload as a
     * raw stream file instead (to profile `pseq capture record --from FILE`). */
    const char *stream_path = NULL;
    if (argc > 2 && strcmp(argv[1], "--stream") == 0) {
        stream_path = argv[2];
        argc -= 2;
        argv += 2;
    }
    const char *env_path = argc > 1 ? argv[1] : PSEQ_SRCDIR "/tests/capture-io/data/studio-256x128.exr";
    pseq_raster_t env;
    char message[512];
    if (pseq_raster_read(env_path, 3, 8192, &env, message)) {
        fprintf(stderr, "bench-record: %s\n", message);
        return 1;
    }
    static uint8_t *planes[DISTINCT][CAMERAS];
    for (int s = 0; s < DISTINCT; s++)
        for (int c = 0; c < CAMERAS; c++) {
            planes[s][c] = malloc(W * H + W / 2 * H);
            /* The rig moves: the environment turns a little between frames. */
            expose(&env, c, s * 0.01, planes[s][c], planes[s][c] + W * H);
        }
    pseq_raster_free(&env);
    if (stream_path) {
        FILE *f = fopen(stream_path, "wb");
        if (!f)
            return 1;
        pid_t child = fork();
        if (child == 0)
            feed(fileno(f), planes);
        int status;
        waitpid(child, &status, 0);
        return fclose(f) != 0 || !WIFEXITED(status) || WEXITSTATUS(status);
    }
    const char *base = getenv("PSEQ_BENCH_DIR") ? getenv("PSEQ_BENCH_DIR") : "/tmp";
    char dir[480];
    snprintf(dir, sizeof dir, "%s/bench-record-XXXXXX", base);
    if (!mkdtemp(dir))
        return 1;
    const int cores = pseq_cpu_count();
    const double raw_mb = SETS_PER_RUN * CAMERAS * (double)pseq_raw_stream_frame_bytes(W, H, 4) / 1e6;
    printf("bench-record: %d frame sets of %d x %dx%d (4-bit exponents) per run, %.0f MB; median of %d runs\n",
           SETS_PER_RUN, CAMERAS, W, H, raw_mb, RUNS);
    printf("real time: %.0f frame sets/s = %.1f MB/s. Ratios to it: by wall clock (the machine may be\n"
           "shared), and per CPU-second of the recorder process (all its threads), beside zstd alone\n"
           "compressing the same planes in memory on one thread (the same run's baseline). Threads: 1,\n"
           "the reading thread alone; %d, every core (runs of the two alternate). 'x 1 thr': wall-clock\n"
           "speed-up over one thread.\n",
           REAL_TIME_FPS, raw_mb / SETS_PER_RUN * REAL_TIME_FPS, cores);
    printf("%-18s %3s %9s %9s %9s %9s %6s %8s\n", "codec", "thr", "sets/s", "x wall", "x CPU", "x zstd", "ratio",
           "x 1 thr");
    struct {
        const char *name;
        int codec, level;
    } configs[] = { { "none", PSEQ_CODEC_NONE, 1 },
                    { "zstd -3 (default)", PSEQ_CODEC_ZSTD, -3 },
                    { "zstd -1", PSEQ_CODEC_ZSTD, -1 },
                    { "zstd 1", PSEQ_CODEC_ZSTD, 1 } };
    const int thread_counts[2] = { 1, cores };
    int bad = 0;
    for (size_t k = 0; k < sizeof configs / sizeof *configs && !bad; k++) {
        double fps[2][RUNS], cpu_fps[2][RUNS], ratio = 0;
        for (int r = 0; r < RUNS && !bad; r++)
            for (int m = 0; m < 2 && !bad; m++) {
                struct result res = { 0, 0, 0, 0 };
                bad = run_once(dir, configs[k].codec, configs[k].level, thread_counts[m], planes, &res);
                fps[m][r] = SETS_PER_RUN / res.wall;
                cpu_fps[m][r] = SETS_PER_RUN / res.cpu;
                ratio = (double)res.bytes_in / (double)res.bytes_out;
            }
        if (bad)
            break;
        char alone[16] = "-";
        if (configs[k].codec == PSEQ_CODEC_ZSTD)
            snprintf(alone, sizeof alone, "%.1f", 1.0 / zstd_alone_cpu(configs[k].level, planes) / REAL_TIME_FPS);
        double one = 0;
        for (int m = 0; m < 2; m++) {
            qsort(fps[m], RUNS, sizeof *fps[m], cmp_double);
            qsort(cpu_fps[m], RUNS, sizeof *cpu_fps[m], cmp_double);
            double f = fps[m][RUNS / 2];
            if (m == 0)
                one = f;
            printf("%-18s %3d %9.1f %9.1f %9.1f %9s %6.2f %8.2f\n", m ? "" : configs[k].name, thread_counts[m], f,
                   f / REAL_TIME_FPS, cpu_fps[m][RUNS / 2] / REAL_TIME_FPS, alone, ratio, f / one);
        }
    }
    if (!bad) {
        printf("\nwhere one thread's time goes, CPU ms per frame set (each step alone, in memory; 20x real\n"
               "time leaves %.1f ms of wall clock per set, %.1f ms of CPU on %d cores):\n",
               1000 / (20 * REAL_TIME_FPS), cores * 1000 / (20 * REAL_TIME_FPS), cores);
        printf("%-8s %6s %13s %9s %6s %7s %9s %7s %6s\n", "level", "pipe", "parse+checks", "(checks)", "stage", "(copy)",
               "compress", "append", "sum");
        static const int levels[] = { -3, 1 };
        for (int k = 0; k < 2; k++) {
            struct steps t;
            time_steps(dir, levels[k], planes, &t);
            printf("%-8d %6.2f %13.2f %9.2f %6.2f %7.2f %9.2f %7.2f %6.2f\n", levels[k], 1e3 * t.pipe, 1e3 * t.parse,
                   1e3 * t.checksum, 1e3 * t.stage, 1e3 * t.copy, 1e3 * t.compress, 1e3 * t.append,
                   1e3 * (t.pipe + t.parse + t.stage + t.compress + t.append));
        }
    }
    rmdir(dir);
    for (int s = 0; s < DISTINCT; s++)
        for (int c = 0; c < CAMERAS; c++)
            free(planes[s][c]);
    return bad;
}
