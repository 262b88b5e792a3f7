/* make-synth.c — write a synthetic capture (tests/assemble/synth.c) for the
 * CLI tests: make-synth OUT [--size N] [--frames N] [--no-tracking]
 * [--no-calibration-for ID] [--skip-raw ID] [--mono] [--yaw DEG_S]
 * [--backtrack] [--still N] [--lateral M] [--perspective] [--stacks]
 * [--calibration-grow N] [--tracking-frames N] [--sensitivity S]
 * [--dyn-range LOG10] [--repeat-pixels]. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "synth.h"

int main(int argc, char **argv)
{
    if (argc < 2 || argv[1][0] == '-') { /* OUT first: an option there is a mistake, not a file name */
        fprintf(stderr, "usage: make-synth OUT [options]\n");
        return 2;
    }
    synth_options_t o;
    synth_defaults(&o);
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : "0";
        if (strcmp(a, "--size") == 0)
            o.size = (uint32_t)atoi(v), o.radius_px = 0.46 * o.size, i++;
        else if (strcmp(a, "--frames") == 0)
            o.frames = (uint32_t)atoi(v), i++;
        else if (strcmp(a, "--no-tracking") == 0)
            o.no_tracking = 1;
        else if (strcmp(a, "--no-calibration-for") == 0)
            o.no_calibration_for = atoi(v), i++;
        else if (strcmp(a, "--skip-raw") == 0)
            o.skip_raw_camera = atoi(v), i++;
        else if (strcmp(a, "--mono") == 0)
            o.mono = 1;
        else if (strcmp(a, "--yaw") == 0)
            o.yaw_deg_s = atof(v), i++;
        else if (strcmp(a, "--backtrack") == 0)
            o.backtrack = 1;
        else if (strcmp(a, "--still") == 0)
            o.still_frames = atoi(v), i++;
        else if (strcmp(a, "--lateral") == 0)
            o.lateral_m = atof(v), i++;
        else if (strcmp(a, "--perspective") == 0)
            o.perspective = 1;
        else if (strcmp(a, "--stacks") == 0)
            o.stacks = 1;
        else if (strcmp(a, "--calibration-grow") == 0)
            o.calibration_grow = atoi(v), i++;
        else if (strcmp(a, "--tracking-frames") == 0)
            o.tracking_frames = atoi(v), i++;
        else if (strcmp(a, "--sensitivity") == 0)
            o.sensitivity = atof(v), i++;
        else if (strcmp(a, "--dyn-range") == 0)
            o.dyn_range_log10 = atof(v), i++;
        else if (strcmp(a, "--repeat-pixels") == 0)
            o.repeat_pixels = 1;
        else {
            fprintf(stderr, "make-synth: unknown option %s\n", a);
            return 2;
        }
    }
    return synth_write(argv[1], &o) ? 1 : 0;
}
