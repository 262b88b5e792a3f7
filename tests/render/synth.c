/* synth.c — see synth.h. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "pseq_pixel.h"
#include "synth.h"

void synth_field_default(synth_field_t *f)
{
    memset(f, 0, sizeof *f);
    f->half = 0.5;
    f->period_z = 0.25;
    f->contrast = 0.6;
}

static int spot_hit(const synth_field_t *f, const double P[3], const double d[3], double *t)
{
    if (!(f->spot_radius > 0))
        return 0;
    double oc[3] = { P[0] - f->spot[0], P[1] - f->spot[1], P[2] - f->spot[2] };
    double b = pseq_dot3(oc, d), c = pseq_dot3(oc, oc) - f->spot_radius * f->spot_radius;
    double disc = b * b - c;
    if (disc < 0)
        return 0;
    double t0 = -b - sqrt(disc);
    if (t0 <= 0)
        return 0;
    *t = t0;
    return 1;
}

/* Where the ray Y0 + t·dir (t in (0, tmax)) crosses the bars' plane: 1 open,
 * 0 on a bar, −1 no crossing. */
static int bars_open(const synth_field_t *f, const double Y0[3], const double dir[3], double tmax)
{
    double o[3] = { Y0[0] - f->spot[0], Y0[1] - f->spot[1], Y0[2] - f->spot[2] };
    double dn = pseq_dot3(dir, f->bars_normal);
    if (dn == 0)
        return -1;
    double t = (f->bars_distance - pseq_dot3(o, f->bars_normal)) / dn;
    if (!(t > 0 && t < tmax))
        return -1;
    double y[3] = { o[0] + t * dir[0], o[1] + t * dir[1], o[2] + t * dir[2] }, across[3];
    pseq_cross3(f->bars_normal, f->bars_along, across);
    double phase = pseq_dot3(y, across) / f->bars_period;
    return phase - floor(phase) < 0.5;
}

void synth_radiance(const synth_field_t *f, const double P[3], const double din[3], float rgb[3])
{
    double d[3] = { din[0], din[1], din[2] };
    pseq_normalize3(d);
    double t = INFINITY, ts;
    int wall = -1;
    for (int a = 0; a < 2; a++)
        if (d[a] != 0) {
            double ta = (copysign(f->half, d[a]) - P[a]) / d[a];
            if (ta > 0 && ta < t) {
                t = ta;
                wall = 2 * a + (d[a] > 0);
            }
        }
    if (spot_hit(f, P, d, &ts) && ts < t) {
        if (f->bars_period > 0 && bars_open(f, P, d, ts) == 0)
            rgb[0] = rgb[1] = rgb[2] = f->bars_rgb;
        else
            memcpy(rgb, f->spot_rgb, 3 * sizeof *rgb);
        return;
    }
    if (wall < 0) {
        rgb[0] = rgb[1] = rgb[2] = 1;
        return;
    }
    double h[3] = { P[0] + t * d[0], P[1] + t * d[1], P[2] + t * d[2] };
    double across = wall < 2 ? h[1] : h[0];
    double phase = 1.3 * wall, shade = 0.8 + 0.2 * cos(PSEQ_PI * across / f->half);
    double lit = 1;
    if (f->bars_period > 0) { /* the spot's light through the gaps, beyond the plane */
        double l[3] = { f->spot[0] - h[0], f->spot[1] - h[1], f->spot[2] - h[2] };
        double r = pseq_normalize3(l);
        lit += f->bars_gain * (bars_open(f, h, l, r) == 1);
    }
    for (int c = 0; c < 3; c++)
        rgb[c] = (float)(lit * (0.5 + 0.5 * (1 + f->contrast * sin(2 * PSEQ_PI * h[2] / f->period_z + phase + 0.7 * c)) *
                                          shade));
}

void synth_spot_default(synth_field_t *f, synth_capture_t *c)
{
    synth_field_default(f);
    f->spot[0] = 0.2, f->spot[1] = 0.3, f->spot[2] = 0.15;
    f->spot_radius = 0.008;
    f->spot_rgb[0] = f->spot_rgb[1] = f->spot_rgb[2] = 20000;
    synth_capture_default(c);
    c->count = 48;
    c->width = 256;
    c->height = 128;
}

void synth_capture_default(synth_capture_t *c)
{
    memset(c, 0, sizeof *c);
    c->count = 64;
    c->z_first = -0.4;
    c->z_last = 0.4;
    c->axis[2] = 1;
    c->mapping = PSEQ_MAP_LATLONG;
    c->width = 128;
    c->height = 64;
    c->pixel_type = PSEQ_PIXEL_FLOAT;
    c->radius_m = 0.025;
    c->viewing = PSEQ_VIEW_ORTHOGRAPHIC;
    c->distance_m = 0.5;
    c->orientation[0] = 1;
}

