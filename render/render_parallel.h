/* render_parallel.h — a parallel for over pthreads: items are handed out one at a
 * time from an atomic counter, so the split never depends on timing and
 * results written per item are deterministic. Private to render/. */
#ifndef PSEQ_RENDER_RENDER_PARALLEL_H
#define PSEQ_RENDER_RENDER_PARALLEL_H

#include <stddef.h>

#include "pseq.h"

/* Call fn(ctx, i, thread) for every i < n on `threads` threads (the caller's
 * among them; thread numbers 0..threads-1). Returns PSEQ_OK, or
 * PSEQ_ERR_OUT_OF_MEMORY if no thread could be started (then nothing ran).
 * Threads that fail to start leave their share to the others. */
pseq_result_t pseq_render_parallel_for(size_t n, int threads, void (*fn)(void *ctx, size_t i, int thread), void *ctx);

/* Number of online processors (≥ 1). */
int pseq_render_processor_count(void);

#endif /* PSEQ_RENDER_RENDER_PARALLEL_H */
