/* env_batch.c — environment1D for many points at once
 * (pseq_environment1d_batch, pseq_env.h; spec/environment1d.md §4–§5).
 *
 * Random points are bound by memory latency: each lookup reads 8 texels of
 * two slices of a volume far larger than the cache, and one at a time the
 * core waits for each miss in turn. The batch works in blocks of
 * ENV_BATCH_BLOCK points, software-pipelined: it brackets block b + 1
 * (volume frame, mapping position, footprint, slices — the arithmetic of
 * env1d.c) and prefetches its texels while it blends block b, so up to
 * 2 × 8 × ENV_BATCH_BLOCK misses are in flight instead of 8. 64 points a
 * block measured faster than 8, 16 or 32 (bench-env1d's volume and points,
 * the batch alone, coherent and random alike).
 *
 * On AVX2 machines the bracketing of latlong and octahedral volumes runs
 * four lookups at a time in lanes (env_batch_avx2.c). The blend runs in
 * SIMD lanes over RGB: AVX2 machines take F16C for the half → float
 * conversion (both slices of a tap in one register), others SSE2 with the
 * exact scalar conversion (env_half); chosen once at run time. Every path does the scalar path's
 * float operations in its order (no FMA), so all return bit for bit what
 * pseq_environment1d returns (tests/render/test-env-batch), but for a NaN
 * texel's payload: F16C quiets signalling NaNs, env_half keeps them (all
 * 64 Ki halves compared: only those 1022 differ). */
#include <string.h>

#include "env_batch.h"
#include "env_internal.h"
#include "env_position.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define ENV_BATCH_X86 1
#endif

#define ENV_BATCH_BLOCK 64

typedef env_lane_t lane_t;

/* What pseq_environment1d computes before its fetch. */
static void bracket(const pseq_env1d_t *e, const pseq_env_volume_t *v, const double P[3], const double d[3],
                    lane_t *l)
{
    double pv[3], dv[3], u, w;
    env1d_to_volume(e, P, d, pv, dv);
    env_position(v->rec.mapping, dv, &u, &w);
    texel_footprint(v->rec.mapping, v->rec.width, v->rec.height, u, w, &l->f);
    env1d_slices(e, pv, dv, &l->k0, &l->k1, &l->t);
}

static size_t texel_bytes(const pseq_env_volume_t *v)
{
    return v->rec.pixel_type == PSEQ_PIXEL_HALF ? 6 : v->rec.pixel_type == PSEQ_PIXEL_FLOAT ? 12 : 4;
}

/* Each texel's first and last byte read: a half texel is read whole as 8
 * bytes (fetch_half_avx2), and one in ten of those crosses into the next cache
 * line, which would otherwise be a miss the pipeline waits for (measured:
 * 1.25× the coherent rate, 1.07× the random one, medians of 5 alternating
 * runs). */
static void prefetch(const pseq_env_volume_t *v, const lane_t *l, size_t n)
{
    size_t tb = texel_bytes(v), last = tb == 6 ? 7 : tb - 1;
    for (size_t j = 0; j < n; j++) {
        const unsigned char *b0 = v->pixels + (size_t)l[j].k0 * v->slice_bytes;
        const unsigned char *b1 = v->pixels + (size_t)l[j].k1 * v->slice_bytes;
        for (int i = 0; i < 4; i++) {
            __builtin_prefetch(b0 + l[j].f.index[i] * tb);
            __builtin_prefetch(b0 + l[j].f.index[i] * tb + last);
            if (l[j].k1 != l[j].k0) {
                __builtin_prefetch(b1 + l[j].f.index[i] * tb);
                __builtin_prefetch(b1 + l[j].f.index[i] * tb + last);
            }
        }
    }
}

typedef void (*fetch_fn)(const pseq_env_volume_t *v, const lane_t *l, float scale, float *rgb);

static void fetch_scalar(const pseq_env_volume_t *v, const lane_t *l, float scale, float *rgb)
{
    env_fetch2(v, l->k0, l->k1, l->t, &l->f, scale, rgb);
}

#ifdef ENV_BATCH_X86
/* One RGB texel in lanes 0..2 (lane 3 zero), read without touching the
 * bytes after it (the last texel of the mapping may end the file). */
static inline __m128 load_float_rgb(const unsigned char *p)
{
    float c[4] = { 0, 0, 0, 0 };
    memcpy(c, p, 12);
    return _mm_loadu_ps(c);
}

