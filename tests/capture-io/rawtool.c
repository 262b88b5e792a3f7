/* rawtool.c — a test helper for the recorder's CLI tests: writes a
 * deterministic raw camera stream (spec/raw-stream.md) with chosen faults,
 * and checks a container against it frame by frame.
 *
 *   rawtool gen [OPTIONS]          the stream on stdout
 *   rawtool check FILE [OPTIONS]   verify FILE's raw frames; print its gaps
 *
 * Options (both): --cameras N (ids 0..N-1, bands red, green, blue for 3),
 * --frames N, --first F, --size WxH, --bits 4|8, --seed S.
 * gen only: --pace-us US (sleep between frame sets), and faults, each
 * CAMERA:FRAME: --drop, --dup, --late (sent after the next frame),
 * --garbage (100 bytes before it), --corrupt (a flipped payload byte),
 * --cut (only half of it, then the stream goes on), --end-inside (half of it,
 * then the stream ends), --wrong-size, --unknown ID:FRAME (a frame from camera ID).
 * check only: --flushed K (the first K frames in stream order must be there),
 * --all (every frame must be there), --list (a line per raw frame too, so
 * that every record is listed in file order). Every raw frame in FILE must
 * equal the generated one. */
#include <errno.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "pseq.h"
#include "pseq_records.h"
#include "capture/raw_stream.h"

#define MAX_FAULTS 64

enum { F_DROP, F_DUP, F_LATE, F_GARBAGE, F_CORRUPT, F_CUT, F_END_INSIDE, F_WRONG_SIZE, F_UNKNOWN, F_KINDS };
static const char *const fault_names[F_KINDS] = { "--drop",  "--dup", "--late",       "--garbage",  "--corrupt",
                                                  "--cut",   "--end-inside", "--wrong-size", "--unknown" };

struct fault {
    int kind;
    uint32_t camera;
    int64_t frame;
};

struct config {
    uint32_t cameras, width, height, bits;
    int64_t frames, first;
    uint32_t seed;
    long pace_us;
    struct fault faults[MAX_FAULTS];
    int nfaults;
    long long flushed;
    int all;
    int list;
};

/* The planes of (camera, frame): a smooth pattern plus noise, exponents < N. */
static void fill(const struct config *c, uint32_t camera, int64_t frame, uint32_t w, uint32_t h, uint8_t *planes)
{
    uint32_t x = c->seed * 2654435761u ^ camera * 40503u ^ (uint32_t)frame * 2246822519u;
    x |= 1;
    size_t stride = pseq_exponent_stride(w, c->bits);
    uint8_t *e = planes + (size_t)w * h;
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t i = 0; i < w; i++) {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            planes[(size_t)y * w + i] = (uint8_t)(((i + y + (uint32_t)frame) & 0x7F) + (x & 0x1F) + 64);
            unsigned ex = ((i / 16 + y / 16 + camera) % 8);
            uint8_t *row = e + (size_t)y * stride;
            if (c->bits == 8)
                row[i] = (uint8_t)ex;
            else if (i % 2 == 0)
                row[i / 2] = (uint8_t)ex;
            else
                row[i / 2] |= (uint8_t)(ex << 4);
        }
}

static void make(const struct config *c, uint32_t camera, int64_t frame, uint32_t w, uint32_t h, uint8_t *planes,
                 pseq_raw_frame_t *f)
{
    fill(c, camera, frame, w, h, planes);
    memset(f, 0, sizeof *f);
    f->camera = camera;
    f->frame = frame;
    f->time_us = 1000000 + frame * 40000 + camera * 10;
    f->width = w;
    f->height = h;
    f->exposure_count = 8;
    f->exponent_bits = c->bits;
    f->row_time_us = 9.6;
    f->mantissa = planes;
    f->exponent = planes + (size_t)w * h;
}

static uint32_t band_of(const struct config *c, uint32_t camera)
{
    return c->cameras == 3 && camera < 3 ? PSEQ_BAND_RED + camera : PSEQ_BAND_MONO;
}

static int has_fault(const struct config *c, int kind, uint32_t camera, int64_t frame)
{
    for (int i = 0; i < c->nfaults; i++)
        if (c->faults[i].kind == kind && c->faults[i].camera == camera && c->faults[i].frame == frame)
            return 1;
    return 0;
}

static void write_all(const void *p, size_t n)
{
    const uint8_t *b = p;
    while (n) {
        ssize_t k = write(STDOUT_FILENO, b, n);
        if (k < 0) {
            if (errno == EINTR)
                continue;
            exit(errno == EPIPE ? 0 : 1); /* the recorder went away (killed): done */
        }
        b += k;
        n -= (size_t)k;
    }
}

