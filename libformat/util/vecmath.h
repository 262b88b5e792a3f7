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

#endif /* PSEQ_UTIL_VECMATH_H */
