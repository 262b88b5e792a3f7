/* render_frame.c — one frame: the frame's geometry, then 16×16 tiles of the
 * requested region handed to threads. Each camera sample draws from its own
 * random stream keyed by (seed, frame, pixel, sample) and each pixel's sum
 * runs over its samples in order, so a pixel's value never depends on the
 * region, the tiling or the threads: regions assemble bit-exactly into the
 * whole image (spec/scene.md §8). A tile's light lookups wait in a queue
 * and are made a batch at a time (lookup_queue.h); its samples are then
 * finished in their order, so the pixels are those of direct lookups. */
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/util/parallel.h"
#include "libformat/util/vecmath.h"
#include "render_internal.h"

#define TILE 16

typedef struct job {
    const pseq_render_scene_t *scene;
    const pseq_render_options_t *opt;
    integrator_t it;
    camera_t camera;
    int64_t frame;
    uint32_t x0, y0, x1, y1, tiles_x;
    size_t tiles;
    float *rgba;
    pthread_mutex_t lock;
    uint64_t done;
    atomic_int cancelled;
} job_t;

static void backplate(const job_t *j, double px, double py, const double o[3], const double d[3], double rgb[3])
{
    const pseq_render_scene_t *s = j->scene;
    rgb[0] = rgb[1] = rgb[2] = 0;
    if (s->backplate == PSEQ_BACKPLATE_ENVIRONMENT) {
        float le[3];
        j->it.light->radiance(j->it.light->ctx, o, d, le);
        for (int i = 0; i < 3; i++)
            rgb[i] = le[i];
    } else if (s->backplate == PSEQ_BACKPLATE_IMAGE) {
        /* bilinear over the plate stretched to the frame, clamped at its edges */
        uint32_t w = s->backplate_width, h = s->backplate_height;
        double x = px / j->camera.desc.width * w - 0.5, y = py / j->camera.desc.height * h - 0.5;
        double xf = floor(x), yf = floor(y), fx = x - xf, fy = y - yf;
        for (int k = 0; k < 4; k++) {
            int64_t xi = (int64_t)xf + (k & 1), yi = (int64_t)yf + (k >> 1);
            xi = xi < 0 ? 0 : xi >= w ? w - 1 : xi;
            yi = yi < 0 ? 0 : yi >= h ? h - 1 : yi;
            double wgt = ((k & 1) ? fx : 1 - fx) * ((k >> 1) ? fy : 1 - fy);
            const float *p = s->backplate_pixels + 3 * ((size_t)yi * w + (size_t)xi);
            for (int i = 0; i < 3; i++)
                rgb[i] += wgt * p[i];
        }
    }
}

/* A camera sample whose light lookups wait in the tile's queue: its pixel,
 * its first lookup and its value without them (the backplate's image). */
typedef struct pending {
    uint32_t pixel; /* in the tile, row-major */
    size_t first;
    double L[3];
} pending_t;

typedef struct tile_sums {
    double sum[TILE * TILE][3];
    double covered[TILE * TILE];
} tile_sums_t;

/* A sample's value into its pixel's sum (samples in their order). */
static void add_sample(tile_sums_t *t, uint32_t pixel, const double L[3])
{
    for (int i = 0; i < 3; i++)
        if (isfinite(L[i])) /* a NaN or ∞ sample would poison the pixel: count it as 0 */
            t->sum[pixel][i] += L[i];
}

/* Look up the queue's light and finish its samples, in the order they were
 * taken, so each pixel's sum is the one direct lookups give bit for bit. */
static void flush(const job_t *j, lookup_queue_t *q, pending_t *p, size_t *n, tile_sums_t *t)
{
    lookup_queue_evaluate(q, j->it.light);
    for (size_t k = 0; k < *n; k++) {
        lookup_queue_add(q, p[k].first, k + 1 < *n ? p[k + 1].first : q->count, p[k].L);
        add_sample(t, p[k].pixel, p[k].L);
    }
    q->count = 0;
    *n = 0;
}

/* Lookups queued for a batch: enough that the batch's pipeline (blocks of
 * 64, env_batch.c) runs full, few enough to stay in L2 (≈ 100 B each). */
#define QUEUE_LOOKUPS 1024

