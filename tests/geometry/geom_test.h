/* geom_test.h — what the geometry tests share: a seeded generator, angles
 * between vectors, and the exact area of spherical triangles (an
 * independent check on texel solid angles). Header-only, tests only. */
#ifndef GEOM_TEST_H
#define GEOM_TEST_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>

#include "libformat/util/vecmath.h"

/* SplitMix64: deterministic for a seed, printed by the tests on failure. */
static inline uint64_t gt_next(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

/* Uniform in [0, 1). */
static inline double gt_uniform(uint64_t *s)
{
    return (gt_next(s) >> 11) * (1.0 / 9007199254740992.0);
}

/* Uniform on the unit sphere. */
static inline void gt_direction(uint64_t *s, double d[3])
{
    double z = 2 * gt_uniform(s) - 1, p = 2 * PSEQ_PI * gt_uniform(s);
    double r = sqrt(fmax(0, 1 - z * z));
    d[0] = r * cos(p);
    d[1] = r * sin(p);
    d[2] = z;
}

/* Angle between two non-zero vectors, accurate for tiny angles. */
static inline double gt_angle(const double a[3], const double b[3])
{
    double c[3];
    pseq_cross3(a, b, c);
    return atan2(pseq_length3(c), pseq_dot3(a, b));
}

/* Area of the spherical triangle of unit vectors a, b, c (Van Oosterom and
 * Strackee 1983): tan(Ω/2) = a·(b×c) / (1 + a·b + b·c + c·a). */
static inline double gt_triangle_area(const double a[3], const double b[3], const double c[3])
{
    double bc[3];
    pseq_cross3(b, c, bc);
    double num = pseq_dot3(a, bc);
    double den = 1 + pseq_dot3(a, b) + pseq_dot3(b, c) + pseq_dot3(c, a);
    return fabs(2 * atan2(num, den));
}

#endif /* GEOM_TEST_H */
