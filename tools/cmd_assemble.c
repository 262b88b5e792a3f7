/* cmd_assemble.c — `pseq assemble IN [OUT]`: raw frames (or imported
 * probes) into HDR probes in world directions and a probe volume
 * (capture/assemble.h; the paper's section 4). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "capture/assemble.h"
#include "cli.h"
#include "light_tables.h"
#include "libformat/imageio/image_io.h"
#include "pseq_mapping.h"
#include "pseq_pixel.h"

static const char usage[] =
    "usage: pseq assemble [OPTIONS] IN [OUT]\n"
    "\n"
    "Assemble the raw frames of IN (or the probes imported into it) into HDR light\n"
    "probes in world directions and one probe volume along the fitted capture axis.\n"
    "OUT gets every record of IN plus a probe per frame, the volume and provenance;\n"
    "without OUT, IN is replaced, but only once the whole result is complete.\n"
    "Earlier assembly output (assembled probes, volumes) is replaced, not kept.\n"
    "\n"
    "  --mapping M         latlong (default) or octahedral (equal-area)\n"
    "  --size WxH          output size (default: as many texels as the sphere has pixels)\n"
    "  --pixel T           half (default) or float\n"
    "  --method M          eq3 (default: mantissa·k(exponent), Eq. 3), eq2 (highest\n"
    "                      unsaturated readout of full exposure stacks, Eq. 2) or\n"
    "                      debevec (Debevec–Malik weighted merge of the stacks)\n"
    "  --duplicates D      average (default) or best: what to do with probes that lie\n"
    "                      within the merge distance of each other along the axis\n"
    "  --merge-mm MM       merge distance in millimetres (default: a quarter of the\n"
    "                      mean spacing)\n"
    "  --warn-deviation F  warn when the path's RMS deviation from its axis exceeds\n"
    "                      F times its length (default 0.05)\n"
    "  --threads N         worker threads (default: every core)\n"
    "  --no-fill           leave the blind spot behind the sphere black\n"
    "  --no-rolling        no per-row rolling-shutter correction\n"
    "  --no-probes         write only the volume, no per-frame probes\n"
    "  --probe-set         write a probe set (any path: passes, grids, handheld) for\n"
    "                      `pseq render --mode lightfield` instead of the 1D volume\n"
    "  --zstd              compress the probe records (the volume is never compressed)\n"
    "  --force             replace OUT if it exists, and remove a stale OUT.partial\n"
    "                      (one no running process holds: left by a killed run)\n"
    "  --no-sync           skip the fsync before the final rename\n"
    "  --png FILE          also write up to 8 slices of the volume, tone-mapped, as a PNG\n"
    "  --light-tables[=SCENE]  then store the light's set-up (direction tables, sources)\n"
    "                      in OUT for SCENE's lights or the default one, so renders map it\n"
    "                      (as pseq convert --light-tables; OUT is complete without it)\n"
    CLI_LIMITS_USAGE
    "  -q, --quiet         no summary on stdout\n";

static void on_progress(void *user, uint64_t done, uint64_t total)
{
    (void)user;
    cli_progress("assembling", done, total);
}

static void on_warn(void *user, const char *message)
{
    (void)user;
    cli_progress_done();
    cli_warn("warning: %s", message);
}

/* Up to 8 slices, evenly spread along the axis, stacked top to bottom and
 * tone-mapped (Reinhard, L/(1+L), with the mean luminance of the middle
 * slice at 0.18) into an sRGB PNG for people to look at. */
static int write_preview(const char *container, const char *png)
{
    pseq_reader_t *r = NULL;
    pseq_payload_t p = { 0 };
    pseq_volume_t v;
    size_t i;
    pseq_result_t rc = pseq_reader_open(&r, container, NULL, 0);
    if (!rc)
        rc = pseq_reader_find(r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &i);
    if (!rc)
        rc = pseq_reader_load(r, i, &p);
    if (!rc)
        rc = pseq_parse_volume(&p, &v);
    if (rc) {
        int status = cli_fail(container, rc, pseq_reader_message(r));
        pseq_payload_release(r, &p);
        pseq_reader_close(&r);
        return status;
    }
    uint32_t rows = v.count < 8 ? v.count : 8;
    size_t slice = (size_t)v.width * v.height;
    pseq_raster_t img = { v.width, v.height * rows, 3, malloc(slice * rows * 3 * sizeof(float)) };
    if (!img.pixels) {
        pseq_payload_release(r, &p);
        pseq_reader_close(&r);
        cli_error("%s: out of memory", png);
        return CLI_FAILED;
    }
    for (uint32_t k = 0; k < rows; k++) {
        uint32_t s = rows > 1 ? (uint32_t)((uint64_t)k * (v.count - 1) / (rows - 1)) : 0;
        pseq_pixels_decode(v.pixel_type, 3, (const uint8_t *)v.pixels + s * pseq_volume_slice_bytes(&v), slice,
                           img.pixels + k * slice * 3);
    }
    double lum = 0;
    const float *mid = img.pixels + (rows / 2) * slice * 3;
    for (size_t t = 0; t < slice; t++)
        lum += 0.2126 * mid[3 * t] + 0.7152 * mid[3 * t + 1] + 0.0722 * mid[3 * t + 2];
    double scale = lum > 0 ? 0.18 / (lum / slice) : 1;
    for (size_t t = 0; t < slice * rows * 3; t++) {
        double x = img.pixels[t] > 0 ? img.pixels[t] * scale : 0;
        img.pixels[t] = (float)(x / (1 + x));
    }
    char message[512];
    rc = pseq_raster_write(png, &img, PSEQ_RASTER_UINT8, message);
    free(img.pixels);
    pseq_payload_release(r, &p);
    pseq_reader_close(&r);
    if (rc) {
        cli_error("%s", message);
        return CLI_FAILED;
    }
    return CLI_OK;
}

