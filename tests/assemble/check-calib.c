/* check-calib.c — compare estimated calibration records with the true ones
 * (the simulator's), for the calibration tests:
 *   check-calib sphere TRUE EST TOL_PX          centre and radius, pixels
 *   check-calib rotation TRUE EST TOL_PX        alignment, as the arc it moves a
 *       direction at 90° from the camera axis: angle·R/√2 pixels
 *   check-calib dark-flat TRUE EST TOL_DN TOL   dark offsets (RMS DN) and the
 *       flat field (RMS relative)
 * Prints every camera's error; exit 0 when all are within tolerance. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pseq_records.h"

typedef struct cal {
    pseq_payload_t p;
    pseq_calibration_t c;
} cal_t;

static int load(pseq_reader_t *r, uint32_t camera, cal_t *out)
{
    size_t i;
    return pseq_find_calibration(r, camera, 0, &i) || pseq_reader_load(r, i, &out->p) ||
           pseq_parse_calibration(&out->p, &out->c);
}

int main(int argc, char **argv)
{
    if (argc < 5) {
        fprintf(stderr, "usage: check-calib sphere|rotation|dark-flat TRUE EST TOL [TOL2]\n");
        return 2;
    }
    const char *what = argv[1];
    double tol = atof(argv[4]), tol2 = argc > 5 ? atof(argv[5]) : 0;
    pseq_reader_t *rt = NULL, *re = NULL;
    if (pseq_reader_open(&rt, argv[2], NULL, 0) || pseq_reader_open(&re, argv[3], NULL, 0)) {
        fprintf(stderr, "check-calib: cannot open %s or %s\n", argv[2], argv[3]);
        return 2;
    }
    int ok = 1, seen = 0;
    for (size_t i = 0; pseq_reader_find(rt, PSEQ_KIND_CAMERA, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, i, &i) == PSEQ_OK; i++) {
        pseq_camera_t cam;
        cal_t t, e;
        if (pseq_read_camera(rt, i, &cam) || load(rt, cam.id, &t) || load(re, cam.id, &e)) {
            fprintf(stderr, "check-calib: camera record %zu: no calibration to compare\n", i);
            return 2;
        }
        seen++;
        if (strcmp(what, "sphere") == 0) {
            double dc = hypot(e.c.sphere.center_px[0] - t.c.sphere.center_px[0],
                              e.c.sphere.center_px[1] - t.c.sphere.center_px[1]);
            double dr = fabs(e.c.sphere.radius_px - t.c.sphere.radius_px);
            printf("camera %u: centre off by %.3f px, radius by %.3f px (tolerance %.3f)\n", cam.id, dc, dr, tol);
            ok &= dc <= tol && dr <= tol;
        } else if (strcmp(what, "rotation") == 0) {
            double d = fabs(e.c.alignment[0] * t.c.alignment[0] + e.c.alignment[1] * t.c.alignment[1] +
                            e.c.alignment[2] * t.c.alignment[2] + e.c.alignment[3] * t.c.alignment[3]);
            double angle = 2 * acos(d > 1 ? 1 : d), px = angle * t.c.sphere.radius_px / sqrt(2.0);
            printf("camera %u: rotation off by %.4f° = %.3f px (tolerance %.3f px)\n", cam.id, angle * 180 / M_PI, px,
                   tol);
            ok &= px <= tol;
        } else if (strcmp(what, "dark-flat") == 0) {
            size_t plane = (size_t)t.c.width * t.c.height, n = plane * t.c.exposure_count;
            double sd = 0, sf = 0;
            if (!t.c.dark || !e.c.dark || !t.c.flat || !e.c.flat) {
                fprintf(stderr, "check-calib: camera %u: dark or flat planes missing\n", cam.id);
                return 2;
            }
            for (size_t k = 0; k < n; k++)
                sd += (e.c.dark[k] - t.c.dark[k]) * (e.c.dark[k] - t.c.dark[k]);
            for (size_t k = 0; k < plane; k++)
                sf += (e.c.flat[k] / t.c.flat[k] - 1) * (e.c.flat[k] / t.c.flat[k] - 1);
            sd = sqrt(sd / n);
            sf = sqrt(sf / plane);
            printf("camera %u: dark offsets off by %.4f DN RMS (tolerance %.3f), flat field by %.4f%% RMS "
                   "(tolerance %.3f%%)\n",
                   cam.id, sd, tol, 100 * sf, 100 * tol2);
            ok &= sd <= tol && sf <= tol2;
        } else {
            fprintf(stderr, "check-calib: unknown check %s\n", what);
            return 2;
        }
        pseq_payload_release(rt, &t.p);
        pseq_payload_release(re, &e.p);
    }
    pseq_reader_close(&rt);
    pseq_reader_close(&re);
    return seen && ok ? 0 : 1;
}
