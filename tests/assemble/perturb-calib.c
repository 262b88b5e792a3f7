/* perturb-calib.c — copy a container with its calibration records spoiled,
 * so that the calibration estimators must find the truth from the data:
 *   perturb-calib IN OUT [--sphere DX,DY,DR] [--no-alignment] [--no-dark-flat]
 * moves every sphere centre by (DX, DY) and its radius by DR pixels, sets
 * every alignment to the identity, or drops the dark and flat planes. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pseq_records.h"

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: perturb-calib IN OUT [--sphere DX,DY,DR] [--no-alignment] [--no-dark-flat]\n");
        return 2;
    }
    double dx = 0, dy = 0, dr = 0;
    int no_align = 0, no_darkflat = 0;
    for (int i = 3; i < argc; i++) {
        if (strcmp(argv[i], "--sphere") == 0 && i + 1 < argc && sscanf(argv[i + 1], "%lf,%lf,%lf", &dx, &dy, &dr) == 3)
            i++;
        else if (strcmp(argv[i], "--no-alignment") == 0)
            no_align = 1;
        else if (strcmp(argv[i], "--no-dark-flat") == 0)
            no_darkflat = 1;
        else {
            fprintf(stderr, "perturb-calib: bad option %s\n", argv[i]);
            return 2;
        }
    }
    pseq_reader_t *r = NULL;
    pseq_writer_t *w = NULL;
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    wo.flags = PSEQ_WRITE_OVERWRITE;
    wo.sync = PSEQ_SYNC_NEVER;
    if (pseq_reader_open(&r, argv[1], NULL, 0) || pseq_writer_open(&w, argv[2], NULL, &wo)) {
        fprintf(stderr, "perturb-calib: cannot open %s or %s\n", argv[1], argv[2]);
        return 1;
    }
    int rc = 0;
    for (size_t i = 0; i < pseq_reader_count(r) && !rc; i++) {
        pseq_record_info_t info;
        pseq_reader_info(r, i, &info);
        if (info.kind != PSEQ_KIND_CALIBRATION) {
            rc = pseq_writer_copy(w, r, i);
            continue;
        }
        pseq_payload_t p;
        pseq_calibration_t c;
        if ((rc = pseq_reader_load(r, i, &p)) || (rc = pseq_parse_calibration(&p, &c)))
            break;
        c.sphere.center_px[0] += dx;
        c.sphere.center_px[1] += dy;
        c.sphere.radius_px += dr;
        if (no_align) {
            c.alignment[0] = 1;
            c.alignment[1] = c.alignment[2] = c.alignment[3] = 0;
        }
        if (no_darkflat)
            c.dark = c.flat = NULL;
        rc = pseq_write_calibration(w, &c);
        pseq_payload_release(r, &p);
    }
    if (!rc)
        rc = pseq_writer_finish(w);
    pseq_writer_close(&w);
    pseq_reader_close(&r);
    if (rc)
        fprintf(stderr, "perturb-calib: %s\n", pseq_strerror(rc));
    return rc ? 1 : 0;
}
