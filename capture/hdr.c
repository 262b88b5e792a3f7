/* hdr.c — shading correction and HDR assembly (see hdr.h; the paper's
 * section 4.1, Eqs. 2 and 3). */
#include "hdr.h"

#include "libformat/util/parallel.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

pseq_result_t pseq_shading_init(pseq_shading_t *s, const pseq_calibration_t *cal)
{
    memset(s, 0, sizeof *s);
    if (!cal || cal->exposure_count == 0 || cal->exposure_count > PSEQ_HDR_MAX_EXPOSURES || !cal->exposures ||
        cal->width == 0 || cal->height == 0 || !(cal->saturation_level > cal->black_level))
        return PSEQ_ERR_INVALID_ARGUMENT;
    s->width = cal->width;
    s->height = cal->height;
    s->exposure_count = cal->exposure_count;
    for (uint32_t j = 0; j < cal->exposure_count; j++) {
        double k = cal->exposures[j].k;
        if (!isfinite(k) || !(k > 0))
            return PSEQ_ERR_INVALID_ARGUMENT;
        s->k[j] = (float)k;
    }
    s->black = (float)cal->black_level;
    s->saturation = (float)cal->saturation_level;
    s->dark = cal->dark;
    if (cal->dark) {
        /* Each pixel reads the one offset its exponent names: laid out pixel
         * by pixel, that is a gather within a few cache lines (and fixed
         * point, see PSEQ_DARK_UNITS). */
        size_t n = (size_t)cal->width * cal->height, N = cal->exposure_count;
        /* Cache-line aligned (eight pixels of 8 exposures are two whole
         * lines) and followed by 128 zero bytes, so that eq3_run_avx512 can
         * load 64 offsets from any pixel without masks. */
        size_t used = n * N * sizeof *s->dark_by_pixel, bytes = ((used + 63) & ~(size_t)63) + 128;
        s->dark_by_pixel = aligned_alloc(64, bytes);
        if (!s->dark_by_pixel)
            return PSEQ_ERR_OUT_OF_MEMORY;
        memset((uint8_t *)s->dark_by_pixel + used, 0, bytes - used);
        for (size_t j = 0; j < N; j++)
            for (size_t i = 0; i < n; i++) {
                float d = cal->dark[j * n + i] * PSEQ_DARK_UNITS;
                if (!(d >= INT16_MIN)) { /* NaN, or below −256 DN */
                    pseq_shading_free(s);
                    return PSEQ_ERR_INVALID_ARGUMENT;
                }
                s->dark_by_pixel[i * N + j] = (int16_t)(d < INT16_MAX ? lrintf(d) : INT16_MAX);
            }
    }
    if (cal->flat) {
        size_t n = (size_t)cal->width * cal->height;
        s->inv_flat = malloc(n * sizeof *s->inv_flat);
        if (!s->inv_flat)
            return PSEQ_ERR_OUT_OF_MEMORY;
        for (size_t i = 0; i < n; i++) {
            if (!(cal->flat[i] > 0) || !isfinite(cal->flat[i])) {
                pseq_shading_free(s);
                return PSEQ_ERR_INVALID_ARGUMENT;
            }
            s->inv_flat[i] = 1.0f / cal->flat[i];
        }
    }
    return PSEQ_OK;
}

void pseq_shading_free(pseq_shading_t *s)
{
    if (!s)
        return;
    free(s->inv_flat);
    free(s->dark_by_pixel);
    s->inv_flat = NULL;
    s->dark_by_pixel = NULL;
}

pseq_result_t pseq_shading_check_frame(const pseq_shading_t *s, const pseq_raw_frame_t *f, char message[256])
{
    if (f->width != s->width || f->height != s->height) {
        snprintf(message, 256, "frame is %ux%u, its calibration %ux%u", f->width, f->height, s->width, s->height);
        return PSEQ_ERR_CORRUPT;
    }
    if (f->exposure_count > s->exposure_count) {
        snprintf(message, 256, "frame has %u exposures, its calibration %u", f->exposure_count, s->exposure_count);
        return PSEQ_ERR_CORRUPT;
    }
    return PSEQ_OK;
}

/* One run of Eq. 3 along a row, branch-free so that it vectorizes (gathers
 * of k and of the dark offset each pixel's exponent names). */
