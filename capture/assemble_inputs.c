/* assemble_inputs.c — gathering and checking assembly's inputs (see
 * assemble_inputs.h). */
#include "assemble_inputs.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/util/message.h"
#include "assemble.h"
#include "libformat/util/vecmath.h"

const char *asm_channel_name(int c)
{
    static const char *names[3] = { "red", "green", "blue" };
    return c >= 0 && c < 3 ? names[c] : "?";
}

static const char *reader_why(pseq_reader_t *r, pseq_result_t rc)
{
    const char *m = pseq_reader_message(r);
    return m && *m ? m : pseq_strerror(rc);
}

/* The probe record's flags, from its fixed part. */
static pseq_result_t probe_flags(pseq_reader_t *r, size_t i, pseq_probe_t *probe)
{
    pseq_payload_t p;
    pseq_result_t rc = pseq_reader_load(r, i, &p);
    if (rc)
        return rc;
    rc = pseq_parse_probe(&p, probe);
    probe->pixels = NULL; /* not kept */
    pseq_payload_release(r, &p);
    return rc;
}

int asm_superseded(const pseq_record_info_t *info, pseq_reader_t *r, size_t index)
{
    /* light tables are derived from the volume alone (spec/format.md §6.11):
     * they go with the volume they were made from */
    if (info->kind == PSEQ_KIND_VOLUME || info->kind == PSEQ_KIND_LIGHT_TABLES ||
        info->kind == PSEQ_KIND_PROBE_SET)
        return 1;
    if (info->kind != PSEQ_KIND_PROBE || (info->flags & PSEQ_RECORD_GROUND_TRUTH))
        return 0;
    pseq_probe_t pr;
    return probe_flags(r, index, &pr) == PSEQ_OK && (pr.flags & PSEQ_PROBE_ASSEMBLED);
}

/* ---- cameras ---- */

static pseq_result_t gather_cameras(pseq_reader_t *r, asm_inputs_t *in, char *msg)
{
    int have[3] = { 0, 0, 0 }, mono = 0;
    uint32_t mono_id = 0;
    for (size_t i = 0; pseq_reader_find(r, PSEQ_KIND_CAMERA, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, i, &i) == PSEQ_OK; i++) {
        pseq_camera_t cam;
        pseq_result_t rc = pseq_read_camera(r, i, &cam);
        if (rc)
            return pseq_say(msg, PSEQ_MESSAGE_SIZE, rc, "camera record %zu: %s", i, reader_why(r, rc));
        if (cam.band == PSEQ_BAND_MONO) {
            if (mono++)
                return pseq_say(msg, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "two monochrome cameras (ids %u and %u)", mono_id, cam.id);
            mono_id = cam.id;
            continue;
        }
        if (cam.band < PSEQ_BAND_RED || cam.band > PSEQ_BAND_BLUE)
            return pseq_say(msg, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "camera %u: unknown band %u", cam.id, cam.band);
        int c = (int)cam.band - PSEQ_BAND_RED;
        if (have[c])
            return pseq_say(msg, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "two %s cameras (ids %u and %u)", asm_channel_name(c), in->camera[c],
                       cam.id);
        have[c] = 1;
        in->camera[c] = cam.id;
    }
    if (have[0] || have[1] || have[2]) {
        for (int c = 0; c < 3; c++)
            if (!have[c])
                return pseq_say(msg, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "no %s camera: assembly needs red, green and blue (or one monochrome)",
                           asm_channel_name(c));
        in->has_camera = 1;
    } else if (mono) {
        in->camera[0] = in->camera[1] = in->camera[2] = mono_id;
        in->has_camera = 1;
    }
    return PSEQ_OK;
}

static int channel_of(const asm_inputs_t *in, uint32_t camera)
{
    for (int c = 0; c < 3; c++)
        if (in->camera[c] == camera)
            return c;
    return -1;
}

/* ---- calibrations ---- */

static int by_valid_from(const void *a, const void *b)
{
    const asm_calibration_t *x = a, *y = b;
    if (x->camera != y->camera)
        return x->camera < y->camera ? -1 : 1;
    if (x->valid_from != y->valid_from)
        return x->valid_from < y->valid_from ? -1 : 1;
    return (x->record > y->record) - (x->record < y->record);
}