/* Reflected direction at the surface point of polar angle beta (from +z)
 * in the plane of azimuth e; returns the reflected ray's angle from +z. */
static double reflect_at(const synth_capture_t *c, double beta, const double e[3], double s[3], double r[3])
{
    double n[3] = { sin(beta) * e[0], sin(beta) * e[1], cos(beta) };
    for (int i = 0; i < 3; i++)
        s[i] = c->radius_m * n[i];
    double in[3] = { 0, 0, -1 };
    if (c->viewing == PSEQ_VIEW_PERSPECTIVE) {
        in[0] = s[0];
        in[1] = s[1];
        in[2] = s[2] - c->distance_m;
        pseq_normalize3(in);
    }
    double k = 2 * pseq_dot3(in, n);
    for (int i = 0; i < 3; i++)
        r[i] = in[i] - k * n[i];
    return acos(fmax(-1.0, fmin(1.0, r[2])));
}

void synth_mirror_point(const synth_capture_t *c, const double din[3], double s[3], double r[3])
{
    double d[3] = { din[0], din[1], din[2] };
    pseq_normalize3(d);
    double e[3] = { d[0], d[1], 0 };
    if (!(pseq_normalize3(e) > 0))
        e[0] = 1;
    double target = acos(fmax(-1.0, fmin(1.0, d[2])));
    /* the visible cap: up to the rim for orthographic views, the limb for perspective */
    double hi = c->viewing == PSEQ_VIEW_PERSPECTIVE ? acos(c->radius_m / c->distance_m) : PSEQ_PI / 2, lo = 0;
    for (int it = 0; it < 44; it++) {
        double mid = 0.5 * (lo + hi);
        if (reflect_at(c, mid, e, s, r) < target)
            lo = mid;
        else
            hi = mid;
    }
    reflect_at(c, 0.5 * (lo + hi), e, s, r);
}

pseq_result_t synth_capture_pixels(const synth_field_t *f, const synth_capture_t *c, float *pixels)
{
    size_t texels = (size_t)c->width * c->height;
    double q[4], qc[4];
    memcpy(q, c->orientation, sizeof q);
    pseq_quat_conjugate(q, qc);
    for (uint32_t k = 0; k < c->count; k++) {
        double C[3];
        synth_probe_center(c, k, C);
        float *slice = pixels + (size_t)k * texels * 3;
        for (uint32_t y = 0; y < c->height; y++)
            for (uint32_t x = 0; x < c->width; x++) {
                double dw[3], dr[3], s[3], r[3], sw[3], rw[3];
                pseq_mapping_direction(c->mapping, (x + 0.5) / c->width, (y + 0.5) / c->height, dw);
                pseq_quat_rotate(qc, dw, dr);
                synth_mirror_point(c, dr, s, r);
                pseq_quat_rotate(q, s, sw);
                pseq_quat_rotate(q, r, rw);
                for (int i = 0; i < 3; i++)
                    sw[i] += C[i];
                synth_radiance(f, sw, rw, slice + 3 * ((size_t)y * c->width + x));
            }
    }
    return PSEQ_OK;
}

double synth_probe_z(const synth_capture_t *c, uint32_t k)
{
    return c->count > 1 ? c->z_first + (c->z_last - c->z_first) * k / (c->count - 1) : c->z_first;
}

void synth_probe_center(const synth_capture_t *c, uint32_t k, double C[3])
{
    double z = synth_probe_z(c, k);
    for (int i = 0; i < 3; i++)
        C[i] = c->origin[i] + z * c->axis[i];
}

/* One record of `n` entries and encoded slices: a volume, or a probe set. */
static pseq_result_t write_record(const char *path, const synth_capture_t *c, const double axis_origin[3], size_t n,
                                  const pseq_volume_entry_t *entries, const unsigned char *pixels, int probe_set)
{
    pseq_volume_t v;
    memset(&v, 0, sizeof v);
    v.mapping = c->mapping;
    v.width = c->width;
    v.height = c->height;
    v.channels = 3;
    v.pixel_type = c->pixel_type;
    v.count = (uint32_t)n;
    memcpy(v.axis_origin, axis_origin, sizeof v.axis_origin);
    memcpy(v.axis_direction, c->axis, sizeof v.axis_direction);
    v.sphere.radius_m = c->radius_m;
    v.sphere.radius_px = 256;
    v.sphere.center_px[0] = v.sphere.center_px[1] = 256;
    v.sphere.viewing = c->viewing;
    v.sphere.distance_m = c->distance_m;
    v.entries = entries;
    v.pixels = pixels;
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.flags = PSEQ_WRITE_OVERWRITE;
    wo.sync = PSEQ_SYNC_NEVER;
    pseq_writer_t *w = NULL;
    pseq_result_t rc = pseq_writer_open(&w, path, NULL, &wo);
    if (!rc)
        rc = probe_set ? pseq_write_probe_set(w, &v) : pseq_write_volume(w, &v, PSEQ_CODEC_NONE);
    if (!rc)
        rc = pseq_writer_finish(w);
    pseq_writer_close(&w);
    return rc;
}