PSEQ_VECTOR_KERNEL
static void eq3_run(const pseq_shading_t *s, const uint8_t *m, const uint8_t *e, int n, int last,
                    const int16_t *dark, const float *inv_flat, float *o, uint64_t counts[3])
{
    float k[PSEQ_HDR_MAX_EXPOSURES];
    memcpy(k, s->k, sizeof k);
    const int N = (int)s->exposure_count;
    const float black = s->black, saturation = s->saturation;
    int sat = 0, neg = 0, bad = 0;
    for (int x = 0; x < n; x++) {
        int ex = e[x];
        bad += ex > last;
        ex = ex > last ? last : ex;
        float raw = m[x];
        /* Shading correction (section 4.1), then Eq. 3: E = m·k(e). */
        float d = dark ? (float)dark[x * N + ex] * (1.0f / PSEQ_DARK_UNITS) : 0.0f;
        float g = inv_flat ? inv_flat[x] : 1.0f;
        float v = (raw - black - d) * g;
        neg += v < 0;
        v = v < 0 ? 0 : v;
        sat += raw >= saturation;
        o[x] = v * k[ex];
    }
    counts[0] += (uint64_t)sat;
    counts[1] += (uint64_t)neg;
    counts[2] += (uint64_t)bad;
}

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define HAVE_EQ3_AVX512 1
/* Eq. 3 for rigs of at most 8 exposures (the paper's sensor has 8), eight
 * pixels a step without gathers: k(e) is a permute of one register of the
 * exposure table, and the dark offsets of eight pixels (their 8·N int16,
 * pixel-major) are two 512-bit loads from which one two-source word permute
 * picks the offset each pixel's exponent names. The loads are unmasked
 * (masked loads from memory not in cache are several times slower on AMD
 * Zen 4); the table's zero padding keeps them inside it. The arithmetic is
 * eq3_run's, operation for operation (no fused multiply-adds), so the result is the
 * same to the bit; x0 = 0 and the caller runs the tail (n % 8) with eq3_run. */
#if defined(__clang__) /* contracts only within one expression: never across these intrinsics */
#define EQ3_NO_CONTRACT
#else
#define EQ3_NO_CONTRACT optimize("fp-contract=off")
#endif
__attribute__((target("avx512f,avx512bw,avx512vl,avx2"), EQ3_NO_CONTRACT)) static void
eq3_run_avx512(const pseq_shading_t *s, const uint8_t *m, const uint8_t *e, int n, int last, const int16_t *dark,
               const float *inv_flat, float *o, uint64_t counts[3])
{
    const int N = (int)s->exposure_count;
    float k8[8] = { 0 };
    memcpy(k8, s->k, (size_t)N * sizeof *k8);
    const __m256 k = _mm256_loadu_ps(k8);
    const __m256 black = _mm256_set1_ps(s->black), saturation = _mm256_set1_ps(s->saturation);
    const __m256 unit = _mm256_set1_ps(1.0f / PSEQ_DARK_UNITS), zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1);
    const __m128i lane_base = _mm_mullo_epi16(_mm_setr_epi16(0, 1, 2, 3, 4, 5, 6, 7), _mm_set1_epi16((short)N));
    const __m128i top = _mm_set1_epi8((char)last);
    uint64_t sat = 0, neg = 0, bad = 0;
    for (int x = 0; x + 8 <= n; x += 8) {
        __m128i ex = _mm_loadl_epi64((const __m128i *)(const void *)(e + x));
        bad += (uint64_t)__builtin_popcount((unsigned)_mm_movemask_epi8(_mm_cmpgt_epi8(ex, top)) & 0xFFu);
        ex = _mm_min_epu8(ex, top);
        __m256 raw = _mm256_cvtepi32_ps(_mm256_cvtepu8_epi32(_mm_loadl_epi64((const __m128i *)(const void *)(m + x))));
        __m256 d = zero;
        if (dark) {
            const int16_t *row = dark + (size_t)x * (size_t)N;
            __m512i a = _mm512_loadu_si512(row), b = _mm512_loadu_si512(row + 32);
            __m128i idx = _mm_add_epi16(lane_base, _mm_cvtepu8_epi16(ex));
            __m512i picked = _mm512_permutex2var_epi16(a, _mm512_castsi128_si512(idx), b);
            d = _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_cvtepi16_epi32(_mm512_castsi512_si128(picked))), unit);
        }
        __m256 g = inv_flat ? _mm256_loadu_ps(inv_flat + x) : one;
        __m256 v = _mm256_mul_ps(_mm256_sub_ps(_mm256_sub_ps(raw, black), d), g);
        neg += (uint64_t)__builtin_popcount((unsigned)_mm256_movemask_ps(_mm256_cmp_ps(v, zero, _CMP_LT_OQ)));
        v = _mm256_max_ps(zero, v); /* v < 0 ? 0 : v: this operand order keeps −0 as eq3_run does */
        sat += (uint64_t)__builtin_popcount((unsigned)_mm256_movemask_ps(_mm256_cmp_ps(raw, saturation, _CMP_GE_OQ)));
        _mm256_storeu_ps(o + x, _mm256_mul_ps(v, _mm256_permutevar8x32_ps(k, _mm256_cvtepu8_epi32(ex))));
    }
    counts[0] += sat;
    counts[1] += neg;
    counts[2] += bad;
}
#endif

