/* env_batch_avx2.c — the bracketing of pseq_environment1d_batch in AVX2
 * lanes, four lookups at a time (spec/environment1d.md §4–§5): placement,
 * direction → latlong or octahedral (u, v) with vecmath.h's polynomial
 * atan, the bilinear footprint with its borders, and for reprojected
 * lookups with one camera direction the ray's axis projection and σ,
 * leaving only the slice search itself (env_bracket) to each lookup.
 *
 * Profiled (perf record on bench-env1d's coherent batch, the blend's stall
 * fixed) this arithmetic done one lookup at a time was over half of a
 * lookup; the footprint's wrap took an integer division per tap.
 * Each lane performs the scalar path's double operations in its order —
 * products and sums as written there, IEEE division and square root, no FMA
 * (not enabled by this target, and -std=c11 does not contract) — so a lane
 * returns the bits one lookup at a time returns (tests/render/
 * test-env-batch, test-env-position). Keep this file in step with env1d.c,
 * env_position.h, vecmath.h's pseq_*_position_fast and texel.h's
 * texel_footprint. */
#include <float.h>
#include <string.h>

#include "env_batch.h"
#include "env_internal.h"
#include "env_position.h"
#include "libformat/util/vecmath.h"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>

#define AVX2 __attribute__((target("avx2,f16c")))

int env_bracket4_avx2_applies(const pseq_env_volume_t *v)
{
    return v->rec.mapping == PSEQ_MAP_LATLONG || v->rec.mapping == PSEQ_MAP_OCTAHEDRAL;
}

AVX2 static inline __m256d set1(double x)
{
    return _mm256_set1_pd(x);
}

/* copysign(a, s) and (double)signbit(x), lane by lane. */
AVX2 static inline __m256d copysign4(__m256d a, __m256d s)
{
    const __m256d sign = set1(-0.0);
    return _mm256_or_pd(_mm256_andnot_pd(sign, a), _mm256_and_pd(sign, s));
}

AVX2 static inline __m256d signbit4(__m256d x)
{
    const __m256i sign = _mm256_set1_epi64x(INT64_MIN);
    __m256i set = _mm256_cmpeq_epi64(_mm256_and_si256(_mm256_castpd_si256(x), sign), sign);
    return _mm256_and_pd(_mm256_castsi256_pd(set), set1(1.0));
}

/* pseq_atan01_fast (vecmath.h), the same Estrin scheme. */
AVX2 static inline __m256d atan01_4(__m256d t)
{
    __m256d t2 = _mm256_mul_pd(t, t), t4 = _mm256_mul_pd(t2, t2), t8 = _mm256_mul_pd(t4, t4);
    __m256d p01 = _mm256_sub_pd(set1(0.9999998863818209), _mm256_mul_pd(set1(0.33332597022106575), t2));
    __m256d p23 = _mm256_sub_pd(set1(0.19985906674998108), _mm256_mul_pd(set1(0.1416122856916221), t2));
    __m256d p45 = _mm256_sub_pd(set1(0.10498943810111847), _mm256_mul_pd(set1(0.07234852713128975), t2));
    __m256d p67 = _mm256_sub_pd(set1(0.0397811693375975), _mm256_mul_pd(set1(0.014401324527608644), t2));
    __m256d p03 = _mm256_add_pd(p01, _mm256_mul_pd(p23, t4)), p47 = _mm256_add_pd(p45, _mm256_mul_pd(p67, t4));
    __m256d tail = _mm256_add_pd(p47, _mm256_mul_pd(t8, set1(0.002456716153295596)));
    return _mm256_mul_pd(t, _mm256_add_pd(p03, _mm256_mul_pd(t8, tail)));
}

/* pseq_atan2_fast (vecmath.h). maxpd/minpd keep the ternaries' operand
 * order: max(a, b) is a > b ? a : b. */
AVX2 static inline __m256d atan2_4(__m256d y, __m256d x)
{
    const __m256d sign = set1(-0.0);
    __m256d ax = _mm256_andnot_pd(sign, x), ay = _mm256_andnot_pd(sign, y);
    __m256d mx = _mm256_max_pd(ax, ay), mn = _mm256_min_pd(ay, ax);
    __m256d t = _mm256_and_pd(_mm256_div_pd(mn, mx), _mm256_cmp_pd(mx, _mm256_setzero_pd(), _CMP_GT_OQ));
    __m256d a = atan01_4(t);
    __m256d swap = _mm256_and_pd(_mm256_cmp_pd(ay, ax, _CMP_GT_OQ), set1(1.0));
    a = _mm256_add_pd(_mm256_mul_pd(swap, set1(0.5 * PSEQ_PI)),
                      _mm256_mul_pd(_mm256_sub_pd(set1(1.0), _mm256_mul_pd(set1(2.0), swap)), a));
    a = _mm256_add_pd(_mm256_mul_pd(signbit4(x), set1(PSEQ_PI)), copysign4(a, x));
    return copysign4(a, y);
}

