/* calibrate_common.c — see calibrate_common.h. */
#include "calibrate_common.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "libformat/util/message.h"
#include "pseq_mapping.h"
#include "pseq_pixel.h"
#include "provenance.h"

static const char *why(pseq_reader_t *r, pseq_result_t rc)
{
    const char *m = r ? pseq_reader_message(r) : "";
    return m && *m ? m : pseq_strerror(rc);
}

void pseq_calibrate_options_default(pseq_calibrate_options_t *o)
{
    memset(o, 0, sizeof *o);
    o->first_frame = PSEQ_ANY_FRAME;
    o->last_frame = PSEQ_ANY_FRAME;
    o->max_frames = 8;
    o->camera = PSEQ_ANY_CAMERA;
}

static int by_i64(const void *a, const void *b)
{
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* The record camera k recorded at `frame`: a raw frame, or else an image of
 * the sphere as that camera took it (an imported photograph: a sphere-view
 * probe). PSEQ_ERR_NOT_FOUND if neither. */
static pseq_result_t camera_image(const cal_input_t *in, uint32_t camera, int64_t frame, size_t *index)
{
    if (pseq_reader_find(in->r, PSEQ_KIND_RAW_FRAME, camera, frame, 0, index) == PSEQ_OK)
        return PSEQ_OK;
    return pseq_reader_find(in->r, PSEQ_KIND_PROBE, camera, frame, 0, index);
}

/* Frames that every camera has an image of, in the options' range: raw
 * frames, or where the file has none, probes of the camera (only a
 * sphere-view probe carries a camera id together with its camera's pixels). */
static pseq_result_t choose_frames(cal_input_t *in, const pseq_calibrate_options_t *o, char *msg)
{
    uint16_t kind = PSEQ_KIND_RAW_FRAME;
    size_t n = pseq_reader_count_matching(in->r, kind, in->cams[0].id, PSEQ_ANY_FRAME);
    if (n == 0) {
        kind = PSEQ_KIND_PROBE;
        n = pseq_reader_count_matching(in->r, kind, in->cams[0].id, PSEQ_ANY_FRAME);
    }
    in->frames = malloc((n ? n : 1) * sizeof *in->frames);
    if (!in->frames)
        return PSEQ_ERR_OUT_OF_MEMORY;
    size_t m = 0;
    for (size_t i = 0; pseq_reader_find(in->r, kind, in->cams[0].id, PSEQ_ANY_FRAME, i, &i) == PSEQ_OK; i++) {
        pseq_record_info_t info;
        pseq_reader_info(in->r, i, &info);
        if ((o->first_frame != PSEQ_ANY_FRAME && info.frame < o->first_frame) ||
            (o->last_frame != PSEQ_ANY_FRAME && info.frame > o->last_frame))
            continue;
        int all = 1;
        for (size_t k = 1; k < in->camera_count; k++) {
            size_t j;
            all &= camera_image(in, in->cams[k].id, info.frame, &j) == PSEQ_OK;
        }
        if (all && m < n)
            in->frames[m++] = info.frame;
    }
    qsort(in->frames, m, sizeof *in->frames, by_i64);
    size_t keep = o->max_frames ? o->max_frames : 8;
    if (m > keep) { /* evenly spread over the range */
        for (size_t k = 0; k < keep; k++)
            in->frames[k] = in->frames[k * (m - 1) / (keep - 1 ? keep - 1 : 1)];
        m = keep;
    }
    in->frame_count = m;
    if (m == 0)
        return pseq_say(msg, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "%s: no frame that every camera recorded%s", in->path,
                   o->first_frame != PSEQ_ANY_FRAME || o->last_frame != PSEQ_ANY_FRAME ? " in the range given" : "");
    return PSEQ_OK;
}

pseq_result_t cal_open(const char *path, const pseq_calibrate_options_t *o, int need_frames, cal_input_t *in,
                       char message[PSEQ_MESSAGE_SIZE])
{
    memset(in, 0, sizeof *in);
    in->path = path;
    pseq_result_t rc = pseq_reader_open(&in->r, path, NULL, 0);
    if (rc)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: %s", path, why(in->r, rc));
    for (size_t i = 0; pseq_reader_find(in->r, PSEQ_KIND_CAMERA, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, i, &i) == PSEQ_OK;
         i++) {
        pseq_camera_t cam;
        if ((rc = pseq_read_camera(in->r, i, &cam)))
            return pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: camera record %zu: %s", path, i, why(in->r, rc));
        if (in->camera_count == CAL_MAX_CAMERAS)
            return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_LIMIT, "%s: more than %d cameras", path, CAL_MAX_CAMERAS);
        cal_camera_t *c = &in->cams[in->camera_count++];
        c->id = cam.id;
        c->band = cam.band;
    }
    if (in->camera_count == 0)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "%s: no camera records", path);
    if (need_frames && (rc = choose_frames(in, o, message)))
        return rc;
    int64_t at = in->frame_count ? in->frames[0] : INT64_MAX;
    for (size_t k = 0; k < in->camera_count; k++) {
        cal_camera_t *c = &in->cams[k];
        if (pseq_find_calibration(in->r, c->id, at, &c->record))
            return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND,
                       "%s: camera %u has no calibration record%s (its exposure table is needed)", path, c->id,
                       in->frame_count ? " for the frames used" : "");
        if ((rc = pseq_reader_load(in->r, c->record, &c->payload)) ||
            (rc = pseq_parse_calibration(&c->payload, &c->cal)))
            return pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: calibration record %zu: %s", path, c->record, why(in->r, rc));
        if ((rc = pseq_shading_init(&c->shading, &c->cal)))
            return pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: camera %u: the calibration's exposure table or levels are unusable", path,
                       c->id);
    }
    in->reference = 0;
    for (size_t k = 0; k < in->camera_count; k++)
        if (in->cams[k].id == in->cams[0].cal.reference_camera)
            in->reference = (int)k;
    return PSEQ_OK;
}

