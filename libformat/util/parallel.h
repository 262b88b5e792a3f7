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
