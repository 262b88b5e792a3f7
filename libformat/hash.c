/* hash.c — XXH3-64 through libxxhash or its AVX2 build (hash.h). */
#include "hash.h"

#include <stdlib.h>
#include <xxhash.h>

struct hash_state {
    void *avx2;           /* hash_avx2_new's state, or NULL */
    XXH3_state_t *library;
};

/* Asked once (CPUID is a trap to the hypervisor in a virtual machine). */
static int use_avx2(void)
{
    static int known = -1;
    int v = __atomic_load_n(&known, __ATOMIC_RELAXED);
    if (v < 0) {
#if defined(__GNUC__) && defined(__x86_64__)
        v = hash_avx2_built() && __builtin_cpu_supports("avx2");
#else
        v = 0;
#endif
        __atomic_store_n(&known, v, __ATOMIC_RELAXED);
    }
    return v;
}

uint64_t hash64(const void *data, size_t size)
{
    return use_avx2() ? hash_avx2_64(data, size) : XXH3_64bits(data, size);
}

hash_state_t *hash_new(void)
{
    hash_state_t *h = calloc(1, sizeof *h);
    if (!h)
        return NULL;
    if (use_avx2() ? !(h->avx2 = hash_avx2_new()) : !(h->library = XXH3_createState())) {
        free(h);
        return NULL;
    }
    hash_reset(h);
    return h;
}

void hash_free(hash_state_t *h)
{
    if (!h)
        return;
    if (h->avx2)
        hash_avx2_free(h->avx2);
    if (h->library)
        XXH3_freeState(h->library);
    free(h);
}

void hash_reset(hash_state_t *h)
{
    if (h->avx2)
        hash_avx2_reset(h->avx2);
    else
        XXH3_64bits_reset(h->library);
}

void hash_update(hash_state_t *h, const void *data, size_t size)
{
    if (h->avx2)
        hash_avx2_update(h->avx2, data, size);
    else
        XXH3_64bits_update(h->library, data, size);
}

uint64_t hash_digest(const hash_state_t *h)
{
    return h->avx2 ? hash_avx2_digest(h->avx2) : XXH3_64bits_digest(h->library);
}
