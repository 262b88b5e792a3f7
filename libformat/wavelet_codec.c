/* wavelet_codec.c — codec 1 of volume-coded records (pseq_codec.h): a
 * separable 3-D CDF 9/7 wavelet transform of a block of slices, uniform
 * quantization with a small dead zone, zigzag LEB128 integers and zstd.
 * The bitstream is spec/format.md §6.10.1; the encoder's choices (step,
 * levels, dead zone) are ours. */
#include "pseq_codec.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <zstd.h>

#define HEADER 56
#define MAX_LEVELS 5
#define DEAD_ZONE 0.1 /* a coefficient under (0.5 + DEAD_ZONE)·Δ quantizes to 0 */
#define FLOOR_FRACTION 1e-3 /* log coding's ε, of the block's mean */

/* JPEG 2000's irreversible 9/7 lifting, normalised to be nearly orthonormal
 * (synthesis norms 0.99 and 1.02), so that one step serves every subband. */
static const double ALPHA = -1.586134342059924, BETA = -0.052980118572961, GAMMA = 0.882911075530934,
                    DELTA = 0.443506852043971, KAPPA = 1.230174104914001;

/* One line of length n ≥ 2 at `stride`: s (⌈n/2⌉ low-pass) then d. */
static void lift_forward(float *x, size_t n, size_t stride, double *t)
{
    size_t ns = (n + 1) / 2, nd = n / 2;
    double *s = t, *d = t + ns;
    for (size_t i = 0; i < ns; i++)
        s[i] = x[2 * i * stride];
    for (size_t i = 0; i < nd; i++)
        d[i] = x[(2 * i + 1) * stride];
#define S(i) s[(i) < ns ? (i) : ns - 1]
#define D(i) d[(i) < nd ? (i) : nd - 1]
    for (size_t i = 0; i < nd; i++)
        d[i] += ALPHA * (s[i] + S(i + 1));
    for (size_t i = 0; i < ns; i++)
        s[i] += BETA * ((i ? d[i - 1] : d[0]) + D(i));
    for (size_t i = 0; i < nd; i++)
        d[i] += GAMMA * (s[i] + S(i + 1));
    for (size_t i = 0; i < ns; i++)
        s[i] += DELTA * ((i ? d[i - 1] : d[0]) + D(i));
    for (size_t i = 0; i < ns; i++)
        x[i * stride] = (float)(s[i] * (M_SQRT2 / KAPPA));
    for (size_t i = 0; i < nd; i++)
        x[(ns + i) * stride] = (float)(d[i] * (KAPPA / M_SQRT2));
}

static void lift_inverse(float *x, size_t n, size_t stride, double *t)
{
    size_t ns = (n + 1) / 2, nd = n / 2;
    double *s = t, *d = t + ns;
    for (size_t i = 0; i < ns; i++)
        s[i] = x[i * stride] / (M_SQRT2 / KAPPA);
    for (size_t i = 0; i < nd; i++)
        d[i] = x[(ns + i) * stride] / (KAPPA / M_SQRT2);
    for (size_t i = 0; i < ns; i++)
        s[i] -= DELTA * ((i ? d[i - 1] : d[0]) + D(i));
    for (size_t i = 0; i < nd; i++)
        d[i] -= GAMMA * (s[i] + S(i + 1));
    for (size_t i = 0; i < ns; i++)
        s[i] -= BETA * ((i ? d[i - 1] : d[0]) + D(i));
    for (size_t i = 0; i < nd; i++)
        d[i] -= ALPHA * (s[i] + S(i + 1));
#undef S
#undef D
    for (size_t i = 0; i < ns; i++)
        x[2 * i * stride] = (float)s[i];
    for (size_t i = 0; i < nd; i++)
        x[(2 * i + 1) * stride] = (float)d[i];
}

struct dims {
    size_t w, h, s;
    uint32_t levels_xy, levels_z;
};

