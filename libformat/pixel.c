/* pixel.c — pixel types of probe and volume records (spec/format.md §7):
 * IEEE binary16, binary32, shared-exponent RGB9E5 (as in
 * EXT_texture_shared_exponent) and Ward's RGBE (Graphics Gems II, "Real pixels"). */
#include <math.h>
#include <string.h>

#include "internal.h"
#include "pseq_pixel.h"

const char *pseq_pixel_type_name(uint32_t t)
{
    switch (t) {
    case PSEQ_PIXEL_HALF: return "half";
    case PSEQ_PIXEL_FLOAT: return "float";
    case PSEQ_PIXEL_RGB9E5: return "rgb9e5";
    case PSEQ_PIXEL_RGBE: return "rgbe";
    }
    return NULL;
}

pseq_result_t pseq_pixel_type_from_name(const char *name, uint32_t *t)
{
    for (uint32_t k = PSEQ_PIXEL_HALF; k <= PSEQ_PIXEL_RGBE; k++)
        if (name && strcmp(name, pseq_pixel_type_name(k)) == 0) {
            *t = k;
            return PSEQ_OK;
        }
    return PSEQ_ERR_UNSUPPORTED;
}

uint16_t pseq_float_to_half(float f)
{
    uint32_t x;
    memcpy(&x, &f, 4);
    uint32_t sign = (x >> 16) & 0x8000u;
    uint32_t e = (x >> 23) & 0xFFu;
    uint32_t m = x & 0x7FFFFFu;
    if (e == 0xFF) /* Inf or NaN (keep NaN quiet and non-zero) */
        return (uint16_t)(sign | 0x7C00u | (m ? 0x200u | (m >> 13) : 0));
    int32_t he = (int32_t)e - 127 + 15;
    if (he >= 0x1F) /* overflow */
        return (uint16_t)(sign | 0x7C00u);
    if (he <= 0) { /* subnormal half or zero */
        if (he < -10)
            return (uint16_t)sign;
        m |= 0x800000u;
        uint32_t shift = (uint32_t)(14 - he);
        uint32_t hm = m >> shift;
        uint32_t rem = m & ((1u << shift) - 1u), half = 1u << (shift - 1);
        if (rem > half || (rem == half && (hm & 1u)))
            hm++;
        return (uint16_t)(sign | hm);
    }
    uint32_t hm = m >> 13, rem = m & 0x1FFFu;
    uint32_t h = sign | ((uint32_t)he << 10) | hm;
    if (rem > 0x1000u || (rem == 0x1000u && (hm & 1u)))
        h++; /* may carry into the exponent, which is still correct rounding */
    return (uint16_t)h;
}

float pseq_half_to_float(uint16_t h)
{
    uint32_t sign = (uint32_t)(h & 0x8000u) << 16;
    uint32_t e = (h >> 10) & 0x1Fu;
    uint32_t m = h & 0x3FFu;
    uint32_t x;
    if (e == 0) {
        if (m == 0) {
            x = sign;
        } else { /* subnormal: normalise */
            int shift = 0;
            while (!(m & 0x400u)) {
                m <<= 1;
                shift++;
            }
            m &= 0x3FFu;
            x = sign | ((uint32_t)(127 - 15 + 1 - shift) << 23) | (m << 13);
        }
    } else if (e == 0x1F) {
        x = sign | 0x7F800000u | (m << 13);
    } else {
        x = sign | ((e - 15 + 127) << 23) | (m << 13);
    }
    float f;
    memcpy(&f, &x, 4);
    return f;
}

