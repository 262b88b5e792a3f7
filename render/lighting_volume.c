/* lighting_volume.c — irradiance and SH coefficients on a world grid
 * around the capture path (pseq_lighting.h). */
#include "pseq_lighting.h"

#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lighting_quadrature.h"
#include "libformat/util/parallel.h"
#include "libformat/util/vecmath.h"

/* The path as a polyline of at most PATH_POINTS points: every stride-th
 * entry position and the last. Finer than the voxels in any real capture,
 * and it keeps the distance test cheap. */
#define PATH_POINTS 257

struct path {
    uint32_t n;
    double p[PATH_POINTS][3];
};

static void path_of(const pseq_volume_t *v, struct path *path)
{
    uint32_t stride = (v->count + PATH_POINTS - 2) / (PATH_POINTS - 1);
    stride = stride ? stride : 1;
    path->n = 0;
    for (uint32_t k = 0; k < v->count; k += stride)
        memcpy(path->p[path->n++], v->entries[k].position, sizeof path->p[0]);
    if ((v->count - 1) % stride)
        memcpy(path->p[path->n++], v->entries[v->count - 1].position, sizeof path->p[0]);
}

/* Distance from p to the polyline. */
static double path_distance(const struct path *path, const double p[3])
{
    double best = INFINITY;
    for (uint32_t k = 0; k < path->n; k++) {
        const double *a = path->p[k], *b = path->p[k + 1 < path->n ? k + 1 : k];
        double ab[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] }, ap[3] = { p[0] - a[0], p[1] - a[1], p[2] - a[2] };
        double len2 = pseq_dot3(ab, ab), t = len2 > 0 ? pseq_dot3(ap, ab) / len2 : 0;
        t = t < 0 ? 0 : t > 1 ? 1 : t;
        double d[3] = { ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2] };
        double n = pseq_length3(d);
        best = n < best ? n : best;
    }
    return best;
}

struct work {
    pseq_lighting_t *out;
    const lighting_rules_t *rules;
    pseq_radiance_batch_fn fn;
    void *user;
    const pseq_lighting_options_t *o;
    double tolerance;
    uint64_t count;
    float *error;           /* [count]: each voxel's estimated error, summarised at the end */
    uint32_t *refined;      /* [count]: blocks it refined */
    lighting_scratch_t *scratch[PSEQ_MAX_THREADS]; /* each thread's, made on its first batch */
    atomic_uint_fast64_t done;
    atomic_int failed;
    pseq_result_t error_code;
};

/* Voxels handed to a thread at a time: few enough to balance the load,
 * enough to keep the counter and the progress report cheap. */
#define BATCH 16

static void compute(void *arg, size_t start, size_t end, int thread)
{
    struct work *wk = arg;
    pseq_lighting_t *L = wk->out;
    if (atomic_load(&wk->failed))
        return;
    pseq_result_t rc = wk->scratch[thread] ? PSEQ_OK : lighting_scratch_create(wk->rules, &wk->scratch[thread]);
    if (rc) {
        wk->error_code = rc;
        atomic_store(&wk->failed, 1);
        return;
    }
    lighting_scratch_t *scratch = wk->scratch[thread];
    for (uint64_t q = start; q < end; q++) {
        const int32_t *ijk = L->ijk + 3 * q;
        double p[3];
        for (int a = 0; a < 3; a++)
            p[a] = L->origin[a] + L->voxel_m * ijk[a];
        lighting_integral_t in;
        rc = lighting_integrate(wk->rules, scratch, p, wk->fn, wk->user, wk->tolerance, &in);
        if (rc) {
            wk->error_code = rc;
            atomic_store(&wk->failed, 1);
            return;
        }
        for (int c = 0; c < 3; c++) {
            /* Mean of E(n) over normals: ∫max(0, n·ω) dn = π for every ω,
             * so it is (π/4π)·∫L dω. */
            L->irradiance[3 * q + c] = (float)(in.total[c] / 4);
            for (int i = 0; i < PSEQ_SH_COUNT; i++)
                L->sh[(PSEQ_SH_COUNT * q + i) * 3 + c] = (float)in.sh[i][c];
        }
        wk->error[q] = (float)in.error;
        wk->refined[q] = in.refined;
    }
    uint64_t done = atomic_fetch_add(&wk->done, end - start) + (end - start);
    if (wk->o->progress && (done == wk->count || done % 256 < BATCH))
        wk->o->progress(wk->o->progress_user, done, wk->count);
}

