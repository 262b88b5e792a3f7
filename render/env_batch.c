/* env_batch.c — environment1D over arrays of points and directions, one call
 * for many lookups (pseq_env.h): what callers outside C (the Python package)
 * use so that a whole array costs one call. A plain loop over
 * pseq_environment1d, so every value is the single lookup's, bit for bit. */
#include "pseq_env.h"

void pseq_environment1d_batch(const pseq_env1d_t *e, size_t n, const double *P, const double *d, float *rgb)
{
    for (size_t i = 0; i < n; i++)
        pseq_environment1d(e, P + 3 * i, d + 3 * i, rgb + 3 * i);
}