static inline __m128 load_half_rgb_soft(const unsigned char *p)
{
    uint16_t h[3];
    memcpy(h, p, 6);
    return _mm_set_ps(0.0f, env_half(h[2]), env_half(h[1]), env_half(h[0]));
}

/* The scalar fetch's sum, r += a·p + c·q for each of the 4 taps, in lanes. */
#define ENV_BATCH_BLEND(load)                                                                    \
    const unsigned char *b0 = v->pixels + (size_t)l->k0 * v->slice_bytes;                        \
    const unsigned char *b1 = v->pixels + (size_t)l->k1 * v->slice_bytes;                        \
    size_t tb = texel_bytes(v);                                                                  \
    float w0 = (1 - l->t) * scale, w1 = l->t * scale;                                            \
    __m128 acc = _mm_setzero_ps();                                                               \
    for (int i = 0; i < 4; i++) {                                                                \
        __m128 p = load(b0 + l->f.index[i] * tb), q = load(b1 + l->f.index[i] * tb);             \
        __m128 a = _mm_set1_ps(l->f.weight[i] * w0), c = _mm_set1_ps(l->f.weight[i] * w1);       \
        acc = _mm_add_ps(acc, _mm_add_ps(_mm_mul_ps(a, p), _mm_mul_ps(c, q)));                   \
    }                                                                                            \
    float out[4];                                                                                \
    _mm_storeu_ps(out, acc);                                                                     \
    rgb[0] = out[0], rgb[1] = out[1], rgb[2] = out[2];

/* A path's fetch: its half loader for half volumes, floats alike for all,
 * the scalar fetch for shared-exponent texels. */
#define ENV_BATCH_FETCH(name, attributes, load_half)                                             \
    attributes static void name(const pseq_env_volume_t *v, const lane_t *l, float scale, float *rgb) \
    {                                                                                            \
        if (v->rec.pixel_type == PSEQ_PIXEL_HALF) {                                              \
            ENV_BATCH_BLEND(load_half)                                                           \
        } else if (v->rec.pixel_type == PSEQ_PIXEL_FLOAT) {                                      \
            ENV_BATCH_BLEND(load_float_rgb)                                                      \
        } else {                                                                                 \
            fetch_scalar(v, l, scale, rgb);                                                      \
        }                                                                                        \
    }

ENV_BATCH_FETCH(fetch_sse2, , load_half_rgb_soft)

/* Four halves at p (an RGB texel and the next texel's first channel, which
 * is masked off), read whole: assembling the 6 bytes in memory instead
 * would stall the load on store forwarding. Only where 8 bytes are left in
 * the volume (end8 = its end − 8); the last texel goes the slow way. */
__attribute__((target("avx2,f16c"))) static inline __m128i load_half4(const unsigned char *p,
                                                                      const unsigned char *end8)
{
    if (__builtin_expect(p <= end8, 1))
        return _mm_loadl_epi64((const __m128i *)(const void *)p);
    uint64_t bits = 0;
    memcpy(&bits, p, 6);
    return _mm_cvtsi64_si128((long long)bits);
}

/* AVX2 + F16C: both slices' texels of a tap in one register (slice k0 in the
 * low half, k1 in the high), converted at once; per lane the same
 * r += a·p + c·q as the scalar fetch, in its order. */
__attribute__((target("avx2,f16c"))) static void fetch_half_avx2(const pseq_env_volume_t *v, const lane_t *l,
                                                                 float scale, float *rgb)
{
    const unsigned char *b0 = v->pixels + (size_t)l->k0 * v->slice_bytes;
    const unsigned char *b1 = v->pixels + (size_t)l->k1 * v->slice_bytes;
    const unsigned char *end8 = v->pixels + v->slice_bytes * v->rec.count - 8;
    const __m128i rgb_only = _mm_set_epi32(0x0000ffff, (int)0xffffffff, 0x0000ffff, (int)0xffffffff);
    float w0 = (1 - l->t) * scale, w1 = l->t * scale;
    __m128 acc = _mm_setzero_ps();
    for (int i = 0; i < 4; i++) {
        __m128i h = _mm_unpacklo_epi64(load_half4(b0 + l->f.index[i] * 6, end8),
                                       load_half4(b1 + l->f.index[i] * 6, end8));
        __m256 pq = _mm256_cvtph_ps(_mm_and_si128(h, rgb_only));
        __m256 ac = _mm256_set_m128(_mm_set1_ps(l->f.weight[i] * w1), _mm_set1_ps(l->f.weight[i] * w0));
        __m256 m = _mm256_mul_ps(ac, pq);
        acc = _mm_add_ps(acc, _mm_add_ps(_mm256_castps256_ps128(m), _mm256_extractf128_ps(m, 1)));
    }
    float out[4];
    _mm_storeu_ps(out, acc);
    rgb[0] = out[0], rgb[1] = out[1], rgb[2] = out[2];
}

