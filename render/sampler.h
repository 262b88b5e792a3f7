/* sampler.h — the renderer's stratified samples: padded (0,2)-sequences
 * hashed per pixel sample with the one mixer (libformat/util/rng.h), so
 * every camera sample has its own stream whatever the tiling or thread
 * count. Private to render/. */
#ifndef PSEQ_RENDER_SAMPLER_H
#define PSEQ_RENDER_SAMPLER_H

#include <stdint.h>

#include "libformat/util/rng.h"

/* Each pair of dimensions of a pixel's samples is the first two dimensions
 * of Sobol's sequence (van der Corput and its (0,2) partner), its sample
 * order shuffled by a hashed random permutation (Kensler 2013: XOR would not
 * do, the sequence being linear over GF(2), so pairs would repeat each
 * other) and its digits scrambled by a hash of (pixel stream, dimension):
 * Kollig & Keller 2002, pbrt-v4's PaddedSobolSampler. Every pair
 * stays stratified over the pixel's samples whatever the others do, and the
 * values depend only on (seed, frame, pixel, sample, dimension). */
typedef struct sampler {
    uint64_t key;     /* the pixel's stream */
    uint32_t index;   /* sample number within the pixel */
    uint32_t count;   /* samples per pixel, rounded up to a power of two */
    uint32_t dim;     /* next dimension pair */
} sampler_t;

static inline uint32_t rng_reverse_bits(uint32_t x)
{
    x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
    x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
    x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
    x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
    return (x >> 16) | (x << 16);
}

/* Sobol's second dimension: direction numbers v_1 = 2³¹, v_{k+1} = v_k ⊕ (v_k >> 1). */
static inline uint32_t rng_sobol_second(uint32_t i)
{
    uint32_t r = 0;
    for (uint32_t v = 1u << 31; i; i >>= 1, v ^= v >> 1)
        if (i & 1)
            r ^= v;
    return r;
}

/* A random permutation of [0, n) for n a power of two, from seed p
 * (Kensler, "Correlated Multi-Jittered Sampling", 2013, listing 3). */
static inline uint32_t rng_permute(uint32_t i, uint32_t n, uint32_t p)
{
    uint32_t w = n - 1;
    if (!w)
        return 0;
    i ^= p;
    i *= 0xe170893du;
    i ^= p >> 16;
    i ^= (i & w) >> 4;
    i ^= p >> 8;
    i *= 0x0929eb3fu;
    i ^= p >> 23;
    i ^= (i & w) >> 1;
    i *= 1 | p >> 27;
    i *= 0x6935fa69u;
    i ^= (i & w) >> 11;
    i *= 0x74dcb303u;
    i ^= (i & w) >> 2;
    i *= 0x9e501cc3u;
    i ^= (i & w) >> 2;
    i *= 0xc860a3dfu;
    i &= w;
    i ^= i >> 5;
    return (i + p) & w;
}

static inline void sampler_start(sampler_t *s, uint64_t seed, int64_t frame, uint64_t pixel, uint32_t index,
                                 uint32_t samples)
{
    s->key = rng_mix64(seed ^ rng_mix64((uint64_t)frame ^ rng_mix64(pixel ^ 0x5bd1e995ull)));
    s->index = index;
    uint32_t p = 1;
    while (p < samples && p < (1u << 31))
        p <<= 1;
    s->count = p;
    s->dim = 0;
}

/* The next two dimensions, each in [0, 1). */
static inline void sampler_2d(sampler_t *s, double *u, double *v)
{
    uint64_t h = rng_mix64(s->key ^ (RNG_GOLDEN_GAMMA * (s->dim + 1)));
    s->dim++;
    uint32_t i = rng_permute(s->index & (s->count - 1), s->count, (uint32_t)rng_mix64(h));
    uint32_t a = rng_reverse_bits(i) ^ (uint32_t)h, b = rng_sobol_second(i) ^ (uint32_t)(h >> 32);
    *u = a * 0x1p-32;
    *v = b * 0x1p-32;
}

/* One dimension (half of a pair). */
static inline double sampler_1d(sampler_t *s)
{
    double u, v;
    sampler_2d(s, &u, &v);
    return u;
}

#endif /* PSEQ_RENDER_SAMPLER_H */
