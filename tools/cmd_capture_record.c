/* cmd_capture_record.c — `pseq capture record OUT [--from FILE|-]`: record
 * a camera host's raw stream (spec/raw-stream.md) into a container while the
 * capture runs. The work is capture/recorder.c; this parses options, writes
 * session and provenance records, reports, and finishes the file. */
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"
#include "cmd_capture.h"
#include "metadata.h"
#include "pseq.h"
#include "pseq_records.h"
#include "capture/recorder.h"
#include "libformat/util/parallel.h"
#include "libformat/util/utc_time.h"

static const char usage[] =
    "usage: pseq capture record OUT [--from FILE|-] [OPTIONS]\n"
    "\n"
    "Record the raw stream of a camera host (spec/raw-stream.md) into the container\n"
    "OUT while the capture runs: a camera record per camera (from its first frame),\n"
    "every intact frame as a raw-frame record, and a gap record for every frame that\n"
    "was dropped, repeated, late, cut short or refused. The stream ends at end of\n"
    "input, or on SIGINT/SIGTERM/SIGHUP (what was received is kept, a frame cut short\n"
    "is a gap, and OUT is finished). Until then OUT.partial\n"
    "is flushed after every complete frame set (and at least every --flush-frames\n"
    "frames, and when input pauses for 0.1 s): if the recorder is killed,\n"
    "'pseq recover OUT.partial NEW.pseq' restores every frame received before the last\n"
    "flush. A .partial left so is never removed: recording to OUT again is refused\n"
    "until it is recovered and removed.\n"
    "\n"
    "  --from FILE|-        read the stream from FILE, or standard input (-, the default)\n"
    "  --cameras LIST       camera ids to expect, e.g. 0,1,2 (default: those that send one\n"
    "                       of the stream's first two frame numbers)\n"
    "  --session KEY=VALUE  session metadata (repeatable): name, place, rig, operator, notes\n"
    "  --calibration FILE   copy the calibration records of container FILE\n"
    "  --level N            zstd level for frames, -7..19 (default -3; 1 stores about\n"
    "                       15% smaller for about 1.5x the CPU time: README, Speed)\n"
    "  --no-compress        store frames uncompressed\n"
    "  --threads N          threads compressing frames, the one reading the stream\n"
    "                       included (default: every core); frames are stored in the\n"
    "                       order they arrive whatever N\n"
    "  --sync               fsync at every flush (survives power loss; slower)\n"
    "  --flush-frames N     flush after N frames at the latest (default: 2 per camera)\n"
    "  --flush-log FILE     after every flush append 'flushed FRAMES BYTES' to FILE\n"
    "  --max-size WxH       largest frame accepted (default 8192x8192)\n"
    CLI_LIMITS_USAGE
    "  --force              replace OUT if it exists (never a stale OUT.partial)\n"
    "\n"
    "Exit status: 0 when the stream was intact (dropped, duplicate and late frames are\n"
    "warnings, recorded as gaps); 1 when data arrived damaged or was refused (garbage,\n"
    "truncated or corrupt frames, unknown cameras, wrong sizes) or writing failed; 2 for\n"
    "wrong arguments. OUT is finished with everything intact in every case but a failed\n"
    "write or an empty stream.\n";

struct record_cli {
    const char *out, *from, *stream_name, *flush_log_path, *calibration;
    uint32_t cameras[PSEQ_RECORDER_MAX_CAMERAS];
    size_t camera_count;
    metadata_session_t session;
    long long level, flush_frames, threads;
    int compress, sync, force;
    uint32_t max_w, max_h;
    cli_limits_t limits;
    int flush_log;
    uint64_t logged_flushes;
    double last_status;
    int status_shown;
};

static volatile sig_atomic_t stop_requested;

static void on_signal(int sig)
{
    (void)sig;
    stop_requested = 1;
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + t.tv_nsec * 1e-9;
}

static void report(void *user, int is_error, const char *message)
{
    struct record_cli *c = user;
    if (c->status_shown) {
        fputc('\n', stderr);
        c->status_shown = 0;
    }
    cli_error("%s: %s%s", c->stream_name, is_error ? "" : "warning: ", message);
}

