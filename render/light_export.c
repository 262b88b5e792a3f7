/* light_export.c — a probe volume's compact sources as point lights and the
 * far field without them (pseq_light_export.h), for renderers that cannot
 * look up environment1D themselves.
 *
 * The sources are those the renderer aims at (pseq_env1d_find_sources,
 * spec/environment1d.md §7.2). Probe k sees source X from its virtual
 * viewpoint V_k (pseq_env1d_apparent_viewpoint in nearest mode at the
 * slice's own axis point), inside a cone of the source's angular radius
 * (plus two texels for the interpolation) around X − V_k. The far field of
 * a direction is the mean of the slices whose cone does not cover it: a
 * near source moves across the probes by parallax, so almost every
 * direction is clear in most slices. What a source adds to slice k is
 * Φ_k = Σ_cone (L − far)·ω over the slice's texels, its radiant intensity
 * I_k = Φ_k·|X − V_k|² (a small source of intensity I lights a patch at
 * distance d with irradiance I/d², which is what Φ_k is for the sphere). */
#include "pseq_light_export.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pseq_env_light.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "pseq_pixel.h"
#include "libformat/util/parallel.h"

/* Each slice's view of each source: the cone axis and its cosine. */
typedef struct cones {
    size_t count;     /* sources */
    uint32_t slices;
    double (*axis)[3];/* [slices][count] unit X − V_k */
    double *cos_limit;/* [count] */
    double *distance; /* [slices][count] |X − V_k| */
} cones_t;

/* A slice's view of one source: rgb of what it adds (×d² once measured), and d. */
typedef struct view {
    double rgb[3];
    double distance_m;
} view_t;

static double view_luminance(const view_t *w)
{
    return 0.2126 * w->rgb[0] + 0.7152 * w->rgb[1] + 0.0722 * w->rgb[2];
}

static int by_luminance(const void *a, const void *b)
{
    double x = view_luminance(a), y = view_luminance(b);
    return x < y ? -1 : x > y;
}

static int by_distance(const void *a, const void *b)
{
    double x = ((const view_t *)a)->distance_m, y = ((const view_t *)b)->distance_m;
    return x < y ? -1 : x > y;
}

static double texel_angle(const pseq_volume_t *rec)
{
    return sqrt(4 * PSEQ_PI / ((double)rec->width * rec->height));
}

static void cones_free(cones_t *c)
{
    free(c->axis);
    free(c->cos_limit);
    free(c->distance);
    memset(c, 0, sizeof *c);
}

