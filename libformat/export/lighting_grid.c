/* lighting_grid.c — see pseq_lighting_grid.h. */
#include "pseq_lighting_grid.h"

#include <stdlib.h>
#include <string.h>

void pseq_lighting_free(pseq_lighting_t *l)
{
    free(l->ijk);
    free(l->irradiance);
    free(l->sh);
    memset(l, 0, sizeof *l);
}