/* Eq. 3 for pixels [xa, xb) of row y (xa even: whole exponent bytes). */
static void eq3_row(const pseq_shading_t *s, const pseq_raw_frame_t *f, uint32_t y, uint32_t xa, uint32_t xb,
                    int wide, float *out, uint64_t counts[3])
{
    const size_t stride = pseq_exponent_stride(f->width, f->exponent_bits);
    /* Exponents are checked against N only by pseq verify (it is O(pixels)),
     * so a hostile plane must not index past the table: such pixels are
     * counted and read as the last exposure. */
    const unsigned last = f->exposure_count - 1;
    const size_t N = s->exposure_count;
    const uint8_t *erow = f->exponent + (size_t)y * stride;
    uint8_t exps[4096];
    for (uint32_t x0 = xa; x0 < xb; x0 += sizeof exps) {
        uint32_t n = xb - x0 < sizeof exps ? xb - x0 : (uint32_t)sizeof exps;
        const size_t at = (size_t)y * f->width + x0;
        /* x0 is even (xa is, and the buffer's size is): whole bytes. */
        pseq_exponent_unpack_row(erow + (f->exponent_bits == 8 ? x0 : x0 / 2), n, f->exponent_bits, exps);
        const uint8_t *mr = f->mantissa + at;
        const int16_t *dr = s->dark_by_pixel ? s->dark_by_pixel + at * N : NULL;
        const float *gr = s->inv_flat ? s->inv_flat + at : NULL;
        uint32_t done = 0;
#if HAVE_EQ3_AVX512
        if (wide) {
            done = n & ~7u;
            eq3_run_avx512(s, mr, exps, (int)done, (int)last, dr, gr, out + at, counts);
        }
#else
        (void)wide;
#endif
        if (done < n)
            eq3_run(s, mr + done, exps + done, (int)(n - done), (int)last, dr ? dr + done * N : NULL,
                    gr ? gr + done : NULL, out + at + done, counts);
    }
}

static int eq3_wide(const pseq_shading_t *s)
{
#if HAVE_EQ3_AVX512
    return s->exposure_count <= 8 && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl");
#else
    (void)s;
    return 0;
#endif
}

static void add_stats(pseq_hdr_stats_t *stats, uint64_t pixels, const uint64_t counts[3])
{
    if (!stats)
        return;
    stats->pixels += pixels;
    stats->saturated += counts[0];
    stats->below_black += counts[1];
    stats->bad_exponents += counts[2];
}

void pseq_hdr_eq3_rows(const pseq_shading_t *s, const pseq_raw_frame_t *f, uint32_t y0, uint32_t y1, float *out,
                       pseq_hdr_stats_t *stats)
{
    uint64_t counts[3] = { 0, 0, 0 };
    int wide = eq3_wide(s);
    for (uint32_t y = y0; y < y1; y++)
        eq3_row(s, f, y, 0, f->width, wide, out, counts);
    add_stats(stats, (uint64_t)(y1 - y0) * f->width, counts);
}