static void send_frame(const struct config *c, uint32_t camera, int64_t frame, uint8_t *buf, uint8_t *planes,
                       int damage)
{
    pseq_raw_frame_t f;
    uint32_t w = c->width, h = c->height;
    if (damage == F_WRONG_SIZE)
        w /= 2;
    make(c, camera, frame, w, h, planes, &f);
    size_t n = pseq_raw_stream_frame_bytes(w, h, c->bits);
    if (pseq_raw_stream_encode(&f, band_of(c, camera), buf, n))
        exit(1);
    if (damage == F_CORRUPT)
        buf[PSEQ_RAW_HEADER_SIZE + 7] ^= 0x10;
    if (damage == F_CUT || damage == F_END_INSIDE)
        n /= 2;
    write_all(buf, n);
    if (damage == F_END_INSIDE)
        exit(0);
}

static int gen(const struct config *c)
{
    signal(SIGPIPE, SIG_IGN);
    size_t most = pseq_raw_stream_frame_bytes(c->width, c->height, c->bits);
    uint8_t *buf = malloc(most), *planes = malloc(most);
    if (!buf || !planes)
        return 1;
    int64_t late_frame = 0;
    uint32_t late_camera = 0;
    int late = 0;
    for (int64_t k = 0; k < c->frames; k++) {
        int64_t frame = c->first + k;
        for (uint32_t cam = 0; cam < c->cameras; cam++) {
            if (has_fault(c, F_GARBAGE, cam, frame)) {
                uint8_t junk[100];
                for (int i = 0; i < 100; i++)
                    junk[i] = (uint8_t)(i * 37 + 11);
                write_all(junk, sizeof junk);
            }
            if (has_fault(c, F_DROP, cam, frame))
                continue;
            if (has_fault(c, F_LATE, cam, frame)) {
                late = 1;
                late_camera = cam;
                late_frame = frame;
                continue;
            }
            int damage = -1;
            for (int d = F_CORRUPT; d <= F_WRONG_SIZE; d++)
                if (has_fault(c, d, cam, frame))
                    damage = d;
            send_frame(c, cam, frame, buf, planes, damage);
            if (has_fault(c, F_DUP, cam, frame))
                send_frame(c, cam, frame, buf, planes, -1);
            if (late && cam == late_camera && frame == late_frame + 1) {
                send_frame(c, cam, late_frame, buf, planes, -1);
                late = 0;
            }
        }
        for (int i = 0; i < c->nfaults; i++)
            if (c->faults[i].kind == F_UNKNOWN && c->faults[i].frame == frame)
                send_frame(c, c->faults[i].camera, frame, buf, planes, -1);
        if (c->pace_us > 0) {
            struct timespec t = { c->pace_us / 1000000, (c->pace_us % 1000000) * 1000 };
            nanosleep(&t, NULL);
        }
    }
    free(buf);
    free(planes);
    return 0;
}

