/* parallel.h — the project's one parallel for-loop (over pthreads) and its
 * one processor count. Every pool of threads in the tree is one of these
 * loops; nothing else creates worker threads.
 *
 * A loop runs fn(user, begin, end, thread) over pieces [begin, end) that
 * together cover [0, count) exactly once, cut in one of two ways:
 *   pseq_parallel_for          chunked: one contiguous piece per thread,
 *                              piece t = [count·t/T, count·(t+1)/T), for
 *                              work of even cost (rows, texels);
 *   pseq_parallel_for_dynamic  work-stealing: pieces of `grain` items handed
 *                              out in increasing order from an atomic
 *                              counter, for work of uneven cost (tiles,
 *                              frames). Which thread runs a piece depends on
 *                              timing, so results must be written per item.
 * `thread` (0 .. T-1, where T is `threads` capped at PSEQ_MAX_THREADS and at
 * the number of pieces) names per-thread state: no two pieces with the same
 * number ever run at once. Thread 0 is the caller's. Both return when every
 * piece has run; threads <= 1 runs everything on the calling thread, and a
 * thread that cannot be started leaves its share to the others, so a loop
 * always completes and never fails. */
#ifndef PSEQ_PARALLEL_H
#define PSEQ_PARALLEL_H

#include <stddef.h>

/* The most threads a loop uses, and so the size of per-thread arrays. */
#define PSEQ_MAX_THREADS 64

typedef void (*pseq_range_fn)(void *user, size_t begin, size_t end, int thread);

void pseq_parallel_for(int threads, size_t count, pseq_range_fn fn, void *user);

/* As pseq_parallel_for, pieces of `grain` items (0 counts as 1) taken in
 * increasing order, each by whichever thread is free. */
void pseq_parallel_for_dynamic(int threads, size_t count, size_t grain, pseq_range_fn fn, void *user);

/* The processors this process may run on (its CPU affinity mask, so a Slurm
 * task or `taskset` limited to N cores gets N; the online count where the
 * mask cannot be read), from 1 to PSEQ_MAX_THREADS. */
int pseq_cpu_count(void);

/* The thread count for a request: `requested` if > 0 (at most
 * PSEQ_MAX_THREADS), else pseq_cpu_count() — what "--threads 0" means. */
int pseq_thread_count(long requested);

/* For the few per-pixel kernels of assembly: full vectorization (GCC's -O2
 * vectorizes only trivially safe loops), and an AVX2 clone chosen at load
 * time on x86-64 hosts that have it. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define PSEQ_VECTOR_KERNEL __attribute__((optimize("O3"), target_clones("avx2", "default")))
#elif defined(__GNUC__) && !defined(__clang__)
#define PSEQ_VECTOR_KERNEL __attribute__((optimize("O3")))
#else
#define PSEQ_VECTOR_KERNEL
#endif

#endif /* PSEQ_PARALLEL_H */