static void tick(void *user, const pseq_recorder_stats_t *s)
{
    struct record_cli *c = user;
    if (c->flush_log >= 0 && s->flushes != c->logged_flushes) {
        char line[96];
        int n = snprintf(line, sizeof line, "flushed %llu %llu\n", (unsigned long long)s->frames_flushed,
                         (unsigned long long)s->bytes_in);
        /* One write per line: a reader never sees half a line from a live recorder. */
        if (write(c->flush_log, line, (size_t)n) != n)
            cli_warn("%s: cannot write the flush log", c->flush_log_path);
        c->logged_flushes = s->flushes;
    }
    double t = now_s();
    if (isatty(STDERR_FILENO) && !getenv("PSEQ_QUIET") && t - c->last_status > 0.25) {
        fprintf(stderr, "\rrecording: %llu frames, %llu frame sets, %llu gaps, %.1f MB in", (unsigned long long)s->frames,
                (unsigned long long)s->frame_sets, (unsigned long long)s->gaps, (double)s->bytes_in / 1e6);
        fflush(stderr);
        c->status_shown = 1;
        c->last_status = t;
    }
}

static int parse_cameras(struct record_cli *c, const char *text)
{
    const char *p = text;
    while (*p) {
        char *end;
        errno = 0;
        unsigned long v = strtoul(p, &end, 10);
        if (end == p || errno || v >= UINT32_MAX - 1 || (*end && *end != ','))
            return cli_usage_error("--cameras: '%s' is not a list of camera ids like 0,1,2", text);
        for (size_t i = 0; i < c->camera_count; i++)
            if (c->cameras[i] == v)
                return cli_usage_error("--cameras: camera %lu is listed twice", v);
        if (c->camera_count == PSEQ_RECORDER_MAX_CAMERAS)
            return cli_usage_error("--cameras: more than %d cameras", PSEQ_RECORDER_MAX_CAMERAS);
        c->cameras[c->camera_count++] = (uint32_t)v;
        p = *end ? end + 1 : end;
    }
    return c->camera_count ? CLI_OK : cli_usage_error("--cameras: empty list");
}

enum {
    OPT_FROM = CLI_OPT_COMMAND, OPT_CAMERAS, OPT_SESSION, OPT_CALIBRATION, OPT_LEVEL, OPT_NO_COMPRESS, OPT_SYNC,
    OPT_FLUSH_FRAMES, OPT_FLUSH_LOG, OPT_MAX_SIZE, OPT_FORCE, OPT_THREADS
};

static const struct option options[] = {
    CLI_OPTION_HELP,
    { "from", required_argument, NULL, OPT_FROM },
    { "cameras", required_argument, NULL, OPT_CAMERAS },
    { "session", required_argument, NULL, OPT_SESSION },
    { "calibration", required_argument, NULL, OPT_CALIBRATION },
    { "level", required_argument, NULL, OPT_LEVEL },
    { "no-compress", no_argument, NULL, OPT_NO_COMPRESS },
    { "sync", no_argument, NULL, OPT_SYNC },
    { "flush-frames", required_argument, NULL, OPT_FLUSH_FRAMES },
    { "flush-log", required_argument, NULL, OPT_FLUSH_LOG },
    { "max-size", required_argument, NULL, OPT_MAX_SIZE },
    { "force", no_argument, NULL, OPT_FORCE },
    { "threads", required_argument, NULL, OPT_THREADS },
    CLI_LIMITS_OPTIONS,
    CLI_OPTIONS_END
};

static int parse_args(struct record_cli *c, int argc, char **argv)
{
    cli_options_t args = CLI_OPTIONS(argc, argv, options);
    int opt;
    while ((opt = cli_next_option(&args)) != -1) {
        const char *v = args.value;
        int rc = CLI_OK;
        switch (opt) {
        case 'h':
            fputs(usage, stdout);
            return -1;
        case OPT_FROM: c->from = v; break;
        case OPT_CAMERAS: rc = parse_cameras(c, v); break;
        case OPT_SESSION: rc = metadata_session_arg(&c->session, v); break;
        case OPT_CALIBRATION: c->calibration = v; break;
        case OPT_LEVEL: rc = cli_parse_int(v, "--level", -7, 19, &c->level) ? CLI_USAGE : CLI_OK; break;
        case OPT_FLUSH_FRAMES:
            rc = cli_parse_int(v, "--flush-frames", 1, 1 << 20, &c->flush_frames) ? CLI_USAGE : CLI_OK;
            break;
        case OPT_FLUSH_LOG: c->flush_log_path = v; break;
        case OPT_MAX_SIZE:
            rc = cli_parse_size(v, "--max-size", 1, 65536, &c->max_w, &c->max_h) ? CLI_USAGE : CLI_OK;
            break;
        case OPT_NO_COMPRESS: c->compress = 0; break;
        case OPT_THREADS: rc = cli_parse_int(v, "--threads", 1, 64, &c->threads) ? CLI_USAGE : CLI_OK; break;
        case OPT_SYNC: c->sync = 1; break;
        case OPT_FORCE: c->force = 1; break;
        case CLI_ARGUMENT:
            if (c->out)
                return cli_usage_error("unexpected argument '%s'", v);
            c->out = v;
            break;
        default: /* --max-memory, --yes; or cli_next_option's usage error */
            rc = cli_limits_option(opt, v, &c->limits) == 1 ? CLI_OK : CLI_USAGE;
        }
        if (rc)
            return rc;
    }
    if (!c->out)
        return cli_usage_error("OUT is needed");
    return CLI_OK;
}