pseq_result_t synth_write_pixels(const char *path, const synth_capture_t *c, const float *src)
{
    size_t texels = (size_t)c->width * c->height, n = c->count;
    size_t slice_bytes = pseq_pixel_bytes(c->pixel_type, 3, texels);
    unsigned char *pixels = malloc(slice_bytes * n);
    pseq_volume_entry_t *entries = calloc(n, sizeof *entries);
    pseq_result_t rc = PSEQ_ERR_OUT_OF_MEMORY;
    if (!pixels || !entries)
        goto done;
    for (uint32_t k = 0; k < n; k++) {
        entries[k].z = synth_probe_z(c, k);
        entries[k].frame = (int64_t)k;
        synth_probe_center(c, k, entries[k].position);
        memcpy(entries[k].orientation, c->orientation, sizeof entries[k].orientation);
        rc = pseq_pixels_encode(c->pixel_type, 3, src + (size_t)k * texels * 3, texels, pixels + k * slice_bytes);
        if (rc)
            goto done;
    }
    rc = write_record(path, c, c->origin, n, entries, pixels, 0);
done:
    free(pixels);
    free(entries);
    return rc;
}

pseq_result_t synth_write_volume(const char *path, const synth_field_t *f, const synth_capture_t *c)
{
    float *px = malloc((size_t)c->width * c->height * 3 * c->count * sizeof *px);
    if (!px)
        return PSEQ_ERR_OUT_OF_MEMORY;
    pseq_result_t rc = synth_capture_pixels(f, c, px);
    if (!rc)
        rc = synth_write_pixels(path, c, px);
    free(px);
    return rc;
}

pseq_result_t synth_write_passes(const char *path, const synth_field_t *f, const synth_capture_t *c, uint32_t passes,
                                 double spacing_m, int probe_set)
{
    size_t texels = (size_t)c->width * c->height, n = (size_t)c->count * passes;
    size_t slice_bytes = pseq_pixel_bytes(c->pixel_type, 3, texels);
    unsigned char *pixels = malloc(slice_bytes * n);
    float *one = malloc(texels * 3 * sizeof *one);
    pseq_volume_entry_t *entries = calloc(n, sizeof *entries);
    pseq_result_t rc = PSEQ_ERR_OUT_OF_MEMORY;
    if (!pixels || !entries || !one)
        goto done;
    double step = c->count > 1 ? (c->z_last - c->z_first) / (c->count - 1) : 0;
    for (size_t i = 0; i < n; i++) {
        uint32_t k = (uint32_t)(i / passes), j = (uint32_t)(i % passes);
        synth_capture_t one_probe = *c;
        one_probe.count = 1;
        one_probe.z_first = one_probe.z_last = 0;
        double z = synth_probe_z(c, k) + step * j / passes;
        for (int a = 0; a < 3; a++)
            one_probe.origin[a] = c->origin[a] + z * c->axis[a];
        one_probe.origin[0] += spacing_m * j;
        entries[i].z = z;
        entries[i].frame = (int64_t)i;
        memcpy(entries[i].position, one_probe.origin, sizeof entries[i].position);
        memcpy(entries[i].orientation, c->orientation, sizeof entries[i].orientation);
        if ((rc = synth_capture_pixels(f, &one_probe, one)) ||
            (rc = pseq_pixels_encode(c->pixel_type, 3, one, texels, pixels + i * slice_bytes)))
            goto done;
    }
    double axis_origin[3] = { c->origin[0] + 0.5 * spacing_m * (passes - 1), c->origin[1], c->origin[2] };
    rc = write_record(path, c, axis_origin, n, entries, pixels, probe_set); /* the axis runs between the passes */
done:
    free(pixels);
    free(entries);
    free(one);
    return rc;
}

double synth_uniform(uint64_t *s)
{
    *s ^= *s >> 12;
    *s ^= *s << 25;
    *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ull) >> 11) * 0x1p-53;
}
