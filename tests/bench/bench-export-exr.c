/* bench-export-exr.c — `pseq export exr` against oiiotool converting the
 * same probes (issue 3), in one run: K probes of 1024×512 RGB half in a
 * container go out as half ZIP OpenEXR files; oiiotool takes the same
 * probes as uncompressed half EXRs (its cheapest input) to the same
 * output, in one invocation over the frame sequence. Both use every core.
 * Prints the medians of several runs and their ratio (> 1: pseq faster).
 * Usage: bench-export-exr [PROBES] [RUNS]; run from the build folder. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../export/bench_util.h"
#include "../export/fixture.h"

int main(int argc, char **argv)
{
    int probes = argc > 1 ? atoi(argv[1]) : 16, runs = argc > 2 ? atoi(argv[2]) : 3;
    char *dir = fixture_tmpdir();
    char cwd[4096], cmd[16384];
    if (!dir || !getcwd(cwd, sizeof cwd) || probes < 1 || runs < 1)
        return 1;
    fixture_t f = FIXTURE_DEFAULTS;
    f.probes = (uint32_t)probes;
    f.width = 1024;
    f.height = 512;
    f.codec = PSEQ_CODEC_NONE; /* probes mapped, as an archive for export would keep them */
    if (fixture_write(fixture_path(dir, "in.pseq", 0), &f))
        return 1;
    snprintf(cmd, sizeof cmd, "'%s/pseq' export exr '%s/in.pseq' -o '%s/raw.%%04d.exr' --compression none", cwd, dir,
             dir);
    if (bench_run(cmd, NULL) != 0)
        return 1;
    double ours[16], theirs[16];
    runs = runs > 16 ? 16 : runs;
    for (int r = 0; r < runs; r++) {
        snprintf(cmd, sizeof cmd, "'%s/pseq' export exr '%s/in.pseq' -o '%s/ours.%%04d.exr' --force", cwd, dir, dir);
        double t0 = bench_now();
        if (bench_run(cmd, NULL) != 0)
            return 1;
        ours[r] = bench_now() - t0;
        snprintf(cmd, sizeof cmd,
                 "oiiotool --frames 100-%d '%s/raw.#.exr' -d half --compression zip -o '%s/theirs.#.exr' >/dev/null "
                 "2>&1",
                 99 + probes, dir, dir);
        t0 = bench_now();
        if (bench_run(cmd, NULL) != 0) {
            fprintf(stderr, "bench-export-exr: oiiotool failed\n");
            return 1;
        }
        theirs[r] = bench_now() - t0;
    }
    double a = bench_median(ours, runs), b = bench_median(theirs, runs);
    double mb = (double)probes * 1024 * 512 * 3 * 2 / 1e6;
    printf("export exr: %d probes 1024x512 half -> half zip EXR, median of %d runs\n", probes, runs);
    printf("  pseq export exr  %7.3f s  %7.1f MB/s of pixels\n", a, mb / a);
    printf("  oiiotool         %7.3f s  %7.1f MB/s of pixels\n", b, mb / b);
    printf("  ratio oiiotool/pseq = %.2f (> 1: pseq faster)\n", b / a);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    bench_run(cmd, NULL);
    free(dir);
    return 0;
}
