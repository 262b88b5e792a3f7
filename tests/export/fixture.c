/* fixture.c — containers with known content (fixture.h). */
#include "fixture.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <unistd.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/util/vecmath.h"
#include "pseq_pixel.h"
#include "pseq_records.h"

const double fixture_axis_origin[3] = { 0.5, 1.0, -2.0 };
const double fixture_axis_direction[3] = { 1.0, 0.0, 0.0 };
/* 30° about +y: cos 15°, 0, sin 15°, 0 */
const double fixture_orientation[4] = { 0.96592582628906831, 0.0, 0.25881904510252074, 0.0 };

void fixture_radiance(const double d[3], double z, double out[3])
{
    double s = 1.0 + 0.5 * z;
    out[0] = (1.25 + d[0]) * s;
    out[1] = (1.25 + d[1]) * s * 0.5;
    out[2] = (1.25 + d[2]) * s * 2.0;
}

void fixture_latlong_direction(uint32_t width, uint32_t height, double x, double y, double d[3])
{
    /* ImfEnvmap.cpp: longitude decreases to the right from +π, latitude
     * from +π/2 at the top; direction (sin lon cos lat, sin lat, cos lon cos lat). */
    double u = (x + 0.5) / width, v = (y + 0.5) / height;
    double lon = PSEQ_PI - 2 * PSEQ_PI * u, lat = PSEQ_PI * (0.5 - v);
    d[0] = sin(lon) * cos(lat);
    d[1] = sin(lat);
    d[2] = cos(lon) * cos(lat);
}

static void fill(const fixture_t *f, double z, const double *rig_to_world, float *rgb)
{
    if (f->constant_z)
        z = 0;
    for (uint32_t y = 0; y < f->height; y++)
        for (uint32_t x = 0; x < f->width; x++) {
            double d[3], w[3], L[3];
            fixture_latlong_direction(f->width, f->height, x, y, d);
            if (rig_to_world)
                pseq_quat_rotate(rig_to_world, d, w);
            else
                memcpy(w, d, sizeof w);
            fixture_radiance(w, z, L);
            float *o = rgb + 3 * ((size_t)y * f->width + x);
            for (int c = 0; c < 3; c++)
                o[c] = (float)L[c];
        }
}

static void position_at(double z, double p[3])
{
    for (int k = 0; k < 3; k++)
        p[k] = fixture_axis_origin[k] + z * fixture_axis_direction[k];
}

static pseq_result_t write_metadata(pseq_writer_t *w, const fixture_t *f)
{
    pseq_kv_t session[] = { { "name", "export fixture" }, { "rig", "synthetic" }, { "notes", "tests/export" } };
    pseq_kv_t prov[] = { { "tool", "tests/export/fixture" }, { "version", "1" } };
    pseq_result_t rc = pseq_write_session(w, session, 3);
    if (!rc)
        rc = pseq_write_provenance(w, prov, 2);
    pseq_camera_t cam = { .id = 0, .band = PSEQ_BAND_RED, .width = 32, .height = 32, .bit_depth = 8,
                          .exposure_count = 2 };
    strcpy(cam.name, "red");
    if (!rc)
        rc = pseq_write_camera(w, &cam);
    pseq_exposure_t ex[2] = { { 0.001, 1, 1000 }, { 0.004, 1, 250 } };
    pseq_calibration_t cal = { .camera = 0, .valid_from_frame = f->first_frame, .width = 32, .height = 32,
                               .exposure_count = 2, .exposures = ex, .black_level = 2, .saturation_level = 250,
                               .sphere = { { 16, 16 }, 15, 0.025, PSEQ_VIEW_ORTHOGRAPHIC, 0, 0.02 },
                               .reference_camera = 0, .alignment = { 1, 0, 0, 0 } };
    if (!rc)
        rc = pseq_write_calibration(w, &cal);
    pseq_tracking_sample_t *t = calloc(f->probes, sizeof *t);
    if (!t)
        return PSEQ_ERR_OUT_OF_MEMORY;
    for (uint32_t k = 0; k < f->probes; k++) {
        t[k].frame = f->first_frame + k;
        t[k].time_us = 40000 * (int64_t)k;
        position_at(k * f->spacing_m, t[k].position);
        memcpy(t[k].orientation, fixture_orientation, sizeof t[k].orientation);
        t[k].quality = 1;
    }
    if (!rc)
        rc = pseq_write_tracking(w, t, f->probes);
    free(t);
    return rc;
}

