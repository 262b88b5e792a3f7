/* mirror_ball_resample.c — a camera's view of the mirror sphere (any centre,
 * radius, orthographic or perspective) to the orthographic inscribed
 * mirror-ball mapping, with the area-correct resampler of pseq_image.h
 * (spec/conventions.md §3, §4.4, §6). Kept apart from importer.c because
 * it is the one file of the importer that needs the resampler. */
#include <stdlib.h>

#include "importer.h"
#include "pseq_image.h"

pseq_result_t pseq_import_mirror_ball_resample(const float *rgb, uint32_t width, uint32_t height,
                                               const pseq_sphere_view_t *view, uint32_t side, float **out)
{
    if (!rgb || !view || !out || side == 0 || width == 0 || height == 0)
        return PSEQ_ERR_INVALID_ARGUMENT;
    *out = NULL;
    pseq_image_t src = { 0, view, width, height, 3, 0, 0, rgb, NULL, NULL, NULL };
    pseq_image_t dst = { PSEQ_MAP_MIRROR_BALL, NULL, side, side, 3, 0, 0, NULL, NULL, NULL, NULL };
    float *px = malloc((size_t)side * side * 3 * sizeof *px);
    if (!px)
        return PSEQ_ERR_OUT_OF_MEMORY;
    pseq_resample_options_t opt = PSEQ_RESAMPLE_OPTIONS_INIT;
    pseq_result_t rc = pseq_image_resample(&src, &dst, px, NULL, &opt);
    if (rc) {
        free(px);
        return rc;
    }
    *out = px;
    return PSEQ_OK;
}
