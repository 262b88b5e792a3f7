/* recorder.c — raw stream events into container records, with gap records
 * for every irregularity and the flush policy of recorder.h; frames go
 * through the ring of record_pipeline.h. */
#include "recorder.h"

#include <errno.h>
#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "pseq_records.h"
#include "libformat/util/parallel.h"
#include "record_pipeline.h"

#define DEFAULT_SPAN ((int64_t)1 << 24)

struct camera {
    uint32_t id, band;
    uint32_t width, height, bits, exposures; /* from its first frame */
    int known;        /* in the camera set */
    int recorded;     /* camera record written */
    int64_t accounted; /* highest frame number stored or reported; PSEQ_NO_FRAME before any */
    int64_t covered_from; /* lowest frame number stored or reported */
    int64_t base;     /* frame number of seen[0] */
    uint8_t *seen;    /* 1 for each frame number stored */
    size_t seen_len;
    uint64_t refused; /* frames of an unknown camera */
    int64_t run_first, run_count; /* the current run of refused frames, written as one gap */
};

struct pseq_recorder {
    pseq_writer_t *w;
    record_pipeline_t *pipe; /* every raw frame goes through it; other records wait for it to drain */
    pseq_raw_decoder_t *d;   /* pseq_recorder_run's: its frames are staged without a copy */
    int threads;             /* compressing threads in pseq_recorder_run, the reading one included */
    pseq_recorder_options_t opt;
    pseq_recorder_report_fn report;
    void *user;
    pseq_recorder_tick_fn tick;
    void *tick_user;
    struct camera cams[PSEQ_RECORDER_MAX_CAMERAS];
    size_t ncams;
    int discovering;     /* the camera set is still being learnt from the first frame number */
    uint32_t since_flush; /* raw frames */
    int dirty;           /* records appended since the last flush */
    int stopped;         /* the run was asked to stop: the frame being received when it was is cut by us */
    pseq_recorder_stats_t stats;
};