static pseq_result_t cones_build(const pseq_env_volume_t *v, const double (*position)[3],
                                 const double *angular_radius, size_t count, cones_t *c)
{
    memset(c, 0, sizeof *c);
    const pseq_volume_t *rec = pseq_env_volume_record(v);
    c->count = count;
    c->slices = rec->count;
    c->axis = malloc((size_t)rec->count * (count ? count : 1) * sizeof *c->axis);
    c->distance = malloc((size_t)rec->count * (count ? count : 1) * sizeof *c->distance);
    c->cos_limit = malloc((count ? count : 1) * sizeof *c->cos_limit);
    if (!c->axis || !c->distance || !c->cos_limit) {
        cones_free(c);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    if (!count)
        return PSEQ_OK;
    /* the nearest mode's viewpoint at a slice's own axis point is that slice's */
    pseq_env1d_config_t config = PSEQ_ENV1D_CONFIG;
    config.mode = PSEQ_ENV_NEAREST;
    pseq_env1d_t *e = NULL;
    char why[256];
    pseq_result_t rc = pseq_env1d_create(&e, v, &config, why);
    if (rc) {
        cones_free(c);
        return rc;
    }
    for (size_t s = 0; s < count; s++)
        c->cos_limit[s] = cos(fmin(PSEQ_PI, angular_radius[s] + 2 * texel_angle(rec)));
    for (uint32_t k = 0; k < rec->count; k++) {
        double P[3], V[3];
        for (int i = 0; i < 3; i++)
            P[i] = rec->axis_origin[i] + rec->entries[k].z * rec->axis_direction[i];
        for (size_t s = 0; s < count; s++) {
            pseq_env1d_apparent_viewpoint(e, P, position[s], V);
            double *a = c->axis[(size_t)k * count + s];
            for (int i = 0; i < 3; i++)
                a[i] = position[s][i] - V[i];
            c->distance[(size_t)k * count + s] = pseq_normalize3(a);
        }
    }
    pseq_env1d_destroy(&e);
    return PSEQ_OK;
}

/* Does a source's image cover direction d (unit) in slice k? */
static int covered(const cones_t *c, uint32_t k, const double d[3])
{
    for (size_t s = 0; s < c->count; s++)
        if (pseq_dot3(d, c->axis[(size_t)k * c->count + s]) >= c->cos_limit[s])
            return 1;
    return 0;
}

typedef struct far_job {
    const pseq_env_volume_t *v;
    const cones_t *cones;
    uint32_t mapping, width, height;
    float *rgb;
} far_job_t;

static void far_field_row(const far_job_t *j, size_t y)
{
    uint32_t slices = pseq_env_volume_record(j->v)->count;
    for (uint32_t x = 0; x < j->width; x++) {
        double d[3], sum[3] = { 0, 0, 0 }, darkest = INFINITY;
        float dark_rgb[3] = { 0, 0, 0 };
        uint32_t clear = 0;
        pseq_mapping_direction(j->mapping, (x + 0.5) / j->width, (y + 0.5) / j->height, d);
        for (uint32_t k = 0; k < slices; k++) {
            float c[3];
            pseq_env_volume_environment(j->v, k, d, c);
            if (!covered(j->cones, k, d)) {
                for (int i = 0; i < 3; i++)
                    sum[i] += c[i];
                clear++;
            } else if (pseq_luminance(c) < darkest) {
                darkest = pseq_luminance(c);
                memcpy(dark_rgb, c, sizeof dark_rgb);
            }
        }
        float *out = j->rgb + 3 * ((size_t)y * j->width + x);
        for (int i = 0; i < 3; i++)
            out[i] = clear ? (float)(sum[i] / clear) : dark_rgb[i];
    }
}

static void far_field_rows(void *ctx, size_t begin, size_t end, int thread)
{
    (void)thread;
    for (size_t y = begin; y < end; y++)
        far_field_row(ctx, y);
}

static pseq_result_t far_field(const pseq_env_volume_t *v, const cones_t *cones, uint32_t mapping, uint32_t width,
                               uint32_t height, float *rgb)
{
    far_job_t job = { v, cones, mapping, width, height, rgb };
    pseq_parallel_for_dynamic(pseq_cpu_count(), height, 1, far_field_rows, &job);
    return PSEQ_OK;
}

/* What each source adds to each slice, Φ_k, over the slice's own texels
 * against the far field `far` at those texels; then the median intensity
 * and distance over the slices that see it. */
static pseq_result_t measure(const pseq_env_volume_t *v, const cones_t *cones, const float *far,
                             pseq_exported_source_t *out)
{
    const pseq_volume_t *rec = pseq_env_volume_record(v);
    size_t texels = (size_t)rec->width * rec->height, n = cones->count;
    double (*dir)[3] = malloc(texels * sizeof *dir), *omega = malloc(texels * sizeof *omega);
    view_t *views = calloc((size_t)rec->count * n, sizeof *views), *seen = malloc(rec->count * sizeof *seen);
    float *slice = malloc(texels * 3 * sizeof *slice);
    pseq_result_t rc = PSEQ_ERR_OUT_OF_MEMORY;
    if (!dir || !omega || !views || !seen || !slice)
        goto done;
    for (uint32_t y = 0; y < rec->height; y++)
        for (uint32_t x = 0; x < rec->width; x++) {
            size_t t = (size_t)y * rec->width + x;
            omega[t] = pseq_mapping_texel_solid_angle(rec->mapping, rec->width, rec->height, x, y);
            pseq_mapping_direction(rec->mapping, (x + 0.5) / rec->width, (y + 0.5) / rec->height, dir[t]);
        }
    size_t bytes = pseq_volume_slice_bytes(rec);
    for (uint32_t k = 0; k < rec->count; k++) {
        rc = PSEQ_ERR_UNSUPPORTED;
        if (pseq_pixels_decode(rec->pixel_type, 3, (const unsigned char *)rec->pixels + (size_t)k * bytes, texels,
                               slice))
            goto done;
        for (size_t s = 0; s < n; s++) {
            const double *a = cones->axis[(size_t)k * n + s];
            view_t *w = &views[(size_t)k * n + s];
            for (size_t t = 0; t < texels; t++)
                if (pseq_dot3(dir[t], a) >= cones->cos_limit[s])
                    for (int i = 0; i < 3; i++)
                        w->rgb[i] += (slice[3 * t + i] - far[3 * t + i]) * omega[t];
            w->distance_m = cones->distance[(size_t)k * n + s];
        }
    }
    for (size_t s = 0; s < n; s++) {
        /* the slices that see it: at least a quarter of its largest Φ */
        double most = 0;
        for (uint32_t k = 0; k < rec->count; k++)
            most = fmax(most, view_luminance(&views[(size_t)k * n + s]));
        size_t m = 0;
        for (uint32_t k = 0; k < rec->count; k++) {
            const view_t *w = &views[(size_t)k * n + s];
            if (most > 0 && view_luminance(w) >= 0.25 * most) {
                seen[m] = *w;
                for (int i = 0; i < 3; i++) /* I_k = Φ_k·d_k² */
                    seen[m].rgb[i] *= w->distance_m * w->distance_m;
                m++;
            }
        }
        pseq_exported_source_t *o = &out[s];
        o->seen_by = (uint32_t)m;
        if (!m)
            continue;
        qsort(seen, m, sizeof *seen, by_luminance);
        for (int i = 0; i < 3; i++)
            o->intensity[i] = fmax(0.0, seen[m / 2].rgb[i]);
        qsort(seen, m, sizeof *seen, by_distance);
        o->distance_m = seen[m / 2].distance_m;
        o->radius_m = o->angular_radius_rad * o->distance_m;
    }
    rc = PSEQ_OK;
done:
    free(dir);
    free(omega);
    free(views);
    free(seen);
    free(slice);
    return rc;
}

pseq_result_t pseq_light_export_sources(const pseq_env_volume_t *v, pseq_exported_source_t *out, size_t max,
                                        size_t *found)
{
    *found = 0;
    if (!max)
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (max > PSEQ_LIGHT_MAX_SOURCES)
        max = PSEQ_LIGHT_MAX_SOURCES;
    pseq_env1d_config_t config = PSEQ_ENV1D_CONFIG;
    pseq_env1d_t *e = NULL;
    char why[256];
    pseq_result_t rc = pseq_env1d_create(&e, v, &config, why);
    if (rc)
        return rc;
    pseq_point_source_t points[PSEQ_LIGHT_MAX_SOURCES];
    size_t n = 0;
    rc = pseq_env1d_find_sources(e, points, max, &n);
    pseq_env1d_destroy(&e);
    if (rc || !n)
        return rc;
    double position[PSEQ_LIGHT_MAX_SOURCES][3], radius[PSEQ_LIGHT_MAX_SOURCES];
    for (size_t s = 0; s < n; s++) {
        memset(&out[s], 0, sizeof out[s]);
        memcpy(out[s].position, points[s].position, sizeof position[s]);
        memcpy(position[s], points[s].position, sizeof position[s]);
        out[s].angular_radius_rad = radius[s] = points[s].radius_rad;
    }
    cones_t cones;
    if ((rc = cones_build(v, (const double (*)[3])position, radius, n, &cones)))
        return rc;
    const pseq_volume_t *rec = pseq_env_volume_record(v);
    /* the far field at the volume's own texels, for what each source adds */
    float *far = malloc((size_t)rec->width * rec->height * 3 * sizeof *far);
    rc = far ? far_field(v, &cones, rec->mapping, rec->width, rec->height, far) : PSEQ_ERR_OUT_OF_MEMORY;
    if (!rc)
        rc = measure(v, &cones, far, out);
    free(far);
    cones_free(&cones);
    if (!rc)
        *found = n;
    return rc;
}

pseq_result_t pseq_light_export_far_field(const pseq_env_volume_t *v, const pseq_exported_source_t *sources,
                                          size_t count, uint32_t width, uint32_t height, float *rgb)
{
    if (!width || !height || count > PSEQ_LIGHT_MAX_SOURCES)
        return PSEQ_ERR_INVALID_ARGUMENT;
    double position[PSEQ_LIGHT_MAX_SOURCES][3], radius[PSEQ_LIGHT_MAX_SOURCES];
    for (size_t s = 0; s < count; s++) {
        memcpy(position[s], sources[s].position, sizeof position[s]);
        radius[s] = sources[s].angular_radius_rad;
    }
    cones_t cones;
    pseq_result_t rc = cones_build(v, (const double (*)[3])position, radius, count, &cones);
    if (rc)
        return rc;
    rc = far_field(v, &cones, PSEQ_MAP_LATLONG, width, height, rgb);
    cones_free(&cones);
    return rc;
}