void pseq_hdr_eq3_spans(const pseq_shading_t *s, const pseq_raw_frame_t *f, const uint32_t (*span)[2], float *out,
                        pseq_hdr_stats_t *stats)
{
    uint64_t counts[3] = { 0, 0, 0 }, pixels = 0;
    int wide = eq3_wide(s);
    for (uint32_t y = 0; y < f->height; y++) {
        uint32_t xa = span[y][0] & ~1u, xb = span[y][1] < f->width ? span[y][1] : f->width;
        if (xa < xb) {
            eq3_row(s, f, y, xa, xb, wide, out, counts);
            pixels += xb - xa;
        }
    }
    add_stats(stats, pixels, counts);
}

static inline float stack_sample(const pseq_exposure_stack_t *st, uint32_t j, size_t pixel)
{
    size_t at = (size_t)j * st->width * st->height + pixel;
    return st->sample_bits == 16 ? (float)((const uint16_t *)st->samples)[at] : (float)((const uint8_t *)st->samples)[at];
}

/* The exposure Eq. 2 picks for one pixel: the highest readout below
 * saturation; when all are saturated, the one with the largest k (the
 * shortest), whose value is a lower bound. */
static uint32_t eq2_choice(const pseq_shading_t *s, const pseq_exposure_stack_t *st, size_t pixel, int *saturated)
{
    uint32_t best = UINT32_MAX, shortest = 0;
    float best_raw = -1;
    for (uint32_t j = 0; j < st->exposure_count; j++) {
        float raw = stack_sample(st, j, pixel);
        if (s->k[j] > s->k[shortest])
            shortest = j;
        if (raw < s->saturation && raw > best_raw) {
            best_raw = raw;
            best = j;
        }
    }
    *saturated = best == UINT32_MAX;
    return *saturated ? shortest : best;
}

/* Eq. 2 for one pixel: E = X_ij / T_j, with k_j standing for 1/(T_j·gain). */
static float eq2_value(const pseq_shading_t *s, const pseq_exposure_stack_t *st, size_t pixel, uint64_t *saturated)
{
    int sat;
    uint32_t j = eq2_choice(s, st, pixel, &sat);
    *saturated += (uint64_t)sat;
    return pseq_shading_correct(s, stack_sample(st, j, pixel), j, pixel) * s->k[j];
}

void pseq_hdr_eq2_rows(const pseq_shading_t *s, const pseq_exposure_stack_t *st, uint32_t y0, uint32_t y1,
                       float *out, pseq_hdr_stats_t *stats)
{
    uint64_t sat = 0;
    for (uint32_t y = y0; y < y1; y++)
        for (uint32_t x = 0; x < st->width; x++) {
            size_t i = (size_t)y * st->width + x;
            out[i] = eq2_value(s, st, i, &sat);
        }
    if (stats) {
        stats->pixels += (uint64_t)(y1 - y0) * st->width;
        stats->saturated += sat;
    }
}

void pseq_hdr_debevec_rows(const pseq_shading_t *s, const pseq_exposure_stack_t *st, uint32_t y0, uint32_t y1,
                           float *out, pseq_hdr_stats_t *stats)
{
    const float half_range = 0.5f * (s->saturation - s->black);
    uint64_t sat = 0;
    for (uint32_t y = y0; y < y1; y++)
        for (uint32_t x = 0; x < st->width; x++) {
            size_t i = (size_t)y * st->width + x;
            double sum_w = 0, sum_wl = 0;
            for (uint32_t j = 0; j < st->exposure_count; j++) {
                float raw = stack_sample(st, j, i);
                if (raw >= s->saturation)
                    continue;
                /* The hat weight of Debevec–Malik on the signal the readout
                 * measured (a linear sensor's z − z_min after correction). */
                float c = pseq_shading_correct(s, raw, j, i);
                float wgt = fminf(c, s->saturation - s->black - c) / half_range;
                if (wgt <= 0 || c <= 0)
                    continue;
                sum_w += wgt;
                sum_wl += wgt * log((double)c * s->k[j]);
            }
            out[i] = sum_w > 0 ? (float)exp(sum_wl / sum_w) : eq2_value(s, st, i, &sat);
        }
    if (stats) {
        stats->pixels += (uint64_t)(y1 - y0) * st->width;
        stats->saturated += sat;
    }
}
