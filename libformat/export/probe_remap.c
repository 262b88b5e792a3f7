/* probe_remap.c — one probe into another mapping or size with the shared
 * area-correct resampler (pseq_image.h, spec/conventions.md §6), its rows
 * shared among threads. */
#include "probe_remap.h"

#include <pthread.h>
#include <unistd.h>

#include "pseq_image.h"

struct rows {
    const pseq_image_t *src, *dst;
    float *out;
    pseq_resample_options_t options;
    pseq_result_t rc;
};

static void *resample_rows(void *arg)
{
    struct rows *r = arg;
    r->rc = pseq_image_resample(r->src, r->dst, r->out, NULL, &r->options);
    return NULL;
}

uint32_t probe_remap_camera(const pseq_probe_t *src, uint32_t dst_mapping)
{
    return src->mapping == PSEQ_MAP_SPHERE_VIEW && dst_mapping != PSEQ_MAP_SPHERE_VIEW ? PSEQ_NO_CAMERA
                                                                                        : src->camera;
}

#define MAX_THREADS 16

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
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    n = n < 1 ? 1 : n > MAX_THREADS ? MAX_THREADS : n;
    if (n > (long)dst->height)
        n = (long)dst->height;
    struct rows job[MAX_THREADS];
    pthread_t tid[MAX_THREADS];
    int started[MAX_THREADS] = { 0 };
    for (long t = 0; t < n; t++) {
        job[t] = (struct rows){ &s, &d, out, PSEQ_RESAMPLE_OPTIONS_INIT, PSEQ_OK };
        job[t].options.row_begin = (uint32_t)(dst->height * t / n);
        job[t].options.row_end = (uint32_t)(dst->height * (t + 1) / n);
        if (t > 0)
            started[t] = pthread_create(&tid[t], NULL, resample_rows, &job[t]) == 0;
    }
    /* Rows whose thread could not start are done here, after our own share. */
    for (long t = 0; t < n; t++)
        if (t == 0 || !started[t])
            resample_rows(&job[t]);
    pseq_result_t rc = PSEQ_OK;
    for (long t = 0; t < n; t++) {
        if (t > 0 && started[t])
            pthread_join(tid[t], NULL);
        if (job[t].rc && !rc)
            rc = job[t].rc;
    }
    return rc;
}