static int check(const struct config *c, const char *path)
{
    pseq_reader_t *r = NULL;
    pseq_result_t rc = pseq_reader_open(&r, path, NULL, 0);
    if (rc) {
        fprintf(stderr, "rawtool: %s: %s\n", path, pseq_reader_message(r));
        pseq_reader_close(&r);
        return 1;
    }
    size_t most = pseq_raw_stream_frame_bytes(c->width, c->height, c->bits);
    uint8_t *planes = malloc(most);
    int bad = 0;
    size_t n = pseq_reader_count(r);
    uint64_t frames = 0;
    for (size_t i = 0; i < n && !bad; i++) {
        pseq_record_info_t info;
        pseq_reader_info(r, i, &info);
        pseq_payload_t p;
        if (info.kind == PSEQ_KIND_RAW_FRAME) {
            pseq_raw_frame_t f, want;
            if (pseq_reader_load(r, i, &p) || pseq_parse_raw_frame(&p, &f)) {
                fprintf(stderr, "rawtool: %s: record %zu: unreadable raw frame\n", path, i);
                bad = 1;
                break;
            }
            make(c, f.camera, f.frame, c->width, c->height, planes, &want);
            size_t m = (size_t)want.width * want.height, e = pseq_exponent_stride(want.width, c->bits) * want.height;
            if (f.camera >= c->cameras || f.width != want.width || f.height != want.height ||
                f.time_us != want.time_us || f.row_time_us != want.row_time_us ||
                f.exposure_count != want.exposure_count || f.exponent_bits != want.exponent_bits ||
                memcmp(f.mantissa, want.mantissa, m) != 0 || memcmp(f.exponent, want.exponent, e) != 0) {
                fprintf(stderr, "rawtool: %s: frame %lld camera %u differs from what was sent\n", path,
                        (long long)f.frame, f.camera);
                bad = 1;
            }
            if (pseq_reader_count_matching(r, PSEQ_KIND_RAW_FRAME, f.camera, f.frame) != 1) {
                fprintf(stderr, "rawtool: %s: frame %lld camera %u stored more than once\n", path,
                        (long long)f.frame, f.camera);
                bad = 1;
            }
            pseq_payload_release(r, &p);
            if (c->list)
                printf("frame %lld camera %u\n", (long long)f.frame, f.camera);
            frames++;
        } else if (info.kind == PSEQ_KIND_GAP) {
            pseq_gap_t g;
            static const char *const reasons[] = { "?", "dropped", "duplicate", "out-of-order", "truncated" };
            if (pseq_reader_load(r, i, &p) || pseq_parse_gap(&p, &g)) {
                bad = 1;
                break;
            }
            printf("gap camera %u %s frame %lld count %lld\n", g.camera, g.reason <= 4 ? reasons[g.reason] : "?",
                   (long long)g.first_frame, (long long)g.count);
            pseq_payload_release(r, &p);
        } else if (info.kind == PSEQ_KIND_CAMERA) {
            pseq_camera_t cam;
            if (pseq_read_camera(r, i, &cam)) {
                bad = 1;
                break;
            }
            printf("camera %u %s %ux%u N=%u\n", cam.id, cam.name, cam.width, cam.height, cam.exposure_count);
        }
    }
    /* Stream order is frame-major, cameras in id order. */
    long long need = c->all ? (long long)(c->frames * c->cameras) : c->flushed;
    for (long long k = 0; k < need && !bad; k++) {
        int64_t frame = c->first + k / c->cameras;
        uint32_t cam = (uint32_t)(k % c->cameras);
        size_t at;
        if (pseq_reader_find(r, PSEQ_KIND_RAW_FRAME, cam, frame, 0, &at) != PSEQ_OK) {
            fprintf(stderr, "rawtool: %s: frame %lld camera %u (number %lld in stream order) is missing\n", path,
                    (long long)frame, cam, k + 1);
            bad = 1;
        }
    }
    printf("frames %llu\n", (unsigned long long)frames);
    free(planes);
    pseq_reader_close(&r);
    return bad;
}

static int parse_fault(struct config *c, int kind, const char *v)
{
    unsigned cam;
    long long frame;
    char tail;
    if (c->nfaults == MAX_FAULTS || sscanf(v, "%u:%lld%c", &cam, &frame, &tail) != 2)
        return 1;
    c->faults[c->nfaults++] = (struct fault){ kind, cam, frame };
    return 0;
}

int main(int argc, char **argv)
{
    struct config c = { 3, 64, 48, 4, 10, 0, 1, 0, { { 0, 0, 0 } }, 0, 0, 0, 0 };
    if (argc < 2)
        return 2;
    const char *path = NULL;
    int i = 2;
    if (strcmp(argv[1], "check") == 0 && argc > 2)
        path = argv[i++];
    for (; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : "";
        int bad = 0, kind = -1;
        for (int k = 0; k < F_KINDS; k++)
            if (strcmp(a, fault_names[k]) == 0)
                kind = k;
        if (kind >= 0)
            bad = parse_fault(&c, kind, v);
        else if (strcmp(a, "--cameras") == 0)
            c.cameras = (uint32_t)atoi(v);
        else if (strcmp(a, "--frames") == 0)
            c.frames = atoll(v);
        else if (strcmp(a, "--first") == 0)
            c.first = atoll(v);
        else if (strcmp(a, "--size") == 0)
            bad = sscanf(v, "%ux%u", &c.width, &c.height) != 2;
        else if (strcmp(a, "--bits") == 0)
            c.bits = (uint32_t)atoi(v);
        else if (strcmp(a, "--seed") == 0)
            c.seed = (uint32_t)atoi(v);
        else if (strcmp(a, "--pace-us") == 0)
            c.pace_us = atol(v);
        else if (strcmp(a, "--flushed") == 0)
            c.flushed = atoll(v);
        else if (strcmp(a, "--all") == 0) {
            c.all = 1;
            continue;
        } else if (strcmp(a, "--list") == 0) {
            c.list = 1;
            continue;
        } else
            bad = 1;
        if (bad) {
            fprintf(stderr, "rawtool: bad argument %s %s\n", a, v);
            return 2;
        }
        i++;
    }
    if (c.cameras == 0 || c.width == 0 || c.height == 0 || (c.bits != 4 && c.bits != 8))
        return 2;
    if (strcmp(argv[1], "gen") == 0)
        return gen(&c);
    if (path)
        return check(&c, path);
    return 2;
}
