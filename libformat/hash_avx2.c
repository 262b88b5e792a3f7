/* hash_avx2.c — libxxhash's XXH3 compiled header-only for AVX2 (see
 * hash.h). GCC only: the whole file targets AVX2, and hash.c calls it only
 * on CPUs that have it. */
#include "hash.h"

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#pragma GCC target("avx2")
#define XXH_INLINE_ALL
#define XXH_VECTOR XXH_AVX2
#include <xxhash.h>

int hash_avx2_built(void)
{
    return 1;
}

uint64_t hash_avx2_64(const void *data, size_t size)
{
    return XXH3_64bits(data, size);
}

void *hash_avx2_new(void)
{
    return XXH3_createState();
}

void hash_avx2_free(void *state)
{
    XXH3_freeState(state);
}

void hash_avx2_reset(void *state)
{
    XXH3_64bits_reset(state);
}

void hash_avx2_update(void *state, const void *data, size_t size)
{
    XXH3_64bits_update(state, data, size);
}

uint64_t hash_avx2_digest(const void *state)
{
    return XXH3_64bits_digest(state);
}
#else
int hash_avx2_built(void)
{
    return 0;
}
uint64_t hash_avx2_64(const void *data, size_t size)
{
    (void)data, (void)size;
    return 0;
}
void *hash_avx2_new(void)
{
    return NULL;
}
void hash_avx2_free(void *state)
{
    (void)state;
}
void hash_avx2_reset(void *state)
{
    (void)state;
}
void hash_avx2_update(void *state, const void *data, size_t size)
{
    (void)state, (void)data, (void)size;
}
uint64_t hash_avx2_digest(const void *state)
{
    (void)state;
    return 0;
}
#endif
