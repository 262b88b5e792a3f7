/* mapping.c — the meaning of the mappings of probe and volume records and of
 * calibration's mirror-ball views (spec/conventions.md). */
#include <math.h>
#include <string.h>

#include "internal.h"
#include "pseq_mapping.h"
#include "pseq_math.h"

const char *pseq_mapping_name(uint32_t m)
{
    switch (m) {
    case PSEQ_MAP_LATLONG: return "latlong";
    case PSEQ_MAP_OCTAHEDRAL: return "octahedral";
    case PSEQ_MAP_ANGULAR: return "angular";
    case PSEQ_MAP_MIRROR_BALL: return "mirror-ball";
    }
    return NULL;
}

pseq_result_t pseq_mapping_from_name(const char *name, uint32_t *m)
{
    for (uint32_t k = PSEQ_MAP_LATLONG; k <= PSEQ_MAP_MIRROR_BALL; k++)
        if (name && strcmp(name, pseq_mapping_name(k)) == 0) {
            *m = k;
            return PSEQ_OK;
        }
    return PSEQ_ERR_UNSUPPORTED;
}
