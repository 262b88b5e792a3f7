/* parallel.c — see parallel.h. */
#include "parallel.h"

#include <pthread.h>
#include <unistd.h>

#define MAX_THREADS 64

struct piece {
    pseq_range_fn fn;
    void *user;
    size_t begin, end;
    int thread;
};

static void *run_piece(void *arg)
{
    struct piece *p = arg;
    p->fn(p->user, p->begin, p->end, p->thread);
    return NULL;
}

void pseq_parallel_for(int threads, size_t count, pseq_range_fn fn, void *user)
{
    if (count == 0)
        return;
    if (threads > MAX_THREADS)
        threads = MAX_THREADS;
    if ((size_t)threads > count)
        threads = (int)count;
    if (threads <= 1) {
        fn(user, 0, count, 0);
        return;
    }
    struct piece pieces[MAX_THREADS];
    pthread_t ids[MAX_THREADS];
    int started[MAX_THREADS] = { 0 };
    for (int t = 0; t < threads; t++)
        pieces[t] = (struct piece){ fn, user, count * (size_t)t / (size_t)threads,
                                    count * (size_t)(t + 1) / (size_t)threads, t };
    for (int t = 1; t < threads; t++)
        started[t] = pthread_create(&ids[t], NULL, run_piece, &pieces[t]) == 0;
    run_piece(&pieces[0]);
    for (int t = 1; t < threads; t++) {
        if (started[t])
            pthread_join(ids[t], NULL);
        else
            run_piece(&pieces[t]);
    }
}

int pseq_cpu_count(void)
{
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > MAX_THREADS ? MAX_THREADS : (int)n;
}