void cal_close(cal_input_t *in)
{
    for (size_t k = 0; k < in->camera_count; k++) {
        pseq_shading_free(&in->cams[k].shading);
        pseq_payload_release(in->r, &in->cams[k].payload);
    }
    free(in->frames);
    pseq_reader_close(&in->r);
    memset(in, 0, sizeof *in);
}

/* Radiance of a sphere-view probe (record i) as the mean of its channels:
 * the image its camera took, already in radiance (imported photographs). */
static pseq_result_t probe_radiance(cal_input_t *in, const cal_camera_t *c, size_t i, int64_t frame, float *plane,
                                    char *message)
{
    pseq_payload_t p;
    pseq_probe_t pr;
    pseq_result_t rc = pseq_reader_load(in->r, i, &p);
    if (rc)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: frame %lld: camera %u: %s", in->path, (long long)frame, c->id, why(in->r, rc));
    if ((rc = pseq_parse_probe(&p, &pr))) {
        pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: frame %lld: camera %u: probe record %zu: %s", in->path, (long long)frame, c->id, i,
            pseq_strerror(rc));
    } else if (pr.mapping != PSEQ_MAP_SPHERE_VIEW || pr.width != c->cal.width || pr.height != c->cal.height) {
        rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT,
                 "%s: frame %lld: camera %u: the probe is a %ux%u %s image, not the camera's %ux%u view of the sphere",
                 in->path, (long long)frame, c->id, pr.width, pr.height, pseq_mapping_name(pr.mapping), c->cal.width,
                 c->cal.height);
    } else {
        size_t n = (size_t)pr.width * pr.height;
        float *rgb = malloc(n * pr.channels * sizeof *rgb);
        if (!rgb)
            rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_OUT_OF_MEMORY, "%s: out of memory for a %ux%u probe", in->path, pr.width,
                     pr.height);
        else if ((rc = pseq_pixels_decode(pr.pixel_type, pr.channels, pr.pixels, n, rgb)))
            pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: frame %lld: camera %u: %s", in->path, (long long)frame, c->id, pseq_strerror(rc));
        for (size_t k = 0; !rc && k < n; k++) {
            double sum = 0;
            for (uint32_t ch = 0; ch < pr.channels; ch++)
                sum += rgb[k * pr.channels + ch];
            plane[k] = (float)(sum / pr.channels);
        }
        free(rgb);
    }
    pseq_payload_release(in->r, &p);
    return rc;
}