__attribute__((target("avx2,f16c"))) static void fetch_avx2(const pseq_env_volume_t *v, const lane_t *l,
                                                            float scale, float *rgb)
{
    if (v->rec.pixel_type == PSEQ_PIXEL_HALF) {
        fetch_half_avx2(v, l, scale, rgb);
    } else if (v->rec.pixel_type == PSEQ_PIXEL_FLOAT) {
        ENV_BATCH_BLEND(load_float_rgb)
    } else {
        fetch_scalar(v, l, scale, rgb);
    }
}
#endif

static fetch_fn path_fetch(int path)
{
#ifdef ENV_BATCH_X86
    if (path == ENV_BATCH_AVX2)
        return fetch_avx2;
    if (path == ENV_BATCH_SSE2)
        return fetch_sse2;
#endif
    (void)path;
    return fetch_scalar;
}

int env_batch_best_path(void)
{
#ifdef ENV_BATCH_X86
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("f16c"))
        return ENV_BATCH_AVX2;
    if (__builtin_cpu_supports("sse2"))
        return ENV_BATCH_SSE2;
#endif
    return ENV_BATCH_SCALAR;
}

void env_batch_path(const pseq_env1d_t *e, size_t n, const double *P, const double *d, float *rgb, int path)
{
    const pseq_env_volume_t *v = pseq_env1d_volume(e);
    float scale = pseq_env1d_config(e)->intensity;
    fetch_fn fetch = path_fetch(path);
    int lanes4 = path == ENV_BATCH_AVX2 && env_bracket4_avx2_applies(v);
    lane_t lanes[2][ENV_BATCH_BLOCK];
    size_t blocks = (n + ENV_BATCH_BLOCK - 1) / ENV_BATCH_BLOCK;
    for (size_t b = 0; b <= blocks; b++) {
        /* bracket and prefetch block b while block b − 1 is blended */
        lane_t *next = lanes[b & 1], *cur = lanes[(b + 1) & 1];
        size_t first = b * ENV_BATCH_BLOCK, count = b < blocks ? n - first : 0;
        if (count > ENV_BATCH_BLOCK)
            count = ENV_BATCH_BLOCK;
        size_t j = 0;
        if (lanes4) /* four at a time in AVX2 lanes; a group they cannot take, one at a time */
            for (; j + 4 <= count; j += 4)
                if (!env_bracket4_avx2(e, P + 3 * (first + j), d + 3 * (first + j), &next[j]))
                    for (size_t i = j; i < j + 4; i++)
                        bracket(e, v, P + 3 * (first + i), d + 3 * (first + i), &next[i]);
        for (; j < count; j++)
            bracket(e, v, P + 3 * (first + j), d + 3 * (first + j), &next[j]);
        prefetch(v, next, count);
        if (b == 0)
            continue;
        size_t prev = (b - 1) * ENV_BATCH_BLOCK, m = n - prev < ENV_BATCH_BLOCK ? n - prev : ENV_BATCH_BLOCK;
        for (size_t i = 0; i < m; i++)
            fetch(v, &cur[i], scale, rgb + 3 * (prev + i));
    }
}

void pseq_environment1d_batch(const pseq_env1d_t *e, size_t n, const double *P, const double *d, float *rgb)
{
    if (pseq_env1d_config(e)->mode == PSEQ_ENV_DEPTH) { /* the proxy's ray first: one at a time */
        for (size_t i = 0; i < n; i++)
            pseq_environment1d(e, P + 3 * i, d + 3 * i, rgb + 3 * i);
        return;
    }
    static int best = -1; /* a benign race: every thread computes the same value */
    int path = __atomic_load_n(&best, __ATOMIC_RELAXED);
    if (path < 0) {
        path = env_batch_best_path();
        __atomic_store_n(&best, path, __ATOMIC_RELAXED);
    }
    env_batch_path(e, n, P, d, rgb, path);
}
