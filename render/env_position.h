/* env_position.h — (u, v) of a lookup direction in a volume's mapping for
 * environment1D, one at a time (env1d.c) and in a batch (env_batch.c), so
 * both compute the same bits. Private to render/.
 *
 * Latlong and octahedral take vecmath.h's polynomial atan2 (error bound
 * there, measured by tests/render/test-env-position against a long double
 * closed form); the other mappings, and zero or non-finite directions, take
 * the exact pseq_mapping_position. */
#ifndef PSEQ_RENDER_ENV_POSITION_H
#define PSEQ_RENDER_ENV_POSITION_H

#include <float.h>
#include <math.h>

#include "pseq_mapping.h"
#include "pseq_records.h"
#include "libformat/util/vecmath.h"

/* 1 where env_position takes the polynomial for direction d. */
static inline int env_position_is_fast(uint32_t mapping, const double d[3])
{
    double n2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    return (mapping == PSEQ_MAP_LATLONG || mapping == PSEQ_MAP_OCTAHEDRAL) && n2 > 0 && n2 <= DBL_MAX;
}

/* The closed square [0, 1]², as pseq_mapping_position promises: the
 * polynomial may land a hair outside. */
static inline double env_position_clamp(double x)
{
    return x < 0 ? 0 : x > 1 ? 1 : x;
}

static inline void env_position(uint32_t mapping, const double d[3], double *u, double *v)
{
    if (!env_position_is_fast(mapping, d)) {
        pseq_mapping_position(mapping, d, u, v);
        return;
    }
    if (mapping == PSEQ_MAP_LATLONG)
        pseq_latlong_position_fast(d, u, v);
    else
        pseq_octahedral_position_fast(d, u, v);
    *u = env_position_clamp(*u);
    *v = env_position_clamp(*v);
}

#endif /* PSEQ_RENDER_ENV_POSITION_H */
