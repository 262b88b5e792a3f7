/* hash.h — XXH3-64 with seed 0, the checksum of every header and payload
 * (spec/format.md §1), through libxxhash; on x86-64 CPUs with AVX2 through
 * the same library's header-only build of its AVX2 kernel (hash_avx2.c).
 * Debian's libxxhash is built for SSE2, and assembly and the recorder hash
 * every byte they read and write. The two give the same hashes. */
#ifndef PSEQ_HASH_H
#define PSEQ_HASH_H
#include <stddef.h>
#include <stdint.h>

typedef struct hash_state hash_state_t;

uint64_t hash64(const void *data, size_t size);
hash_state_t *hash_new(void); /* NULL when out of memory */
void hash_free(hash_state_t *h);
void hash_reset(hash_state_t *h);
void hash_update(hash_state_t *h, const void *data, size_t size);
uint64_t hash_digest(const hash_state_t *h);

/* hash_avx2.c: the AVX2 build, when this compiler can make it (else 0 and
 * these are never called). */
int hash_avx2_built(void);
uint64_t hash_avx2_64(const void *data, size_t size);
void *hash_avx2_new(void);
void hash_avx2_free(void *state);
void hash_avx2_reset(void *state);
void hash_avx2_update(void *state, const void *data, size_t size);
uint64_t hash_avx2_digest(const void *state);
#endif /* PSEQ_HASH_H */