pseq_result_t fixture_write(const char *path, const fixture_t *f)
{
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.codec = (uint8_t)f->codec;
    wo.sync = PSEQ_SYNC_NEVER;
    wo.flags = PSEQ_WRITE_OVERWRITE;
    pseq_writer_t *w = NULL;
    pseq_result_t rc = pseq_writer_open(&w, path, NULL, &wo);
    size_t n = (size_t)f->width * f->height;
    float *rgb = malloc(n * 3 * sizeof(float));
    void *enc = malloc(n * 3 * sizeof(float));
    if (!rc && (!rgb || !enc))
        rc = PSEQ_ERR_OUT_OF_MEMORY;
    if (!rc)
        rc = write_metadata(w, f);
    for (uint32_t k = 0; k < f->probes && !rc; k++) {
        double z = k * f->spacing_m;
        pseq_probe_t p = { .frame = f->first_frame + k, .time_us = 40000 * (int64_t)k, .camera = PSEQ_NO_CAMERA,
                           .mapping = PSEQ_MAP_LATLONG, .width = f->width, .height = f->height, .channels = 3,
                           .axis_z = z };
        position_at(z, p.position);
        memcpy(p.orientation, fixture_orientation, sizeof p.orientation);
        fill(f, z, fixture_orientation, rgb);
        if (f->with_probes) {
            p.pixel_type = f->pixel_type;
            rc = pseq_pixels_encode(f->pixel_type, 3, rgb, n, enc);
            p.pixels = enc;
            if (!rc)
                rc = pseq_write_probe(w, &p);
        }
        if (f->with_truth && !rc) {
            p.pixel_type = PSEQ_PIXEL_FLOAT;
            p.flags = PSEQ_PROBE_GROUND_TRUTH;
            p.pixels = rgb;
            rc = pseq_write_probe(w, &p);
        }
    }
    if (f->with_volume && !rc) {
        pseq_volume_entry_t *e = calloc(f->probes, sizeof *e);
        pseq_volume_t v = { .mapping = PSEQ_MAP_LATLONG, .width = f->width, .height = f->height, .channels = 3,
                            .pixel_type = PSEQ_PIXEL_FLOAT, .count = f->probes,
                            .sphere = { { 16, 16 }, 15, 0.025, PSEQ_VIEW_ORTHOGRAPHIC, 0, 0.02 }, .entries = e };
        memcpy(v.axis_origin, fixture_axis_origin, sizeof v.axis_origin);
        memcpy(v.axis_direction, fixture_axis_direction, sizeof v.axis_direction);
        rc = e ? PSEQ_OK : PSEQ_ERR_OUT_OF_MEMORY;
        for (uint32_t k = 0; e && k < f->probes; k++) {
            e[k].z = k * f->spacing_m;
            e[k].frame = f->first_frame + k;
            position_at(e[k].z, e[k].position);
            memcpy(e[k].orientation, fixture_orientation, sizeof e[k].orientation);
        }
        /* Streamed, a slice at a time, as a converter writes it. */
        if (!rc)
            rc = pseq_write_volume_begin(w, &v, f->volume_codec);
        for (uint32_t k = 0; k < f->probes && !rc; k++) {
            fill(f, e[k].z, NULL, rgb);
            rc = pseq_writer_put(w, rgb, n * 3 * sizeof(float));
        }
        if (!rc)
            rc = pseq_write_volume_end(w, &v);
        free(e);
    }
    if (!rc)
        rc = pseq_writer_finish(w);
    if (rc)
        fprintf(stderr, "fixture: %s: %s (%s)\n", path, pseq_writer_message(w), pseq_strerror(rc));
    pseq_writer_close(&w);
    free(rgb);
    free(enc);
    return rc;
}

char *fixture_tmpdir(void)
{
    const char *base = getenv("TMPDIR");
    char tmpl[4096];
    snprintf(tmpl, sizeof tmpl, "%s/pseq-export-XXXXXX", base && *base ? base : "/tmp");
    char *d = mkdtemp(tmpl);
    return d ? strdup(d) : NULL;
}

void fixture_rmdir(char *dir)
{
    if (!dir)
        return;
    DIR *d = opendir(dir);
    struct dirent *e;
    while (d && (e = readdir(d))) {
        if (strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0)
            continue;
        char p[4096];
        snprintf(p, sizeof p, "%s/%s", dir, e->d_name);
        unlink(p);
    }
    if (d)
        closedir(d);
    rmdir(dir);
    free(dir);
}

const char *fixture_path(const char *dir, const char *name, int slot)
{
    static char buf[4][4096];
    snprintf(buf[slot & 3], sizeof buf[0], "%s/%s", dir, name);
    return buf[slot & 3];
}

double fixture_rel_rmse(const float *a, const float *b, size_t n)
{
    double e = 0, s = 0;
    for (size_t i = 0; i < n; i++) {
        e += ((double)a[i] - b[i]) * ((double)a[i] - b[i]);
        s += (double)b[i] * b[i];
    }
    return sqrt(e / s);
}
