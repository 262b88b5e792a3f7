/* record_pipeline.c — a ring of frames compressed by whichever thread is
 * free and appended in the order queued (record_pipeline.h). One mutex
 * guards the ring; compressing and appending run outside it, appending by
 * one thread at a time (`appending`). */
#include "record_pipeline.h"

#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdlib.h>
#include <unistd.h>

enum { FREE, QUEUED, BUSY, DONE };

struct slot {
    pseq_encoded_t *e;
    uint8_t *buf;    /* a decoder's buffer holding the frame staged in place, or NULL */
    size_t cap;
    int state;
    int flush_after; /* flush the writer right after appending this frame */
};

struct record_pipeline {
    pseq_writer_t *w;
    pthread_mutex_t mu;
    pthread_cond_t work;     /* a frame was queued, or stop */
    pthread_cond_t progress; /* a slot finished, was appended, or appending ended */
    struct slot *ring;
    size_t depth;
    uint64_t head, tail;     /* slots [head, tail) are in use, in queue order (index mod depth) */
    int appending;           /* a thread is writing to the writer */
    int stop;
    int workers;             /* workers inside record_pipeline_work */
    pseq_result_t rc;        /* the first failure: every later call returns it */
    uint64_t appended, flushes, frames_flushed;
    int wake[2];
};

static struct slot *at(record_pipeline_t *p, uint64_t i)
{
    return &p->ring[i % p->depth];
}

pseq_result_t record_pipeline_open(record_pipeline_t **out, pseq_writer_t *w, size_t depth)
{
    if (!out || !w || depth == 0)
        return PSEQ_ERR_INVALID_ARGUMENT;
    *out = NULL;
    record_pipeline_t *p = calloc(1, sizeof *p);
    if (!p || !(p->ring = calloc(depth, sizeof *p->ring))) {
        free(p);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    p->w = w;
    p->depth = depth;
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->work, NULL);
    pthread_cond_init(&p->progress, NULL);
    p->wake[0] = p->wake[1] = -1;
    if (pipe(p->wake) == 0) {
        for (int i = 0; i < 2; i++) {
            fcntl(p->wake[i], F_SETFL, fcntl(p->wake[i], F_GETFL) | O_NONBLOCK);
            fcntl(p->wake[i], F_SETFD, FD_CLOEXEC);
        }
    } else {
        p->wake[0] = p->wake[1] = -1;
    }
    for (size_t i = 0; i < depth; i++)
        if (pseq_encoded_open(&p->ring[i].e, w)) {
            record_pipeline_close(&p);
            return PSEQ_ERR_OUT_OF_MEMORY;
        }
    *out = p;
    return PSEQ_OK;
}

/* Caller holds mu and the appending role; the writer is free. */
static void flush_locked(record_pipeline_t *p)
{
    pthread_mutex_unlock(&p->mu);
    pseq_result_t rc = pseq_writer_flush(p->w);
    pthread_mutex_lock(&p->mu);
    if (rc && !p->rc)
        p->rc = rc;
    if (!rc) {
        p->flushes++;
        p->frames_flushed = p->appended;
        if (p->wake[1] >= 0) {
            char b = 1;
            (void)!write(p->wake[1], &b, 1); /* full: a wake-up is pending anyway */
        }
    }
}

/* Append the finished frames at the head of the ring, in order, with the
 * flushes asked for after them. Caller holds mu; nobody is appending. */
static void append_ready(record_pipeline_t *p)
{
    p->appending = 1;
    while (p->head < p->tail && at(p, p->head)->state == DONE) {
        struct slot *s = at(p, p->head);
        if (!p->rc) {
            pthread_mutex_unlock(&p->mu);
            /* A frame that failed to stage or compress fails here, in order, with its message. */
            pseq_result_t rc = pseq_writer_append_encoded(p->w, s->e);
            pthread_mutex_lock(&p->mu);
            if (rc && !p->rc)
                p->rc = rc;
            if (!rc)
                p->appended++;
            /* Read under the lock: a flush may be asked for while the frame was appended. */
            if (!p->rc && s->flush_after)
                flush_locked(p);
        }
        s->state = FREE;
        s->flush_after = 0;
        p->head++;
        pthread_cond_broadcast(&p->progress);
    }
    p->appending = 0;
    pthread_cond_broadcast(&p->progress);
}

/* Do one piece of work for the ring: compress its oldest queued frame, or
 * append what is finished. Caller holds mu. Returns 0 if there was none. */
static int help(record_pipeline_t *p)
{
    for (uint64_t i = p->head; i < p->tail; i++) {
        struct slot *s = at(p, i);
        if (s->state != QUEUED)
            continue;
        s->state = BUSY;
        pthread_mutex_unlock(&p->mu);
        pseq_encoded_compress(s->e); /* a failure stays in s->e: appending reports it */
        pthread_mutex_lock(&p->mu);
        s->state = DONE;
        if (!p->appending)
            append_ready(p);
        pthread_cond_broadcast(&p->progress);
        return 1;
    }
    if (!p->appending && p->head < p->tail && at(p, p->head)->state == DONE) {
        append_ready(p);
        return 1;
    }
    return 0;
}