static void render_tile(job_t *j, size_t index)
{
    if (atomic_load(&j->cancelled) || (j->opt->cancel && *j->opt->cancel)) {
        atomic_store(&j->cancelled, 1);
        return;
    }
    uint32_t tx = (uint32_t)(index % j->tiles_x), ty = (uint32_t)(index / j->tiles_x);
    uint32_t xa = j->x0 + tx * TILE, ya = j->y0 + ty * TILE;
    uint32_t xb = xa + TILE < j->x1 ? xa + TILE : j->x1, yb = ya + TILE < j->y1 ? ya + TILE : j->y1;
    uint32_t width = j->camera.desc.width, spp = j->opt->samples;
    /* a path queues at most one lookup per vertex and one where it leaves */
    size_t per_path = (size_t)j->opt->max_depth + 1, room = per_path > QUEUE_LOOKUPS / 2 ? 2 * per_path : QUEUE_LOOKUPS;
    lookup_queue_t queue, *q = &queue;
    pending_t *pend = malloc(sizeof *pend * room);
    tile_sums_t tile = { { { 0 } }, { 0 } }, *sums = &tile;
    if (!pend || !lookup_queue_init(q, room))
        q = NULL; /* out of memory: one lookup at a time, the same image */
    size_t pending = 0;
    int environment = j->scene->backplate == PSEQ_BACKPLATE_ENVIRONMENT;
    for (uint32_t y = ya; y < yb; y++)
        for (uint32_t x = xa; x < xb; x++) {
            uint32_t in_tile = (y - ya) * TILE + (x - xa);
            uint64_t pixel = (uint64_t)y * width + x;
            for (uint32_t s = 0; s < spp; s++) {
                if (q && (q->count + per_path > q->capacity || pending == room))
                    flush(j, q, pend, &pending, sums);
                sampler_t smp;
                sampler_start(&smp, j->opt->seed, j->frame, pixel, s, spp);
                double jx, jy, o[3], d[3], L[3];
                sampler_2d(&smp, &jx, &jy);
                double px = x + jx, py = y + jy;
                camera_ray(&j->camera, px, py, o, d);
                size_t first = q ? q->count : 0;
                if (integrate_path(&j->it, o, d, &smp, L, q)) {
                    sums->covered[in_tile] += 1;
                } else if (q && environment) { /* the light itself: (1·L)·1 = L */
                    L[0] = L[1] = L[2] = 0;
                    lookup_queue_push(q, o, d, (double[3]){ 1, 1, 1 }, 1);
                } else {
                    backplate(j, px, py, o, d, L);
                }
                if (q)
                    pend[pending++] = (pending_t){ in_tile, first, { L[0], L[1], L[2] } };
                else
                    add_sample(sums, in_tile, L);
            }
        }
    if (q) {
        flush(j, q, pend, &pending, sums);
        lookup_queue_free(q);
    }
    free(pend);
    for (uint32_t y = ya; y < yb; y++)
        for (uint32_t x = xa; x < xb; x++) {
            uint32_t in_tile = (y - ya) * TILE + (x - xa);
            float *out = j->rgba + 4 * ((size_t)(y - j->y0) * (j->x1 - j->x0) + (x - j->x0));
            for (int i = 0; i < 3; i++)
                out[i] = (float)(sums->sum[in_tile][i] / spp);
            out[3] = (float)(sums->covered[in_tile] / spp);
        }
    if (j->opt->progress) {
        pthread_mutex_lock(&j->lock);
        j->done++;
        j->opt->progress(j->opt->progress_user, j->done, j->tiles);
        pthread_mutex_unlock(&j->lock);
    }
}

static void render_tiles(void *ctx, size_t begin, size_t end, int thread)
{
    (void)thread;
    for (size_t index = begin; index < end; index++)
        render_tile(ctx, index);
}

pseq_result_t pseq_render_frame(const pseq_render_scene_t *s, int64_t frame, const pseq_light_t *light,
                                const pseq_render_options_t *opt, float *rgba)
{
    if (!s || !light || !light->radiance || !opt || opt->size < sizeof *opt || !rgba || !s->has_camera ||
        opt->samples < 1 || opt->max_depth < 1 || opt->threads < 1)
        return PSEQ_ERR_INVALID_ARGUMENT;
    job_t *j = calloc(1, sizeof *j);
    if (!j)
        return PSEQ_ERR_OUT_OF_MEMORY;
    j->scene = s;
    j->opt = opt;
    j->frame = frame;
    j->rgba = rgba;
    camera_init(&j->camera, &s->camera);
    j->x0 = opt->x0, j->y0 = opt->y0, j->x1 = opt->x1, j->y1 = opt->y1;
    if (!j->x0 && !j->y0 && !j->x1 && !j->y1) {
        j->x1 = s->camera.width;
        j->y1 = s->camera.height;
    }
    if (j->x1 <= j->x0 || j->y1 <= j->y0 || j->x1 > s->camera.width || j->y1 > s->camera.height) {
        free(j);
        return PSEQ_ERR_INVALID_ARGUMENT;
    }
    frame_geometry_t g;
    if (!frame_geometry_build(s, frame, &g)) {
        free(j);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    j->it.scene = s;
    j->it.geometry = &g;
    j->it.light = light;
    j->it.max_depth = opt->max_depth;
    j->tiles_x = (j->x1 - j->x0 + TILE - 1) / TILE;
    j->tiles = (size_t)j->tiles_x * ((j->y1 - j->y0 + TILE - 1) / TILE);
    pthread_mutex_init(&j->lock, NULL);
    /* Tiles one at a time: their cost varies with what they see. */
    pseq_parallel_for_dynamic(opt->threads, j->tiles, 1, render_tiles, j);
    pthread_mutex_destroy(&j->lock);
    frame_geometry_free(&g);
    pseq_result_t rc = atomic_load(&j->cancelled) ? PSEQ_ERR_STATE : PSEQ_OK;
    free(j);
    return rc;
}
