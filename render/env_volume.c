/* env_volume.c — open a container's probe volume mapped in place and
 * precompute what lookups need (camera directions, slice spacing, the
 * single-viewpoint offset table); the plain bilinear environment() of one
 * probe. Derivations: spec/environment1d.md §2–§3, §5. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "env_internal.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"

static pseq_result_t fail(pseq_env_volume_t *v, pseq_result_t code, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static pseq_result_t fail(pseq_env_volume_t *v, pseq_result_t code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(v->message, sizeof v->message, fmt, ap);
    va_end(ap);
    return code;
}

/* g(c) = σ(θ)·cos(θ/2) on c = cos(θ/2) in [0,1], from the geometry library's
 * axis crossing (spec/mirror-sphere.md §3). For orthographic views g = R/2
 * exactly; for perspective ones it varies smoothly, and directions the camera
 * cannot see (the blind cone behind the sphere) keep the value at the edge of
 * what it sees. A view without a usable sphere gives σ = 0: no offset. */
static void build_offset_table(pseq_env_volume_t *v)
{
    const pseq_sphere_view_t *view = &v->rec.sphere;
    double last = NAN;
    /* from c = 1 (towards the camera) down to c = 0 (straight behind) */
    for (int i = ENV_OFFSET_TABLE; i >= 0; i--) {
        double c = (double)i / ENV_OFFSET_TABLE;
        double half = acos(c < 1 ? c : 1), theta = 2 * half;
        double dir[3] = { sin(theta), 0, cos(theta) }, s;
        if (i == ENV_OFFSET_TABLE)
            dir[0] = 0, dir[2] = 1;
        if (view->radius_m > 0 && pseq_sphere_view_axis_crossing(view, dir, &s) && isfinite(s))
            last = s * c;
        v->offset_g[i] = isfinite(last) ? last : NAN;
    }
    /* nothing seen at all (or no sphere): no offset */
    for (int i = 0; i <= ENV_OFFSET_TABLE; i++)
        if (!isfinite(v->offset_g[i]))
            v->offset_g[i] = 0;
}

static pseq_result_t prepare(pseq_env_volume_t *v)
{
    const pseq_volume_t *r = &v->rec;
    if (r->mapping != PSEQ_MAP_LATLONG && r->mapping != PSEQ_MAP_OCTAHEDRAL)
        return fail(v, PSEQ_ERR_UNSUPPORTED, "%s: volume mapping %u: lookups need latlong or octahedral",
                    pseq_reader_path(v->reader), r->mapping);
    if (r->channels != 3)
        return fail(v, PSEQ_ERR_UNSUPPORTED, "%s: volume has %u channels: lookups need RGB",
                    pseq_reader_path(v->reader), r->channels);
    v->slice_texels = (size_t)r->width * r->height;
    v->slice_bytes = pseq_volume_slice_bytes(r);
    v->pixels = r->pixels;
    uint32_t n = r->count;
    v->z = malloc(sizeof *v->z * n);
    v->camera = malloc(sizeof *v->camera * n);
    v->camera_axial = malloc(sizeof *v->camera_axial * n);
    if (!v->z || !v->camera || !v->camera_axial)
        return fail(v, PSEQ_ERR_OUT_OF_MEMORY, "out of memory");
    double mean[3] = { 0, 0, 0 };
    for (uint32_t k = 0; k < n; k++) {
        const pseq_volume_entry_t *e = &r->entries[k];
        v->z[k] = e->z;
        double q[4] = { e->orientation[0], e->orientation[1], e->orientation[2], e->orientation[3] };
        if (!(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] > 0.5)) /* unset: identity */
            q[0] = 1, q[1] = q[2] = q[3] = 0;
        pseq_quat_normalize(q);
        static const double rig_z[3] = { 0, 0, 1 };
        pseq_quat_rotate(q, rig_z, v->camera[k]);
        pseq_normalize3(v->camera[k]);
        v->camera_axial[k] = pseq_dot3(v->camera[k], r->axis_direction);
        for (int i = 0; i < 3; i++)
            mean[i] += v->camera[k][i];
    }
    pseq_normalize3(mean);
    memcpy(v->camera_mean, mean, sizeof mean);
    v->camera_mean_axial = pseq_dot3(mean, r->axis_direction);
    v->uniform_camera = 1;
    for (uint32_t k = 0; k < n; k++)
        if (pseq_dot3(v->camera[k], mean) < cos(1e-6))
            v->uniform_camera = 0;
    v->uniform_spacing = 0;
    if (n >= 2) {
        double range = v->z[n - 1] - v->z[0], dz = range / (n - 1);
        v->uniform_spacing = 1;
        for (uint32_t k = 0; k < n; k++)
            if (fabs(v->z[k] - (v->z[0] + k * dz)) > 1e-9 * range)
                v->uniform_spacing = 0;
        v->dz_inverse = 1 / dz;
    }
    build_offset_table(v);
    return PSEQ_OK;
}

