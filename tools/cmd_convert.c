/* cmd_convert.c — `pseq convert IN OUT`: a new container from an old one,
 * resampled, cropped, re-compressed (libformat/pseq_convert.h does the work). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cmd_export.h"
#include "libformat/export/pseq_convert.h"
#include "pseq_mapping.h"
#include "pseq_pixel.h"
#include "light_tables.h"
#include "range.h"

static const char usage[] =
    "usage: pseq convert IN OUT [options]\n"
    "\n"
    "Write a new container from IN, record by record, with memory bounded by a few\n"
    "probes whatever IN's length. Calibration, cameras, session, tracking and\n"
    "provenance always come along, and a provenance record says what was done.\n"
    "OUT appears only when complete; IN is never modified.\n"
    "\n"
    "  --size WxH           resample probes and volume slices to this size (area-correct)\n"
    "  --mapping M          resample them into latlong, octahedral, angular or mirror-ball\n"
    "                       (a camera's sphere-view probe so resampled names no camera:\n"
    "                       an RGB probe)\n"
    "  --spacing M          resample the volume along its axis to M metres between slices\n"
    "  --frames A:B         keep frames A to B (raw frames, probes, slices, gaps)\n"
    "  --z A:B              keep probes and slices whose axis position (metres) is in [A, B]\n"
    "  --codec zstd|none    store every record with zstd, or uncompressed (for mapped\n"
    "                       access); default: records keep their codec\n"
    "  --level N            zstd level 1..22 (default 3)\n"
    "  --probe-pixel T      store probes as half, float, rgb9e5 or rgbe (lossy but 4 bytes)\n"
    "  --volume-pixel T     store volume slices as half or float\n"
    "  --volume-codec C     wavelet: store the volume by a transform codec across the sequence\n"
    "                       (a volume-coded record, many times smaller, not mappable);\n"
    "                       none: decode such a volume back into a mappable one\n"
    "  --codec-error E      wavelet: relative RMSE allowed in each block of slices (default 0.01)\n"
    "  --codec-step S       wavelet: a fixed quantization step instead, in the coded domain:\n"
    "                       ln(radiance + ε) for non-negative volumes (spec/format.md §6.10.1)\n"
    "  --codec-block N      wavelet: slices per independently decodable block (default 16)\n"
    "  --adaptive E         keep only the volume slices needed for lookups between them to stay\n"
    "                       within relative RMSE E of the full volume\n"
    "  --light-tables[=SCENE]  store the light's set-up (direction tables and triangulated\n"
    "                       sources) in OUT, so renders map it instead of building it: for\n"
    "                       SCENE's lights (its volume must be IN's), else for the default\n"
    "                       light (reprojected); every other record is copied as it is, stale\n"
    "                       light tables are left out. Not with the options above\n"
    "  -f, --force          replace OUT if it exists, and remove a stale OUT.partial\n"
    "                       (one no running process holds: left by a killed run)\n"
    CLI_LIMITS_USAGE
    "  -q, --quiet          no summary\n";

int cmd_convert(int argc, char **argv)
{
    const char *in = NULL, *out = NULL;
    pseq_convert_options_t o = PSEQ_CONVERT_OPTIONS;
    int quiet = 0, light_tables = 0, transforms = 0;
    const char *light_scene = NULL;
    cli_limits_t limits = { 0 };
    enum {
        OPT_SIZE = CLI_OPT_COMMAND, OPT_MAPPING, OPT_SPACING, OPT_FRAMES, OPT_Z, OPT_CODEC, OPT_LEVEL,
        OPT_PROBE_PIXEL, OPT_VOLUME_PIXEL, OPT_VOLUME_CODEC, OPT_CODEC_ERROR, OPT_CODEC_STEP, OPT_CODEC_BLOCK,
        OPT_ADAPTIVE, OPT_LIGHT_TABLES
    };
    static const struct option options[] = {
        CLI_OPTION_HELP,
        { "force", no_argument, NULL, 'f' },
        { "quiet", no_argument, NULL, 'q' },
        { "size", required_argument, NULL, OPT_SIZE },
        { "mapping", required_argument, NULL, OPT_MAPPING },
        { "spacing", required_argument, NULL, OPT_SPACING },
        { "frames", required_argument, NULL, OPT_FRAMES },
        { "z", required_argument, NULL, OPT_Z },
        { "codec", required_argument, NULL, OPT_CODEC },
        { "level", required_argument, NULL, OPT_LEVEL },
        { "probe-pixel", required_argument, NULL, OPT_PROBE_PIXEL },
        { "volume-pixel", required_argument, NULL, OPT_VOLUME_PIXEL },
        { "volume-codec", required_argument, NULL, OPT_VOLUME_CODEC },
        { "codec-error", required_argument, NULL, OPT_CODEC_ERROR },
        { "codec-step", required_argument, NULL, OPT_CODEC_STEP },
        { "codec-block", required_argument, NULL, OPT_CODEC_BLOCK },
        { "adaptive", required_argument, NULL, OPT_ADAPTIVE },
        { "light-tables", optional_argument, NULL, OPT_LIGHT_TABLES },
        CLI_LIMITS_OPTIONS,
        CLI_OPTIONS_END
    };
    cli_options_t args = CLI_OPTIONS(argc, argv, options);
    int opt;
    while ((opt = cli_next_option(&args)) != -1) {
        const char *a = args.name, *v = args.value;
        long long n;
        uint32_t t;
        int bad = 0;
        switch (opt) {
        case 'h':
            fputs(usage, stdout);
            return CLI_OK;
        case OPT_SIZE: bad = cli_parse_size(v, a, 1, 32768, &o.width, &o.height); break;
        case OPT_MAPPING:
            if (pseq_mapping_from_name(v, &o.mapping))
                return cli_usage_error("unknown mapping '%s' (latlong, octahedral, angular, mirror-ball)", v);
            break;
        case OPT_SPACING: bad = cli_parse_double(v, a, 1e-9, 1e6, &o.spacing_m); break;
        case OPT_FRAMES: bad = range_parse_frames(v, a, &o.frame_first, &o.frame_last); break;
        case OPT_Z: bad = range_parse_metres(v, a, &o.z_first_m, &o.z_last_m); break;
        case OPT_CODEC:
            if (strcmp(v, "zstd") == 0)
                o.codec = PSEQ_CODEC_ZSTD;
            else if (strcmp(v, "none") == 0)
                o.codec = PSEQ_CODEC_NONE;
            else
                return cli_usage_error("unknown codec '%s' (zstd or none)", v);
            break;
        case OPT_LEVEL:
            if (!(bad = cli_parse_int(v, a, 1, 22, &n)))
                o.zstd_level = (int)n;
            break;
        case OPT_PROBE_PIXEL:
        case OPT_VOLUME_PIXEL:
            if (pseq_pixel_type_from_name(v, &t))
                return cli_usage_error("unknown pixel type '%s' (half, float, rgb9e5, rgbe)", v);
            if (opt == OPT_VOLUME_PIXEL && t != PSEQ_PIXEL_HALF && t != PSEQ_PIXEL_FLOAT)
                return cli_usage_error("volume slices are half or float (renderers map them), not %s", v);
            *(opt == OPT_VOLUME_PIXEL ? &o.volume_pixel : &o.probe_pixel) = t;
            break;
        case OPT_VOLUME_CODEC:
            if (strcmp(v, "wavelet") == 0)
                o.volume_codec = PSEQ_VOLUME_CODEC_WAVELET;
            else if (strcmp(v, "none") == 0)
                o.volume_codec = PSEQ_CODEC_NONE;
            else
                return cli_usage_error("unknown volume codec '%s' (wavelet or none)", v);
            break;
        case OPT_CODEC_ERROR: bad = cli_parse_double(v, a, 1e-9, 0.5, &o.codec_error); break;
        case OPT_CODEC_STEP: bad = cli_parse_double(v, a, 1e-12, 1e12, &o.codec_step); break;
        case OPT_CODEC_BLOCK:
            if (!(bad = cli_parse_int(v, a, 1, 4096, &n)))
                o.codec_block = (uint32_t)n;
            break;
        case OPT_ADAPTIVE: bad = cli_parse_double(v, a, 1e-9, 0.5, &o.adaptive_error); break;
        case OPT_LIGHT_TABLES:
            light_tables = 1;
            light_scene = v;
            break;
        case 'f': o.flags |= PSEQ_WRITE_OVERWRITE; break;
        case 'q': quiet = 1; break;
        case CLI_ARGUMENT:
            if (in && out)
                return cli_usage_error("IN and OUT only");
            *(in ? &out : &in) = v;
            break;
        default: /* --max-memory, --yes; or cli_next_option's usage error */
            bad = cli_limits_option(opt, v, &limits) != 1;
        }
        if (bad)
            return CLI_USAGE;
        transforms += opt >= OPT_SIZE && opt <= OPT_ADAPTIVE;
    }
    if (!in || !out)
        return cli_usage_error("convert needs IN and OUT");
    if (light_tables && transforms)
        return cli_usage_error("--light-tables copies IN's records as they are: convert first, then add the tables");
    if (o.zstd_level && o.codec == PSEQ_CONVERT_KEEP_CODEC)
        o.codec = PSEQ_CODEC_ZSTD;
    if (o.zstd_level && o.codec == PSEQ_CODEC_NONE)
        return cli_usage_error("--level goes with --codec zstd");
    if ((o.codec_error > 0 || o.codec_step > 0 || o.codec_block) && o.volume_codec == PSEQ_CONVERT_KEEP_CODEC)
        o.volume_codec = PSEQ_VOLUME_CODEC_WAVELET;
    if ((o.codec_error > 0 || o.codec_step > 0 || o.codec_block) && o.volume_codec == PSEQ_CODEC_NONE)
        return cli_usage_error("--codec-error, --codec-step and --codec-block go with --volume-codec wavelet");
    if (o.adaptive_error > 0 && o.spacing_m > 0)
        return cli_usage_error("choose --spacing or --adaptive, not both");
    int distinct = cli_check_distinct(in, out);
    if (distinct != CLI_OK)
        return distinct;
    if (cli_check_partial(out, (o.flags & PSEQ_WRITE_OVERWRITE) != 0, CLI_STALE_DERIVED) != CLI_OK ||
        cli_check_output(out, (o.flags & PSEQ_WRITE_OVERWRITE) != 0))
        return CLI_FAILED;
    if (light_tables)
        return light_tables_convert(in, out, light_scene, o.flags, quiet, "pseq convert", argc, argv);
    char *command = cli_command_line(argc, argv);
    o.command = command;
    o.progress = cmd_export_progress;
    o.progress_user = "convert";
    o.preflight = cli_preflight_check;
    o.preflight_user = &limits;
    char message[512];
    pseq_convert_report_t rep;
    pseq_result_t rc = pseq_convert(in, out, &o, &rep, message);
    free(command);
    if (rc) {
        cli_progress_done();
        cli_error("%s", message);
        return rc == PSEQ_ERR_INVALID_ARGUMENT ? CLI_USAGE : CLI_FAILED;
    }
    if (!quiet) {
        printf("%s: %llu records (%llu copied, %llu rewritten, %llu dropped), %llu -> %llu bytes\n", out,
               (unsigned long long)rep.records_out, (unsigned long long)rep.copied,
               (unsigned long long)rep.rewritten, (unsigned long long)rep.dropped,
               (unsigned long long)rep.bytes_in, (unsigned long long)rep.bytes_out);
        if (rep.slices_in)
            printf("volume: %llu slices -> %llu, %llu bytes stored%s", (unsigned long long)rep.slices_in,
                   (unsigned long long)rep.slices_out, (unsigned long long)rep.volume_bytes,
                   rep.volume_error > 0 ? "" : "\n");
        if (rep.slices_in && rep.volume_error > 0)
            printf(", relative error %.3g\n", rep.volume_error);
    }
    return CLI_OK;
}
