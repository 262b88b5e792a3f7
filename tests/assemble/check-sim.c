/* check-sim.c — compare an assembled simulator container with the
 * simulator's ground truth (spec/simulator.md §4), for the CLI tests:
 *
 *   check-sim sensor FILE MAX_OVER [SPAN]   Eq. 3 on every raw frame against the
 *       per-camera truth: every unsaturated pixel within the quantization
 *       bound of Fig. 5 (half a DN of its readout, k_e/(2·flat)), except at
 *       most MAX_OVER of them (a fraction; 0 for a noise-free sensor).
 *       The unsaturated radiance tested must span SPAN:1 (default any).
 *   check-sim volume FILE MEDIAN L1 [ENERGY [F [TURN_DEG]]]   every volume slice against the latlong
 *       truth of its frame, where all three channels see and the sensor
 *       resolves the radiance (20 DN in its longest readout), after both are
 *       area-downsampled F× (default 1): the median relative error at most
 *       MEDIAN, the solid-angle weighted L1 error Σ|Δ|/ΣL at most L1 and the
 *       total energy within ENERGY (default 0.03). TURN_DEG turns the slices
 *       by that many degrees about +y first: the check must then fail.
 *       (Texels beside small bright sources differ by the cameras' finite
 *       resolution, which the truth does not have: hence the L1 measure.)
 *
 * Exit 0 when within the limits, 1 otherwise, 2 for bad use. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "capture/hdr.h"
#include "pseq_image.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "pseq_pixel.h"

static pseq_reader_t *r;

static void die(const char *what, pseq_result_t rc)
{
    fprintf(stderr, "check-sim: %s: %s %s\n", what, pseq_strerror(rc), pseq_reader_message(r));
    exit(2);
}

static int by_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The ground-truth probe of `frame` for `camera` (PSEQ_NO_CAMERA: latlong). */
static int find_truth(uint32_t camera, int64_t frame, size_t *index)
{
    for (size_t i = 0; pseq_reader_find(r, PSEQ_KIND_PROBE, camera, frame, i, &i) == PSEQ_OK; i++) {
        pseq_record_info_t info;
        pseq_reader_info(r, i, &info);
        if (info.flags & PSEQ_RECORD_GROUND_TRUTH) {
            *index = i;
            return 1;
        }
    }
    return 0;
}