int cmd_assemble(int argc, char **argv)
{
    pseq_assemble_options_t o;
    memset(&o, 0, sizeof o);
    const char *paths[2] = { NULL, NULL }, *png = NULL, *light_scene = NULL;
    int npaths = 0, quiet = 0, light_tables = 0;
    cli_limits_t limits = { 0 };
    enum {
        OPT_MAPPING = CLI_OPT_COMMAND, OPT_SIZE, OPT_PIXEL, OPT_METHOD, OPT_DUPLICATES, OPT_MERGE_MM,
        OPT_WARN_DEVIATION, OPT_THREADS, OPT_NO_FILL, OPT_NO_ROLLING, OPT_NO_PROBES, OPT_ZSTD, OPT_FORCE,
        OPT_NO_SYNC, OPT_PNG, OPT_LIGHT_TABLES, OPT_PROBE_SET
    };
    static const struct option options[] = {
        CLI_OPTION_HELP,
        { "quiet", no_argument, NULL, 'q' },
        { "mapping", required_argument, NULL, OPT_MAPPING },
        { "size", required_argument, NULL, OPT_SIZE },
        { "pixel", required_argument, NULL, OPT_PIXEL },
        { "method", required_argument, NULL, OPT_METHOD },
        { "duplicates", required_argument, NULL, OPT_DUPLICATES },
        { "merge-mm", required_argument, NULL, OPT_MERGE_MM },
        { "warn-deviation", required_argument, NULL, OPT_WARN_DEVIATION },
        { "threads", required_argument, NULL, OPT_THREADS },
        { "no-fill", no_argument, NULL, OPT_NO_FILL },
        { "no-rolling", no_argument, NULL, OPT_NO_ROLLING },
        { "no-probes", no_argument, NULL, OPT_NO_PROBES },
        { "probe-set", no_argument, NULL, OPT_PROBE_SET },
        { "zstd", no_argument, NULL, OPT_ZSTD },
        { "force", no_argument, NULL, OPT_FORCE },
        { "no-sync", no_argument, NULL, OPT_NO_SYNC },
        { "png", required_argument, NULL, OPT_PNG },
        { "light-tables", optional_argument, NULL, OPT_LIGHT_TABLES },
        CLI_LIMITS_OPTIONS,
        CLI_OPTIONS_END
    };
    cli_options_t args = CLI_OPTIONS(argc, argv, options);
    int opt;
    while ((opt = cli_next_option(&args)) != -1) {
        const char *val = args.value;
        long long n;
        double d;
        int bad = 0;
        switch (opt) {
        case 'h':
            fputs(usage, stdout);
            return CLI_OK;
        case OPT_MAPPING:
            if (pseq_mapping_from_name(val, &o.mapping) ||
                (o.mapping != PSEQ_MAP_LATLONG && o.mapping != PSEQ_MAP_OCTAHEDRAL))
                return cli_usage_error("--mapping: '%s' is not latlong or octahedral", val);
            break;
        case OPT_SIZE: bad = cli_parse_size(val, "--size", 1, 32768, &o.width, &o.height); break;
        case OPT_PIXEL:
            if (pseq_pixel_type_from_name(val, &o.pixel_type) ||
                (o.pixel_type != PSEQ_PIXEL_HALF && o.pixel_type != PSEQ_PIXEL_FLOAT))
                return cli_usage_error("--pixel: '%s' is not half or float", val);
            break;
        case OPT_METHOD:
            if (strcmp(val, "eq3") == 0)
                o.method = PSEQ_HDR_EQ3;
            else if (strcmp(val, "eq2") == 0)
                o.method = PSEQ_HDR_EQ2;
            else if (strcmp(val, "debevec") == 0)
                o.method = PSEQ_HDR_DEBEVEC;
            else
                return cli_usage_error("--method: '%s' is not eq3, eq2 or debevec", val);
            break;
        case OPT_DUPLICATES:
            if (strcmp(val, "average") == 0)
                o.duplicates = PSEQ_DUPLICATES_AVERAGE;
            else if (strcmp(val, "best") == 0)
                o.duplicates = PSEQ_DUPLICATES_BEST;
            else
                return cli_usage_error("--duplicates: '%s' is not average or best", val);
            break;
        case OPT_MERGE_MM:
            if (!(bad = cli_parse_double(val, "--merge-mm", 0, 1e6, &d)))
                o.merge_m = d * 1e-3;
            break;
        case OPT_WARN_DEVIATION: bad = cli_parse_double(val, "--warn-deviation", 1e-9, 1e9, &o.warn_deviation); break;
        case OPT_THREADS:
            if (!(bad = cli_parse_int(val, "--threads", 1, 64, &n)))
                o.threads = (int)n;
            break;
        case OPT_NO_FILL: o.no_fill = 1; break;
        case OPT_NO_ROLLING: o.no_rolling = 1; break;
        case OPT_NO_PROBES: o.no_probes = 1; break;
        case OPT_LIGHT_TABLES:
            light_tables = 1;
            light_scene = val;
            break;
        case OPT_PROBE_SET: o.probe_set = 1; break;
        case OPT_ZSTD: o.probe_codec = PSEQ_CODEC_ZSTD; break;
        case OPT_FORCE: o.overwrite = 1; break;
        case OPT_NO_SYNC: o.sync_never = 1; break;
        case OPT_PNG: png = val; break;
        case 'q': quiet = 1; break;
        case CLI_ARGUMENT:
            if (npaths == 2)
                return cli_usage_error("at most IN and OUT");
            paths[npaths++] = val;
            break;
        default: /* --max-memory, --yes; or cli_next_option's usage error */
            bad = cli_limits_option(opt, val, &limits) != 1;
        }
        if (bad)
            return CLI_USAGE;
    }
    if (npaths == 0)
        return cli_usage_error("no IN given");
    int distinct = paths[1] ? cli_check_distinct(paths[0], paths[1]) : CLI_OK;
    if (distinct == CLI_OK && png)
        distinct = cli_check_distinct(paths[0], png);
    if (distinct == CLI_OK && png && paths[1])
        distinct = cli_check_distinct(png, paths[1]);
    if (distinct != CLI_OK)
        return distinct;
    if (cli_check_partial(paths[1] ? paths[1] : paths[0], o.overwrite, CLI_STALE_DERIVED) != CLI_OK)
        return CLI_FAILED;
    if (png)
        cli_remove_stale_temps(png);
    /* Every output before the work: a preview that cannot be written must
     * neither cost the assembly nor leave OUT written behind a failure. */
    if (cli_check_output(paths[1] ? paths[1] : paths[0], !paths[1] || o.overwrite) || (png && cli_check_output(png, 1)))
        return CLI_FAILED;
    char *command = cli_command_line(argc, argv);
    o.command = command;
    o.progress = on_progress;
    o.warn = on_warn;
    o.preflight = cli_preflight_check;
    o.preflight_user = &limits;
    pseq_assemble_report_t rep;
    char message[PSEQ_MESSAGE_SIZE];
    pseq_result_t rc = pseq_assemble(paths[0], paths[1], &o, &rep, message);
    cli_progress_done();
    free(command);
    if (rc) {
        cli_error("%s", message);
        return CLI_FAILED;
    }
    const char *out = paths[1] ? paths[1] : paths[0];
    if (png && write_preview(out, png) != CLI_OK)
        return CLI_FAILED;
    /* the light's set-up of the volume just made, stored with it: OUT is
     * rewritten once more, beside itself, and renamed over itself */
    if (light_tables && light_tables_convert(out, out, light_scene, PSEQ_WRITE_OVERWRITE, quiet, NULL, argc, argv))
        return CLI_FAILED;
    if (!quiet) {
        printf("%s: %llu probes, %llu %s, %s %ux%u %s\n", out, (unsigned long long)rep.frames,
               (unsigned long long)rep.slices, o.probe_set ? "probe-set entries" : "volume slices",
               pseq_mapping_name(rep.mapping), rep.width, rep.height, pseq_pixel_type_name(rep.pixel_type));
        printf("axis: origin (%.4f, %.4f, %.4f) m, direction (%.4f, %.4f, %.4f), length %.4f m\n",
               rep.axis.origin[0], rep.axis.origin[1], rep.axis.origin[2], rep.axis.direction[0],
               rep.axis.direction[1], rep.axis.direction[2], rep.axis.extent_m);
        printf("deviation from the axis: RMS %.4f m, max %.4f m; merge distance %.4f mm\n", rep.axis.rms_deviation_m,
               rep.axis.max_deviation_m, rep.merge_m * 1e3);
        double busy = rep.frame_seconds - rep.table_seconds;
        printf("%.1f frames/s (%.2f s for the frames after %.2f s building tables, %.2f s in all); %llu frames "
               "rolling-corrected\n",
               busy > 0 ? rep.frames / busy : 0.0, busy, rep.table_seconds, rep.seconds,
               (unsigned long long)rep.rolling_frames);
    }
    return CLI_OK;
}