pseq_result_t pseq_env_volume_open(pseq_env_volume_t **out, const char *path, uint32_t which, uint32_t flags)
{
    return env_volume_open_kind(out, path, which, flags, PSEQ_KIND_VOLUME);
}

pseq_result_t env_volume_open_kind(pseq_env_volume_t **out, const char *path, uint32_t which, uint32_t flags,
                                   uint16_t kind)
{
    int set = kind == PSEQ_KIND_PROBE_SET;
    const char *what = set ? "probe set" : "probe volume";
    if (!out)
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_env_volume_t *v = calloc(1, sizeof *v);
    *out = v;
    if (!v)
        return PSEQ_ERR_OUT_OF_MEMORY;
    if (!path)
        return fail(v, PSEQ_ERR_INVALID_ARGUMENT, "no path given");
    pseq_result_t rc = pseq_reader_open(&v->reader, path, NULL, 0);
    if (rc)
    {
        const char *m = v->reader && *pseq_reader_message(v->reader) ? pseq_reader_message(v->reader)
                                                                      : pseq_strerror(rc);
        return strstr(m, path) ? fail(v, rc, "%s", m) : fail(v, rc, "%s: %s", path, m);
    }
    size_t i = 0, start = 0;
    for (uint32_t n = 0;; n++, start = i + 1) {
        rc = pseq_reader_find(v->reader, kind, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, start, &i);
        if (rc == PSEQ_ERR_NOT_FOUND)
            return which ? fail(v, rc, "%s: has no %s number %u (counting from 0)", path, what, which)
                         : fail(v, rc, "%s: has no %s (run pseq assemble%s)", path, what, set ? " --probe-set" : "");
        if (rc)
            return fail(v, rc, "%s: %s", path, pseq_reader_message(v->reader));
        if (n == which)
            break;
    }
    pseq_record_info_t info;
    rc = pseq_reader_info(v->reader, i, &info);
    if (rc)
        return fail(v, rc, "%s: %s", path, pseq_reader_message(v->reader));
    if (info.codec != PSEQ_CODEC_NONE && !(flags & PSEQ_ENV_ALLOW_DECODE))
        return fail(v, PSEQ_ERR_UNSUPPORTED,
                    "%s: the %s is compressed and cannot be mapped (pseq convert --codec none)", path, what);
    v->payload_hash = info.payload_hash;
    rc = pseq_reader_load(v->reader, i, &v->payload);
    if (rc)
        return fail(v, rc, "%s: %s", path, pseq_reader_message(v->reader));
    v->mapped = v->payload.owned == NULL;
    v->probe_set = set;
    rc = set ? pseq_parse_probe_set(&v->payload, &v->rec) : pseq_parse_volume(&v->payload, &v->rec);
    if (rc)
        return fail(v, rc, "%s: %s record %zu: %s", path, what, i, pseq_strerror(rc));
    return prepare(v);
}

void pseq_env_volume_close(pseq_env_volume_t **pv)
{
    if (!pv || !*pv)
        return;
    pseq_env_volume_t *v = *pv;
    if (v->reader) {
        pseq_payload_release(v->reader, &v->payload);
        pseq_reader_close(&v->reader);
    }
    free(v->z);
    free(v->camera);
    free(v->camera_axial);
    free(v);
    *pv = NULL;
}

const char *pseq_env_volume_message(const pseq_env_volume_t *v)
{
    return v ? v->message : "out of memory";
}

const pseq_volume_t *pseq_env_volume_record(const pseq_env_volume_t *v)
{
    return &v->rec;
}

uint64_t pseq_env_volume_payload_hash(const pseq_env_volume_t *v)
{
    return v->payload_hash;
}

int pseq_env_volume_is_mapped(const pseq_env_volume_t *v)
{
    return v->mapped;
}

uint64_t pseq_env_volume_pixel_bytes(const pseq_env_volume_t *v)
{
    return (uint64_t)v->slice_bytes * v->rec.count;
}

void pseq_env_volume_environment(const pseq_env_volume_t *v, uint32_t k, const double dir[3], float rgb[3])
{
    double u, w;
    texel_footprint_t f;
    pseq_mapping_position(v->rec.mapping, dir, &u, &w);
    texel_footprint(v->rec.mapping, v->rec.width, v->rec.height, u, w, &f);
    k = k < v->rec.count ? k : v->rec.count - 1;
    env_fetch2(v, k, k, 0.0f, &f, 1.0f, rgb);
}

double pseq_env_volume_offset(const pseq_env_volume_t *v, uint32_t k, const double dir[3])
{
    if (k >= v->rec.count)
        k = v->rec.count - 1;
    return env_offset_from_cos(v, pseq_dot3(dir, v->camera[k]));
}
