/* env3d-points.c — environment3D through the C API one lookup at a time
 * (pseq_environment3d), for tests/python/lightfield.sh to compare the Python
 * package's vectorised lookups with, bit for bit.
 * Usage: env3d-points SET.pseq K FOCUS IN OUT: IN holds N rows of six
 * doubles (P, d), OUT receives N rows of three floats; K viewpoints blended,
 * FOCUS metres (0: parallel rays); every other setting the default. */
#include <stdio.h>
#include <stdlib.h>

#include "render/pseq_env3d.h"

int main(int argc, char **argv)
{
    if (argc != 6) {
        fprintf(stderr, "usage: env3d-points SET K FOCUS IN OUT\n");
        return 2;
    }
    pseq_env3d_t *e = NULL;
    pseq_env3d_config_t config = PSEQ_ENV3D_CONFIG;
    config.k = (uint32_t)atoi(argv[2]);
    config.focus_m = atof(argv[3]);
    if (pseq_env3d_open(&e, argv[1], 0, PSEQ_ENV_ALLOW_DECODE, &config)) {
        fprintf(stderr, "env3d-points: %s: cannot set up the lookup: %s\n", argv[1], pseq_env3d_message(e));
        pseq_env3d_close(&e);
        return 1;
    }
    FILE *in = fopen(argv[4], "rb"), *out = fopen(argv[5], "wb");
    double row[6];
    float rgb[3];
    if (!in || !out) {
        perror("env3d-points");
        return 1;
    }
    while (fread(row, sizeof row, 1, in) == 1) {
        pseq_environment3d(e, row, row + 3, rgb);
        if (fwrite(rgb, sizeof rgb, 1, out) != 1) {
            perror(argv[5]);
            return 1;
        }
    }
    int rc = ferror(in) || fclose(out) ? 1 : 0;
    fclose(in);
    pseq_env3d_close(&e);
    return rc;
}
