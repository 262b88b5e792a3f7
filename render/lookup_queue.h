/* lookup_queue.h — light lookups a path defers so that many are evaluated
 * in one batch call (issue 14; spec/scene.md §7).
 *
 * The path integrator needs the light's radiance L(P, d) only as a factor
 * of a contribution whose other factors (throughput, BSDF value, MIS
 * weight) it knows when it asks: nothing it decides depends on L. So it
 * queues (P, d, a, m) for a contribution (a·L)·m, and the queue looks up
 * all its (P, d) with one call to the light's batch lookup, which brackets
 * many at once and prefetches their texels (env_batch.c) where one lookup at
 * a time would wait on each cache miss in turn. The contributions are then
 * added in the order they were made with the operations the direct
 * lookups used, and the batch returns what the single lookup does bit for
 * bit, so a render is the same to the bit either way.
 * Private to render/. */
#ifndef PSEQ_RENDER_LOOKUP_QUEUE_H
#define PSEQ_RENDER_LOOKUP_QUEUE_H

#include <stddef.h>

#include "pseq_light.h"

typedef struct lookup_queue {
    size_t count, capacity;
    double *P, *d; /* [capacity][3]: where, towards where */
    double *a;     /* [capacity][3]: the contribution is (a[c]·L[c])·m per channel c */
    double *m;     /* [capacity] */
    float *rgb;    /* [capacity][3]: L, after lookup_queue_evaluate */
} lookup_queue_t;

/* Room for `capacity` lookups (caller frees with lookup_queue_free);
 * 0 when out of memory (then nothing is held). */
int lookup_queue_init(lookup_queue_t *q, size_t capacity);
void lookup_queue_free(lookup_queue_t *q);

/* Queue one lookup; the caller keeps count < capacity. */
static inline void lookup_queue_push(lookup_queue_t *q, const double P[3], const double d[3], const double a[3],
                                     double m)
{
    size_t k = q->count++;
    for (int i = 0; i < 3; i++) {
        q->P[3 * k + i] = P[i];
        q->d[3 * k + i] = d[i];
        q->a[3 * k + i] = a[i];
    }
    q->m[k] = m;
}

/* The radiance of every queued lookup, through l->radiance_batch when the
 * light has one, else one at a time. */
void lookup_queue_evaluate(lookup_queue_t *q, const pseq_light_t *l);

/* L += (a·L_k)·m for the evaluated lookups k = begin..end−1, in order. */
static inline void lookup_queue_add(const lookup_queue_t *q, size_t begin, size_t end, double L[3])
{
    for (size_t k = begin; k < end; k++)
        for (int i = 0; i < 3; i++)
            L[i] += q->a[3 * k + i] * q->rgb[3 * k + i] * q->m[k];
}

#endif /* PSEQ_RENDER_LOOKUP_QUEUE_H */