static pseq_result_t gather_calibrations(pseq_reader_t *r, asm_inputs_t *in, char *msg)
{
    size_t n = pseq_reader_count_matching(r, PSEQ_KIND_CALIBRATION, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME);
    in->cals = calloc(n ? n : 1, sizeof *in->cals);
    if (!in->cals)
        return PSEQ_ERR_OUT_OF_MEMORY;
    for (size_t i = 0; pseq_reader_find(r, PSEQ_KIND_CALIBRATION, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, i, &i) == PSEQ_OK;
         i++) {
        pseq_payload_t p;
        pseq_calibration_t cal;
        pseq_result_t rc = pseq_reader_load(r, i, &p);
        if (!rc && (rc = pseq_parse_calibration(&p, &cal)))
            pseq_payload_release(r, &p);
        if (rc)
            return pseq_say(msg, PSEQ_MESSAGE_SIZE, rc, "calibration record %zu: %s", i, reader_why(r, rc));
        asm_calibration_t *a = &in->cals[in->cal_count++];
        a->record = i;
        a->camera = cal.camera;
        a->valid_from = cal.valid_from_frame;
        a->width = cal.width;
        a->height = cal.height;
        a->sphere = cal.sphere;
        a->reference_camera = cal.reference_camera;
        memcpy(a->alignment, cal.alignment, sizeof a->alignment);
        pseq_quat_normalize(a->alignment);
        if (!(fabs(a->alignment[0]) + fabs(a->alignment[1]) + fabs(a->alignment[2]) + fabs(a->alignment[3]) > 0))
            a->alignment[0] = 1;
        /* A row integrates its exposures one after another (the rolling
         * schedule of section 3.2), dual-gain readouts sharing one. */
        double window = 0;
        for (uint32_t j = 0; j < cal.exposure_count; j++) {
            int seen = 0;
            for (uint32_t k = 0; k < j; k++)
                seen |= cal.exposures[k].time_s == cal.exposures[j].time_s;
            if (!seen)
                window += cal.exposures[j].time_s;
        }
        a->window_us = window * 1e6;
        pseq_payload_release(r, &p);
    }
    qsort(in->cals, in->cal_count, sizeof *in->cals, by_valid_from);
    return PSEQ_OK;
}

/* The calibration of `camera` that holds at `frame`, or -1. */
static int calibration_for(const asm_inputs_t *in, uint32_t camera, int64_t frame)
{
    int best = -1;
    for (size_t k = 0; k < in->cal_count; k++)
        if (in->cals[k].camera == camera && in->cals[k].valid_from <= frame)
            best = (int)k;
    return best;
}

/* ---- frames ---- */

typedef struct item {
    int64_t frame;
    int channel;
    size_t record;
} item_t;

static int by_frame(const void *a, const void *b)
{
    const item_t *x = a, *y = b;
    if (x->frame != y->frame)
        return x->frame < y->frame ? -1 : 1;
    return x->channel - y->channel;
}

static asm_frame_t *new_frame(asm_inputs_t *in, int64_t frame)
{
    asm_frame_t *f = &in->frames[in->frame_count++];
    memset(f, 0, sizeof *f);
    f->frame = frame;
    for (int c = 0; c < 3; c++) {
        f->raw[c] = f->stack[c] = ASM_NO_RECORD;
        f->cal[c] = -1;
    }
    f->probe = ASM_NO_RECORD;
    return f;
}

