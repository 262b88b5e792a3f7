/* make-fixture.c — write a fixture container (fixture.h) for the shell
 * tests and benchmarks of export and conversion:
 *   make-fixture OUT [--probes K] [--size WxH] [--spacing M] [--pixel T]
 *                    [--volume] [--no-probes] [--truth] [--constant-z] [--codec none|zstd] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fixture.h"
#include "pseq_pixel.h"

int main(int argc, char **argv)
{
    fixture_t f = FIXTURE_DEFAULTS;
    const char *out = NULL;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (strcmp(a, "--probes") == 0 && v) {
            f.probes = (uint32_t)atoi(v), i++;
        } else if (strcmp(a, "--size") == 0 && v && sscanf(v, "%ux%u", &f.width, &f.height) == 2) {
            i++;
        } else if (strcmp(a, "--spacing") == 0 && v) {
            f.spacing_m = atof(v), i++;
        } else if (strcmp(a, "--pixel") == 0 && v && pseq_pixel_type_from_name(v, &f.pixel_type) == PSEQ_OK) {
            i++;
        } else if (strcmp(a, "--volume") == 0) {
            f.with_volume = 1;
        } else if (strcmp(a, "--no-probes") == 0) {
            f.with_probes = 0;
        } else if (strcmp(a, "--constant-z") == 0) {
            f.constant_z = 1;
        } else if (strcmp(a, "--truth") == 0) {
            f.with_truth = 1;
        } else if (strcmp(a, "--codec") == 0 && v) {
            f.codec = strcmp(v, "none") == 0 ? PSEQ_CODEC_NONE : PSEQ_CODEC_ZSTD, i++;
        } else if (strcmp(a, "--volume-codec") == 0 && v) {
            f.volume_codec = strcmp(v, "none") == 0 ? PSEQ_CODEC_NONE : PSEQ_CODEC_ZSTD, i++;
        } else if (!out && a[0] != '-') {
            out = a;
        } else {
            fprintf(stderr, "make-fixture: bad argument '%s'\n", a);
            return 2;
        }
    }
    if (!out || f.probes == 0 || f.width == 0 || f.height == 0) {
        fprintf(stderr, "usage: make-fixture OUT [--probes K] [--size WxH] [--spacing M] [--pixel T] [--volume] "
                        "[--no-probes] [--truth] [--codec none|zstd] [--volume-codec none|zstd]\n");
        return 2;
    }
    return fixture_write(out, &f) == PSEQ_OK ? 0 : 1;
}
