/* rng.h — the one random-number mixer, and the counter-based generator of
 * the simulator. SplitMix64 (Steele, Lea & Flood 2014, "Fast splittable
 * pseudorandom number generators"): rng_mix64 is its finaliser, a bijective
 * 64-bit mix that the renderer's sampler (render/sampler.h) hashes its
 * streams with; rng_t is its generator, where every draw is a pure function
 * of (seed, what, where), so results do not depend on how work is split
 * between threads. */
#ifndef PSEQ_RNG_H
#define PSEQ_RNG_H

#include <math.h>
#include <stdint.h>

#define RNG_GOLDEN_GAMMA 0x9e3779b97f4a7c15ull /* 2^64 / φ, SplitMix64's increment */

static inline uint64_t rng_mix64(uint64_t z)
{
    z += RNG_GOLDEN_GAMMA;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/* A key for the stream of draws belonging to one (a, b, c, d) tuple. */
static inline uint64_t rng_key(uint64_t seed, uint64_t a, uint64_t b, uint64_t c)
{
    return rng_mix64(rng_mix64(rng_mix64(rng_mix64(seed) ^ a) ^ b) ^ c);
}

typedef struct rng {
    uint64_t state;
    double spare; /* the second value of the last Box–Muller pair */
    int has_spare;
} rng_t;

static inline rng_t rng_stream(uint64_t key)
{
    rng_t r = { key, 0, 0 };
    return r;
}

/* SplitMix64's step: the state advances by the gamma and is mixed. */
static inline uint64_t rng_next(rng_t *r)
{
    uint64_t z = r->state;
    r->state += RNG_GOLDEN_GAMMA;
    return rng_mix64(z);
}

/* Uniform in (0, 1): never 0, so logarithms are safe. */
static inline double rng_uniform(rng_t *r)
{
    return ((double)(rng_next(r) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

/* Standard normal: Marsaglia's polar method, both values of each pair used
 * in turn (no trigonometry: it is on the simulator's hot path). */
static inline double rng_normal(rng_t *r)
{
    if (r->has_spare) {
        r->has_spare = 0;
        return r->spare;
    }
    double u, v, s;
    do {
        u = 2 * rng_uniform(r) - 1;
        v = 2 * rng_uniform(r) - 1;
        s = u * u + v * v;
    } while (s >= 1 || s == 0);
    double k = sqrt(-2.0 * log(s) / s);
    r->spare = v * k;
    r->has_spare = 1;
    return u * k;
}

/* Poisson(λ): Knuth's product method below 30, else the normal
 * approximation rounded (its error in mean and variance is O(1/λ)). */
static inline double rng_poisson(rng_t *r, double lambda)
{
    if (!(lambda > 0))
        return 0;
    if (lambda < 30) {
        double limit = exp(-lambda), p = 1;
        int k = 0;
        do {
            k++;
            p *= rng_uniform(r);
        } while (p > limit);
        return k - 1;
    }
    double x = floor(lambda + sqrt(lambda) * rng_normal(r) + 0.5);
    return x > 0 ? x : 0;
}

#endif /* PSEQ_RNG_H */
