/* parallel.h — a parallel for-loop over pthreads: the range [0, count) is cut
 * into contiguous pieces, one per thread, each run by fn(user, begin, end,
 * thread). Used where assembly and calibration split rows or texels. */
#ifndef PSEQ_PARALLEL_H
#define PSEQ_PARALLEL_H

#include <stddef.h>

typedef void (*pseq_range_fn)(void *user, size_t begin, size_t end, int thread);

/* Runs every piece and returns when all are done. threads <= 1, or a failure
 * to start a thread, runs the remaining pieces on the calling thread. */
void pseq_parallel_for(int threads, size_t count, pseq_range_fn fn, void *user);

/* Online processors (at least 1), for a default thread count. */
int pseq_cpu_count(void);

#endif /* PSEQ_PARALLEL_H */
