/* synth.c — synthetic captures for assembly's tests (see synth.h). */
#include "synth.h"

#include "capture/hdr.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pseq.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"

#define BLACK 8.0
#define SATURATION 250.0

void synth_defaults(synth_options_t *o)
{
    memset(o, 0, sizeof *o);
    o->size = 96;
    o->frames = 6;
    o->radius_px = 44;
    o->distance_m = 0.6;
    o->rim_exclude = 0.04;
    o->align_deg = 5;
    o->dark = 1;
    o->flat = 1;
    o->speed_m_s = 0.5;
    o->frame_us = 40000;
    o->dyn_range_log10 = 8;
    o->sensitivity = 1;
}

static double hash01(uint64_t a, uint64_t b)
{
    uint64_t h = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull);
    h ^= h >> 31;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 29;
    return (double)(h >> 11) / 9007199254740992.0;
}

float synth_dark(int c, uint32_t j, size_t i)
{
    return (float)(0.3 + 0.15 * j + 1.5 * hash01(i * 7 + (uint64_t)c, j + 11));
}

float synth_flat(int c, size_t i)
{
    return (float)(1 + 0.08 * (hash01(i, 1000 + (uint64_t)c) - 0.5));
}

void synth_exposures(const synth_options_t *o, pseq_exposure_t e[SYNTH_EXPOSURES])
{
    /* Four integrations, each read at gains 1 and 4, like the paper's rig:
     * T·g from 2 µs to 4·37 ms, readouts 4× or 6.6× apart. */
    static const double T[4] = { 2e-6, 5.2915e-5, 1.39998e-3, 0.037 };
    for (int j = 0; j < SYNTH_EXPOSURES; j++) {
        e[j].time_s = T[j / 2];
        e[j].gain = (j & 1) ? 4 : 1;
        e[j].k = 1.0 / (e[j].time_s * e[j].gain * o->sensitivity);
    }
}

void synth_spot_direction(double d[3])
{
    d[0] = 0.35;
    d[1] = 0.25;
    d[2] = 0.9;
    pseq_normalize3(d);
}

double synth_radiance(const synth_options_t *o, int c, const double d[3])
{
    double sun[3] = { 0.3, 0.5, 0.81 };
    pseq_normalize3(sun);
    double s = 0.5 * (1 + pseq_dot3(d, sun));
    s = 0.94 * s + 0.06 * (0.5 + 0.5 * d[0] * d[2]);
    double L = pow(10.0, o->base_log10 + o->dyn_range_log10 * s) * (1.0 - 0.15 * c);
    if (o->spot) {
        double sp[3];
        synth_spot_direction(sp);
        double cosang = pseq_dot3(d, sp);
        double ang = acos(cosang > 1 ? 1 : cosang);
        double sigma = 2.0 * PSEQ_PI / 180;
        L += 20 * pow(10.0, o->base_log10 + o->dyn_range_log10 * 0.6) * exp(-ang * ang / (2 * sigma * sigma));
    }
    return L;
}

void synth_sphere_view(const synth_options_t *o, pseq_sphere_view_t *v)
{
    memset(v, 0, sizeof *v);
    v->center_px[0] = 0.5 * o->size + o->center_dx;
    v->center_px[1] = 0.5 * o->size + o->center_dy;
    v->radius_px = o->radius_px;
    v->radius_m = 0.05;
    v->viewing = o->perspective ? PSEQ_VIEW_PERSPECTIVE : PSEQ_VIEW_ORTHOGRAPHIC;
    v->distance_m = o->perspective ? o->distance_m : 0;
    v->rim_exclude = o->rim_exclude;
}

void synth_alignment(const synth_options_t *o, int c, double q[4])
{
    double y[3] = { 0, 1, 0 };
    double deg = c == 0 ? o->align_deg : c == 2 ? -o->align_deg : 0;
    if (o->mono)
        deg = 0;
    pseq_quat_from_axis_angle(y, deg * PSEQ_PI / 180, q);
}

void synth_pose(const synth_options_t *o, double t_us, double position[3], double orientation[4])
{
    double t = t_us * 1e-6;
    double t_still = o->still_frames * o->frame_us * 1e-6;
    double t_end = o->frames * o->frame_us * 1e-6;
    double tm = t < t_still ? 0 : t - t_still;
    double x = o->speed_m_s * tm;
    if (o->backtrack) {
        double half = 0.5 * (t_end - t_still);
        if (tm > half)
            x = o->speed_m_s * (2 * half - tm);
    }
    position[0] = 1.0 + x;
    position[1] = 1.5 + o->lateral_m * sin(2 * PSEQ_PI * t / (t_end > 0 ? t_end / 2 : 1));
    position[2] = -2.0;
    double yax[3] = { 0, 1, 0 };
    pseq_quat_from_axis_angle(yax, o->yaw_deg_s * t * PSEQ_PI / 180, orientation);
}

