/* context.c — the allocator and limits of pseq_init_t, carried by every handle. */
#include <stdlib.h>

#include "internal.h"

static void *default_alloc(void *user, size_t n)
{
    (void)user;
    return malloc(n);
}

static void default_free(void *user, void *p)
{
    (void)user;
    free(p);
}

pseq_result_t context_init(pseq_context_t *ctx, const pseq_init_t *init)
{
    pseq_init_t defaults = PSEQ_INIT;
    if (!init)
        init = &defaults;
    if (init->size != sizeof(pseq_init_t))
        return PSEQ_ERR_INVALID_ARGUMENT;
    if ((init->alloc == NULL) != (init->free == NULL))
        return PSEQ_ERR_INVALID_ARGUMENT;
    ctx->alloc = init->alloc ? init->alloc : default_alloc;
    ctx->free = init->free ? init->free : default_free;
    ctx->user = init->user;
    ctx->max_record_bytes = init->max_record_bytes ? init->max_record_bytes : DEFAULT_MAX_RECORD_BYTES;
    ctx->max_records = init->max_records ? init->max_records : DEFAULT_MAX_RECORDS;
    if (ctx->max_records > UINT32_MAX) /* the reader's lookup table holds 32-bit positions */
        ctx->max_records = UINT32_MAX;
    ctx->max_image_side = init->max_image_side ? init->max_image_side : DEFAULT_MAX_IMAGE_SIDE;
    ctx->max_items = init->max_items ? init->max_items : DEFAULT_MAX_ITEMS;
    return PSEQ_OK;
}

void *ctx_alloc(const pseq_context_t *ctx, size_t n)
{
    return ctx->alloc(ctx->user, n ? n : 1);
}

void *ctx_calloc(const pseq_context_t *ctx, size_t n)
{
    void *p = ctx_alloc(ctx, n);
    if (p)
        memset(p, 0, n ? n : 1);
    return p;
}

void ctx_free(const pseq_context_t *ctx, void *p)
{
    if (p)
        ctx->free(ctx->user, p);
}

char *ctx_strdup(const pseq_context_t *ctx, const char *s)
{
    size_t n = strlen(s) + 1;
    char *d = ctx_alloc(ctx, n);
    if (d)
        memcpy(d, s, n);
    return d;
}
