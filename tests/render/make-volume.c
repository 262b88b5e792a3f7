/* make-volume.c — writes a small synthetic probe volume (synth.h: a light
 * field captured by brute-force mirror-sphere ray tracing) for the CLI
 * tests and benchmarks, which must not depend on the simulator.
 *
 *   make-volume OUT.pseq [COUNT [WIDTHxHEIGHT [half|float [spot]]]]
 *   make-volume --empty OUT.pseq     a container without a volume
 *   make-volume --passes N set|volume OUT.pseq [COUNT [WIDTHxHEIGHT]]
 *                                    N passes 0.1 m apart (synth_write_passes)
 *                                    as a probe set or a 1D volume */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pseq_records.h"
#include "synth.h"

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--empty") == 0) {
        pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
        wo.flags = PSEQ_WRITE_OVERWRITE;
        wo.sync = PSEQ_SYNC_NEVER;
        pseq_writer_t *w = NULL;
        pseq_kv_t kv = { "name", "a container without a probe volume" };
        int rc = pseq_writer_open(&w, argv[2], NULL, &wo) || pseq_write_session(w, &kv, 1) || pseq_writer_finish(w);
        pseq_writer_close(&w);
        return rc;
    }
    if (argc >= 5 && strcmp(argv[1], "--passes") == 0) {
        synth_capture_t c;
        synth_capture_default(&c);
        synth_field_t f;
        synth_field_default(&f);
        c.count = argc > 5 ? (uint32_t)atoi(argv[5]) : 16;
        c.width = 64, c.height = 32;
        if (argc > 6 && sscanf(argv[6], "%ux%u", &c.width, &c.height) != 2)
            return 2;
        int passes = atoi(argv[2]);
        if (passes < 1 || c.count < 1)
            return 2;
        c.origin[0] = -0.05 * (passes - 1);
        pseq_result_t rc = synth_write_passes(argv[4], &f, &c, (uint32_t)passes, 0.1, strcmp(argv[3], "set") == 0);
        if (rc)
            fprintf(stderr, "make-volume: %s: %s\n", argv[4], pseq_strerror(rc));
        return rc ? 1 : 0;
    }
    if (argc < 2) {
        fprintf(stderr, "usage: make-volume OUT.pseq [COUNT [WxH [half|float [spot]]]]\n");
        return 2;
    }
    synth_capture_t c;
    synth_capture_default(&c);
    synth_field_t f;
    synth_field_default(&f);
    c.count = 24;
    c.width = 64;
    c.height = 32;
    if (argc > 2)
        c.count = (uint32_t)atoi(argv[2]);
    if (argc > 3 && sscanf(argv[3], "%ux%u", &c.width, &c.height) != 2)
        return 2;
    if (argc > 4)
        c.pixel_type = strcmp(argv[4], "half") == 0 ? PSEQ_PIXEL_HALF : PSEQ_PIXEL_FLOAT;
    if (argc > 5 && strcmp(argv[5], "spot") == 0) {
        /* a small, very bright source off the path: a projector's lens */
        f.spot[0] = 0.25, f.spot[1] = 0.35, f.spot[2] = 0.2;
        f.spot_radius = 0.01;
        f.spot_rgb[0] = f.spot_rgb[1] = f.spot_rgb[2] = 20000;
    }
    if (c.count < 1 || !c.width || !c.height)
        return 2;
    pseq_result_t rc = synth_write_volume(argv[1], &f, &c);
    if (rc)
        fprintf(stderr, "make-volume: %s: %s\n", argv[1], pseq_strerror(rc));
    return rc ? 1 : 0;
}
