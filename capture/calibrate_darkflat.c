/* calibrate_darkflat.c — fixed-pattern noise from calibration captures
 * (calibrate.h; the shading correction of the paper's section 4.1).
 *
 * Dark: captures with no light reaching the sensor (a capped lens), with
 * exposure stacks, so that every exposure's readout of every pixel is seen.
 * The dark offset of exposure j at pixel x is the mean readout over the
 * frames minus the black level (the calibration's: black and dark only act
 * through their sum, so the split stays the rig's). Read noise averages out
 * as 1/√frames.
 *
 * Flat: captures of a uniform field (an integrating sphere, a diffuser; for
 * the simulator a uniform environment). Each pixel's radiance by Eq. 3 after
 * black and (new) dark correction, averaged over the frames, divided by the
 * mean over all pixels: the flat field has mean 1, as the calibration record
 * wants. Saturated or unexposed readouts are left out; a pixel with none
 * keeps gain 1.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "calibrate_common.h"

/* Frames of `camera` in a capture file, within the options' range. */
static size_t frames_of(pseq_reader_t *r, uint16_t kind, uint32_t camera, const pseq_calibrate_options_t *o,
                        size_t *indices, size_t cap)
{
    size_t n = 0;
    for (size_t i = 0; pseq_reader_find(r, kind, camera, PSEQ_ANY_FRAME, i, &i) == PSEQ_OK && n < cap; i++) {
        pseq_record_info_t info;
        pseq_reader_info(r, i, &info);
        if ((o->first_frame != PSEQ_ANY_FRAME && info.frame < o->first_frame) ||
            (o->last_frame != PSEQ_ANY_FRAME && info.frame > o->last_frame))
            continue;
        indices[n++] = i;
    }
    return n;
}