static int check_sensor(double max_over, double min_span)
{
    size_t tested = 0, over = 0, saturated = 0;
    double lo = INFINITY, hi = 0, lo5 = INFINITY, hi5 = 0, sum_rel = 0;
    for (size_t i = 0; pseq_reader_find(r, PSEQ_KIND_RAW_FRAME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, i, &i) == PSEQ_OK;
         i++) {
        pseq_record_info_t info;
        pseq_reader_info(r, i, &info);
        size_t ti, ci;
        if (!find_truth(info.camera, info.frame, &ti))
            continue;
        pseq_result_t rc = pseq_find_calibration(r, info.camera, info.frame, &ci);
        if (rc)
            die("calibration", rc);
        pseq_payload_t pf, pt, pc;
        pseq_raw_frame_t f;
        pseq_probe_t t;
        pseq_calibration_t cal;
        if ((rc = pseq_reader_load(r, i, &pf)) || (rc = pseq_parse_raw_frame(&pf, &f)) ||
            (rc = pseq_reader_load(r, ti, &pt)) || (rc = pseq_parse_probe(&pt, &t)) ||
            (rc = pseq_reader_load(r, ci, &pc)) || (rc = pseq_parse_calibration(&pc, &cal)))
            die("load", rc);
        pseq_shading_t sh;
        if ((rc = pseq_shading_init(&sh, &cal)))
            die("shading", rc);
        size_t n = (size_t)f.width * f.height;
        float *E = malloc(n * sizeof *E), *L = malloc(n * sizeof *L);
        pseq_hdr_eq3_rows(&sh, &f, 0, f.height, E, NULL);
        if (t.width != f.width || t.height != f.height || t.channels != 1 ||
            pseq_pixels_decode(t.pixel_type, 1, t.pixels, n, L))
            die("truth", PSEQ_ERR_CORRUPT);
        size_t stride = pseq_exponent_stride(f.width, f.exponent_bits);
        for (uint32_t y = 0; y < f.height; y++)
            for (uint32_t x = 0; x < f.width; x++) {
                size_t p = (size_t)y * f.width + x;
                if (f.mantissa[p] >= cal.saturation_level) {
                    saturated++;
                    continue;
                }
                if (!(L[p] > 0))
                    continue;
                unsigned e = pseq_exponent_at(f.exponent + y * stride, x, f.exponent_bits);
                double flat = cal.flat ? cal.flat[p] : 1.0;
                double bound = 0.5 * cal.exposures[e].k / flat;
                double err = fabs(E[p] - L[p]);
                tested++;
                over += err > bound * 1.001 + 1e-6 * L[p];
                sum_rel += err / L[p];
                lo = fmin(lo, L[p]);
                hi = fmax(hi, L[p]);
                if (bound / L[p] <= 0.05) {
                    lo5 = fmin(lo5, L[p]);
                    hi5 = fmax(hi5, L[p]);
                }
            }
        free(E);
        free(L);
        pseq_shading_free(&sh);
        pseq_payload_release(r, &pf);
        pseq_payload_release(r, &pt);
        pseq_payload_release(r, &pc);
    }
    if (!tested) {
        fprintf(stderr, "check-sim: no raw frames with sensor truth\n");
        return 2;
    }
    printf("Eq. 3 against the sensor truth: %zu pixels (%zu saturated left out), %.4f%% beyond the quantization "
           "bound (limit %.4f%%), mean relative error %.4f%%\n",
           tested, saturated, 100.0 * over / tested, 100 * max_over, 100 * sum_rel / tested);
    printf("radiance span of the unsaturated pixels: %.3g:1 (%.3g..%.3g); bound <= 5%% over %.3g:1\n", hi / lo, lo, hi,
           hi5 / lo5);
    return (double)over / tested <= max_over && hi / lo >= min_span ? 0 : 1;
}

/* Area-correct downsampling by `f` (libformat's shared resampler), so
 * that the comparison is at a scale both sides resolve. */
static float *downsample(uint32_t mapping, uint32_t w, uint32_t h, const float *rgb, uint32_t f)
{
    pseq_image_t src = { mapping, NULL, w, h, 3, 0, 0, rgb, NULL, NULL, NULL };
    pseq_image_t dst = { mapping, NULL, w / f, h / f, 3, 0, 0, NULL, NULL, NULL, NULL };
    float *out = malloc((size_t)(w / f) * (h / f) * 3 * sizeof *out);
    pseq_resample_options_t o = PSEQ_RESAMPLE_OPTIONS_INIT;
    if (!out || pseq_image_resample(&src, &dst, out, NULL, &o))
        die("resample", PSEQ_ERR_INVALID_ARGUMENT);
    return out;
}

