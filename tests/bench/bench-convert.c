/* bench-convert.c — `pseq convert` (issue 3), in one run:
 *  1. streaming throughput: a container of K probes (256×128 RGB half) and
 *     their volume (float) re-compressed (zstd 3), turned lossy (RGB9E5 probes,
 *     half volume) and resampled (probes to 128×64), in MB/s of input and as a
 *     ratio to a plain copy of the same file measured in the same run;
 *  2. peak memory: the resident set (wait4's ru_maxrss) of the command for
 *     sequences of K, 4K and 16K probes and slices, whose ratio should stay
 *     near 1 (memory bounded by a few probes, whatever the length).
 * Usage: bench-convert [PROBES] [RUNS]; run from the build folder. */
#include <stdio.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include "../export/bench_util.h"
#include "../export/fixture.h"

static double file_mb(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0 ? (double)st.st_size / 1e6 : 0;
}

int main(int argc, char **argv)
{
    int probes = argc > 1 ? atoi(argv[1]) : 100, runs = argc > 2 ? atoi(argv[2]) : 3;
    char *dir = fixture_tmpdir();
    char cwd[4096], cmd[16384];
    if (!dir || !getcwd(cwd, sizeof cwd) || probes < 1 || runs < 1)
        return 1;
    runs = runs > 16 ? 16 : runs;
    fixture_t f = FIXTURE_DEFAULTS;
    f.probes = (uint32_t)probes;
    f.width = 256;
    f.height = 128;
    f.with_volume = 1;
    f.codec = PSEQ_CODEC_NONE;
    const char *in = fixture_path(dir, "in.pseq", 0);
    if (fixture_write(in, &f))
        return 1;
    double mb = file_mb(in), copy[16];
    for (int r = 0; r < runs; r++)
        copy[r] = bench_copy(in, fixture_path(dir, "copy.pseq", 1));
    double base = bench_median(copy, runs);
    printf("convert: %d probes 256x128 half + a %d-slice float volume, %.1f MB, median of %d runs\n", probes, probes,
           mb, runs);
    printf("  plain copy                       %7.3f s  %7.1f MB/s\n", base, mb / base);
    const char *cases[][2] = {
        { "--codec zstd --level 3", "re-compressed (zstd 3)" },
        { "--probe-pixel rgb9e5 --volume-pixel half", "lossy (rgb9e5 probes, half volume)" },
        { "--size 128x64", "resampled to 128x64 (area-correct)" },
    };
    for (int c = 0; c < 3; c++) {
        double t[16];
        for (int r = 0; r < runs; r++) {
            snprintf(cmd, sizeof cmd, "'%s/pseq' convert -q -f '%s' '%s/out.pseq' %s", cwd, in, dir, cases[c][0]);
            double t0 = bench_now();
            if (bench_run(cmd, NULL) != 0)
                return 1;
            t[r] = bench_now() - t0;
        }
        double m = bench_median(t, runs);
        printf("  %-33s%7.3f s  %7.1f MB/s  %.2fx the copy's time\n", cases[c][1], m, mb / m, m / base);
    }

    /* Peak memory against length: the same conversion of 4x and 16x longer files. */
    printf("peak resident memory of 'pseq convert --probe-pixel rgb9e5 --spacing 0.005' (probes 128x64):\n");
    long first = 0, worst = 0;
    for (int scale = 1; scale <= 16; scale *= 4) {
        fixture_t g = FIXTURE_DEFAULTS;
        g.probes = (uint32_t)(probes * scale);
        g.width = 128;
        g.height = 64;
        g.with_volume = 1;
        g.codec = PSEQ_CODEC_NONE;
        const char *seq = fixture_path(dir, "seq.pseq", 2);
        if (fixture_write(seq, &g))
            return 1;
        long rss = 0;
        snprintf(cmd, sizeof cmd, "'%s/pseq' convert -q -f '%s' '%s/out.pseq' --probe-pixel rgb9e5 --spacing 0.005", cwd,
                 seq, dir);
        if (bench_run(cmd, &rss) != 0)
            return 1;
        if (!first)
            first = rss;
        worst = rss > worst ? rss : worst;
        printf("  %6d probes and slices, %7.1f MB file: %6.1f MiB peak (%.2fx the shortest)\n", g.probes, file_mb(seq),
               rss / 1024.0, (double)rss / first);
    }
    printf("  largest / smallest peak = %.2f over a 16x longer sequence\n", (double)worst / first);
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    bench_run(cmd, NULL);
    free(dir);
    return 0;
}
