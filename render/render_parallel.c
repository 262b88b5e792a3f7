/* render_parallel.c — see render_parallel.h. */
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <unistd.h>

#include "render_parallel.h"

struct job {
    size_t n;
    atomic_size_t next;
    void (*fn)(void *ctx, size_t i, int thread);
    void *ctx;
};

struct worker {
    struct job *job;
    int thread;
};

static void *run(void *arg)
{
    struct worker *w = arg;
    struct job *j = w->job;
    for (;;) {
        size_t i = atomic_fetch_add(&j->next, 1);
        if (i >= j->n)
            break;
        j->fn(j->ctx, i, w->thread);
    }
    return NULL;
}

pseq_result_t pseq_render_parallel_for(size_t n, int threads, void (*fn)(void *ctx, size_t i, int thread), void *ctx)
{
    struct job job = { n, 0, fn, ctx };
    if (threads < 1)
        threads = 1;
    if ((size_t)threads > n)
        threads = n ? (int)n : 1;
    pthread_t *ids = calloc((size_t)threads, sizeof *ids);
    struct worker *ws = calloc((size_t)threads, sizeof *ws);
    char *started = calloc((size_t)threads, 1);
    if (!ids || !ws || !started) {
        free(ids);
        free(ws);
        free(started);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    for (int t = 0; t < threads; t++) {
        ws[t].job = &job;
        ws[t].thread = t;
    }
    for (int t = 1; t < threads; t++)
        started[t] = pthread_create(&ids[t], NULL, run, &ws[t]) == 0;
    run(&ws[0]);
    for (int t = 1; t < threads; t++)
        if (started[t])
            pthread_join(ids[t], NULL);
    free(ids);
    free(ws);
    free(started);
    return PSEQ_OK;
}

int pseq_render_processor_count(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n >= 1 ? (int)n : 1;
}
