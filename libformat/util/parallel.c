/* parallel.c — see parallel.h. */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE /* sched_getaffinity, CPU_COUNT_S */
#endif
#include "parallel.h"

#include <errno.h>
#include <pthread.h>
#include <sched.h>
#include <stdatomic.h>
#include <unistd.h>

struct loop {
    pseq_range_fn fn;
    void *user;
    size_t count;
    size_t grain; /* 0: chunked, one piece per thread */
    int threads;
    atomic_size_t next; /* dynamic: the first item not yet handed out */
};

struct share {
    struct loop *loop;
    int thread;
};

/* Everything thread `s->thread` does: its one piece, or pieces from the
 * counter until none are left. */
static void *run_share(void *arg)
{
    struct share *s = arg;
    struct loop *l = s->loop;
    if (!l->grain) {
        size_t t = (size_t)s->thread, n = (size_t)l->threads;
        l->fn(l->user, l->count * t / n, l->count * (t + 1) / n, s->thread);
        return NULL;
    }
    for (;;) {
        size_t begin = atomic_fetch_add(&l->next, l->grain);
        if (begin >= l->count)
            return NULL;
        l->fn(l->user, begin, l->count - begin < l->grain ? l->count : begin + l->grain, s->thread);
    }
}

static void run_loop(int threads, size_t count, size_t grain, pseq_range_fn fn, void *user)
{
    if (count == 0)
        return;
    size_t pieces = grain ? count / grain + (count % grain != 0) : count;
    if (threads > PSEQ_MAX_THREADS)
        threads = PSEQ_MAX_THREADS;
    if ((size_t)threads > pieces)
        threads = (int)pieces;
    if (threads < 1)
        threads = 1;
    struct loop l = { fn, user, count, grain, threads, 0 };
    struct share shares[PSEQ_MAX_THREADS];
    pthread_t ids[PSEQ_MAX_THREADS];
    int started[PSEQ_MAX_THREADS] = { 0 };
    for (int t = 0; t < threads; t++)
        shares[t] = (struct share){ &l, t };
    for (int t = 1; t < threads; t++)
        started[t] = pthread_create(&ids[t], NULL, run_share, &shares[t]) == 0;
    run_share(&shares[0]);
    for (int t = 1; t < threads; t++) {
        if (started[t])
            pthread_join(ids[t], NULL);
        else if (!grain)
            run_share(&shares[t]); /* chunked: its piece is still to do (dynamic: the others took it) */
    }
}

void pseq_parallel_for(int threads, size_t count, pseq_range_fn fn, void *user)
{
    run_loop(threads, count, 0, fn, user);
}

void pseq_parallel_for_dynamic(int threads, size_t count, size_t grain, pseq_range_fn fn, void *user)
{
    run_loop(threads, count, grain ? grain : 1, fn, user);
}

/* The CPUs in this process's affinity mask, or 0 if it cannot be read. The
 * mask grows past cpu_set_t's 1024 CPUs if the kernel has more. */
static int affinity_count(void)
{
    for (size_t cpus = 1024; cpus <= 65536; cpus *= 2) {
        cpu_set_t *set = CPU_ALLOC(cpus);
        if (!set)
            return 0;
        size_t bytes = CPU_ALLOC_SIZE(cpus);
        int n = sched_getaffinity(0, bytes, set) == 0 ? CPU_COUNT_S(bytes, set) : -1;
        int again = n < 0 && errno == EINVAL;
        CPU_FREE(set);
        if (!again)
            return n < 0 ? 0 : n;
    }
    return 0;
}

int pseq_cpu_count(void)
{
    long n = affinity_count();
    if (n < 1)
        n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > PSEQ_MAX_THREADS ? PSEQ_MAX_THREADS : (int)n;
}

int pseq_thread_count(long requested)
{
    if (requested <= 0)
        return pseq_cpu_count();
    return requested > PSEQ_MAX_THREADS ? PSEQ_MAX_THREADS : (int)requested;
}