/* Session (defaults, then the user's keys, which win) and provenance. */
static pseq_result_t write_metadata(pseq_writer_t *w, const struct record_cli *c, int argc, char **argv)
{
    char date[32], name[256];
    pseq_utc_now(date);
    const char *base = strrchr(c->out, '/');
    snprintf(name, sizeof name, "%s", base ? base + 1 : c->out);
    char *dot = strrchr(name, '.');
    if (dot && dot != name)
        *dot = 0;
    const pseq_kv_t defaults[] = { { "name", name }, { "date", date }, { "software", pseq_version_string() } };
    pseq_result_t rc = metadata_write_session(w, defaults, 3, &c->session);
    return rc ? rc : metadata_write_provenance(w, "pseq capture record", "pseq capture", argc, argv, c->stream_name);
}

static pseq_result_t copy_calibration(pseq_writer_t *w, const char *path, int *failed)
{
    pseq_reader_t *r = NULL;
    pseq_result_t rc = pseq_reader_open(&r, path, NULL, 0);
    *failed = 0;
    if (rc) {
        cli_fail(path, rc, pseq_reader_message(r));
        pseq_reader_close(&r);
        *failed = 1;
        return rc;
    }
    size_t i = 0, copied = 0;
    while (pseq_reader_find(r, PSEQ_KIND_CALIBRATION, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, i, &i) == PSEQ_OK) {
        if ((rc = pseq_reader_check(r, i)) || (rc = pseq_writer_copy(w, r, i)))
            break;
        copied++;
        i++;
    }
    if (!rc && copied == 0) {
        cli_error("%s: no calibration records", path);
        *failed = 1;
        rc = PSEQ_ERR_NOT_FOUND;
    } else if (rc && pseq_reader_message(r)[0]) {
        cli_fail(path, rc, pseq_reader_message(r));
        *failed = 1;
    }
    pseq_reader_close(&r);
    return rc;
}

