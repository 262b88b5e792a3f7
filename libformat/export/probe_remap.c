/* probe_remap.c — one probe into another mapping or size with the shared
 * area-correct resampler (pseq_image.h, spec/conventions.md §6), its rows
 * shared among threads. */
#include "probe_remap.h"

#include "libformat/util/parallel.h"
#include "pseq_image.h"

struct remap {
    const pseq_image_t *src, *dst;
    float *out;
    pseq_result_t rc[PSEQ_MAX_THREADS]; /* each thread's rows' */
};

static void resample_rows(void *arg, size_t begin, size_t end, int thread)
{
    struct remap *r = arg;
    pseq_resample_options_t options = PSEQ_RESAMPLE_OPTIONS_INIT;
    options.row_begin = (uint32_t)begin;
    options.row_end = (uint32_t)end;
    r->rc[thread] = pseq_image_resample(r->src, r->dst, r->out, NULL, &options);
}

uint32_t probe_remap_camera(const pseq_probe_t *src, uint32_t dst_mapping)
{
    return src->mapping == PSEQ_MAP_SPHERE_VIEW && dst_mapping != PSEQ_MAP_SPHERE_VIEW ? PSEQ_NO_CAMERA
                                                                                        : src->camera;
}

pseq_result_t probe_remap(const pseq_probe_t *src, const float *src_pixels, const pseq_sphere_view_t *view,
                          const pseq_probe_t *dst, int sample_border, float *out)
{
    if (!src || !src_pixels || !dst || !out || dst->width == 0 || dst->height == 0 ||
        (src->mapping == PSEQ_MAP_SPHERE_VIEW) != (view != NULL) || dst->mapping == PSEQ_MAP_SPHERE_VIEW)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_image_t s = { .mapping = view ? 0 : src->mapping, .view = view, .width = src->width,
                       .height = src->height, .channels = src->channels, .pixels = src_pixels };
    pseq_image_t d = { .mapping = dst->mapping, .width = dst->width, .height = dst->height,
                       .channels = src->channels,
                       .flags = sample_border && dst->mapping == PSEQ_MAP_LATLONG ? PSEQ_IMAGE_SAMPLE_BORDER : 0 };
    struct remap r = { &s, &d, out, { PSEQ_OK } };
    pseq_parallel_for(pseq_cpu_count(), dst->height, resample_rows, &r);
    for (int t = 0; t < PSEQ_MAX_THREADS; t++)
        if (r.rc[t])
            return r.rc[t];
    return PSEQ_OK;
}