static pseq_result_t gather_frames(pseq_reader_t *r, asm_inputs_t *in, char *msg)
{
    size_t total = pseq_reader_count(r);
    size_t raws = pseq_reader_count_matching(r, PSEQ_KIND_RAW_FRAME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME);
    size_t probes = pseq_reader_count_matching(r, PSEQ_KIND_PROBE, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME);
    /* A mono camera's record feeds all three channels: up to 3 items each. */
    size_t cap = 3 * raws + probes + 1;
    item_t *items = malloc(cap * sizeof *items);
    in->frames = malloc(cap * sizeof *in->frames);
    if (!items || !in->frames) {
        free(items);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    int mono = in->has_camera && in->camera[0] == in->camera[1];
    size_t n = 0;
    for (size_t i = 0; i < total; i++) {
        pseq_record_info_t info;
        pseq_reader_info(r, i, &info);
        if (info.kind == PSEQ_KIND_RAW_FRAME) {
            int c = channel_of(in, info.camera);
            if (!in->has_camera || c < 0) {
                free(items);
                return pseq_say(msg, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "frame %lld: raw frame from camera %u, which has no camera record",
                           (long long)info.frame, info.camera);
            }
            for (int k = mono ? 0 : c; k <= (mono ? 2 : c); k++)
                items[n++] = (item_t){ info.frame, k, i };
        } else if (info.kind == PSEQ_KIND_PROBE && !(info.flags & PSEQ_RECORD_GROUND_TRUTH)) {
            pseq_probe_t pr;
            pseq_result_t rc = probe_flags(r, i, &pr);
            if (rc) {
                free(items);
                return pseq_say(msg, PSEQ_MESSAGE_SIZE, rc, "frame %lld: probe record %zu: %s", (long long)info.frame, i, reader_why(r, rc));
            }
            if (pr.flags & PSEQ_PROBE_ASSEMBLED) {
                in->superseded++;
                continue;
            }
            items[n++] = (item_t){ info.frame, 3, i }; /* channel 3: an imported RGB probe */
        } else if (info.kind == PSEQ_KIND_VOLUME || info.kind == PSEQ_KIND_LIGHT_TABLES) {
            in->superseded++;
        }
    }
    qsort(items, n, sizeof *items, by_frame);
    asm_frame_t *f = NULL;
    pseq_result_t rc = PSEQ_OK;
    for (size_t k = 0; k < n && !rc; k++) {
        const item_t *it = &items[k];
        if (!f || f->frame != it->frame) {
            f = new_frame(in, it->frame);
        }
        if (it->channel == 3) {
            if (f->probe != ASM_NO_RECORD)
                rc = pseq_say(msg, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "frame %lld: two imported probes (records %zu and %zu)",
                         (long long)f->frame, f->probe, it->record);
            f->probe = it->record;
        } else {
            if (f->raw[it->channel] != ASM_NO_RECORD && f->raw[it->channel] != it->record)
                rc = pseq_say(msg, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "frame %lld: two raw frames from the %s camera (records %zu and %zu)",
                         (long long)f->frame, asm_channel_name(it->channel), f->raw[it->channel], it->record);
            f->raw[it->channel] = it->record;
        }
    }
    free(items);
    if (rc)
        return rc;
    /* A frame with raw data needs all three channels; then an imported probe
     * for the same frame is not used. */
    for (size_t k = 0; k < in->frame_count; k++) {
        asm_frame_t *fr = &in->frames[k];
        int raw = 0;
        for (int c = 0; c < 3; c++)
            raw += fr->raw[c] != ASM_NO_RECORD;
        if (raw == 0)
            continue;
        for (int c = 0; c < 3; c++)
            if (fr->raw[c] == ASM_NO_RECORD)
                return pseq_say(msg, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "frame %lld: no raw frame from the %s camera (id %u)",
                           (long long)fr->frame, asm_channel_name(c), in->camera[c]);
        fr->probe = ASM_NO_RECORD;
    }
    for (size_t k = 0; k < in->frame_count; k++)
        in->imported += in->frames[k].probe != ASM_NO_RECORD;
    if (in->frame_count == 0)
        return pseq_say(msg, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "no raw frames and no imported probes to assemble");
    return PSEQ_OK;
}

/* Each camera's row time and frame height, from its first raw frame: a
 * sensor property that every frame must share. */
static pseq_result_t gather_row_times(pseq_reader_t *r, asm_inputs_t *in, char *msg)
{
    for (int c = 0; c < 3; c++) {
        size_t i;
        if (!in->has_camera || pseq_reader_find(r, PSEQ_KIND_RAW_FRAME, in->camera[c], PSEQ_ANY_FRAME, 0, &i))
            continue;
        pseq_payload_t p;
        pseq_raw_frame_t f;
        pseq_result_t rc = pseq_reader_load(r, i, &p);
        if (!rc && (rc = pseq_parse_raw_frame(&p, &f)))
            pseq_payload_release(r, &p);
        if (rc)
            return pseq_say(msg, PSEQ_MESSAGE_SIZE, rc, "raw frame record %zu: %s", i, reader_why(r, rc));
        in->row_time_us[c] = f.row_time_us;
        in->row_height[c] = f.height;
        in->row_width[c] = f.width;
        pseq_payload_release(r, &p);
        if (!(f.row_time_us >= 0) || !isfinite(f.row_time_us))
            return pseq_say(msg, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "frame %lld: %s camera: row time %g µs", (long long)f.frame,
                       asm_channel_name(c), f.row_time_us);
    }
    return PSEQ_OK;
}

static pseq_result_t gather_stacks(pseq_reader_t *r, asm_inputs_t *in, char *msg)
{
    for (size_t k = 0; k < in->frame_count; k++) {
        asm_frame_t *f = &in->frames[k];
        if (f->raw[0] == ASM_NO_RECORD)
            continue;
        for (int c = 0; c < 3; c++) {
            size_t i;
            if (pseq_reader_find(r, PSEQ_KIND_EXPOSURE_STACK, in->camera[c], f->frame, 0, &i))
                return pseq_say(msg, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "frame %lld: no exposure stack from the %s camera (Eq. 2 and "
                                                    "Debevec–Malik need full stacks; simulate with stacks)",
                           (long long)f->frame, asm_channel_name(c));
            f->stack[c] = i;
        }
    }
    return PSEQ_OK;
}

static int pose_usable(const double position[3], const double q[4])
{
    double n = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    return isfinite(position[0]) && isfinite(position[1]) && isfinite(position[2]) && fabs(n - 1) < 1e-6;
}

static double clamp(double v, double lo, double hi)
{
    return v < lo ? lo : v > hi ? hi : v;
}

/* Times and poses: the probe stands for the instant its reference camera
 * exposed the row through the sphere's centre, at the middle of that row's
 * integration window; the first and last rows on the sphere give the turn
 * during the frame. */
static pseq_result_t gather_poses(pseq_reader_t *r, asm_inputs_t *in, char *msg)
{
    pseq_track_t track = { 0, NULL };
    char why[PSEQ_MESSAGE_SIZE];
    pseq_result_t trc = pseq_track_load(r, &track, why);
    if (trc && trc != PSEQ_ERR_NOT_FOUND)
        return pseq_say(msg, PSEQ_MESSAGE_SIZE, trc, "tracking: %s", why);
    pseq_pose_policy_t policy;
    pseq_result_t rc = pseq_pose_policy_default(track.samples, track.count, &policy);
    if (rc) {
        pseq_track_free(&track);
        return rc;
    }
    for (size_t k = 0; k < in->frame_count && !rc; k++) {
        asm_frame_t *f = &in->frames[k];
        pseq_record_info_t info;
        if (f->probe != ASM_NO_RECORD) {
            pseq_probe_t pr;
            pseq_reader_info(r, f->probe, &info);
            if ((rc = probe_flags(r, f->probe, &pr))) {
                rc = pseq_say(msg, PSEQ_MESSAGE_SIZE, rc, "frame %lld: probe record %zu: %s", (long long)f->frame, f->probe, reader_why(r, rc));
                break;
            }
            f->time_us = pr.time_us;
            f->t_ref_us = (double)pr.time_us;
            if (pose_usable(pr.position, pr.orientation)) {
                memcpy(f->pose.position, pr.position, sizeof pr.position);
                memcpy(f->pose.orientation, pr.orientation, sizeof pr.orientation);
                f->pose.quality = 1;
            } else if (track.count == 0) {
                rc = pseq_say(msg, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "frame %lld: the imported probe has no pose and the file no tracking",
                         (long long)f->frame);
                break;
            } else if ((rc = pseq_pose_at(track.samples, track.count, pr.time_us, &policy, &f->pose, why))) {
                rc = pseq_say(msg, PSEQ_MESSAGE_SIZE, rc, "frame %lld: no tracking for it: %s", (long long)f->frame, why);
                break;
            }
            memcpy(f->q_first, f->pose.orientation, sizeof f->q_first);
            memcpy(f->q_last, f->pose.orientation, sizeof f->q_last);
            continue;
        }
        int c = in->reference;
        pseq_reader_info(r, f->raw[c], &info);
        const asm_calibration_t *cal = &in->cals[f->cal[c]];
        double h = in->row_height[c], cy = cal->sphere.center_px[1], rad = cal->sphere.radius_px;
        f->time_us = info.time_us;
        f->row_time_us = in->row_time_us[c];
        f->ref_row = clamp(cy - 0.5, 0, h - 1);
        f->first_row = clamp(cy - rad - 0.5, 0, h - 1);
        f->last_row = clamp(cy + rad - 0.5, 0, h - 1);
        double t0 = (double)info.time_us + 0.5 * cal->window_us;
        f->t_ref_us = t0 + f->ref_row * f->row_time_us;
        if (track.count == 0) {
            rc = pseq_say(msg, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "frame %lld: the file has no tracking records (assembly needs poses)",
                     (long long)f->frame);
            break;
        }
        if ((rc = pseq_pose_at(track.samples, track.count, llround(f->t_ref_us), &policy, &f->pose, why))) {
            rc = pseq_say(msg, PSEQ_MESSAGE_SIZE, rc, "frame %lld: no tracking for it: %s", (long long)f->frame, why);
            break;
        }
        pseq_pose_t p;
        double t_first = t0 + f->first_row * f->row_time_us, t_last = t0 + f->last_row * f->row_time_us;
        memcpy(f->q_first, f->pose.orientation, sizeof f->q_first);
        memcpy(f->q_last, f->pose.orientation, sizeof f->q_last);
        if (pseq_pose_at(track.samples, track.count, llround(t_first), &policy, &p, NULL) == PSEQ_OK &&
            pseq_pose_at(track.samples, track.count, llround(t_last), &policy, &p, NULL) == PSEQ_OK) {
            pseq_pose_at(track.samples, track.count, llround(t_first), &policy, &p, NULL);
            memcpy(f->q_first, p.orientation, sizeof f->q_first);
            pseq_pose_at(track.samples, track.count, llround(t_last), &policy, &p, NULL);
            memcpy(f->q_last, p.orientation, sizeof f->q_last);
        } else {
            /* At the ends of the tracked span: no turn is known. */
            f->first_row = f->last_row = f->ref_row;
        }
    }
    pseq_track_free(&track);
    return rc;
}

pseq_result_t asm_inputs_gather(pseq_reader_t *r, int method, asm_inputs_t *in, char message[512])
{
    memset(in, 0, sizeof *in);
    in->reference = 1;
    pseq_result_t rc;
    if ((rc = gather_cameras(r, in, message)) || (rc = gather_calibrations(r, in, message)) ||
        (rc = gather_frames(r, in, message)) || (rc = gather_row_times(r, in, message))) {
        asm_inputs_free(in);
        return rc;
    }
    /* Calibrations per frame and channel; sizes must agree with the frames. */
    for (size_t k = 0; k < in->frame_count && !rc; k++) {
        asm_frame_t *f = &in->frames[k];
        if (f->probe != ASM_NO_RECORD) {
            if (in->has_camera)
                for (int c = 0; c < 3; c++)
                    f->cal[c] = calibration_for(in, in->camera[c], f->frame);
            continue;
        }
        for (int c = 0; c < 3 && !rc; c++) {
            f->cal[c] = calibration_for(in, in->camera[c], f->frame);
            if (f->cal[c] < 0) {
                rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_NOT_FOUND, "frame %lld: the %s camera (id %u) has no calibration for it",
                         (long long)f->frame, asm_channel_name(c), in->camera[c]);
                break;
            }
            const asm_calibration_t *cal = &in->cals[f->cal[c]];
            if (in->row_width[c] != cal->width || in->row_height[c] != cal->height)
                rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "frame %lld: %s camera: frames are %ux%u, its calibration %ux%u",
                         (long long)f->frame, asm_channel_name(c), in->row_width[c], in->row_height[c], cal->width,
                         cal->height);
            else if (!(cal->sphere.radius_px > 0))
                rc = pseq_say(message, PSEQ_MESSAGE_SIZE, PSEQ_ERR_CORRUPT, "frame %lld: %s camera: calibration has no sphere (radius %g px)",
                         (long long)f->frame, asm_channel_name(c), cal->sphere.radius_px);
        }
    }
    /* The reference channel: the camera the calibrations align to. */
    if (!rc && in->cal_count && in->has_camera) {
        for (size_t k = 0; k < in->cal_count; k++)
            if (in->cals[k].camera == in->camera[1]) {
                int ref = channel_of(in, in->cals[k].reference_camera);
                if (ref >= 0)
                    in->reference = ref;
                break;
            }
        if (in->camera[0] == in->camera[1])
            in->reference = 1;
    }
    if (!rc && method != PSEQ_HDR_EQ3)
        rc = gather_stacks(r, in, message);
    if (!rc)
        rc = gather_poses(r, in, message);
    if (rc)
        asm_inputs_free(in);
    return rc;
}

void asm_inputs_free(asm_inputs_t *in)
{
    if (!in)
        return;
    free(in->cals);
    free(in->frames);
    memset(in, 0, sizeof *in);
}