/* The estimate asked before the bake (pseq_estimate_t): per quadrature
 * direction its vector, weight and SH basis (doubles) and each thread's
 * radiance; per active voxel (at most max_voxels) its index, irradiance and
 * SH, and the same again in OpenVDB when the grid is written. */
static int lighting_refused(const pseq_lighting_options_t *o, char message[512])
{
    if (!o->preflight)
        return 0;
    double directions = (double)(o->directions_w ? o->directions_w : 64) * (o->directions_h ? o->directions_h : 32);
    double threads = o->threads ? o->threads : PSEQ_MAX_THREADS; /* at most this many scratch sets */
    double voxels = (double)(o->max_voxels ? o->max_voxels : (1u << 24));
    double per_voxel = 3 * sizeof(int32_t) + (1 + PSEQ_SH_COUNT) * 3 * sizeof(float);
    pseq_estimate_t e = { directions * ((4 + PSEQ_SH_COUNT) * sizeof(double) + threads * 3 * sizeof(float)) +
                              2 * voxels * per_voxel,
                          0, NULL };
    return o->preflight(o->preflight_user, &e, message, 512) != 0;
}

pseq_result_t pseq_lighting_compute(const pseq_volume_t *v, const pseq_lighting_options_t *o, pseq_radiance_batch_fn fn,
                                    void *user, pseq_lighting_t *L, char message[512])
{
    memset(L, 0, sizeof *L);
    message[0] = 0;
    if (!v || !o || o->size != sizeof *o || !fn || v->count == 0) {
        snprintf(message, 512, "lighting volume: bad arguments");
        return PSEQ_ERR_INVALID_ARGUMENT;
    }
    if (lighting_refused(o, message))
        return PSEQ_ERR_LIMIT;
    /* The path's bounding box. */
    double lo[3] = { INFINITY, INFINITY, INFINITY }, hi[3] = { -INFINITY, -INFINITY, -INFINITY }, length = 0;
    for (uint32_t k = 0; k < v->count; k++) {
        const double *p = v->entries[k].position;
        for (int a = 0; a < 3; a++) {
            lo[a] = fmin(lo[a], p[a]);
            hi[a] = fmax(hi[a], p[a]);
        }
        if (k) {
            const double *q = v->entries[k - 1].position;
            double d[3] = { p[0] - q[0], p[1] - q[1], p[2] - q[2] };
            length += pseq_length3(d);
        }
    }
    double voxel = o->voxel_m > 0 ? o->voxel_m : (length > 0 ? length / 32 : 0.01);
    double radius = o->radius_m > 0 ? o->radius_m : 8 * voxel;
    uint64_t cells = 1;
    for (int a = 0; a < 3; a++) {
        lo[a] -= radius;
        hi[a] += radius;
        /* a box of a whole number of voxels (the default: 32 along the path
         * plus 8 each side) keeps its last layer despite rounding */
        L->dims[a] = (uint32_t)fmin(floor((hi[a] - lo[a]) / voxel * (1 + 1e-9)) + 1, 4e9);
        L->origin[a] = 0.5 * (lo[a] + hi[a]) - 0.5 * voxel * (L->dims[a] - 1); /* centred on the box */
        cells *= L->dims[a];
    }
    uint64_t limit = o->max_voxels ? o->max_voxels : (1u << 24);
    if (cells > 4 * limit) {
        snprintf(message, 512, "a lighting grid of %ux%ux%u voxels is too large; choose a larger voxel", L->dims[0],
                 L->dims[1], L->dims[2]);
        return PSEQ_ERR_LIMIT;
    }
    L->voxel_m = voxel;
    L->radius_m = radius;
    /* Two passes over the box: count the voxels near the path, then list them.
     * A voxel exactly radius from the path counts (to rounding: the default
     * request puts the layers beyond both ends there). */
    double reach = radius * (1 + 1e-9);
    struct path path;
    path_of(v, &path);
    uint64_t active = 0;
    for (int pass = 0; pass < 2; pass++) {
        uint64_t n = 0;
        for (uint32_t z = 0; z < L->dims[2]; z++)
            for (uint32_t y = 0; y < L->dims[1]; y++)
                for (uint32_t x = 0; x < L->dims[0]; x++) {
                    double p[3] = { L->origin[0] + voxel * x, L->origin[1] + voxel * y, L->origin[2] + voxel * z };
                    if (path_distance(&path, p) > reach)
                        continue;
                    if (pass == 1) {
                        L->ijk[3 * n] = (int32_t)x;
                        L->ijk[3 * n + 1] = (int32_t)y;
                        L->ijk[3 * n + 2] = (int32_t)z;
                    }
                    n++;
                }
        if (pass == 0) {
            active = n;
            if (active > limit) {
                snprintf(message, 512,
                         "%llu voxels lie near the path, more than the limit of %llu; choose a larger voxel or a "
                         "smaller radius",
                         (unsigned long long)active, (unsigned long long)limit);
                return PSEQ_ERR_LIMIT;
            }
            L->ijk = malloc((active ? active : 1) * 3 * sizeof *L->ijk);
            if (!L->ijk)
                goto oom;
        }
    }
    L->count = active;
    L->irradiance = calloc((active ? active : 1) * 3, sizeof(float));
    L->sh = calloc((active ? active : 1) * 3 * PSEQ_SH_COUNT, sizeof(float));
    lighting_rules_t *rules = NULL;
    pseq_result_t rc = lighting_rules_create(o->radiance_from_volume ? v : NULL,
                                             o->directions_w ? o->directions_w : 64,
                                             o->directions_h ? o->directions_h : 32, &rules);
    if (rc && rc != PSEQ_ERR_OUT_OF_MEMORY) {
        snprintf(message, 512, "the volume's texels cannot be integrated: %s", pseq_strerror(rc));
        pseq_lighting_free(L);
        return rc;
    }
    struct work wk = { .out = L, .rules = rules, .fn = fn, .user = user, .o = o, .count = active,
                       .tolerance = o->tolerance > 0 ? o->tolerance : 0.005 };
    wk.error = malloc((active ? active : 1) * sizeof *wk.error);
    wk.refined = malloc((active ? active : 1) * sizeof *wk.refined);
    if (!L->irradiance || !L->sh || rc || !wk.error || !wk.refined) {
        free(wk.error);
        free(wk.refined);
        lighting_rules_free(&rules);
        goto oom;
    }
    L->directions = lighting_rules_directions(rules);
    L->tolerance = wk.tolerance;
    L->error_estimated = lighting_rules_estimated(rules);
    atomic_init(&wk.done, 0);
    atomic_init(&wk.failed, 0);
    pseq_parallel_for_dynamic(pseq_thread_count(o->threads), active, BATCH, compute, &wk);
    for (int t = 0; t < PSEQ_MAX_THREADS; t++)
        lighting_scratch_free(&wk.scratch[t]);
    lighting_rules_free(&rules);
    if (atomic_load(&wk.failed)) {
        free(wk.error);
        free(wk.refined);
        snprintf(message, 512, "radiance lookup failed: %s", pseq_strerror(wk.error_code));
        pseq_lighting_free(L);
        return wk.error_code ? wk.error_code : PSEQ_ERR_INVALID_ARGUMENT;
    }
    double sum = 0, refined = 0;
    for (uint64_t q = 0; q < active; q++) {
        L->error_max = fmax(L->error_max, wk.error[q]);
        sum += wk.error[q];
        refined += wk.refined[q];
        L->above_tolerance += wk.error[q] > wk.tolerance;
    }
    L->error_mean = active ? sum / (double)active : 0;
    L->refined_mean = active ? refined / (double)active : 0;
    free(wk.error);
    free(wk.refined);
    return PSEQ_OK;
oom:
    snprintf(message, 512, "out of memory for a lighting grid of %ux%ux%u voxels", L->dims[0], L->dims[1], L->dims[2]);
    pseq_lighting_free(L);
    return PSEQ_ERR_OUT_OF_MEMORY;
}
