/* record_pipeline.h — the recorder's frames compressed on every core while
 * the reading thread goes on parsing (README, "pseq capture record").
 *
 * A bounded ring of frames: the reading thread stages each frame (copies it
 * out of the decoder's buffer) into the next free slot; any free thread
 * compresses the oldest staged slot (pseq_encoded_compress); whichever thread
 * finishes the oldest slot appends it, and every finished slot after it, to
 * the writer, strictly in the order staged, one thread at a time. A flush
 * requested after a frame runs right after that frame is appended, before
 * the next one, so the flush policy of recorder.h holds record for record:
 * only its moment moves, by at most the ring's depth of frames.
 *
 * The reading thread never waits on a worker that is not running: when the
 * ring is full, or when it drains the ring, it compresses staged frames
 * itself; with no worker (pseq_recorder_event outside pseq_recorder_run, or
 * one thread) every frame is compressed and appended before
 * record_pipeline_frame returns. */
#ifndef PSEQ_RECORD_PIPELINE_H
#define PSEQ_RECORD_PIPELINE_H

#include <stddef.h>
#include <stdint.h>

#include "pseq.h"
#include "pseq_records.h"
#include "raw_stream.h"

typedef struct record_pipeline record_pipeline_t;

/* A ring of `depth` (>= 1) frames in front of `w` (borrowed). */
pseq_result_t record_pipeline_open(record_pipeline_t **p, pseq_writer_t *w, size_t depth);
/* Drains first; accepts NULL. */
void record_pipeline_close(record_pipeline_t **p);

/* Queue frame `f`. With `d`, f is the frame `d` has just returned: where
 * its planes lie as the record's (pseq_stage_raw_frame_in_place) the slot
 * takes d's buffer, trading it for its own (pseq_raw_decoder_swap), and
 * nothing is copied; else (or with d NULL) the planes are copied. Returns
 * the first failure of any earlier frame or flush (the writer's message
 * says why), else PSEQ_OK. */
pseq_result_t record_pipeline_frame(record_pipeline_t *p, const pseq_raw_frame_t *f, pseq_raw_decoder_t *d);

/* Flush the writer right after the last frame queued is appended (at once
 * if every frame is); returns without waiting. */
pseq_result_t record_pipeline_flush_after(record_pipeline_t *p);

/* Wait until every queued frame is appended and every flush asked for has
 * run, compressing queued frames on this thread meanwhile. Afterwards the
 * writer is the caller's until the next frame is queued. */
pseq_result_t record_pipeline_drain(record_pipeline_t *p);

/* A worker: compress and append frames until record_pipeline_stop. */
void record_pipeline_work(record_pipeline_t *p);
/* Workers return (after the frame each is compressing); start undoes it. */
void record_pipeline_stop(record_pipeline_t *p);
void record_pipeline_start(record_pipeline_t *p);

/* Flushes run so far, and frames appended before the last of them. */
void record_pipeline_progress(record_pipeline_t *p, uint64_t *flushes, uint64_t *frames_flushed);

/* A descriptor that becomes readable after each flush, so that a thread
 * waiting in poll() for input learns of it; record_pipeline_progress reads
 * it empty. -1 if none could be made (then poll's timeout is the bound). */
int record_pipeline_wake_fd(const record_pipeline_t *p);

#endif /* PSEQ_RECORD_PIPELINE_H */