static int record(struct record_cli *c, int argc, char **argv)
{
    /* Pre-flight: the largest frame --max-size admits, in the decoder's
     * buffer and three times in each slot of the recorder's ring of
     * threads + 1 frames (the decoder's buffer it took, room for a copy and
     * for the compressed form; record_pipeline.c). A stream's length, so
     * the output's, is not known before it ends. */
    double frame = (double)pseq_raw_stream_frame_bytes(c->max_w ? c->max_w : 8192, c->max_h ? c->max_h : 8192, 8);
    pseq_estimate_t e = { frame * (1.0 + 3.0 * (pseq_thread_count(c->threads) + 1)), 0, NULL };
    if (cli_check_output(c->out, c->force) || cli_preflight(&c->limits, &e))
        return CLI_FAILED;
    int fd = STDIN_FILENO;
    if (c->from && strcmp(c->from, "-") != 0) {
        fd = open(c->from, O_RDONLY | O_CLOEXEC);
        if (fd < 0) {
            cli_error("%s: %s", c->from, strerror(errno));
            return CLI_FAILED;
        }
    }
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.codec = c->compress ? PSEQ_CODEC_ZSTD : PSEQ_CODEC_NONE;
    wo.zstd_level = (int)c->level;
    wo.sync = c->sync ? PSEQ_SYNC_EVERY_FLUSH : PSEQ_SYNC_AT_CLOSE;
    if (c->force)
        wo.flags |= PSEQ_WRITE_OVERWRITE;
    pseq_writer_t *w = NULL;
    pseq_recorder_t *rec = NULL;
    int status = CLI_FAILED;
    pseq_result_t rc = pseq_writer_open(&w, c->out, NULL, &wo);
    if (rc) {
        cli_fail(c->out, rc, pseq_writer_message(w));
        goto done;
    }
    if ((rc = write_metadata(w, c, argc, argv)))
        goto write_failed;
    if (c->calibration) {
        int reported;
        if ((rc = copy_calibration(w, c->calibration, &reported))) {
            if (reported)
                goto done;
            goto write_failed;
        }
    }
    pseq_recorder_options_t ro = PSEQ_RECORDER_OPTIONS;
    ro.cameras = c->camera_count ? c->cameras : NULL;
    ro.camera_count = c->camera_count;
    ro.flush_frames = (uint32_t)c->flush_frames;
    ro.threads = (int)c->threads;
    ro.limits.max_width = c->max_w;
    ro.limits.max_height = c->max_h;
    if ((rc = pseq_recorder_open(&rec, w, &ro, report, c))) {
        cli_error("%s: cannot start the recorder: %s", c->out, pseq_strerror(rc));
        goto done;
    }
    /* The header, session and provenance are durable before the first frame. */
    if ((rc = pseq_writer_flush(w)))
        goto write_failed;
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal; /* no SA_RESTART: a blocked read returns to see the flag */
    /* In place of the tool's handlers (signals.h), which would remove the
     * .partial: from here on it holds frames. */
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    rc = pseq_recorder_run(rec, fd, &stop_requested, tick, c);
    if (c->status_shown) {
        fputc('\n', stderr);
        c->status_shown = 0;
    }
    if (rc == PSEQ_ERR_IO && pseq_writer_message(w)[0] == 0) {
        cli_error("%s: read: %s", c->stream_name, strerror(errno));
        goto done;
    }
    if (rc)
        goto write_failed;
    pseq_recorder_stats_t st;
    pseq_recorder_stats(rec, &st);
    if (st.frames == 0) {
        cli_error("%s: no frames received; nothing written to %s", c->stream_name, c->out);
        goto done;
    }
    if ((rc = pseq_writer_finish(w)))
        goto write_failed;
    printf("%s: %llu frames from %u camera%s (frames %lld..%lld, %llu complete sets), %llu gap records, "
           "%llu stream bytes%s\n",
           c->out, (unsigned long long)st.frames, st.cameras, st.cameras == 1 ? "" : "s", (long long)st.first_frame,
           (long long)st.last_frame, (unsigned long long)st.frame_sets, (unsigned long long)st.gaps,
           (unsigned long long)st.bytes_in, stop_requested ? " (stopped by a signal)" : "");
    status = st.errors ? CLI_FAILED : CLI_OK;
    goto done;
write_failed:
    cli_fail(c->out, rc, pseq_writer_message(w));
done:
    pseq_recorder_close(&rec);
    pseq_writer_close(&w);
    if (fd != STDIN_FILENO)
        close(fd);
    return status;
}

int cmd_capture_record(int argc, char **argv)
{
    struct record_cli c;
    memset(&c, 0, sizeof c);
    c.level = -3;
    c.compress = 1;
    c.flush_log = -1;
    int rc = parse_args(&c, argc, argv);
    if (rc == 0) {
        c.stream_name = c.from && strcmp(c.from, "-") != 0 ? c.from : "stdin";
        const char *inputs[] = { c.from, c.calibration };
        for (size_t k = 0; k < 2 && rc == 0; k++) {
            rc = cli_check_distinct(inputs[k], c.out);
            if (rc == 0 && c.flush_log_path)
                rc = cli_check_distinct(inputs[k], c.flush_log_path);
        }
        if (rc == 0 && c.flush_log_path)
            rc = cli_check_distinct(c.out, c.flush_log_path);
        if (rc == 0)
            rc = cli_check_partial(c.out, c.force, CLI_STALE_KEEP);
        if (rc == 0 && c.flush_log_path) {
            c.flush_log = open(c.flush_log_path, O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0666);
            if (c.flush_log < 0) {
                cli_error("%s: %s", c.flush_log_path, strerror(errno));
                rc = CLI_FAILED;
            }
        }
        if (rc == 0)
            rc = record(&c, argc, argv);
        if (c.flush_log >= 0)
            close(c.flush_log);
    } else if (rc < 0) {
        rc = CLI_OK; /* --help */
    }
    metadata_free(&c.session);
    return rc;
}
