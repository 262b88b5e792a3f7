/* env1d-points.c — environment1D through the C API one lookup at a time
 * (pseq_environment1d), for tests/python/lookups.sh to compare the Python
 * package's vectorised lookups with, bit for bit.
 * Usage: env1d-points VOLUME.pseq MODE PROBE IN OUT: IN holds N rows of six
 * doubles (P, d), OUT receives N rows of three floats. PROBE is the slice of
 * the single mode. */
#include <stdio.h>
#include <stdlib.h>

#include "render/pseq_env.h"

int main(int argc, char **argv)
{
    if (argc != 6) {
        fprintf(stderr, "usage: env1d-points VOLUME MODE PROBE IN OUT\n");
        return 2;
    }
    pseq_env_volume_t *v = NULL;
    pseq_env1d_t *e = NULL;
    pseq_env1d_config_t config = PSEQ_ENV1D_CONFIG;
    char message[256];
    config.probe = (uint32_t)atoi(argv[3]);
    if (pseq_env_volume_open(&v, argv[1], 0, 0) || pseq_env_mode_from_name(argv[2], &config.mode) ||
        pseq_env1d_create(&e, v, &config, message)) {
        fprintf(stderr, "env1d-points: %s: cannot set up the lookup: %s\n", argv[1], pseq_env_volume_message(v));
        return 1;
    }
    FILE *in = fopen(argv[4], "rb"), *out = fopen(argv[5], "wb");
    double row[6];
    float rgb[3];
    if (!in || !out) {
        perror("env1d-points");
        return 1;
    }
    while (fread(row, sizeof row, 1, in) == 1) {
        pseq_environment1d(e, row, row + 3, rgb);
        if (fwrite(rgb, sizeof rgb, 1, out) != 1) {
            perror(argv[5]);
            return 1;
        }
    }
    int rc = ferror(in) || fclose(out) ? 1 : 0;
    fclose(in);
    pseq_env1d_destroy(&e);
    pseq_env_volume_close(&v);
    return rc;
}