double synth_pixel_bound(const synth_options_t *o, int c, uint32_t x, uint32_t y, unsigned exponent)
{
    pseq_exposure_t e[SYNTH_EXPOSURES];
    synth_exposures(o, e);
    double flat = o->flat ? synth_flat(c, (size_t)y * o->size + x) : 1.0;
    /* Half the mantissa's step, plus the rounding of the dark offset that
     * assembly holds in fixed point (hdr.h). */
    double dn = 0.5 + (o->dark ? 0.5 / PSEQ_DARK_UNITS : 0.0);
    return dn * e[exponent].k / flat;
}

static double window_us(const synth_options_t *o)
{
    pseq_exposure_t e[SYNTH_EXPOSURES];
    synth_exposures(o, e);
    double w = 0;
    for (int j = 0; j < SYNTH_EXPOSURES; j += 2)
        w += e[j].time_s;
    return w * 1e6;
}

/* All readouts of one pixel, then the host's choice (highest unsaturated). */
static void expose(const synth_options_t *o, int c, size_t i, double L, uint8_t raw[SYNTH_EXPOSURES], uint8_t *m,
                   uint8_t *e)
{
    pseq_exposure_t ex[SYNTH_EXPOSURES];
    synth_exposures(o, ex);
    double flat = o->flat ? synth_flat(c, i) : 1.0;
    int best = -1;
    for (int j = 0; j < SYNTH_EXPOSURES; j++) {
        double v = L * flat / ex[j].k + BLACK + (o->dark ? synth_dark(c, (uint32_t)j, i) : 0);
        v = floor(v + 0.5);
        raw[j] = (uint8_t)(v < 0 ? 0 : v > 255 ? 255 : v);
        if (raw[j] < SATURATION && (best < 0 || raw[j] > raw[best]))
            best = j;
    }
    if (best < 0)
        best = 0;
    *m = raw[best];
    *e = (uint8_t)best;
}