/* env_position_clamp: x < 0 ? 0 : x > 1 ? 1 : x. */
AVX2 static inline __m256d clamp01(__m256d x)
{
    return _mm256_min_pd(set1(1.0), _mm256_max_pd(_mm256_setzero_pd(), x));
}

AVX2 static inline __m256d dot4(const __m256d a[3], const __m256d b[3])
{
    return _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(a[0], b[0]), _mm256_mul_pd(a[1], b[1])),
                         _mm256_mul_pd(a[2], b[2]));
}

/* env_position for latlong: pseq_latlong_position_fast, clamped. */
AVX2 static inline void latlong_position4(const __m256d d[3], __m256d *u, __m256d *v)
{
    __m256d h = _mm256_sqrt_pd(_mm256_add_pd(_mm256_mul_pd(d[0], d[0]), _mm256_mul_pd(d[2], d[2])));
    *u = clamp01(_mm256_sub_pd(set1(0.5), _mm256_mul_pd(atan2_4(d[0], d[2]), set1(0.5 / PSEQ_PI))));
    *v = clamp01(_mm256_sub_pd(set1(0.5), _mm256_mul_pd(atan2_4(d[1], h), set1(1.0 / PSEQ_PI))));
}

/* env_position for octahedral: pseq_octahedral_position_fast, clamped. */
AVX2 static inline void octahedral_position4(const __m256d d[3], __m256d *u, __m256d *v)
{
    const __m256d sign = set1(-0.0), one = set1(1.0);
    __m256d inv = _mm256_div_pd(one, _mm256_sqrt_pd(dot4(d, d)));
    __m256d x = _mm256_mul_pd(_mm256_andnot_pd(sign, d[0]), inv), y = _mm256_mul_pd(_mm256_andnot_pd(sign, d[1]), inv);
    __m256d z = _mm256_mul_pd(_mm256_andnot_pd(sign, d[2]), inv);
    __m256d r = _mm256_sqrt_pd(
        _mm256_div_pd(_mm256_add_pd(_mm256_mul_pd(x, x), _mm256_mul_pd(y, y)), _mm256_add_pd(one, z)));
    __m256d mx = _mm256_max_pd(x, y), mn = _mm256_min_pd(y, x);
    __m256d t = _mm256_and_pd(_mm256_div_pd(mn, mx), _mm256_cmp_pd(mx, _mm256_setzero_pd(), _CMP_GT_OQ));
    __m256d phi = _mm256_mul_pd(atan01_4(t), set1(2 / PSEQ_PI));
    __m256d flip = _mm256_and_pd(_mm256_cmp_pd(x, y, _CMP_LT_OQ), one);
    phi = _mm256_add_pd(flip, _mm256_mul_pd(_mm256_sub_pd(one, _mm256_mul_pd(set1(2.0), flip)), phi));
    __m256d bb = _mm256_mul_pd(phi, r), aa = _mm256_sub_pd(r, bb);
    /* lower hemisphere: (aa, bb) → (1 − bb, 1 − aa) */
    __m256d k = _mm256_mul_pd(signbit4(d[2]), _mm256_sub_pd(_mm256_sub_pd(one, aa), bb));
    aa = _mm256_add_pd(aa, k), bb = _mm256_add_pd(bb, k);
    *u = clamp01(_mm256_mul_pd(set1(0.5), _mm256_add_pd(copysign4(aa, d[0]), one)));
    *v = clamp01(_mm256_mul_pd(set1(0.5), _mm256_sub_pd(one, copysign4(bb, d[1]))));
}

AVX2 void env_position4_avx2(uint32_t mapping, const double *d, double u[4], double v[4])
{
    __m256d dd[3], uu, vv;
    for (int k = 0; k < 3; k++)
        dd[k] = _mm256_set_pd(d[9 + k], d[6 + k], d[3 + k], d[k]);
    if (mapping == PSEQ_MAP_LATLONG)
        latlong_position4(dd, &uu, &vv);
    else
        octahedral_position4(dd, &uu, &vv);
    _mm256_storeu_pd(u, uu);
    _mm256_storeu_pd(v, vv);
}


