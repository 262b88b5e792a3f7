/* export_lookup.c — TEMPORARY until the renderer's lookup lands in main. */
#include "export_lookup.h"

#include <stdio.h>

pseq_result_t export_lookup_open(export_lookup_t **l, pseq_reader_t *r, char message[512])
{
    *l = NULL;
    snprintf(message, 512, "%s: the lighting volume needs the renderer's lookup", pseq_reader_path(r));
    return PSEQ_ERR_UNSUPPORTED;
}

void export_lookup_close(export_lookup_t **l)
{
    *l = NULL;
}

pseq_result_t export_lookup_radiance(void *lookup, const double p[3], const double *dirs, size_t n, float *rgb)
{
    (void)lookup; (void)p; (void)dirs; (void)n; (void)rgb;
    return PSEQ_ERR_UNSUPPORTED;
}