static void tell(pseq_recorder_t *r, int is_error, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

static void tell(pseq_recorder_t *r, int is_error, const char *fmt, ...)
{
    if (is_error)
        r->stats.errors++;
    else
        r->stats.warnings++;
    if (!r->report)
        return;
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    r->report(r->user, is_error, msg);
}

static const char *band_name(uint32_t band)
{
    static const char *const names[] = { "mono", "red", "green", "blue" };
    return band <= PSEQ_BAND_BLUE ? names[band] : "mono";
}

static struct camera *find_camera(pseq_recorder_t *r, uint32_t id)
{
    for (size_t i = 0; i < r->ncams; i++)
        if (r->cams[i].id == id)
            return &r->cams[i];
    return NULL;
}

static struct camera *add_camera(pseq_recorder_t *r, uint32_t id, int known)
{
    if (r->ncams == PSEQ_RECORDER_MAX_CAMERAS)
        return NULL;
    struct camera *c = &r->cams[r->ncams++];
    memset(c, 0, sizeof *c);
    c->id = id;
    c->known = known;
    c->accounted = c->covered_from = PSEQ_NO_FRAME;
    if (known)
        r->stats.cameras++;
    return c;
}

pseq_result_t pseq_recorder_open(pseq_recorder_t **out, pseq_writer_t *w, const pseq_recorder_options_t *options,
                                 pseq_recorder_report_fn report, void *user)
{
    if (!out)
        return PSEQ_ERR_INVALID_ARGUMENT;
    *out = NULL;
    pseq_recorder_options_t defaults = PSEQ_RECORDER_OPTIONS;
    if (!options)
        options = &defaults;
    if (!w || options->size != sizeof *options || options->camera_count > PSEQ_RECORDER_MAX_CAMERAS ||
        (options->camera_count && !options->cameras))
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_recorder_t *r = calloc(1, sizeof *r);
    if (!r)
        return PSEQ_ERR_OUT_OF_MEMORY;
    r->w = w;
    r->opt = *options;
    r->opt.cameras = NULL; /* copied into cams */
    if (r->opt.idle_flush_ms <= 0)
        r->opt.idle_flush_ms = 100;
    if (r->opt.max_frame_span <= 0)
        r->opt.max_frame_span = DEFAULT_SPAN;
    r->report = report;
    r->user = user;
    r->stats.first_frame = r->stats.last_frame = PSEQ_NO_FRAME;
    for (size_t i = 0; i < options->camera_count; i++) {
        if (find_camera(r, options->cameras[i])) {
            free(r);
            return PSEQ_ERR_INVALID_ARGUMENT;
        }
        add_camera(r, options->cameras[i], 1);
    }
    r->discovering = options->camera_count == 0;
    /* One frame more than threads: each can compress one while the reading thread stages the next. */
    r->threads = pseq_thread_count(r->opt.threads);
    if (record_pipeline_open(&r->pipe, w, (size_t)r->threads + 1)) {
        free(r);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    *out = r;
    return PSEQ_OK;
}

void pseq_recorder_close(pseq_recorder_t **pr)
{
    if (!pr || !*pr)
        return;
    record_pipeline_close(&(*pr)->pipe);
    for (size_t i = 0; i < (*pr)->ncams; i++)
        free((*pr)->cams[i].seen);
    free(*pr);
    *pr = NULL;
}

void pseq_recorder_stats(const pseq_recorder_t *r, pseq_recorder_stats_t *s)
{
    if (r && s)
        *s = r->stats;
}

static uint32_t flush_frames(const pseq_recorder_t *r)
{
    if (r->opt.flush_frames)
        return r->opt.flush_frames;
    return r->stats.cameras ? 2 * r->stats.cameras : 2;
}

/* Take the flushes the ring has run into the stats; tick if there were any. */
static void note_flushes(pseq_recorder_t *r)
{
    uint64_t flushes, frames_flushed;
    record_pipeline_progress(r->pipe, &flushes, &frames_flushed);
    if (flushes == r->stats.flushes)
        return;
    r->stats.flushes = flushes;
    r->stats.frames_flushed = frames_flushed;
    if (r->tick)
        r->tick(r->tick_user, &r->stats);
}

/* The policy's flush: right after the last record so far is appended
 * (record_pipeline.h), without waiting for it. */
static pseq_result_t flush_after(pseq_recorder_t *r)
{
    if (!r->dirty)
        return PSEQ_OK;
    pseq_result_t rc = record_pipeline_flush_after(r->pipe);
    if (rc)
        return rc;
    r->dirty = 0;
    r->since_flush = 0;
    note_flushes(r);
    return PSEQ_OK;
}

pseq_result_t pseq_recorder_flush(pseq_recorder_t *r)
{
    if (!r)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc = flush_after(r);
    if (!rc)
        rc = record_pipeline_drain(r->pipe);
    note_flushes(r);
    return rc;
}

/* A record other than a frame goes after the frames before it: the ring
 * drains first, and the writer is ours until the next frame. */
static pseq_result_t writer_ready(pseq_recorder_t *r)
{
    return record_pipeline_drain(r->pipe);
}

static pseq_result_t write_gap(pseq_recorder_t *r, uint32_t camera, uint32_t reason, int64_t first, int64_t count,
                               int64_t time_us)
{
    pseq_gap_t g = { camera, reason, first, count, time_us };
    pseq_result_t rc = writer_ready(r);
    if (!rc)
        rc = pseq_write_gap(r->w, &g);
    if (rc)
        return rc;
    r->dirty = 1;
    r->stats.gaps++;
    return PSEQ_OK;
}

/* ---- which frame numbers a camera has stored ---- */

static int is_seen(const struct camera *c, int64_t f)
{
    return c->seen && f >= c->base && (uint64_t)(f - c->base) < c->seen_len && c->seen[f - c->base];
}

/* Frame f fits the camera's span (bounded memory), given the others it has. */
static int within_span(const pseq_recorder_t *r, const struct camera *c, int64_t f)
{
    if (!c->seen)
        return 1;
    int64_t lo = f < c->base ? f : c->base;
    int64_t hi = f >= c->base + (int64_t)c->seen_len ? f : c->base + (int64_t)c->seen_len - 1;
    return hi - lo < r->opt.max_frame_span;
}

static pseq_result_t mark_seen(struct camera *c, int64_t f)
{
    if (!c->seen) {
        c->seen_len = 1024;
        c->seen = calloc(c->seen_len, 1);
        if (!c->seen)
            return PSEQ_ERR_OUT_OF_MEMORY;
        c->base = f;
    }
    if (f < c->base) { /* grow at the front */
        size_t extra = (size_t)(c->base - f) + c->seen_len / 2;
        uint8_t *s = calloc(c->seen_len + extra, 1);
        if (!s)
            return PSEQ_ERR_OUT_OF_MEMORY;
        memcpy(s + extra, c->seen, c->seen_len);
        free(c->seen);
        c->seen = s;
        c->seen_len += extra;
        c->base -= (int64_t)extra;
    } else if ((uint64_t)(f - c->base) >= c->seen_len) {
        size_t len = c->seen_len * 2;
        while ((uint64_t)(f - c->base) >= len)
            len *= 2;
        uint8_t *s = realloc(c->seen, len);
        if (!s)
            return PSEQ_ERR_OUT_OF_MEMORY;
        memset(s + c->seen_len, 0, len - c->seen_len);
        c->seen = s;
        c->seen_len = len;
    }
    c->seen[f - c->base] = 1;
    return PSEQ_OK;
}

/* Every camera of the set has stored frame f. */
static int set_complete(const pseq_recorder_t *r, int64_t f)
{
    for (size_t i = 0; i < r->ncams; i++)
        if (r->cams[i].known && !is_seen(&r->cams[i], f))
            return 0;
    return r->stats.cameras > 0;
}

/* ---- refusals and irregular frame numbers ---- */

static pseq_result_t end_refused_run(pseq_recorder_t *r, struct camera *c, int64_t time_us)
{
    if (c->run_count == 0)
        return PSEQ_OK;
    pseq_result_t rc = write_gap(r, c->id, PSEQ_GAP_DROPPED, c->run_first, c->run_count, time_us);
    c->run_count = 0;
    return rc;
}

/* A frame of a camera outside the set: told once per camera, recorded as runs of gaps. */
static pseq_result_t refuse_unknown(pseq_recorder_t *r, const pseq_raw_frame_t *f)
{
    struct camera *c = find_camera(r, f->camera);
    if (!c)
        c = add_camera(r, f->camera, 0);
    if (!c) {
        tell(r, 1, "frame %lld camera %u: unknown camera id (and too many cameras to track)", (long long)f->frame,
             f->camera);
        return PSEQ_OK;
    }
    if (c->refused++ == 0) {
        char list[256] = "";
        size_t used = 0;
        for (size_t i = 0; i < r->ncams && used < sizeof list - 16; i++)
            if (r->cams[i].known)
                used += (size_t)snprintf(list + used, sizeof list - used, "%s%u", used ? " " : "", r->cams[i].id);
        tell(r, 1, "frame %lld camera %u: unknown camera id (the stream's cameras: %s; name them with --cameras); "
             "its frames are not stored",
             (long long)f->frame, f->camera, used ? list : "none");
    }
    if (c->run_count && f->frame == c->run_first + c->run_count) {
        c->run_count++;
        return PSEQ_OK;
    }
    pseq_result_t rc = end_refused_run(r, c, f->time_us);
    c->run_first = f->frame;
    c->run_count = 1;
    return rc;
}

static pseq_result_t note_dropped(pseq_recorder_t *r, struct camera *c, int64_t first, int64_t last, int64_t time_us,
                                  const char *when)
{
    if (last < first)
        return PSEQ_OK;
    if (last == first)
        tell(r, 0, "camera %u: frame %lld dropped%s", c->id, (long long)first, when);
    else
        tell(r, 0, "camera %u: frames %lld..%lld dropped (%lld frames)%s", c->id, (long long)first, (long long)last,
             (long long)(last - first + 1), when);
    return write_gap(r, c->id, PSEQ_GAP_DROPPED, first, last - first + 1, time_us);
}

static pseq_result_t write_camera(pseq_recorder_t *r, struct camera *c, const pseq_raw_frame_t *f, uint32_t band)
{
    c->band = band;
    c->width = f->width;
    c->height = f->height;
    c->bits = f->exponent_bits;
    c->exposures = f->exposure_count;
    pseq_camera_t rec;
    memset(&rec, 0, sizeof rec);
    rec.id = c->id;
    rec.band = band;
    rec.width = f->width;
    rec.height = f->height;
    rec.bit_depth = 8;
    rec.exposure_count = f->exposure_count;
    if (band == PSEQ_BAND_MONO)
        snprintf(rec.name, sizeof rec.name, "camera %u", c->id);
    else
        snprintf(rec.name, sizeof rec.name, "%s", band_name(band));
    pseq_result_t rc = writer_ready(r);
    if (!rc)
        rc = pseq_write_camera(r->w, &rec);
    if (rc)
        return rc;
    c->recorded = 1;
    r->dirty = 1;
    return PSEQ_OK;
}

/* Cameras that send one of the stream's first two frame numbers form the set
 * (so a camera that dropped the very first frame still belongs); once a later
 * frame number arrives the set is fixed. */
#define DISCOVERY_FRAMES 2

static pseq_result_t close_discovery(pseq_recorder_t *r)
{
    r->discovering = 0;
    int complete = 0;
    for (int64_t k = 0; k < DISCOVERY_FRAMES && r->stats.first_frame != PSEQ_NO_FRAME; k++)
        if (set_complete(r, r->stats.first_frame + k)) {
            r->stats.frame_sets++;
            complete = 1;
        }
    return complete ? flush_after(r) : PSEQ_OK;
}

/* Frame f of a known camera will not be stored but is accounted for by a gap
 * record of its own: note what was dropped before it, and move past it. */
static pseq_result_t account_lost(pseq_recorder_t *r, struct camera *c, int64_t f, int64_t time_us)
{
    if (!c || !c->known || (c->accounted != PSEQ_NO_FRAME && f <= c->accounted) || !within_span(r, c, f))
        return PSEQ_OK;
    pseq_result_t rc;
    if (c->accounted != PSEQ_NO_FRAME && (rc = note_dropped(r, c, c->accounted + 1, f - 1, time_us, "")))
        return rc;
    c->accounted = f;
    if (c->covered_from == PSEQ_NO_FRAME || f < c->covered_from)
        c->covered_from = f;
    return PSEQ_OK;
}

/* A frame whose header arrived but whose data cannot be stored. */
static pseq_result_t take_lost(pseq_recorder_t *r, const pseq_raw_event_t *ev, uint32_t reason, const char *what)
{
    const pseq_raw_frame_t *f = &ev->frame;
    /* A frame cut short by a stop request is a gap like any other, but no
     * fault of the stream: a warning. */
    int is_error = !(r->stopped && ev->type == PSEQ_RAW_TRUNCATED);
    tell(r, is_error, "frame %lld camera %u (stream offset %llu): %s", (long long)f->frame, f->camera,
         (unsigned long long)ev->offset, what);
    pseq_result_t rc = account_lost(r, find_camera(r, f->camera), f->frame, f->time_us);
    return rc ? rc : write_gap(r, f->camera, reason, f->frame, 1, f->time_us);
}

static pseq_result_t take_frame(pseq_recorder_t *r, const pseq_raw_frame_t *f, uint32_t band)
{
    pseq_result_t rc;
    if (r->discovering && r->stats.first_frame != PSEQ_NO_FRAME &&
        f->frame >= r->stats.first_frame + DISCOVERY_FRAMES && (rc = close_discovery(r)))
        return rc;
    struct camera *c = find_camera(r, f->camera);
    if ((!c || !c->known) && r->discovering) {
        c = c ? c : add_camera(r, f->camera, 1);
        if (!c)
            return refuse_unknown(r, f);
        c->known = 1;
    }
    if (!c || !c->known)
        return refuse_unknown(r, f);

    if (!c->recorded) {
        if ((rc = write_camera(r, c, f, band)))
            return rc;
        /* A camera that starts after the session's first frame missed the ones before. */
        if (r->stats.first_frame != PSEQ_NO_FRAME && f->frame > r->stats.first_frame &&
            f->frame - r->stats.first_frame < r->opt.max_frame_span &&
            (rc = note_dropped(r, c, r->stats.first_frame, f->frame - 1, f->time_us, " before its first frame")))
            return rc;
        if (r->stats.first_frame != PSEQ_NO_FRAME && r->stats.first_frame < f->frame)
            c->covered_from = r->stats.first_frame;
    } else if (f->width != c->width || f->height != c->height || f->exponent_bits != c->bits ||
               f->exposure_count != c->exposures) {
        tell(r, 1,
             "frame %lld camera %u: wrong size: %ux%u, %u exposures in %u-bit exponents, but the camera's record "
             "says %ux%u, %u in %u bits; frame not stored",
             (long long)f->frame, c->id, f->width, f->height, f->exposure_count, f->exponent_bits, c->width, c->height,
             c->exposures, c->bits);
        if ((rc = account_lost(r, c, f->frame, f->time_us)))
            return rc;
        return write_gap(r, c->id, PSEQ_GAP_DROPPED, f->frame, 1, f->time_us);
    }
    if (!within_span(r, c, f->frame)) {
        tell(r, 1, "frame %lld camera %u: frame number jumps from %lld (more than %lld frames); frame not stored",
             (long long)f->frame, c->id, (long long)c->accounted, (long long)r->opt.max_frame_span);
        return write_gap(r, c->id, PSEQ_GAP_DROPPED, f->frame, 1, f->time_us);
    }
    if (c->accounted != PSEQ_NO_FRAME) {
        if (f->frame > c->accounted + 1) {
            if ((rc = note_dropped(r, c, c->accounted + 1, f->frame - 1, f->time_us, "")))
                return rc;
        } else if (is_seen(c, f->frame)) {
            tell(r, 0, "frame %lld camera %u: duplicate; the copy is not stored", (long long)f->frame, c->id);
            return write_gap(r, c->id, PSEQ_GAP_DUPLICATE, f->frame, 1, f->time_us);
        } else if (f->frame <= c->accounted) {
            tell(r, 0, "frame %lld camera %u: out of order (after frame %lld); stored", (long long)f->frame, c->id,
                 (long long)c->accounted);
            if ((rc = write_gap(r, c->id, PSEQ_GAP_OUT_OF_ORDER, f->frame, 1, f->time_us)))
                return rc;
        }
    }
    if ((rc = record_pipeline_frame(r->pipe, f, r->d)))
        return rc;
    if ((rc = mark_seen(c, f->frame)))
        return rc;
    if (c->accounted == PSEQ_NO_FRAME || f->frame > c->accounted)
        c->accounted = f->frame;
    if (c->covered_from == PSEQ_NO_FRAME || f->frame < c->covered_from)
        c->covered_from = f->frame;
    r->dirty = 1;
    r->since_flush++;
    r->stats.frames++;
    if (r->stats.first_frame == PSEQ_NO_FRAME || f->frame < r->stats.first_frame)
        r->stats.first_frame = f->frame;
    if (r->stats.last_frame == PSEQ_NO_FRAME || f->frame > r->stats.last_frame)
        r->stats.last_frame = f->frame;
    if (!r->discovering && set_complete(r, f->frame)) {
        r->stats.frame_sets++;
        return flush_after(r);
    }
    if (r->since_flush >= flush_frames(r))
        return flush_after(r);
    return PSEQ_OK;
}

pseq_result_t pseq_recorder_event(pseq_recorder_t *r, const pseq_raw_event_t *ev)
{
    if (!r || !ev)
        return PSEQ_ERR_INVALID_ARGUMENT;
    char what[160];
    switch (ev->type) {
    case PSEQ_RAW_FRAME:
        return take_frame(r, &ev->frame, ev->band);
    case PSEQ_RAW_SKIPPED:
        tell(r, 1, "stream offset %llu: %llu bytes skipped (not a frame: garbage or lost sync)",
             (unsigned long long)ev->offset, (unsigned long long)ev->skipped);
        return PSEQ_OK;
    case PSEQ_RAW_BAD_FRAME:
        return take_lost(r, ev, PSEQ_GAP_TRUNCATED, ev->reason ? ev->reason : "damaged");
    case PSEQ_RAW_TRUNCATED:
        snprintf(what, sizeof what, "truncated: the %s after %llu of its %llu data bytes",
                 r->stopped ? "recording was stopped" : "stream ends", (unsigned long long)ev->received,
                 (unsigned long long)ev->payload_bytes);
        return take_lost(r, ev, PSEQ_GAP_TRUNCATED, what);
    }
    return PSEQ_OK;
}

pseq_result_t pseq_recorder_finish(pseq_recorder_t *r)
{
    if (!r)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_result_t rc;
    if (r->discovering && (rc = close_discovery(r)))
        return rc;
    int64_t first = r->stats.first_frame, last = r->stats.last_frame;
    for (size_t i = 0; i < r->ncams; i++) {
        struct camera *c = &r->cams[i];
        if (!c->known) {
            if ((rc = end_refused_run(r, c, 0)))
                return rc;
            if (c->refused > 1)
                tell(r, 1, "camera %u: %llu frames not stored (unknown camera id)", c->id,
                     (unsigned long long)c->refused);
            continue;
        }
        if (last == PSEQ_NO_FRAME)
            continue;
        if (c->accounted == PSEQ_NO_FRAME) {
            tell(r, 1, "camera %u sent no frames", c->id);
            if ((rc = write_gap(r, c->id, PSEQ_GAP_DROPPED, first, last - first + 1, 0)))
                return rc;
            continue;
        }
        if (c->covered_from > first &&
            (rc = note_dropped(r, c, first, c->covered_from - 1, 0, " before its first frame")))
            return rc;
        if (c->accounted < last && (rc = note_dropped(r, c, c->accounted + 1, last, 0, " at the end of the stream")))
            return rc;
    }
    if (r->stats.frames == 0)
        tell(r, 1, "no frames received");
    return pseq_recorder_flush(r);
}

/* What pseq_recorder_run's threads share. */
struct run {
    pseq_recorder_t *r;
    pseq_raw_decoder_t *d;
    int fd;
    volatile sig_atomic_t *stop;
    pseq_result_t rc;
    int saved_errno;
};

/* The reading thread: input to events to records, until the end or a stop. */
static pseq_result_t read_loop(struct run *u)
{
    pseq_recorder_t *r = u->r;
    pseq_raw_decoder_t *d = u->d;
    pseq_result_t rc = PSEQ_OK;
    int ended = 0;
    for (;;) {
        if (!ended && u->stop && *u->stop) {
            /* Stopped: what is already buffered is still decoded and stored. */
            pseq_raw_decoder_end(d);
            ended = 1;
            r->stopped = 1;
        }
        pseq_raw_event_t ev;
        int t = pseq_raw_decoder_next(d, &ev);
        if (t == PSEQ_RAW_END)
            break;
        if (t != PSEQ_RAW_NEED_MORE) {
            if ((rc = pseq_recorder_event(r, &ev)))
                break;
            continue;
        }
        uint8_t *space;
        size_t room;
        if ((rc = pseq_raw_decoder_space(d, &space, &room)))
            break;
        /* The ring's flushes wake the poll, so ticks follow them while input is slow. */
        struct pollfd p[2] = { { u->fd, POLLIN, 0 }, { record_pipeline_wake_fd(r->pipe), POLLIN, 0 } };
        int ready = poll(p, p[1].fd >= 0 ? 2 : 1, r->opt.idle_flush_ms);
        if (ready > 0 && (p[1].revents & POLLIN)) {
            note_flushes(r);
            if (!(p[0].revents & (POLLIN | POLLHUP | POLLERR)))
                continue;
        }
        if (ready == 0) { /* the input paused: make what we have durable */
            if ((rc = pseq_recorder_flush(r)))
                break;
            if (r->tick)
                r->tick(r->tick_user, &r->stats);
            continue;
        }
        if (ready < 0 && errno != EINTR) {
            rc = PSEQ_ERR_IO;
            break;
        }
        ssize_t n = ready < 0 ? -1 : read(u->fd, space, room);
        if (n < 0) {
            if (errno == EINTR || errno == EAGAIN)
                continue;
            rc = PSEQ_ERR_IO;
            break;
        }
        if (n == 0) {
            pseq_raw_decoder_end(d);
            ended = 1;
            continue;
        }
        pseq_raw_decoder_commit(d, (size_t)n);
        r->stats.bytes_in += (uint64_t)n;
    }
    return rc;
}

/* Piece 0 is the reading thread (the caller's); the others compress. */
static void run_role(void *user, size_t begin, size_t end, int thread)
{
    struct run *u = user;
    (void)end;
    (void)thread;
    if (begin != 0) {
        /* Signals go to the reading thread, whose poll() they must interrupt
         * (a stop request); restored, as this may be the caller's thread. */
        sigset_t all, old;
        sigfillset(&all);
        pthread_sigmask(SIG_BLOCK, &all, &old);
        record_pipeline_work(u->r->pipe);
        pthread_sigmask(SIG_SETMASK, &old, NULL);
        return;
    }
    u->rc = read_loop(u);
    u->saved_errno = errno;
    /* The frames still in the ring are compressed by every thread before they go. */
    pseq_result_t rc = record_pipeline_drain(u->r->pipe);
    if (!u->rc)
        u->rc = rc;
    record_pipeline_stop(u->r->pipe);
}

pseq_result_t pseq_recorder_run(pseq_recorder_t *r, int fd, volatile sig_atomic_t *stop, pseq_recorder_tick_fn tick,
                                void *tick_user)
{
    if (!r || fd < 0)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_raw_decoder_t *d;
    pseq_result_t rc = pseq_raw_decoder_open(&d, &r->opt.limits);
    if (rc)
        return rc;
    r->tick = tick;
    r->tick_user = tick_user;
#ifdef F_SETPIPE_SZ
    /* A larger pipe absorbs the camera host's bursts and halves the reads; not a pipe: no-op. */
    (void)fcntl(fd, F_SETPIPE_SZ, 1 << 20);
#endif
    struct run u = { r, d, fd, stop, PSEQ_OK, 0 };
    r->d = d;
    /* A worker that cannot start runs after the reading thread has stopped
     * them, and returns at once: the reading thread never waits on one. */
    record_pipeline_start(r->pipe);
    pseq_parallel_for(r->threads, (size_t)r->threads, run_role, &u);
    rc = u.rc;
    r->d = NULL;
    pseq_raw_decoder_close(&d);
    note_flushes(r);
    if (!rc)
        rc = pseq_recorder_finish(r);
    r->tick = NULL;
    errno = u.saved_errno;
    return rc;
}