static int check_volume(double max_median, double max_l1, double max_energy, uint32_t factor, double turn_deg)
{
    double turn[4], axis[3] = { 0, 1, 0 };
    pseq_quat_from_axis_angle(axis, turn_deg * PSEQ_PI / 180, turn);
    size_t vi;
    pseq_result_t rc = pseq_reader_find(r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &vi);
    if (rc)
        die("no volume", rc);
    pseq_payload_t pv;
    pseq_volume_t v;
    if ((rc = pseq_reader_load(r, vi, &pv)) || (rc = pseq_parse_volume(&pv, &v)))
        die("volume", rc);
    /* Each channel's blind cone: the camera's −z, rotated into the world,
     * with the half-angle the usable disc leaves (spec/conventions.md §3). */
    double cone = 0, back[3][3], align[3][4], k_min = INFINITY;
    uint32_t cams[3] = { 0, 1, 2 };
    for (int c = 0; c < 3; c++) {
        size_t ci;
        pseq_payload_t pc;
        pseq_calibration_t cal;
        if ((rc = pseq_find_calibration(r, cams[c], 0, &ci)) || (rc = pseq_reader_load(r, ci, &pc)) ||
            (rc = pseq_parse_calibration(&pc, &cal)))
            die("calibration", rc);
        memcpy(align[c], cal.alignment, sizeof align[c]);
        for (uint32_t j = 0; j < cal.exposure_count; j++)
            k_min = fmin(k_min, cal.exposures[j].k);
        double edge[3];
        if (pseq_sphere_view_direction(&cal.sphere,
                                       cal.sphere.center_px[0] + 0.9999 * (1 - cal.sphere.rim_exclude) * cal.sphere.radius_px,
                                       cal.sphere.center_px[1], edge))
            cone = fmax(cone, PSEQ_PI - acos(edge[2]));
        pseq_payload_release(r, &pc);
    }
    double margin = 2 * PSEQ_PI * factor / v.height;
    size_t cap = 0, m = 0, cm[3] = { 0, 0, 0 };
    double *errs = NULL, *cerrs[3] = { NULL, NULL, NULL }, sum = 0, abs_diff = 0, abs_truth = 0, e_mine = 0;
    size_t slices = 0;
    float *mine = malloc((size_t)v.width * v.height * 3 * sizeof *mine);
    for (uint32_t k = 0; k < v.count; k++) {
        size_t ti;
        if (!find_truth(PSEQ_NO_CAMERA, v.entries[k].frame, &ti))
            continue;
        pseq_payload_t pt;
        pseq_probe_t t;
        if ((rc = pseq_reader_load(r, ti, &pt)) || (rc = pseq_parse_probe(&pt, &t)))
            die("truth", rc);
        size_t tn = (size_t)t.width * t.height;
        float *full = malloc(tn * 3 * sizeof *full);
        pseq_pixels_decode(t.pixel_type, 3, t.pixels, tn, full);
        pseq_pixels_decode(v.pixel_type, 3, (const uint8_t *)v.pixels + k * pseq_volume_slice_bytes(&v),
                           (size_t)v.width * v.height, mine);
        float *truth = downsample(t.mapping, t.width, t.height, full, factor);
        float *small = downsample(v.mapping, v.width, v.height, mine, factor);
        free(full);
        t.width /= factor;
        t.height /= factor;
        tn = (size_t)t.width * t.height;
        pseq_image_t img = { v.mapping, NULL, v.width / factor, v.height / factor, 3, 0, 0, small, NULL, NULL, NULL };
        for (int c = 0; c < 3; c++) {
            double zc[3] = { 0, 0, -1 }, a[3];
            pseq_quat_rotate(align[c], zc, a);
            pseq_quat_rotate(v.entries[k].orientation, a, back[c]);
        }
        if (cap < m + 3 * tn) {
            cap = m + 3 * tn;
            errs = realloc(errs, cap * sizeof *errs);
            for (int c = 0; c < 3; c++)
                cerrs[c] = realloc(cerrs[c], cap * sizeof *cerrs[c]);
        }
        /* Small, very bright emitters (the projector's lamp, a fraction of a
         * texel at 3·10^4) are aliased by any finite sampling, the truth's
         * own rays included: texels above 10^4 × the slice's median radiance
         * are left out. */
        double *sorted = malloc(tn * 3 * sizeof *sorted);
        for (size_t q = 0; q < 3 * tn; q++)
            sorted[q] = truth[q];
        qsort(sorted, 3 * tn, sizeof *sorted, by_double);
        double bright = 1e4 * sorted[3 * tn / 2];
        free(sorted);
        for (uint32_t y = 0; y < t.height; y++)
            for (uint32_t x = 0; x < t.width; x++) {
                double d[3];
                if (!pseq_mapping_direction(t.mapping, (x + 0.5) / t.width, (y + 0.5) / t.height, d))
                    continue;
                const float *tt = truth + 3 * ((size_t)y * t.width + x);
                if (tt[0] > bright || tt[1] > bright || tt[2] > bright)
                    continue;
                int skip = 0;
                for (int c = 0; c < 3; c++)
                    skip |= acos(fmax(-1, fmin(1, pseq_dot3(d, back[c])))) < cone + margin;
                if (skip)
                    continue;
                float got[3];
                double dl[3];
                pseq_quat_rotate(turn, d, dl); /* a deliberate error, to show the check fails */
                pseq_image_lookup(&img, dl, got);
                if (got[0] > bright || got[1] > bright || got[2] > bright)
                    continue;
                for (int c = 0; c < 3; c++) {
                    double L = truth[3 * ((size_t)y * t.width + x) + (size_t)c];
                    /* Only radiance the sensor resolves: 20 DN or more in
                     * its longest readout (quantization 2.5% or better). */
                    if (!(L >= 20 * k_min))
                        continue;
                    double e = fabs(got[c] - L) / L;
                    /* Solid-angle weighted, for the energy error. */
                    double om = pseq_mapping_texel_solid_angle(t.mapping, t.width, t.height, x, y);
                    abs_diff += om * fabs(got[c] - L);
                    abs_truth += om * L;
                    e_mine += om * got[c];
                    errs[m++] = e;
                    cerrs[c][cm[c]++] = e;
                    sum += e;
                }
            }
        free(truth);
        free(small);
        pseq_payload_release(r, &pt);
        slices++;
    }
    free(mine);
    if (!m) {
        fprintf(stderr, "check-sim: no slice has a latlong truth\n");
        return 2;
    }
    qsort(errs, m, sizeof *errs, by_double);
    double median = errs[m / 2], p95 = errs[(size_t)(0.95 * (m - 1))];

    double l1 = abs_diff / abs_truth, ratio = e_mine / abs_truth;
    printf("volume against the latlong truth, both downsampled %u×: %zu slices, %zu texel channels where every camera "
           "sees; relative error median %.3f%% (limit %.3f%%), mean %.3f%%, p95 %.3f%%; energy-weighted error "
           "%.3f%% (limit %.3f%%); energy ratio %.4f (limit 1 ± %.3f)\n",
           factor, slices, m, 100 * median, 100 * max_median, 100 * sum / m, 100 * p95, 100 * l1, 100 * max_l1, ratio, max_energy);
    const char *names[3] = { "red", "green (reference)", "blue" };
    for (int c = 0; c < 3; c++) {
        qsort(cerrs[c], cm[c], sizeof *cerrs[c], by_double);
        printf("  %s: median %.3f%%, p95 %.3f%%\n", names[c], 100 * cerrs[c][cm[c] / 2],
               100 * cerrs[c][(size_t)(0.95 * (cm[c] - 1))]);
        free(cerrs[c]);
    }
    free(errs);
    pseq_payload_release(r, &pv);
    return median <= max_median && l1 <= max_l1 && fabs(ratio - 1) <= max_energy ? 0 : 1;
}

int main(int argc, char **argv)
{
    if (argc < 4) {
        fprintf(stderr, "usage: check-sim sensor FILE MAX_OVER [SPAN] | volume FILE MEDIAN L1 [ENERGY [F [TURN_DEG]]]\n");
        return 2;
    }
    pseq_result_t rc = pseq_reader_open(&r, argv[2], NULL, 0);
    if (rc)
        die(argv[2], rc);
    int status;
    if (strcmp(argv[1], "sensor") == 0)
        status = check_sensor(atof(argv[3]), argc > 4 ? atof(argv[4]) : 0);
    else if (strcmp(argv[1], "volume") == 0 && argc > 4)
        status = check_volume(atof(argv[3]), atof(argv[4]), argc > 5 ? atof(argv[5]) : 0.03,
                              argc > 6 ? (uint32_t)atoi(argv[6]) : 1, argc > 7 ? atof(argv[7]) : 0);
    else
        status = 2;
    pseq_reader_close(&r);
    return status;
}