static size_t halve(size_t n, uint32_t level)
{
    for (uint32_t l = 0; l < level; l++)
        n = (n + 1) / 2;
    return n;
}

/* Lines of one axis of the corner (nx, ny, nz) of a channel array. */
static void each_line(float *a, const struct dims *g, int axis, size_t nx, size_t ny, size_t nz, int inverse,
                      double *t)
{
    size_t plane = g->w * g->h;
    void (*f)(float *, size_t, size_t, double *) = inverse ? lift_inverse : lift_forward;
    if (axis == 0)
        for (size_t z = 0; z < nz; z++)
            for (size_t y = 0; y < ny; y++)
                f(a + z * plane + y * g->w, nx, 1, t);
    else if (axis == 1)
        for (size_t z = 0; z < nz; z++)
            for (size_t x = 0; x < nx; x++)
                f(a + z * plane + x, ny, g->w, t);
    else
        for (size_t y = 0; y < ny; y++)
            for (size_t x = 0; x < nx; x++)
                f(a + y * g->w + x, nz, plane, t);
}

/* §6.10.1: levels in turn, axes x, y, z forward (reverse order inverse). */
static void transform(float *a, const struct dims *g, int inverse, double *t)
{
    uint32_t L = g->levels_xy > g->levels_z ? g->levels_xy : g->levels_z;
    for (uint32_t k = 0; k < L; k++) {
        uint32_t l = inverse ? L - 1 - k : k;
        size_t nx = halve(g->w, l), ny = halve(g->h, l), nz = halve(g->s, l);
        int use[3] = { nx >= 2 && l < g->levels_xy, ny >= 2 && l < g->levels_xy, nz >= 2 && l < g->levels_z };
        for (int q = 0; q < 3; q++) {
            int axis = inverse ? 2 - q : q;
            if (use[axis])
                each_line(a, g, axis, nx, ny, nz, inverse, t);
        }
    }
}

static uint32_t auto_levels(size_t n)
{
    uint32_t l = 0;
    while (l < MAX_LEVELS && (n >> (l + 1)) >= 2)
        l++;
    return l;
}

/* Channel weights f_c of the step (§6.10.1). */
static double channel_factor(int colour, uint32_t c)
{
    static const double ycocg[3] = { 0.57735026918962576, 0.70710678118654752, 0.57735026918962576 };
    return colour ? ycocg[c] : 1.0;
}

/* §6.10.1 tone: with a floor ε > 0 the coded values are log(v + ε), so
 * the quantization error is relative, as bright sources and dim walls both
 * need; decoded values are exp(c) − ε, never below 0. */
static void to_log(float *v, size_t n, double floor)
{
    if (floor > 0)
        for (size_t i = 0; i < n; i++)
            v[i] = (float)log((v[i] > 0 ? v[i] : 0) + floor);
}

static void from_log(float *v, size_t n, double floor)
{
    if (floor > 0)
        for (size_t i = 0; i < n; i++) {
            double x = exp(v[i]) - floor;
            v[i] = (float)(x > 0 ? x : 0);
        }
}

/* Interleaved pixels → planar channels (with YCoCg), and back. */
static void to_planes(const float *px, size_t n, uint32_t channels, int colour, float *planes)
{
    for (size_t i = 0; i < n; i++) {
        const float *p = px + i * channels;
        if (colour) {
            planes[i] = 0.25f * (p[0] + 2 * p[1] + p[2]);
            planes[n + i] = 0.5f * (p[0] - p[2]);
            planes[2 * n + i] = 0.25f * (-p[0] + 2 * p[1] - p[2]);
        } else {
            for (uint32_t c = 0; c < channels; c++)
                planes[c * n + i] = p[c];
        }
    }
}

static void from_planes(const float *planes, size_t n, uint32_t channels, int colour, float *px)
{
    for (size_t i = 0; i < n; i++) {
        float *p = px + i * channels;
        if (colour) {
            float y = planes[i], co = planes[n + i], cg = planes[2 * n + i];
            p[0] = y + co - cg;
            p[1] = y + cg;
            p[2] = y - co - cg;
        } else {
            for (uint32_t c = 0; c < channels; c++)
                p[c] = planes[c * n + i];
        }
    }
}