/* Stage f in slot s without a copy: the frame's stream header is the 64
 * bytes before its mantissa, in d's buffer, which the slot then takes. */
static int stage_in_place(struct slot *s, const pseq_raw_frame_t *f, pseq_raw_decoder_t *d)
{
    uint8_t *fixed = (uint8_t *)f->mantissa - PSEQ_RAW_HEADER_SIZE; /* the decoder's own, writable memory */
    if (pseq_stage_raw_frame_in_place(s->e, f, fixed) != PSEQ_OK)
        return 0;
    uint8_t *taken;
    size_t cap;
    if (pseq_raw_decoder_swap(d, s->buf, s->cap, &taken, &cap) != PSEQ_OK) {
        s->buf = NULL; /* freed by the decoder; the planes are where they were: copy them */
        s->cap = 0;
        return 0;
    }
    s->buf = taken;
    s->cap = cap;
    return 1;
}

pseq_result_t record_pipeline_frame(record_pipeline_t *p, const pseq_raw_frame_t *f, pseq_raw_decoder_t *d)
{
    if (!p || !f)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pthread_mutex_lock(&p->mu);
    while (!p->rc && p->tail - p->head == p->depth)
        if (!help(p))
            pthread_cond_wait(&p->progress, &p->mu);
    pseq_result_t rc = p->rc;
    if (rc) {
        pthread_mutex_unlock(&p->mu);
        return rc;
    }
    struct slot *s = at(p, p->tail);
    pthread_mutex_unlock(&p->mu);
    /* The slot is not in the ring yet: staging needs no lock. */
    int staged = d && stage_in_place(s, f, d);
    if (!staged)
        staged = pseq_stage_raw_frame(s->e, f) == PSEQ_OK;
    pthread_mutex_lock(&p->mu);
    s->state = staged ? QUEUED : DONE; /* not staged: appending reports why, in order */
    s->flush_after = 0;
    p->tail++;
    if (p->workers && staged)
        pthread_cond_signal(&p->work);
    else /* no one else will: compress and append it now */
        while (!p->rc && p->head < p->tail)
            if (!help(p))
                pthread_cond_wait(&p->progress, &p->mu);
    rc = p->rc;
    pthread_mutex_unlock(&p->mu);
    return rc;
}

pseq_result_t record_pipeline_flush_after(record_pipeline_t *p)
{
    if (!p)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pthread_mutex_lock(&p->mu);
    if (!p->rc) {
        if (p->head < p->tail) {
            at(p, p->tail - 1)->flush_after = 1;
        } else {
            while (p->appending)
                pthread_cond_wait(&p->progress, &p->mu);
            p->appending = 1;
            flush_locked(p);
            p->appending = 0;
            pthread_cond_broadcast(&p->progress);
        }
    }
    pseq_result_t rc = p->rc;
    pthread_mutex_unlock(&p->mu);
    return rc;
}

pseq_result_t record_pipeline_drain(record_pipeline_t *p)
{
    if (!p)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pthread_mutex_lock(&p->mu);
    while (p->head < p->tail || p->appending)
        if (!help(p))
            pthread_cond_wait(&p->progress, &p->mu);
    pseq_result_t rc = p->rc;
    pthread_mutex_unlock(&p->mu);
    return rc;
}

void record_pipeline_work(record_pipeline_t *p)
{
    pthread_mutex_lock(&p->mu);
    p->workers++;
    while (!p->stop)
        if (!help(p))
            pthread_cond_wait(&p->work, &p->mu);
    p->workers--;
    pthread_mutex_unlock(&p->mu);
}

void record_pipeline_stop(record_pipeline_t *p)
{
    pthread_mutex_lock(&p->mu);
    p->stop = 1;
    pthread_cond_broadcast(&p->work);
    pthread_mutex_unlock(&p->mu);
}

void record_pipeline_start(record_pipeline_t *p)
{
    pthread_mutex_lock(&p->mu);
    p->stop = 0;
    pthread_mutex_unlock(&p->mu);
}

void record_pipeline_progress(record_pipeline_t *p, uint64_t *flushes, uint64_t *frames_flushed)
{
    if (p->wake[0] >= 0) {
        char b[64];
        while (read(p->wake[0], b, sizeof b) > 0) {
        }
    }
    pthread_mutex_lock(&p->mu);
    *flushes = p->flushes;
    *frames_flushed = p->frames_flushed;
    pthread_mutex_unlock(&p->mu);
}

int record_pipeline_wake_fd(const record_pipeline_t *p)
{
    return p ? p->wake[0] : -1;
}

void record_pipeline_close(record_pipeline_t **pp)
{
    if (!pp || !*pp)
        return;
    record_pipeline_t *p = *pp;
    if (p->ring) {
        record_pipeline_drain(p);
        for (size_t i = 0; i < p->depth; i++) {
            pseq_encoded_close(&p->ring[i].e);
            free(p->ring[i].buf);
        }
    }
    for (int i = 0; i < 2; i++)
        if (p->wake[i] >= 0)
            close(p->wake[i]);
    pthread_cond_destroy(&p->work);
    pthread_cond_destroy(&p->progress);
    pthread_mutex_destroy(&p->mu);
    free(p->ring);
    free(p);
    *pp = NULL;
}
