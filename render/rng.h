/* rng.h — the renderer's random numbers: PCG32 (O'Neill 2014, pcg-random.org,
 * "XSH RR" output) seeded per pixel sample through SplitMix64, so every
 * camera sample has its own stream whatever the tiling or thread count.
 * Private to render/. */
#ifndef PSEQ_RENDER_RNG_H
#define PSEQ_RENDER_RNG_H

#include <stdint.h>

typedef struct rng {
    uint64_t state, inc;
} rng_t;

/* SplitMix64 finaliser (Steele et al. 2014): a bijective 64-bit mix. */
static inline uint64_t rng_mix64(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

static inline uint32_t rng_next32(rng_t *r)
{
    uint64_t old = r->state;
    r->state = old * 6364136223846793005ull + r->inc;
    uint32_t xorshifted = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
}

/* The stream of one sample: seed, frame, pixel and sample index hashed together. */
static inline void rng_seed(rng_t *r, uint64_t seed, int64_t frame, uint64_t pixel, uint64_t sample)
{
    uint64_t a = rng_mix64(seed ^ rng_mix64((uint64_t)frame ^ rng_mix64(pixel ^ rng_mix64(sample))));
    uint64_t b = rng_mix64(a ^ 0x632be59bd9b4e019ull);
    r->state = 0;
    r->inc = (b << 1) | 1u;
    rng_next32(r);
    r->state += a;
    rng_next32(r);
}

/* Uniform in [0, 1) with 32 random bits (the largest value is 1 − 2⁻³²). */
static inline double rng_uniform(rng_t *r)
{
    return rng_next32(r) * 0x1p-32;
}

#endif /* PSEQ_RENDER_RNG_H */
