/* recorder.h — the streaming recorder behind `pseq capture record`: raw
 * stream events (raw_stream.h) in, container records out, while the capture
 * runs.
 *
 * What it writes: a camera record for each camera when its first frame
 * arrives (from the stream headers), every intact frame as a raw-frame record
 * in arrival order, and a gap record (pseq_write_gap) for every frame number
 * that was dropped, repeated, late, cut short or refused, so that nothing is
 * hidden. The caller writes session and provenance records and finishes the
 * container.
 *
 * Flush policy (README, "pseq capture record"): the writer is flushed (its
 * records handed to the kernel, and fsync'd under PSEQ_SYNC_EVERY_FLUSH)
 *   - after the frame that completes a frame set (one frame number from every
 *     camera),
 *   - after `flush_frames` raw frames at the latest (default: 2 per camera),
 *     so durability does not wait on a camera that dropped a frame,
 *   - when the input pauses for `idle_flush_ms`, and at the end.
 * After a flush returns, a killed recorder leaves a .partial file from which
 * `pseq recover` restores every record appended so far.
 *
 * Frames are compressed on a ring of frames (record_pipeline.h) by every
 * thread while pseq_recorder_run's thread reads and parses; they are
 * appended in arrival order, and each flush of the policy runs right after
 * the record it follows is appended, before any later one. A gap or camera
 * record waits for the frames before it. stats.flushes and frames_flushed
 * count the flushes that have run (so a tick reports only what is durable). */
#ifndef PSEQ_RECORDER_H
#define PSEQ_RECORDER_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>

#include "pseq.h"
#include "raw_stream.h"

#ifdef __cplusplus
extern "C" {
#endif

#define PSEQ_RECORDER_MAX_CAMERAS 64

typedef struct pseq_recorder_options {
    size_t size;             /* sizeof(pseq_recorder_options_t) */
    const uint32_t *cameras; /* the ids to expect, or NULL: the cameras that send one of the stream's first two frame numbers */
    size_t camera_count;
    uint32_t flush_frames;   /* flush after this many raw frames at the latest; 0: 2 per camera */
    int idle_flush_ms;       /* pseq_recorder_run: flush after this long without input; 0: 100 */
    int64_t max_frame_span;  /* most frame numbers one camera may span; 0: 2^24 (memory: 1 byte each) */
    pseq_raw_decoder_limits_t limits; /* largest frame accepted (pseq_recorder_run) */
    int threads;             /* pseq_recorder_run: threads compressing frames, the reading one included
                                (record_pipeline.h); 1: the reading thread alone; 0: one per core */
} pseq_recorder_options_t;
#define PSEQ_RECORDER_OPTIONS { sizeof(pseq_recorder_options_t), NULL, 0, 0, 0, 0, { 0, 0 }, 0 }

/* Problems are told one line at a time, without the stream's name:
 * "frame 17 camera 2: unknown camera id (...)". Errors are data the recorder
 * had to refuse or that arrived damaged; warnings are gaps in an otherwise
 * intact stream. */
typedef void (*pseq_recorder_report_fn)(void *user, int is_error, const char *message);

typedef struct pseq_recorder_stats {
    uint64_t frames;         /* raw frames stored */
    uint64_t frame_sets;     /* frame numbers stored for every camera */
    uint64_t gaps;           /* gap records written */
    uint64_t errors, warnings;
    uint64_t flushes;
    uint64_t frames_flushed; /* raw frames stored before the last flush: recoverable after a kill */
    uint64_t bytes_in;       /* stream bytes read (pseq_recorder_run) */
    uint32_t cameras;        /* cameras in the set */
    int64_t first_frame, last_frame; /* over all cameras; PSEQ_NO_FRAME before the first frame */
} pseq_recorder_stats_t;

typedef struct pseq_recorder pseq_recorder_t;

/* Start recording into `w` (borrowed; must outlive the recorder). `options`
 * and `report` may be NULL. PSEQ_ERR_INVALID_ARGUMENT for a bad camera list;
 * PSEQ_ERR_OUT_OF_MEMORY. */
pseq_result_t pseq_recorder_open(pseq_recorder_t **rec, pseq_writer_t *w, const pseq_recorder_options_t *options,
                                 pseq_recorder_report_fn report, void *user);
void pseq_recorder_close(pseq_recorder_t **rec);

/* Take one decoder event (FRAME, SKIPPED, BAD_FRAME, TRUNCATED; others are
 * ignored). Returns PSEQ_OK unless writing the container failed (then the
 * writer's message says why and recording cannot go on). */
pseq_result_t pseq_recorder_event(pseq_recorder_t *rec, const pseq_raw_event_t *ev);

/* Flush now if anything was appended since the last flush. */
pseq_result_t pseq_recorder_flush(pseq_recorder_t *rec);

/* The stream has ended: record the frames cameras did not send before the
 * end (gaps up to the last frame number seen), report cameras that never
 * sent, and flush. Does not finish the writer. */
pseq_result_t pseq_recorder_finish(pseq_recorder_t *rec);

void pseq_recorder_stats(const pseq_recorder_t *rec, pseq_recorder_stats_t *stats);

/* Called after every flush (and so at least every idle_flush_ms while input
 * pauses), e.g. to log durability or redraw a status line. */
typedef void (*pseq_recorder_tick_fn)(void *user, const pseq_recorder_stats_t *stats);

/* Read the stream from `fd` to its end, or until *stop becomes non-zero
 * (a signal handler's flag; may be NULL), decoding and recording it; then
 * pseq_recorder_finish. Returns PSEQ_OK, PSEQ_ERR_IO (reading; errno kept),
 * or a writer failure. */
pseq_result_t pseq_recorder_run(pseq_recorder_t *rec, int fd, volatile sig_atomic_t *stop,
                                pseq_recorder_tick_fn tick, void *tick_user);

#ifdef __cplusplus
}
#endif
#endif /* PSEQ_RECORDER_H */