/* RGB9E5: 9-bit mantissas, 5-bit shared exponent, bias 15. */
static uint32_t rgb9e5_encode(const float *rgb)
{
    const double max = (double)(511.0 / 512.0) * 65536.0; /* (2^9-1)/2^9 · 2^(31-15) */
    double c[3];
    for (int i = 0; i < 3; i++) {
        double v = rgb[i];
        c[i] = v > 0 ? (v < max ? v : max) : 0; /* NaN and negatives become 0 */
    }
    double m = c[0] > c[1] ? c[0] : c[1];
    m = m > c[2] ? m : c[2];
    if (m <= 0)
        return 0;
    int e = (int)floor(log2(m));
    if (e < -16)
        e = -16;
    e += 16; /* biased: -15-1 .. */
    int exp_shared = e < 0 ? 0 : e;
    double denom = ldexp(1.0, exp_shared - 15 - 9);
    int maxm = (int)floor(m / denom + 0.5);
    if (maxm == 512) {
        denom *= 2;
        exp_shared++;
    }
    uint32_t out = (uint32_t)exp_shared << 27;
    for (int i = 0; i < 3; i++) {
        uint32_t q = (uint32_t)floor(c[i] / denom + 0.5);
        out |= (q > 511 ? 511 : q) << (9 * i);
    }
    return out;
}

static void rgb9e5_decode(uint32_t v, float *rgb)
{
    int e = (int)(v >> 27);
    double scale = ldexp(1.0, e - 15 - 9);
    for (int i = 0; i < 3; i++)
        rgb[i] = (float)(((v >> (9 * i)) & 0x1FFu) * scale);
}

/* RGBE: 8-bit mantissas and a shared exponent byte, bias 128 (Radiance). */
static void rgbe_encode(const float *rgb, uint8_t out[4])
{
    float c[3];
    for (int i = 0; i < 3; i++)
        c[i] = rgb[i] > 0 ? rgb[i] : 0;
    float m = c[0] > c[1] ? c[0] : c[1];
    m = m > c[2] ? m : c[2];
    if (!(m >= 1e-32f)) {
        memset(out, 0, 4);
        return;
    }
    if (m > 1.7e38f)
        m = 1.7e38f;
    int e;
    float scale = frexpf(m, &e) * 256.0f / m;
    for (int i = 0; i < 3; i++) {
        float q = c[i] * scale;
        out[i] = (uint8_t)(q < 255.0f ? q : 255.0f);
    }
    out[3] = (uint8_t)(e + 128);
}

static void rgbe_decode(const uint8_t in[4], float *rgb)
{
    if (in[3] == 0) {
        rgb[0] = rgb[1] = rgb[2] = 0;
        return;
    }
    /* Mid-point reconstruction, as in Radiance's colr_color. */
    float f = ldexpf(1.0f, (int)in[3] - (128 + 8));
    for (int i = 0; i < 3; i++)
        rgb[i] = ((float)in[i] + 0.5f) * f;
}

/* Half encoding of finite values with the F16C instruction, 8 at a time: the
 * same IEEE round-to-nearest-even as pseq_float_to_half, at a fraction of
 * its cost. Blocks holding Inf or NaN go through the scalar code, which
 * keeps its NaN payload rule. Returns how many values it converted. */
#if defined(__GNUC__) && defined(__x86_64__)
#include <cpuid.h>
#include <immintrin.h>
__attribute__((target("avx,f16c"))) static size_t halves_f16c(const float *src, size_t n, uint16_t *h)
{
    size_t i = 0;
    const __m256i exponent = _mm256_set1_epi32(0x7F800000);
    for (; i + 8 <= n; i += 8) {
        __m256 v = _mm256_loadu_ps(src + i);
        __m256i bits = _mm256_castps_si256(v);
        __m256 e = _mm256_castsi256_ps(_mm256_castps_si256(_mm256_and_ps(_mm256_castsi256_ps(bits),
                                                                        _mm256_castsi256_ps(exponent))));
        if (_mm256_movemask_ps(_mm256_cmp_ps(e, _mm256_castsi256_ps(exponent), _CMP_EQ_OQ)))
            for (size_t k = i; k < i + 8; k++)
                h[k] = pseq_float_to_half(src[k]);
        else
            _mm_storeu_si128((__m128i *)(void *)(h + i), _mm256_cvtps_ph(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC));
    }
    return i;
}