/* Mean of every readout over the dark frames, minus black. */
static pseq_result_t estimate_dark(pseq_reader_t *r, const char *path, const cal_camera_t *c,
                                   const pseq_calibrate_options_t *o, float *dark, uint32_t *used, char *msg)
{
    const pseq_calibration_t *cal = &c->cal;
    size_t plane = (size_t)cal->width * cal->height, total = plane * cal->exposure_count;
    size_t cap = pseq_reader_count(r);
    size_t *idx = malloc((cap ? cap : 1) * sizeof *idx);
    double *sum = calloc(total, sizeof *sum);
    if (!idx || !sum) {
        free(idx);
        free(sum);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    size_t n = frames_of(r, PSEQ_KIND_EXPOSURE_STACK, c->id, o, idx, cap);
    pseq_result_t rc = PSEQ_OK;
    if (n == 0)
        rc = PSEQ_ERR_NOT_FOUND,
        snprintf(msg, PSEQ_MESSAGE_SIZE,
                 "%s: no exposure stacks from camera %u (dark frames need every readout: capture them with stacks)",
                 path, c->id);
    for (size_t f = 0; f < n && !rc; f++) {
        pseq_payload_t p;
        pseq_exposure_stack_t st;
        if ((rc = pseq_reader_load(r, idx[f], &p)))
            break;
        if ((rc = pseq_parse_exposure_stack(&p, &st)) || st.width != cal->width || st.height != cal->height ||
            st.exposure_count != cal->exposure_count) {
            snprintf(msg, PSEQ_MESSAGE_SIZE,
                     "%s: frame %lld: camera %u: the exposure stack does not match the calibration (%ux%u, %u "
                     "exposures)",
                     path, (long long)st.frame, c->id, cal->width, cal->height, cal->exposure_count);
            rc = rc ? rc : PSEQ_ERR_CORRUPT;
        } else {
            for (size_t i = 0; i < total; i++)
                sum[i] += st.sample_bits == 16 ? ((const uint16_t *)st.samples)[i] : ((const uint8_t *)st.samples)[i];
        }
        pseq_payload_release(r, &p);
    }
    if (!rc)
        for (size_t i = 0; i < total; i++)
            dark[i] = (float)(sum[i] / (double)n - cal->black_level);
    *used = (uint32_t)n;
    free(idx);
    free(sum);
    return rc;
}

/* Mean radiance per pixel of the uniform field, normalised to mean 1. */
static pseq_result_t estimate_flat(pseq_reader_t *r, const char *path, const cal_camera_t *c, const float *dark,
                                   const pseq_calibrate_options_t *o, float *flat, uint32_t *used, char *msg)
{
    pseq_calibration_t cal = c->cal;
    cal.dark = dark;
    cal.flat = NULL;
    pseq_shading_t sh;
    pseq_result_t rc = pseq_shading_init(&sh, &cal);
    if (rc)
        return rc;
    size_t plane = (size_t)cal.width * cal.height;
    size_t cap = pseq_reader_count(r);
    size_t *idx = malloc((cap ? cap : 1) * sizeof *idx);
    double *sum = calloc(plane, sizeof *sum);
    uint32_t *count = calloc(plane, sizeof *count);
    float *E = malloc(plane * sizeof *E);
    if (!idx || !sum || !count || !E) {
        rc = PSEQ_ERR_OUT_OF_MEMORY;
        goto out;
    }
    size_t n = frames_of(r, PSEQ_KIND_RAW_FRAME, c->id, o, idx, cap);
    if (n == 0) {
        snprintf(msg, PSEQ_MESSAGE_SIZE, "%s: no raw frames from camera %u", path, c->id);
        rc = PSEQ_ERR_NOT_FOUND;
    }
    for (size_t f = 0; f < n && !rc; f++) {
        pseq_payload_t p;
        pseq_raw_frame_t fr;
        char why[256];
        if ((rc = pseq_reader_load(r, idx[f], &p)))
            break;
        if ((rc = pseq_parse_raw_frame(&p, &fr)) || (rc = pseq_shading_check_frame(&sh, &fr, why))) {
            snprintf(msg, PSEQ_MESSAGE_SIZE, "%s: frame %lld: camera %u: %s", path, (long long)fr.frame,
                     c->id, rc == PSEQ_ERR_CORRUPT ? why : pseq_strerror(rc));
        } else {
            pseq_hdr_eq3_rows(&sh, &fr, 0, fr.height, E, NULL);
            for (size_t i = 0; i < plane; i++)
                /* Saturated, or below a few DN where quantization dominates. */
                if (fr.mantissa[i] < cal.saturation_level && fr.mantissa[i] > cal.black_level + 8 && E[i] > 0) {
                    sum[i] += E[i];
                    count[i]++;
                }
        }
        pseq_payload_release(r, &p);
    }
    if (!rc) {
        double total = 0;
        size_t seen = 0;
        for (size_t i = 0; i < plane; i++)
            if (count[i]) {
                total += sum[i] / count[i];
                seen++;
            }
        if (seen < plane / 2) {
            snprintf(msg, PSEQ_MESSAGE_SIZE,
                     "%s: camera %u: only %zu of %zu pixels are exposed in the flat field captures", path, c->id, seen,
                     plane);
            rc = PSEQ_ERR_CORRUPT;
        } else {
            double mean = total / seen;
            for (size_t i = 0; i < plane; i++)
                flat[i] = count[i] ? (float)(sum[i] / count[i] / mean) : 1.0f;
        }
    }
    *used = (uint32_t)n;
out:
    pseq_shading_free(&sh);
    free(idx);
    free(sum);
    free(count);
    free(E);
    return rc;
}

static double rms_change(const float *a, const float *b, size_t n, double fallback)
{
    double s = 0;
    for (size_t i = 0; i < n; i++) {
        double d = a[i] - (b ? b[i] : fallback);
        s += d * d;
    }
    return n ? sqrt(s / n) : 0;
}

pseq_result_t pseq_calibrate_darkflat(const char *in_path, const char *out, const pseq_calibrate_options_t *o,
                                      pseq_calibrate_report_t *report, char message[PSEQ_MESSAGE_SIZE])
{
    memset(report, 0, sizeof *report);
    cal_input_t in;
    pseq_result_t rc = cal_open(in_path, o, 0, &in, message);
    pseq_reader_t *dark_r = NULL, *flat_r = NULL;
    if (!rc && o->dark_path && (rc = pseq_reader_open(&dark_r, o->dark_path, NULL, 0)))
        snprintf(message, PSEQ_MESSAGE_SIZE, "%s: %s", o->dark_path, pseq_reader_message(dark_r));
    if (!rc && o->flat_path && (rc = pseq_reader_open(&flat_r, o->flat_path, NULL, 0)))
        snprintf(message, PSEQ_MESSAGE_SIZE, "%s: %s", o->flat_path, pseq_reader_message(flat_r));
    pseq_calibration_t updated[CAL_MAX_CAMERAS];
    float *darks[CAL_MAX_CAMERAS] = { NULL }, *flats[CAL_MAX_CAMERAS] = { NULL };
    size_t n = 0;
    for (size_t k = 0; k < in.camera_count && !rc; k++, n++) {
        const cal_camera_t *c = &in.cams[k];
        size_t plane = (size_t)c->cal.width * c->cal.height;
        pseq_calibrate_camera_t *res = &report->camera[n];
        res->camera = c->id;
        updated[n] = c->cal;
        if (dark_r) {
            uint32_t used = 0;
            if (!(darks[n] = malloc(plane * c->cal.exposure_count * sizeof **darks)))
                rc = PSEQ_ERR_OUT_OF_MEMORY;
            else if (!(rc = estimate_dark(dark_r, o->dark_path, c, o, darks[n], &used, message))) {
                res->dark_rms_change_dn = rms_change(darks[n], c->cal.dark, plane * c->cal.exposure_count, 0);
                updated[n].dark = darks[n];
                res->frames_used = used;
            }
        }
        if (!rc && flat_r) {
            uint32_t used = 0;
            if (!(flats[n] = malloc(plane * sizeof **flats)))
                rc = PSEQ_ERR_OUT_OF_MEMORY;
            else if (!(rc = estimate_flat(flat_r, o->flat_path, c, updated[n].dark, o, flats[n], &used, message))) {
                res->flat_rms_change = rms_change(flats[n], c->cal.flat, plane, 1);
                updated[n].flat = flats[n];
                if (used > res->frames_used)
                    res->frames_used = used;
            }
        }
    }
    report->cameras = (uint32_t)n;
    if (!rc && !o->dry_run)
        rc = cal_write(&in, out, updated, n, o, "estimated: dark offsets and flat field from calibration captures",
                       message);
    for (size_t k = 0; k < n; k++) {
        free(darks[k]);
        free(flats[k]);
    }
    pseq_reader_close(&dark_r);
    pseq_reader_close(&flat_r);
    cal_close(&in);
    return rc;
}