/* texel_footprint's latlong rows: a tap beyond a pole is the edge row, half
 * a turn round (shift: W/2 for even W, added to that tap's column). */
AVX2 static inline __m128i fold_row(__m128i y, int32_t h, int32_t half_turn, __m128i *shift)
{
    __m128i below = _mm_cmpgt_epi32(_mm_setzero_si128(), y), above = _mm_cmpgt_epi32(y, _mm_set1_epi32(h - 1));
    __m128i r = _mm_blendv_epi8(y, _mm_sub_epi32(_mm_set1_epi32(-1), y), below);
    r = _mm_blendv_epi8(r, _mm_sub_epi32(_mm_set1_epi32(2 * h - 1), y), above);
    r = _mm_min_epi32(_mm_max_epi32(r, _mm_setzero_si128()), _mm_set1_epi32(h - 1));
    *shift = _mm_and_si128(_mm_or_si128(below, above), _mm_set1_epi32(half_turn));
    return r;
}

/* A column in [−1, 2W) onto [0, W): what xs % W (then + W if negative)
 * gives for these columns (u ∈ [0, 1] puts x0 ≥ −1 and x1 + W/2 < 2W). */
AVX2 static inline __m128i wrap_column(__m128i x, int32_t w)
{
    __m128i W = _mm_set1_epi32(w);
    x = _mm_add_epi32(x, _mm_and_si128(_mm_cmpgt_epi32(_mm_setzero_si128(), x), W));
    return _mm_sub_epi32(x, _mm_andnot_si128(_mm_cmpgt_epi32(W, x), W));
}

/* texel_fold_octahedral on four taps: across a vertical edge, then a
 * horizontal one (from the first fold's result), then clamped. */
AVX2 static inline void fold_octahedral(__m128i *x, __m128i *y, int32_t w, int32_t h)
{
    __m128i zero = _mm_setzero_si128(), m1 = _mm_set1_epi32(-1);
    __m128i lx = _mm_cmpgt_epi32(zero, *x), gx = _mm_cmpgt_epi32(*x, _mm_set1_epi32(w - 1));
    __m128i xa = _mm_blendv_epi8(*x, _mm_sub_epi32(m1, *x), lx);
    xa = _mm_blendv_epi8(xa, _mm_sub_epi32(_mm_set1_epi32(2 * w - 1), *x), gx);
    __m128i ya = _mm_blendv_epi8(*y, _mm_sub_epi32(_mm_set1_epi32(h - 1), *y), _mm_or_si128(lx, gx));
    __m128i ly = _mm_cmpgt_epi32(zero, ya), gy = _mm_cmpgt_epi32(ya, _mm_set1_epi32(h - 1));
    __m128i yb = _mm_blendv_epi8(ya, _mm_sub_epi32(m1, ya), ly);
    yb = _mm_blendv_epi8(yb, _mm_sub_epi32(_mm_set1_epi32(2 * h - 1), ya), gy);
    __m128i xb = _mm_blendv_epi8(xa, _mm_sub_epi32(_mm_set1_epi32(w - 1), xa), _mm_or_si128(ly, gy));
    *x = _mm_min_epi32(_mm_max_epi32(xb, zero), _mm_set1_epi32(w - 1));
    *y = _mm_min_epi32(_mm_max_epi32(yb, zero), _mm_set1_epi32(h - 1));
}