/* F16C from CPUID leaf 1 (ECX bit 29): clang's __builtin_cpu_supports does
 * not know "f16c"; "avx" also covers the OS saving the YMM registers. */
static int has_f16c(void)
{
    unsigned a, b, c, d;
    return __builtin_cpu_supports("avx") && __get_cpuid(1, &a, &b, &c, &d) && (c & bit_F16C);
}

static size_t halves_fast(const float *src, size_t n, uint16_t *h)
{
    /* Asked once: CPUID is a trap to the hypervisor in a virtual machine,
     * and assembly encodes a frame a few thousand texels at a time. */
    static int known = -1;
    int f16c = __atomic_load_n(&known, __ATOMIC_RELAXED);
    if (f16c < 0)
        __atomic_store_n(&known, f16c = has_f16c(), __ATOMIC_RELAXED);
    return f16c ? halves_f16c(src, n, h) : 0;
}
#else
static size_t halves_fast(const float *src, size_t n, uint16_t *h)
{
    (void)src, (void)n, (void)h;
    return 0;
}
#endif

pseq_result_t pseq_pixels_encode(uint32_t type, uint32_t channels, const float *src, size_t count, void *dst)
{
    if ((!src || !dst) && count)
        return PSEQ_ERR_INVALID_ARGUMENT;
    size_t n = count * channels;
    switch (type) {
    case PSEQ_PIXEL_FLOAT:
        memcpy(dst, src, n * sizeof(float));
        return PSEQ_OK;
    case PSEQ_PIXEL_HALF: {
        uint16_t *h = dst;
        for (size_t i = halves_fast(src, n, h); i < n; i++)
            h[i] = pseq_float_to_half(src[i]);
        return PSEQ_OK;
    }
    case PSEQ_PIXEL_RGB9E5: {
        if (channels != 3)
            return PSEQ_ERR_INVALID_ARGUMENT;
        uint8_t *o = dst;
        for (size_t i = 0; i < count; i++) {
            uint32_t v = rgb9e5_encode(src + 3 * i);
            memcpy(o + 4 * i, &v, 4);
        }
        return PSEQ_OK;
    }
    case PSEQ_PIXEL_RGBE: {
        if (channels != 3)
            return PSEQ_ERR_INVALID_ARGUMENT;
        uint8_t *o = dst;
        for (size_t i = 0; i < count; i++)
            rgbe_encode(src + 3 * i, o + 4 * i);
        return PSEQ_OK;
    }
    }
    return PSEQ_ERR_UNSUPPORTED;
}

pseq_result_t pseq_pixels_decode(uint32_t type, uint32_t channels, const void *src, size_t count, float *dst)
{
    if ((!src || !dst) && count)
        return PSEQ_ERR_INVALID_ARGUMENT;
    size_t n = count * channels;
    switch (type) {
    case PSEQ_PIXEL_FLOAT:
        memcpy(dst, src, n * sizeof(float));
        return PSEQ_OK;
    case PSEQ_PIXEL_HALF: {
        const uint16_t *h = src;
        for (size_t i = 0; i < n; i++)
            dst[i] = pseq_half_to_float(h[i]);
        return PSEQ_OK;
    }
    case PSEQ_PIXEL_RGB9E5: {
        if (channels != 3)
            return PSEQ_ERR_INVALID_ARGUMENT;
        const uint8_t *s = src;
        for (size_t i = 0; i < count; i++) {
            uint32_t v;
            memcpy(&v, s + 4 * i, 4);
            rgb9e5_decode(v, dst + 3 * i);
        }
        return PSEQ_OK;
    }
    case PSEQ_PIXEL_RGBE: {
        if (channels != 3)
            return PSEQ_ERR_INVALID_ARGUMENT;
        const uint8_t *s = src;
        for (size_t i = 0; i < count; i++)
            rgbe_decode(s + 4 * i, dst + 3 * i);
        return PSEQ_OK;
    }
    }
    return PSEQ_ERR_UNSUPPORTED;
}