static int64_t quantize(float c, double step)
{
    double r = fabs(c) / step;
    if (r < 0.5 + DEAD_ZONE)
        return 0;
    int64_t q = (int64_t)floor(r + 0.5);
    return c < 0 ? -q : q;
}

/* Relative RMSE of the block decoded from coefficients `coef` quantized with
 * `step`; `work` and `px` are scratch. */
static double trial_error(const float *block, const float *coef, size_t n, uint32_t channels, int colour,
                          double floor, const struct dims *g, double step, float *work, float *px, double *t)
{
    for (uint32_t c = 0; c < channels; c++) {
        double dc = step * channel_factor(colour, c);
        for (size_t i = 0; i < n; i++)
            work[c * n + i] = (float)(quantize(coef[c * n + i], dc) * dc);
        transform(work + c * n, g, 1, t);
    }
    from_planes(work, n, channels, colour, px);
    from_log(px, n * channels, floor);
    double e = 0, s = 0;
    for (size_t i = 0; i < n * channels; i++) {
        double d = (double)px[i] - block[i];
        e += d * d;
        s += (double)block[i] * block[i];
    }
    return s > 0 ? sqrt(e / s) : 0;
}

static size_t put_varint(uint8_t *o, uint64_t v)
{
    size_t n = 0;
    while (v >= 0x80) {
        o[n++] = (uint8_t)(v | 0x80);
        v >>= 7;
    }
    o[n++] = (uint8_t)v;
    return n;
}

static void wr32(uint8_t *p, uint32_t v)
{
    memcpy(p, &v, 4);
}
static void wr64(uint8_t *p, uint64_t v)
{
    memcpy(p, &v, 8);
}
static uint32_t rd32(const uint8_t *p)
{
    uint32_t v;
    memcpy(&v, p, 4);
    return v;
}
static uint64_t rd64(const uint8_t *p)
{
    uint64_t v;
    memcpy(&v, p, 8);
    return v;
}