pseq_result_t synth_write(const char *path, const synth_options_t *o)
{
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    if (o->codec == 1 + PSEQ_CODEC_NONE)
        wo.codec = PSEQ_CODEC_NONE;
    wo.sync = PSEQ_SYNC_NEVER;
    wo.flags = PSEQ_WRITE_OVERWRITE;
    pseq_writer_t *w = NULL;
    pseq_result_t rc = pseq_writer_open(&w, path, NULL, &wo);
    if (rc) {
        fprintf(stderr, "synth: %s\n", pseq_writer_message(w));
        pseq_writer_close(&w);
        return rc;
    }
    const uint32_t W = o->size, H = o->size;
    const size_t px = (size_t)W * H;
    const int cams = o->mono ? 1 : 3;
    uint8_t *keep[3][2] = { { NULL, NULL }, { NULL, NULL }, { NULL, NULL } };
    pseq_exposure_t ex[SYNTH_EXPOSURES];
    synth_exposures(o, ex);
    size_t cal_px = (size_t)(W + (uint32_t)o->calibration_grow) * (H + (uint32_t)o->calibration_grow);
    float *dark = malloc(SYNTH_EXPOSURES * cal_px * sizeof *dark);
    float *flat = malloc(cal_px * sizeof *flat);
    uint8_t *mant = malloc(px), *expo = malloc(px), *packed = malloc(px);
    uint8_t *stack = malloc(SYNTH_EXPOSURES * px);
    if (!dark || !flat || !mant || !expo || !packed || !stack) {
        rc = PSEQ_ERR_OUT_OF_MEMORY;
        goto out;
    }
    pseq_kv_t session[] = { { "name", "synthetic capture (tests/assemble/synth.c)" }, { "rig", "synthetic" } };
    if ((rc = pseq_write_session(w, session, 2)))
        goto out;
    for (int c = 0; c < cams; c++) {
        pseq_camera_t cam;
        memset(&cam, 0, sizeof cam);
        cam.id = (uint32_t)c + 1;
        cam.band = o->mono ? PSEQ_BAND_MONO : (uint32_t)(PSEQ_BAND_RED + c);
        cam.width = W;
        cam.height = H;
        cam.bit_depth = 8;
        cam.exposure_count = SYNTH_EXPOSURES;
        snprintf(cam.name, sizeof cam.name, "%s", o->mono ? "mono" : c == 0 ? "red" : c == 1 ? "green" : "blue");
        if ((rc = pseq_write_camera(w, &cam)))
            goto out;
        if (o->no_calibration_for == c + 1)
            continue;
        size_t cpx = (size_t)(W + (uint32_t)o->calibration_grow) * (H + (uint32_t)o->calibration_grow);
        for (uint32_t j = 0; j < SYNTH_EXPOSURES; j++)
            for (size_t i = 0; i < cpx; i++)
                dark[j * cpx + i] = synth_dark(c, j, i);
        for (size_t i = 0; i < cpx; i++)
            flat[i] = synth_flat(c, i);
        pseq_calibration_t cal;
        memset(&cal, 0, sizeof cal);
        cal.camera = cam.id;
        cal.valid_from_frame = 0;
        cal.width = W + (uint32_t)o->calibration_grow;
        cal.height = H + (uint32_t)o->calibration_grow;
        cal.exposure_count = SYNTH_EXPOSURES;
        cal.exposures = ex;
        cal.black_level = BLACK;
        cal.saturation_level = SATURATION;
        cal.dark = o->dark ? dark : NULL;
        cal.flat = o->flat ? flat : NULL;
        synth_sphere_view(o, &cal.sphere);
        cal.reference_camera = o->mono ? 1 : 2;
        synth_alignment(o, c, cal.alignment);
        if (o->wrong_alignment)
            cal.alignment[0] = 1, cal.alignment[1] = cal.alignment[2] = cal.alignment[3] = 0;
        if ((rc = pseq_write_calibration(w, &cal)))
            goto out;
    }
    if (!o->no_tracking) {
        uint32_t covered = o->tracking_frames > 0 ? (uint32_t)o->tracking_frames : o->frames;
        size_t n = (size_t)(covered * o->frame_us / 10000.0) + 12;
        pseq_tracking_sample_t *s = calloc(n, sizeof *s);
        if (!s) {
            rc = PSEQ_ERR_OUT_OF_MEMORY;
            goto out;
        }
        for (size_t k = 0; k < n; k++) {
            double t = -50000.0 + 10000.0 * (double)k;
            s[k].frame = PSEQ_NO_FRAME;
            s[k].time_us = (int64_t)t;
            synth_pose(o, t, s[k].position, s[k].orientation);
            s[k].quality = 1;
        }
        rc = pseq_write_tracking(w, s, n);
        free(s);
        if (rc)
            goto out;
    }
    pseq_sphere_view_t view;
    synth_sphere_view(o, &view);
    view.rim_exclude = 0; /* the camera sees the whole sphere; assembly decides what to trust */
    const double row_us = o->frame_us / H, win = window_us(o);
    for (uint32_t f = 0; f < o->frames; f++) {
        int64_t t0 = (int64_t)(f * o->frame_us);
        for (int c = 0; c < cams; c++) {
            if (o->skip_raw_camera == c + 1 && f == 1)
                continue;
            double align[4];
            synth_alignment(o, c, align);
            if (o->repeat_pixels && keep[c][0]) {
                memcpy(mant, keep[c][0], px);
                memcpy(expo, keep[c][1], px);
            } else
            for (uint32_t y = 0; y < H; y++) {
                /* Rolling shutter: this row sees the world at its own instant. */
                double pos[3], q[4];
                synth_pose(o, (double)t0 + y * row_us + 0.5 * win, pos, q);
                for (uint32_t x = 0; x < W; x++) {
                    size_t i = (size_t)y * W + x;
                    double d[3], dref[3], dw[3];
                    double L;
                    if (pseq_sphere_view_direction(&view, x + 0.5, y + 0.5, d)) {
                        pseq_quat_rotate(align, d, dref);
                        pseq_quat_rotate(q, dref, dw);
                        L = synth_radiance(o, o->mono ? 1 : c, dw);
                    } else {
                        L = 100; /* the background around the sphere */
                    }
                    uint8_t raw[SYNTH_EXPOSURES];
                    expose(o, c, i, L, raw, &mant[i], &expo[i]);
                    for (int j = 0; j < SYNTH_EXPOSURES; j++)
                        stack[(size_t)j * px + i] = raw[j];
                }
            }
            if (o->repeat_pixels && !keep[c][0]) {
                keep[c][0] = malloc(px);
                keep[c][1] = malloc(px);
                if (!keep[c][0] || !keep[c][1]) {
                    rc = PSEQ_ERR_OUT_OF_MEMORY;
                    goto out;
                }
                memcpy(keep[c][0], mant, px);
                memcpy(keep[c][1], expo, px);
            }
            for (uint32_t y = 0; y < H; y++)
                pseq_exponent_pack_row(expo + (size_t)y * W, W, 4, packed + (size_t)y * pseq_exponent_stride(W, 4));
            pseq_raw_frame_t fr;
            memset(&fr, 0, sizeof fr);
            fr.camera = (uint32_t)c + 1;
            fr.frame = f;
            fr.time_us = t0;
            fr.width = W;
            fr.height = H;
            fr.exposure_count = SYNTH_EXPOSURES;
            fr.exponent_bits = 4;
            fr.row_time_us = row_us;
            fr.mantissa = mant;
            fr.exponent = packed;
            if ((rc = pseq_write_raw_frame(w, &fr)))
                goto out;
            if (o->stacks) {
                pseq_exposure_stack_t st;
                memset(&st, 0, sizeof st);
                st.camera = fr.camera;
                st.frame = f;
                st.time_us = t0;
                st.width = W;
                st.height = H;
                st.exposure_count = SYNTH_EXPOSURES;
                st.sample_bits = 8;
                st.samples = stack;
                if ((rc = pseq_write_exposure_stack(w, &st)))
                    goto out;
            }
        }
    }
    rc = pseq_writer_finish(w);
out:
    if (rc)
        fprintf(stderr, "synth: %s: %s\n", path, *pseq_writer_message(w) ? pseq_writer_message(w) : pseq_strerror(rc));
    pseq_writer_close(&w);
    free(dark);
    free(flat);
    free(mant);
    free(expo);
    free(packed);
    free(stack);
    for (int c = 0; c < 3; c++) {
        free(keep[c][0]);
        free(keep[c][1]);
    }
    return rc;
}
