/* lookup_queue.c — see lookup_queue.h. */
#include <stdlib.h>

#include "lookup_queue.h"

int lookup_queue_init(lookup_queue_t *q, size_t capacity)
{
    q->count = 0;
    q->capacity = capacity;
    q->P = malloc(sizeof *q->P * 3 * capacity);
    q->d = malloc(sizeof *q->d * 3 * capacity);
    q->a = malloc(sizeof *q->a * 3 * capacity);
    q->m = malloc(sizeof *q->m * capacity);
    q->rgb = malloc(sizeof *q->rgb * 3 * capacity);
    if (q->P && q->d && q->a && q->m && q->rgb)
        return 1;
    lookup_queue_free(q);
    return 0;
}

void lookup_queue_free(lookup_queue_t *q)
{
    free(q->P);
    free(q->d);
    free(q->a);
    free(q->m);
    free(q->rgb);
    q->P = q->d = q->a = q->m = NULL;
    q->rgb = NULL;
    q->count = q->capacity = 0;
}

void lookup_queue_evaluate(lookup_queue_t *q, const pseq_light_t *l)
{
    if (l->radiance_batch)
        l->radiance_batch(l->ctx, q->count, q->P, q->d, q->rgb);
    else
        for (size_t k = 0; k < q->count; k++)
            l->radiance(l->ctx, q->P + 3 * k, q->d + 3 * k, q->rgb + 3 * k);
}
