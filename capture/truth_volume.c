/* truth_volume.c — see truth_volume.h. The axis is the one pseq assemble
 * fits (capture/path.h: the principal direction of the probes' positions),
 * oriented so that z grows with the frame number; z_k is each sphere
 * centre's coordinate along it. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "path.h"
#include "pseq_records.h"
#include "truth_volume.h"

typedef struct slice {
    int64_t frame;
    double z;
    size_t record;
    double position[3];
} slice_t;

static int by_z(const void *a, const void *b)
{
    const slice_t *x = a, *y = b;
    return x->z < y->z ? -1 : x->z > y->z;
}

static pseq_result_t say(char *m, pseq_result_t rc, const char *fmt, const char *a, const char *b)
{
    snprintf(m, 512, fmt, a, b);
    return rc;
}

pseq_result_t truth_volume_write(const char *in, const char *out, char message[512])
{
    pseq_reader_t *r = NULL;
    pseq_result_t rc = pseq_reader_open(&r, in, NULL, 0);
    if (rc) {
        say(message, rc, "%s: %s", in, r ? pseq_reader_message(r) : pseq_strerror(rc));
        pseq_reader_close(&r);
        return rc;
    }
    size_t count = pseq_reader_count_matching(r, PSEQ_KIND_PROBE, PSEQ_NO_CAMERA, PSEQ_ANY_FRAME);
    slice_t *s = calloc(count ? count : 1, sizeof *s);
    pseq_volume_entry_t *entries = calloc(count ? count : 1, sizeof *entries);
    unsigned char *pixels = NULL;
    pseq_volume_t v;
    memset(&v, 0, sizeof v);
    size_t n = 0, pose_count = 0;
    pseq_tracking_sample_t *poses = NULL;
    if (!s || !entries) {
        rc = say(message, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory%s", in, "");
        goto done;
    }
    /* the ground-truth latlong probes, their size and pixel type */
    for (size_t i = 0, start = 0; n < count; start = i + 1) {
        if (pseq_reader_find(r, PSEQ_KIND_PROBE, PSEQ_NO_CAMERA, PSEQ_ANY_FRAME, start, &i))
            break;
        pseq_payload_t p;
        pseq_probe_t pr;
        if ((rc = pseq_reader_load(r, i, &p)) || (rc = pseq_parse_probe(&p, &pr))) {
            pseq_payload_release(r, &p);
            say(message, rc, "%s: probe record: %s", in, pseq_strerror(rc));
            goto done;
        }
        int ok = (pr.flags & PSEQ_PROBE_GROUND_TRUTH) && pr.mapping == PSEQ_MAP_LATLONG && pr.channels == 3 &&
                 pr.pixel_type == PSEQ_PIXEL_FLOAT;
        if (ok && n && (pr.width != v.width || pr.height != v.height))
            ok = 0;
        if (ok) {
            v.width = pr.width;
            v.height = pr.height;
            s[n].frame = pr.frame;
            s[n].record = i;
            memcpy(s[n].position, pr.position, sizeof s[n].position);
            n++;
        }
        pseq_payload_release(r, &p);
    }
    if (n < 2) {
        rc = say(message, PSEQ_ERR_NOT_FOUND, "%s: fewer than two ground-truth latlong float probes (pseq capture simulate --truth latlong)%s", in, "");
        goto done;
    }
    /* the capture axis as pseq assemble fits it (capture/path.h), the frame
     * number standing in for the time so that z grows with it */
    pseq_path_point_t *points = calloc(n, sizeof *points);
    pseq_axis_t axis;
    if (!points) {
        rc = say(message, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory%s", in, "");
        goto done;
    }
    for (size_t k = 0; k < n; k++) {
        points[k].frame = s[k].frame;
        points[k].time_us = (double)s[k].frame;
        memcpy(points[k].position, s[k].position, sizeof points[k].position);
    }
    rc = pseq_path_fit_axis(points, n, &axis);
    free(points);
    if (rc) {
        say(message, rc, "%s: cannot fit the capture axis: %s", in, pseq_strerror(rc));
        goto done;
    }
    for (size_t k = 0; k < n; k++)
        s[k].z = pseq_axis_z(&axis, s[k].position);
    qsort(s, n, sizeof *s, by_z);
    /* probes at the same place (standing still) keep the first */
    size_t m = 0;
    for (size_t k = 0; k < n; k++)
        if (!m || s[k].z > s[m - 1].z + 1e-9)
            s[m++] = s[k];
    n = m;
    v.mapping = PSEQ_MAP_LATLONG;
    v.channels = 3;
    v.pixel_type = PSEQ_PIXEL_FLOAT;
    v.count = (uint32_t)n;
    memcpy(v.axis_origin, axis.origin, sizeof v.axis_origin);
    memcpy(v.axis_direction, axis.direction, sizeof v.axis_direction);
    size_t slice = pseq_pixel_bytes(PSEQ_PIXEL_FLOAT, 3, (uint64_t)v.width * v.height);
    pixels = malloc(slice * n);
    if (!pixels) {
        rc = say(message, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory%s", in, "");
        goto done;
    }
    /* the sphere as the reference camera saw it */
    size_t ci;
    uint32_t reference = 0;
    if (!pseq_reader_find(r, PSEQ_KIND_CALIBRATION, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &ci)) {
        pseq_payload_t p;
        pseq_calibration_t cal;
        if (!pseq_reader_load(r, ci, &p) && !pseq_parse_calibration(&p, &cal))
            reference = cal.reference_camera;
        pseq_payload_release(r, &p);
    }
    if (!pseq_find_calibration(r, reference, 0, &ci)) {
        pseq_payload_t p;
        pseq_calibration_t cal;
        if (!pseq_reader_load(r, ci, &p) && !pseq_parse_calibration(&p, &cal))
            v.sphere = cal.sphere;
        pseq_payload_release(r, &p);
    }
    /* orientation of each frame from tracking (identity if none) */
    for (size_t ti = 0, start = 0;
         !pseq_reader_find(r, PSEQ_KIND_TRACKING, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, start, &ti); start = ti + 1) {
        pseq_payload_t tp;
        pseq_tracking_t t;
        if (!pseq_reader_load(r, ti, &tp) && !pseq_parse_tracking(&tp, &t) && t.count) {
            pseq_tracking_sample_t *grown = realloc(poses, (pose_count + t.count) * sizeof *poses);
            if (grown) {
                poses = grown;
                memcpy(poses + pose_count, t.samples, t.count * sizeof *poses);
                pose_count += t.count;
            }
        }
        pseq_payload_release(r, &tp);
    }
    for (size_t k = 0; k < n; k++) {
        pseq_payload_t p;
        pseq_probe_t pr;
        if ((rc = pseq_reader_load(r, s[k].record, &p)) || (rc = pseq_parse_probe(&p, &pr))) {
            pseq_payload_release(r, &p);
            say(message, rc, "%s: probe record: %s", in, pseq_strerror(rc));
            goto done;
        }
        memcpy(pixels + k * slice, pr.pixels, slice);
        pseq_payload_release(r, &p);
        /* a NaN or infinite texel would spread through every render lit by
         * the volume (bilinear and trilinear weights): refuse it here */
        const float *f = (const float *)(pixels + k * slice);
        for (size_t j = 0; j < slice / sizeof *f; j++)
            if (!isfinite(f[j])) {
                snprintf(message, 512, "%.400s: ground-truth probe of frame %lld: texel %zu is not finite", in,
                         (long long)s[k].frame, j / 3);
                rc = PSEQ_ERR_CORRUPT;
                goto done;
            }
        entries[k].z = s[k].z;
        entries[k].frame = s[k].frame;
        memcpy(entries[k].position, s[k].position, sizeof entries[k].position);
        entries[k].orientation[0] = 1;
        for (size_t j = 0; j < pose_count; j++)
            if (poses[j].frame == s[k].frame) {
                memcpy(entries[k].orientation, poses[j].orientation, sizeof entries[k].orientation);
                break;
            }
    }
    v.entries = entries;
    v.pixels = pixels;
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.flags = PSEQ_WRITE_OVERWRITE;
    wo.sync = PSEQ_SYNC_NEVER;
    pseq_writer_t *w = NULL;
    rc = pseq_writer_open(&w, out, NULL, &wo);
    pseq_kv_t prov[] = { { "tool", "pseq fig9" }, { "inputs", in },
                         { "command", "volume of the simulator's ground-truth latlong probes" } };
    if (!rc)
        rc = pseq_write_provenance(w, prov, 3);
    if (!rc)
        rc = pseq_write_volume(w, &v, PSEQ_CODEC_NONE);
    if (!rc)
        rc = pseq_writer_finish(w);
    if (rc)
        say(message, rc, "%s: %s", out, w ? pseq_writer_message(w) : pseq_strerror(rc));
    pseq_writer_close(&w);
done:
    free(poses);
    free(s);
    free(entries);
    free(pixels);
    pseq_reader_close(&r);
    return rc;
}