AVX2 int env_bracket4_avx2(const pseq_env1d_t *e, const double *P, const double *d, env_lane_t out[4])
{
    const pseq_env_volume_t *v = pseq_env1d_volume(e);
    const double *m, *T;
    double inv_scale;
    env1d_frame(e, &m, &T, &inv_scale);
    /* lanes i = 0..3 of points and directions */
    __m256d p[3], dd[3];
    for (int k = 0; k < 3; k++) {
        p[k] = _mm256_set_pd(P[9 + k], P[6 + k], P[3 + k], P[k]);
        dd[k] = _mm256_set_pd(d[9 + k], d[6 + k], d[3 + k], d[k]);
    }
    /* env1d_to_volume: x_v = Rᵀ(x − T)·inv_scale, d_v = Rᵀd normalised */
    __m256d a[3] = { _mm256_sub_pd(p[0], set1(T[0])), _mm256_sub_pd(p[1], set1(T[1])),
                     _mm256_sub_pd(p[2], set1(T[2])) };
    __m256d pv[3], dv[3];
    for (int k = 0; k < 3; k++) {
        __m256d s = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(set1(m[k]), a[0]), _mm256_mul_pd(set1(m[3 + k]), a[1])),
                                  _mm256_mul_pd(set1(m[6 + k]), a[2]));
        pv[k] = _mm256_mul_pd(s, set1(inv_scale));
        dv[k] = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(set1(m[k]), dd[0]), _mm256_mul_pd(set1(m[3 + k]), dd[1])),
                              _mm256_mul_pd(set1(m[6 + k]), dd[2]));
    }
    __m256d n2 = dot4(dv, dv);
    /* env_position's polynomial needs 0 < |d|² ≤ DBL_MAX (before and so
     * after normalising); anything else goes the scalar way */
    __m256d ok = _mm256_and_pd(_mm256_cmp_pd(n2, _mm256_setzero_pd(), _CMP_GT_OQ),
                               _mm256_cmp_pd(n2, set1(DBL_MAX), _CMP_LE_OQ));
    if (_mm256_movemask_pd(ok) != 0xf)
        return 0;
    __m256d n = _mm256_sqrt_pd(n2);
    for (int k = 0; k < 3; k++)
        dv[k] = _mm256_div_pd(dv[k], n);
    int latlong = v->rec.mapping == PSEQ_MAP_LATLONG;
    __m256d u, w;
    if (latlong)
        latlong_position4(dv, &u, &w);
    else
        octahedral_position4(dv, &u, &w);
    /* texel_footprint */
    uint32_t width = v->rec.width, height = v->rec.height;
    __m256d x = _mm256_sub_pd(_mm256_mul_pd(u, set1((double)width)), set1(0.5));
    __m256d y = _mm256_sub_pd(_mm256_mul_pd(w, set1((double)height)), set1(0.5));
    __m256d xf = _mm256_floor_pd(x), yf = _mm256_floor_pd(y);
    __m128 fx = _mm256_cvtpd_ps(_mm256_sub_pd(x, xf)), fy = _mm256_cvtpd_ps(_mm256_sub_pd(y, yf));
    __m128 one = _mm_set1_ps(1.0f), gx = _mm_sub_ps(one, fx), gy = _mm_sub_ps(one, fy);
    __m128 wt[4] = { _mm_mul_ps(gx, gy), _mm_mul_ps(fx, gy), _mm_mul_ps(gx, fy), _mm_mul_ps(fx, fy) };
    __m128i x0 = _mm256_cvttpd_epi32(xf), y0 = _mm256_cvttpd_epi32(yf);
    __m128i x1 = _mm_add_epi32(x0, _mm_set1_epi32(1)), y1 = _mm_add_epi32(y0, _mm_set1_epi32(1));
    __m128i cols[4] = { x0, x1, x0, x1 }, rows[4] = { y0, y0, y1, y1 };
    if (latlong) {
        int32_t half_turn = width & 1 ? 0 : (int32_t)(width / 2);
        __m128i s0, s1;
        rows[0] = rows[1] = fold_row(y0, (int32_t)height, half_turn, &s0);
        rows[2] = rows[3] = fold_row(y1, (int32_t)height, half_turn, &s1);
        __m128i shift[4] = { s0, s0, s1, s1 };
        for (int t = 0; t < 4; t++)
            cols[t] = wrap_column(_mm_add_epi32(cols[t], shift[t]), (int32_t)width);
    } else {
        for (int t = 0; t < 4; t++)
            fold_octahedral(&cols[t], &rows[t], (int32_t)width, (int32_t)height);
    }
    for (int t = 0; t < 4; t++) {
        /* index = row·W + column, in 64 bits */
        __m256i idx = _mm256_add_epi64(_mm256_mul_epu32(_mm256_cvtepu32_epi64(rows[t]), _mm256_set1_epi64x(width)),
                                       _mm256_cvtepu32_epi64(cols[t]));
        uint64_t ix[4];
        float wf[4];
        _mm256_storeu_si256((__m256i *)(void *)ix, idx);
        _mm_storeu_ps(wf, wt[t]);
        for (int i = 0; i < 4; i++) {
            out[i].f.index[t] = (size_t)ix[i];
            out[i].f.weight[t] = wf[i];
        }
    }
    /* the slices: reprojected with one camera direction in lanes up to the
     * slice search (env1d.c's reprojected_bracket), the rest per lookup */
    const pseq_env1d_config_t *cfg = pseq_env1d_config(e);
    if (cfg->mode != PSEQ_ENV_REPROJECTED || !(v->uniform_camera || v->rec.count < 2)) {
        double pl[3][4], dl[3][4];
        for (int k = 0; k < 3; k++) {
            _mm256_storeu_pd(pl[k], pv[k]);
            _mm256_storeu_pd(dl[k], dv[k]);
        }
        for (int i = 0; i < 4; i++) {
            double pi[3] = { pl[0][i], pl[1][i], pl[2][i] }, di[3] = { dl[0][i], dl[1][i], dl[2][i] };
            env1d_slices(e, pi, di, &out[i].k0, &out[i].k1, &out[i].t);
        }
        return 1;
    }
    /* pseq_ray_axis_projection (eq. 5, §4) */
    const double *O = v->rec.axis_origin, *A = v->rec.axis_direction;
    __m256d ax[3] = { set1(A[0]), set1(A[1]), set1(A[2]) };
    __m256d wv[3] = { _mm256_sub_pd(pv[0], set1(O[0])), _mm256_sub_pd(pv[1], set1(O[1])),
                      _mm256_sub_pd(pv[2], set1(O[2])) };
    __m256d wz = dot4(wv, ax), dz = dot4(dv, ax), wp[3], dp[3];
    for (int k = 0; k < 3; k++) {
        wp[k] = _mm256_sub_pd(wv[k], _mm256_mul_pd(wz, ax[k]));
        dp[k] = _mm256_sub_pd(dv[k], _mm256_mul_pd(dz, ax[k]));
    }
    __m256d ddp = dot4(dp, dp);
    __m256d zproj = _mm256_sub_pd(wz, _mm256_mul_pd(_mm256_div_pd(dot4(wp, dp), ddp), dz));
    zproj = _mm256_blendv_pd(wz, zproj, _mm256_cmp_pd(ddp, set1(1e-18), _CMP_GT_OQ)); /* parallel: wz */
    /* σ = env_offset_from_cos(dv · camera_mean) */
    __m256d cm[3] = { set1(v->camera_mean[0]), set1(v->camera_mean[1]), set1(v->camera_mean[2]) };
    __m256d c2 = _mm256_mul_pd(set1(0.5), _mm256_add_pd(set1(1.0), dot4(dv, cm)));
    __m256d c = _mm256_and_pd(_mm256_sqrt_pd(c2), _mm256_cmp_pd(c2, _mm256_setzero_pd(), _CMP_GT_OQ));
    __m256d xc = _mm256_mul_pd(c, set1((double)ENV_OFFSET_TABLE));
    __m128i i0 = _mm_min_epi32(_mm256_cvttpd_epi32(xc), _mm_set1_epi32(ENV_OFFSET_TABLE - 1));
    __m256d tc = _mm256_sub_pd(xc, _mm256_cvtepi32_pd(i0));
    __m256d g0 = _mm256_i32gather_pd(v->offset_g, i0, 8);
    __m256d g1 = _mm256_i32gather_pd(v->offset_g, _mm_add_epi32(i0, _mm_set1_epi32(1)), 8);
    __m256d g = _mm256_add_pd(g0, _mm256_mul_pd(tc, _mm256_sub_pd(g1, g0)));
    __m256d cl = _mm256_blendv_pd(set1(1e-12), c, _mm256_cmp_pd(c, set1(1e-12), _CMP_GT_OQ));
    __m256d sigma = _mm256_div_pd(g, cl);
    __m256d z = _mm256_sub_pd(zproj, _mm256_mul_pd(sigma, set1(v->camera_mean_axial)));
    double zl[4];
    _mm256_storeu_pd(zl, z);
    for (int i = 0; i < 4; i++)
        env_bracket(v, zl[i], &out[i].k0, &out[i].k1, &out[i].t);
    return 1;
}

#else /* no AVX2 on this architecture: every lookup is bracketed one at a time */

int env_bracket4_avx2_applies(const pseq_env_volume_t *v)
{
    (void)v;
    return 0;
}

int env_bracket4_avx2(const pseq_env1d_t *e, const double *P, const double *d, env_lane_t out[4])
{
    (void)e, (void)P, (void)d, (void)out;
    return 0;
}

void env_position4_avx2(uint32_t mapping, const double *d, double u[4], double v[4])
{
    for (int i = 0; i < 4; i++)
        env_position(mapping, d + 3 * i, &u[i], &v[i]);
}

#endif