pseq_result_t cal_radiance(cal_input_t *in, size_t k, int64_t frame, float *plane,
                           char message[PSEQ_MESSAGE_SIZE])
{
    const cal_camera_t *c = &in->cams[k];
    size_t i;
    pseq_result_t rc = camera_image(in, c->id, frame, &i);
    if (rc)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: frame %lld: no raw frame or image of the sphere from camera %u", in->path,
                   (long long)frame, c->id);
    pseq_record_info_t info;
    pseq_reader_info(in->r, i, &info);
    if (info.kind == PSEQ_KIND_PROBE)
        return probe_radiance(in, c, i, frame, plane, message);
    pseq_payload_t p;
    pseq_raw_frame_t f;
    if ((rc = pseq_reader_load(in->r, i, &p)))
        return pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: frame %lld: camera %u: %s", in->path, (long long)frame, c->id, why(in->r, rc));
    char what[256];
    if (!(rc = pseq_parse_raw_frame(&p, &f)) && !(rc = pseq_shading_check_frame(&c->shading, &f, what)))
        pseq_hdr_eq3_rows(&c->shading, &f, 0, f.height, plane, NULL);
    else if (rc)
        pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: frame %lld: camera %u: %s", in->path, (long long)frame, c->id,
            rc == PSEQ_ERR_CORRUPT ? what : pseq_strerror(rc));
    pseq_payload_release(in->r, &p);
    return rc;
}

pseq_result_t cal_write(cal_input_t *in, const char *out_path, const pseq_calibration_t *updated, size_t count,
                        const pseq_calibrate_options_t *o, const char *what,
                        char message[PSEQ_MESSAGE_SIZE])
{
    const char *dest = out_path ? out_path : in->path;
    if (out_path && !o->overwrite && access(out_path, F_OK) == 0)
        return pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_EXISTS, "%s: exists (not replacing it; --force to)", out_path);
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.flags = (!out_path || o->overwrite) ? PSEQ_WRITE_OVERWRITE : 0;
    wo.sync = o->sync_never ? PSEQ_SYNC_NEVER : PSEQ_SYNC_AT_CLOSE;
    pseq_writer_t *w = NULL;
    pseq_result_t rc = pseq_writer_open(&w, dest, NULL, &wo);
    size_t n = pseq_reader_count(in->r);
    int input_damaged = 0; /* a record of IN failed its check: said against IN, not the output */
    for (size_t i = 0; i < n && !rc; i++) {
        pseq_record_info_t info;
        pseq_reader_info(in->r, i, &info);
        int replaced = -1;
        for (size_t k = 0; k < count; k++)
            if (info.kind == PSEQ_KIND_CALIBRATION && info.camera == updated[k].camera &&
                info.frame == updated[k].valid_from_frame)
                replaced = (int)k;
        rc = replaced >= 0 ? pseq_write_calibration(w, &updated[replaced]) : pseq_writer_copy(w, in->r, i);
        input_damaged = rc && replaced < 0 && !*pseq_writer_message(w);
    }
    if (!rc)
        rc = capture_write_provenance(w, "pseq calibrate", o->command, what, in->path);
    if (!rc)
        rc = pseq_writer_finish(w);
    if (rc && input_damaged)
        pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: %s", in->path, pseq_reader_message(in->r));
    else if (rc)
        pseq_say(message, PSEQ_MESSAGE_SIZE, rc, "%s: %s", dest, *pseq_writer_message(w) ? pseq_writer_message(w) : pseq_strerror(rc));
    pseq_writer_close(&w);
    return rc;
}
