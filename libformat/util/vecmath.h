/* vecmath.h — the small vector and quaternion helpers every part of
 * probeseq shares, so that no module keeps its own copy. Header-only.
 * Quaternions are (w, x, y, z), unit length, and rotate v to q·v·q*. */
#ifndef PSEQ_UTIL_VECMATH_H
#define PSEQ_UTIL_VECMATH_H

#include <math.h>

#ifndef PSEQ_PI
#define PSEQ_PI 3.14159265358979323846
#endif

static inline double pseq_dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static inline void pseq_cross3(const double a[3], const double b[3], double out[3])
{
    double x = a[1] * b[2] - a[2] * b[1];
    double y = a[2] * b[0] - a[0] * b[2];
    double z = a[0] * b[1] - a[1] * b[0];
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

/* Relative luminance of linear Rec. 709 RGB (ITU-R BT.709 primaries): the
 * one weighting of colour to brightness that light sampling, the proxies
 * and the sources use. */
static inline double pseq_luminance(const float c[3])
{
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

static inline double pseq_length3(const double a[3])
{
    return sqrt(pseq_dot3(a, a));
}

/* Scale to unit length; returns the old length (0 leaves a unchanged). */
static inline double pseq_normalize3(double a[3])
{
    double n = pseq_length3(a);
    if (n > 0) {
        a[0] /= n;
        a[1] /= n;
        a[2] /= n;
    }
    return n;
}

static inline void pseq_quat_normalize(double q[4])
{
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (n > 0)
        for (int i = 0; i < 4; i++)
            q[i] /= n;
}

/* out = a·b (apply b first, then a). out may alias a or b. */
static inline void pseq_quat_mul(const double a[4], const double b[4], double out[4])
{
    double w = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    double x = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    double y = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    double z = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
    out[0] = w;
    out[1] = x;
    out[2] = y;
    out[3] = z;
}

static inline void pseq_quat_conjugate(const double q[4], double out[4])
{
    out[0] = q[0];
    out[1] = -q[1];
    out[2] = -q[2];
    out[3] = -q[3];
}

/* out = q·v·q* for a unit quaternion. out may alias v. */
static inline void pseq_quat_rotate(const double q[4], const double v[3], double out[3])
{
    /* t = 2·(q.xyz × v); v' = v + w·t + q.xyz × t */
    const double *u = q + 1;
    double t[3], c[3];
    pseq_cross3(u, v, t);
    t[0] *= 2;
    t[1] *= 2;
    t[2] *= 2;
    pseq_cross3(u, t, c);
    double x = v[0] + q[0] * t[0] + c[0];
    double y = v[1] + q[0] * t[1] + c[1];
    double z = v[2] + q[0] * t[2] + c[2];
    out[0] = x;
    out[1] = y;
    out[2] = z;
}

/* Rotation by `angle_rad` about unit `axis`. */
static inline void pseq_quat_from_axis_angle(const double axis[3], double angle_rad, double q[4])
{
    double s = sin(angle_rad / 2);
    q[0] = cos(angle_rad / 2);
    q[1] = axis[0] * s;
    q[2] = axis[1] * s;
    q[3] = axis[2] * s;
}

/* Spherical linear interpolation from a (t=0) to b (t=1), shortest arc. */
static inline void pseq_quat_slerp(const double a[4], const double b[4], double t, double out[4])
{
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
    double s = 1.0;
    if (d < 0) {
        d = -d;
        s = -1.0;
    }
    double wa, wb;
    if (d > 0.9995) { /* nearly parallel: lerp, then normalize */
        wa = 1 - t;
        wb = t;
    } else {
        double th = acos(d);
        double sn = sin(th);
        wa = sin((1 - t) * th) / sn;
        wb = sin(t * th) / sn;
    }
    for (int i = 0; i < 4; i++)
        out[i] = wa * a[i] + s * wb * b[i];
    pseq_quat_normalize(out);
}

/* 3×3 row-major rotation matrix of a unit quaternion. */
static inline void pseq_quat_to_matrix(const double q[4], double m[9])
{
    double w = q[0], x = q[1], y = q[2], z = q[3];
    m[0] = 1 - 2 * (y * y + z * z);
    m[1] = 2 * (x * y - w * z);
    m[2] = 2 * (x * z + w * y);
    m[3] = 2 * (x * y + w * z);
    m[4] = 1 - 2 * (x * x + z * z);
    m[5] = 2 * (y * z - w * x);
    m[6] = 2 * (x * z - w * y);
    m[7] = 2 * (y * z + w * x);
    m[8] = 1 - 2 * (x * x + y * y);
}

/* ---- fast (u, v) of a direction for the hot paths of lookups (libformat's
 * pseq_image_lookup, render's environment1D). pseq_mapping_position stays
 * exact (libm atan2); these agree with it to the bound below.
 *
 * atan(t) on [0, 1] as t·P(t²), P of degree 8 fitted minimax (Lawson's
 * iteration; |error| < 6e-9 rad, a 1e-5 of a pixel even at 16384 columns;
 * measured in tests/render/test-env-position). Estrin's scheme: the same
 * polynomial with a quarter of Horner's dependency chain, which is what a
 * lookup waits on. render/env_batch.c evaluates the same operations in SIMD
 * lanes, in this order, so its lanes return these bits exactly: keep both
 * in step. */
static inline double pseq_atan01_fast(double t)
{
    double t2 = t * t, t4 = t2 * t2, t8 = t4 * t4;
    double p01 = 0.9999998863818209 - 0.33332597022106575 * t2;
    double p23 = 0.19985906674998108 - 0.1416122856916221 * t2;
    double p45 = 0.10498943810111847 - 0.07234852713128975 * t2;
    double p67 = 0.0397811693375975 - 0.014401324527608644 * t2;
    double p03 = p01 + p23 * t4, p47 = p45 + p67 * t4;
    return t * (p03 + t8 * (p47 + t8 * 0.002456716153295596));
}

/* atan2 without branches: on random directions every quadrant test would
 * be a mispredicted jump. Agrees with atan2 on signed zeros' quadrants. */
static inline double pseq_atan2_fast(double y, double x)
{
    double ax = fabs(x), ay = fabs(y);
    /* ternaries compile to maxsd/minsd; fmax/fmin are libm calls at -O2 */
    double mx = ax > ay ? ax : ay, mn = ax > ay ? ay : ax;
    double a = pseq_atan01_fast(mx > 0 ? mn / mx : 0.0);
    double swap = (double)(ay > ax);
    a = swap * (0.5 * PSEQ_PI) + (1 - 2 * swap) * a; /* octant: π/2 − a */
    a = (double)signbit(x) * PSEQ_PI + copysign(a, x); /* x < 0: π − a */
    return copysign(a, y);
}

/* Latlong (u, v) of a non-zero finite direction, as mapping.c computes it
 * (spec/conventions.md §4.1); d need not be unit. */
static inline void pseq_latlong_position_fast(const double d[3], double *u, double *v)
{
    double h = sqrt(d[0] * d[0] + d[2] * d[2]);
    *u = 0.5 - pseq_atan2_fast(d[0], d[2]) * (0.5 / PSEQ_PI);
    *v = 0.5 - pseq_atan2_fast(d[1], h) * (1.0 / PSEQ_PI);
}

/* Equal-area octahedral (u, v) of a non-zero finite direction, as mapping.c
 * computes it (spec/conventions.md §4.2); d need not be unit. */
static inline void pseq_octahedral_position_fast(const double d[3], double *u, double *v)
{
    double n2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    double inv = 1.0 / sqrt(n2);
    double x = fabs(d[0]) * inv, y = fabs(d[1]) * inv, z = fabs(d[2]) * inv;
    double r = sqrt((x * x + y * y) / (1.0 + z));
    double mx = x > y ? x : y, mn = x > y ? y : x;
    double phi = pseq_atan01_fast(mx > 0 ? mn / mx : 0.0) * (2 / PSEQ_PI);
    double flip = (double)(x < y);
    phi = flip + (1 - 2 * flip) * phi;
    double bb = phi * r, aa = r - bb;
    /* lower hemisphere: (aa, bb) → (1 − bb, 1 − aa), branch-free */
    double k = (double)signbit(d[2]) * (1.0 - aa - bb);
    aa += k;
    bb += k;
    *u = 0.5 * (copysign(aa, d[0]) + 1.0);
    *v = 0.5 * (1.0 - copysign(bb, d[1]));
}

#endif /* PSEQ_UTIL_VECMATH_H */