pseq_result_t pseq_wavelet_encode(const float *block, uint32_t width, uint32_t height, uint32_t channels,
                                  uint32_t slices, const pseq_wavelet_options_t *o, uint8_t **bytes, size_t *size,
                                  double *error, double *step_used)
{
    *bytes = NULL;
    *size = 0;
    if (!block || !o || o->size != sizeof *o || width == 0 || height == 0 || slices == 0 || channels == 0 ||
        channels > 4 || (o->step <= 0 && !(o->error > 0)) || !isfinite(o->step) || o->levels_xy > MAX_LEVELS ||
        o->levels_z > MAX_LEVELS)
        return PSEQ_ERR_INVALID_ARGUMENT;
    int colour = o->colour && channels == 3;
    size_t n = (size_t)width * height * slices, maxdim = width > height ? width : height;
    maxdim = maxdim > slices ? maxdim : slices;
    struct dims g = { width, height, slices, o->levels_xy ? o->levels_xy : auto_levels(width < height ? width : height),
                      o->levels_z ? o->levels_z : auto_levels(slices) };
    float *coef = malloc(n * channels * sizeof(float)), *work = malloc(n * channels * sizeof(float));
    float *px = malloc(n * channels * sizeof(float));
    double *t = malloc(maxdim * sizeof(double));
    uint8_t *stream = NULL;
    float *sanitized = NULL;
    pseq_result_t rc = coef && work && px && t ? PSEQ_OK : PSEQ_ERR_OUT_OF_MEMORY;
    if (rc)
        goto done;
    /* Non-finite values (a simulator's or sensor's glitches) code as 0, and
     * the error is measured against that. */
    size_t dirty = 0;
    for (size_t i = 0; i < n * channels; i++)
        dirty += !isfinite(block[i]);
    if (dirty) {
        if (!(sanitized = malloc(n * channels * sizeof(float)))) {
            rc = PSEQ_ERR_OUT_OF_MEMORY;
            goto done;
        }
        for (size_t i = 0; i < n * channels; i++)
            sanitized[i] = isfinite(block[i]) ? block[i] : 0.0f;
        block = sanitized;
    }
    /* The floor: ε = FLOOR_FRACTION of the mean for non-negative blocks
     * (radiance), linear coding otherwise or when asked. */
    double floor = 0, total = 0;
    int negative = 0;
    for (size_t i = 0; i < n * channels; i++) {
        total += block[i];
        negative |= block[i] < 0;
    }
    if (o->tone == PSEQ_WAVELET_LOG || (o->tone == PSEQ_WAVELET_AUTO && !negative))
        floor = total > 0 ? FLOOR_FRACTION * total / (n * channels) : 1e-6;
    float *tone = px;
    memcpy(tone, block, n * channels * sizeof(float));
    to_log(tone, n * channels, floor);
    to_planes(tone, n, channels, colour, coef);
    for (uint32_t c = 0; c < channels; c++)
        transform(coef + c * n, &g, 0, t);

    /* The step: given, or the largest (by bisection on its logarithm) whose
     * error stays within the target, from a guess scaled by the
     * coefficients' own size. */
    double step = o->step, err;
    if (step <= 0) {
        double energy = 0;
        for (size_t i = 0; i < n * channels; i++)
            energy += (double)coef[i] * coef[i];
        double rms = sqrt(energy / (n * channels));
        if (rms == 0) {
            step = 1;
        } else {
            double lo = log(o->error * rms * 3.4641 / 4096), hi = log(o->error * rms * 3.4641 * 64);
            double best = exp(lo);
            for (int it = 0; it < 18; it++) {
                double mid = 0.5 * (lo + hi);
                if (trial_error(block, coef, n, channels, colour, floor, &g, exp(mid), work, px, t) <= o->error) {
                    best = exp(mid);
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            step = best;
        }
    }
    err = trial_error(block, coef, n, channels, colour, floor, &g, step, work, px, t);
    if (!(step > 0) || !isfinite(step) || !isfinite(err)) {
        rc = PSEQ_ERR_INVALID_ARGUMENT;
        goto done;
    }

    /* Coefficient stream: zigzag LEB128 per channel, then one zstd frame. */
    stream = malloc(n * channels * 10);
    if (!stream) {
        rc = PSEQ_ERR_OUT_OF_MEMORY;
        goto done;
    }
    size_t used = 0;
    for (uint32_t c = 0; c < channels; c++) {
        double dc = step * channel_factor(colour, c);
        for (size_t i = 0; i < n; i++) {
            int64_t q = quantize(coef[c * n + i], dc);
            used += put_varint(stream + used, q >= 0 ? (uint64_t)q << 1 : ((uint64_t)(-(q + 1)) << 1) | 1);
        }
    }
    size_t bound = ZSTD_compressBound(used);
    uint8_t *out = malloc(HEADER + bound);
    if (!out) {
        rc = PSEQ_ERR_OUT_OF_MEMORY;
        goto done;
    }
    /* With the frame's own checksum, so damage is found by the decoder too. */
    ZSTD_CCtx *z = ZSTD_createCCtx();
    size_t packed = z ? ZSTD_CCtx_setParameter(z, ZSTD_c_compressionLevel, o->zstd_level ? o->zstd_level : 9) : 1;
    if (z && !ZSTD_isError(packed))
        packed = ZSTD_CCtx_setParameter(z, ZSTD_c_checksumFlag, 1);
    if (z && !ZSTD_isError(packed))
        packed = ZSTD_compress2(z, out + HEADER, bound, stream, used);
    ZSTD_freeCCtx(z);
    if (!z || ZSTD_isError(packed)) {
        free(out);
        rc = z ? PSEQ_ERR_COMPRESS : PSEQ_ERR_OUT_OF_MEMORY;
        goto done;
    }
    memset(out, 0, HEADER);
    wr32(out + 0, 1);
    wr32(out + 4, g.levels_xy);
    wr32(out + 8, g.levels_z);
    wr32(out + 12, (uint32_t)colour);
    memcpy(out + 16, &step, 8);
    wr32(out + 24, channels);
    wr32(out + 28, slices);
    wr32(out + 32, width);
    wr32(out + 36, height);
    wr64(out + 40, used);
    memcpy(out + 48, &floor, 8);
    *bytes = out;
    *size = HEADER + packed;
    if (error)
        *error = err;
    if (step_used)
        *step_used = step;
done:
    free(sanitized);
    free(coef);
    free(work);
    free(px);
    free(t);
    free(stream);
    return rc;
}

pseq_result_t pseq_wavelet_decode(const uint8_t *bytes, size_t size, uint32_t width, uint32_t height,
                                  uint32_t channels, uint32_t slices, float *out)
{
    if (!bytes || !out || size < HEADER)
        return PSEQ_ERR_CORRUPT;
    double step, floor;
    memcpy(&step, bytes + 16, 8);
    memcpy(&floor, bytes + 48, 8);
    uint32_t lxy = rd32(bytes + 4), lz = rd32(bytes + 8), colour = rd32(bytes + 12);
    uint64_t used = rd64(bytes + 40);
    size_t n = (size_t)width * height * slices, maxdim = width > height ? width : height;
    maxdim = maxdim > slices ? maxdim : slices;
    if (rd32(bytes) != 1 || lxy > MAX_LEVELS || lz > MAX_LEVELS || colour > 1 || (colour && channels != 3) ||
        !(step > 0) || !isfinite(step) || rd32(bytes + 24) != channels || rd32(bytes + 28) != slices ||
        rd32(bytes + 32) != width || rd32(bytes + 36) != height || !(floor >= 0) || !isfinite(floor) ||
        used < n * channels || used > n * channels * 10)
        return PSEQ_ERR_CORRUPT;
    unsigned long long content = ZSTD_getFrameContentSize(bytes + HEADER, size - HEADER);
    if (content != used)
        return PSEQ_ERR_CORRUPT;
    uint8_t *stream = malloc(used);
    float *planes = malloc(n * channels * sizeof(float));
    double *t = malloc(maxdim * sizeof(double));
    pseq_result_t rc = stream && planes && t ? PSEQ_OK : PSEQ_ERR_OUT_OF_MEMORY;
    if (!rc) {
        size_t got = ZSTD_decompress(stream, used, bytes + HEADER, size - HEADER);
        if (ZSTD_isError(got) || got != used)
            rc = PSEQ_ERR_DECOMPRESS;
    }
    struct dims g = { width, height, slices, lxy, lz };
    size_t at = 0;
    for (uint32_t c = 0; c < channels && !rc; c++) {
        double dc = step * channel_factor((int)colour, c);
        for (size_t i = 0; i < n && !rc; i++) {
            uint64_t v = 0;
            int shift = 0;
            for (;;) {
                if (at >= used || shift > 63) {
                    rc = PSEQ_ERR_CORRUPT;
                    break;
                }
                uint8_t b = stream[at++];
                v |= (uint64_t)(b & 0x7F) << shift;
                shift += 7;
                if (!(b & 0x80))
                    break;
            }
            int64_t q = (v & 1) ? -(int64_t)(v >> 1) - 1 : (int64_t)(v >> 1);
            planes[c * n + i] = (float)(q * dc);
        }
        if (!rc)
            transform(planes + c * n, &g, 1, t);
    }
    if (!rc && at != used)
        rc = PSEQ_ERR_CORRUPT;
    if (!rc) {
        from_planes(planes, n, channels, (int)colour, out);
        from_log(out, n * channels, floor);
    }
    free(stream);
    free(planes);
    free(t);
    return rc;
}
