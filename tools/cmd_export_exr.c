/* cmd_export_exr.c — `pseq export exr FILE -o OUTPUT`: probes as OpenEXR
 * images (libformat/pseq_export.h does the work). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cmd_export.h"
#include "libformat/export/pseq_export.h"
#include "pseq_mapping.h"
#include "range.h"

static const char usage[] =
    "usage: pseq export exr FILE -o OUTPUT [options]\n"
    "\n"
    "Write probes of a container as OpenEXR images: one file per probe, named by a\n"
    "pattern with one frame-number slot, or all of them as the parts of one\n"
    "multi-part file. Latlong images carry OpenEXR's envmap attribute and\n"
    "orientation; every part carries the probe's frame, time, position and\n"
    "orientation (pseq:frame, pseq:timeUs, pseq:position, pseq:rigToWorld,\n"
    "worldToCamera). Files appear only when complete.\n"
    "\n"
    "  -o, --output PATH     one file, or a pattern: probe.%04d.exr or probe.####.exr\n"
    "      --multipart       every chosen probe a part of the one file OUTPUT\n"
    "      --frames SET      frames A:B (either end may be left out; A alone: one frame),\n"
    "                        or several such joined by commas: 100,104,110:119\n"
    "      --z A:B           probes whose position along the axis (metres) is in [A, B]\n"
    "      --camera ID|rgb   probes of one camera, or the RGB probes (default: any)\n"
    "      --unassembled     the probes as imported or recorded, not those pseq assemble\n"
    "                        derived from them (by default a frame that has both is\n"
    "                        written once, from its assembled probe)\n"
    "      --ground-truth    the simulator's noise-free probes instead of the measured ones\n"
    "      --volume          the slices of the probe volume instead of the probe records\n"
    "      --mapping M       latlong, angular, mirror-ball or octahedral (default: each probe's own)\n"
    "      --size WxH        image size (default: the probe's, or H×H / 2H×H in another mapping)\n"
    "      --sample-border   latlong with OpenEXR's LatLongMap pixel centres (first and last\n"
    "                        columns on the seam; resampled). Default: centres at (x+0.5)/W,\n"
    "                        as renderers read them, pixels unchanged\n"
    "      --float           32-bit float channels (default: half)\n"
    "      --compression C   none, rle, zips, zip (default), piz, pxr24, b44, b44a, dwaa, dwab\n"
    "      --zip-level N     1..9 for zip and zips\n"
    "      --threads N       threads compressing each image (default: one per core)\n"
    "  -f, --force           replace existing files\n"
    CLI_LIMITS_USAGE;

/* Every output file: never the input (a numbered pattern names one per
 * probe), and rid of temporaries a killed export left. */
static int prepare_outputs(const char *in, const char *pattern, const pseq_probe_list_t *list)
{
    if (pseq_output_pattern_slots(pattern) != 1) {
        cli_remove_stale_temps(pattern);
        return CLI_OK;
    }
    for (size_t i = 0; i < list->count; i++) {
        char name[4096];
        if (pseq_output_name(pattern, list->items[i].header.frame, name, sizeof name) != PSEQ_OK)
            continue; /* the export reports it */
        if (cli_check_distinct(in, name) != CLI_OK)
            return CLI_USAGE;
        cli_remove_stale_temps(name);
    }
    return CLI_OK;
}

int cmd_export_exr(int argc, char **argv)
{
    const char *path = NULL;
    pseq_export_exr_options_t o = PSEQ_EXPORT_EXR_OPTIONS;
    pseq_probe_selection_t sel = PSEQ_PROBE_SELECTION_ALL;
    int64_t frame_sets[256][2];
    cli_limits_t limits = { 0 };
    enum {
        OPT_MULTIPART = CLI_OPT_COMMAND, OPT_FRAMES, OPT_Z, OPT_CAMERA, OPT_UNASSEMBLED, OPT_GROUND_TRUTH,
        OPT_VOLUME, OPT_MAPPING, OPT_SIZE, OPT_SAMPLE_BORDER, OPT_FLOAT, OPT_HALF, OPT_COMPRESSION, OPT_ZIP_LEVEL,
        OPT_THREADS
    };
    static const struct option options[] = {
        CLI_OPTION_HELP,
        { "output", required_argument, NULL, 'o' },
        { "force", no_argument, NULL, 'f' },
        { "multipart", no_argument, NULL, OPT_MULTIPART },
        { "frames", required_argument, NULL, OPT_FRAMES },
        { "z", required_argument, NULL, OPT_Z },
        { "camera", required_argument, NULL, OPT_CAMERA },
        { "unassembled", no_argument, NULL, OPT_UNASSEMBLED },
        { "ground-truth", no_argument, NULL, OPT_GROUND_TRUTH },
        { "volume", no_argument, NULL, OPT_VOLUME },
        { "mapping", required_argument, NULL, OPT_MAPPING },
        { "size", required_argument, NULL, OPT_SIZE },
        { "sample-border", no_argument, NULL, OPT_SAMPLE_BORDER },
        { "float", no_argument, NULL, OPT_FLOAT },
        { "half", no_argument, NULL, OPT_HALF },
        { "compression", required_argument, NULL, OPT_COMPRESSION },
        { "zip-level", required_argument, NULL, OPT_ZIP_LEVEL },
        { "threads", required_argument, NULL, OPT_THREADS },
        CLI_LIMITS_OPTIONS,
        CLI_OPTIONS_END
    };
    cli_options_t args = CLI_OPTIONS(argc, argv, options);
    int opt;
    while ((opt = cli_next_option(&args)) != -1) {
        const char *a = args.name, *v = args.value;
        long long n;
        int bad = 0;
        switch (opt) {
        case 'h':
            fputs(usage, stdout);
            return CLI_OK;
        case 'o': o.output = v; break;
        case OPT_MULTIPART: o.multipart = 1; break;
        case OPT_FRAMES:
            bad = range_parse_frame_set(v, a, frame_sets, sizeof frame_sets / sizeof frame_sets[0],
                                        &sel.frame_set_count);
            sel.frame_sets = (const int64_t(*)[2])frame_sets;
            break;
        case OPT_Z: bad = range_parse_metres(v, a, &sel.z_first_m, &sel.z_last_m); break;
        case OPT_CAMERA:
            if (strcmp(v, "rgb") == 0)
                sel.camera = PSEQ_NO_CAMERA;
            else if (!(bad = cli_parse_int(v, a, 0, UINT32_MAX - 2, &n)))
                sel.camera = (uint32_t)n;
            break;
        case OPT_UNASSEMBLED: sel.assembled = PSEQ_SELECT_UNASSEMBLED; break;
        case OPT_GROUND_TRUTH: sel.truth = PSEQ_SELECT_GROUND_TRUTH; break;
        case OPT_VOLUME: sel.from_volume = 1; break;
        case OPT_MAPPING:
            if (pseq_mapping_from_name(v, &o.mapping))
                return cli_usage_error("unknown mapping '%s' (latlong, angular, mirror-ball, octahedral)", v);
            break;
        case OPT_SIZE: bad = cli_parse_size(v, a, 1, 32768, &o.width, &o.height); break;
        case OPT_SAMPLE_BORDER: o.sample_border = 1; break;
        case OPT_FLOAT: o.exr.pixel_type = PSEQ_PIXEL_FLOAT; break;
        case OPT_HALF: o.exr.pixel_type = PSEQ_PIXEL_HALF; break;
        case OPT_COMPRESSION:
            if (pseq_exr_compression_from_name(v, &o.exr.compression))
                return cli_usage_error("unknown compression '%s' (none, rle, zips, zip, piz, pxr24, b44, b44a, "
                                       "dwaa, dwab)",
                                       v);
            break;
        case OPT_ZIP_LEVEL:
            if (!(bad = cli_parse_int(v, a, 1, 9, &n)))
                o.exr.zip_level = (int)n;
            break;
        case OPT_THREADS:
            if (!(bad = cli_parse_int(v, a, 1, 64, &n)))
                o.exr.threads = (uint32_t)n;
            break;
        case 'f': o.exr.flags |= PSEQ_EXR_OVERWRITE; break;
        case CLI_ARGUMENT:
            if (path)
                return cli_usage_error("one FILE only");
            path = v;
            break;
        default: /* --max-memory, --yes; or cli_next_option's usage error */
            bad = cli_limits_option(opt, v, &limits) != 1;
        }
        if (bad)
            return CLI_USAGE;
    }
    if (!path)
        return cli_usage_error("no FILE given");
    if (!o.output)
        return cli_usage_error("no output given (-o)");
    if ((o.width == 0) != (o.height == 0))
        return cli_usage_error("--size needs both width and height");
    /* A pattern's files are checked one by one as they are named. */
    if (cli_check_output(o.output, (o.exr.flags & PSEQ_EXR_OVERWRITE) || pseq_output_pattern_slots(o.output) == 1))
        return CLI_FAILED;

    int distinct = cli_check_distinct(path, o.output);
    if (distinct != CLI_OK)
        return distinct;
    pseq_reader_t *r = NULL;
    if (open_input(path, 0, &r) != CLI_OK)
        return CLI_FAILED;
    pseq_result_t rc;
    char message[512], comments[1024];
    pseq_probe_list_t list;
    int status = CLI_OK;
    if ((rc = pseq_probes_select(r, &sel, &list, message))) {
        cli_error("%s", message);
        status = CLI_FAILED;
    } else if ((status = prepare_outputs(path, o.output, &list)) != CLI_OK) {
        pseq_probe_list_free(&list);
    } else {
        snprintf(comments, sizeof comments, "%s: pseq export exr from %s", pseq_version_string(), path);
        o.exr.comments = comments;
        o.progress = cmd_export_progress;
        o.progress_user = "export exr";
        o.preflight = cli_preflight_check;
        o.preflight_user = &limits;
        if ((rc = pseq_export_exr(r, &list, &o, message))) {
            cli_progress_done();
            cli_error("%s", message);
            status = rc == PSEQ_ERR_INVALID_ARGUMENT ? CLI_USAGE : CLI_FAILED;
        } else if (list.superseded) {
            cli_progress_done();
            printf("wrote the assembled probe of %zu frame%s that also %s an imported or recorded probe; "
                   "--unassembled writes %s instead\n",
                   list.superseded, list.superseded == 1 ? "" : "s", list.superseded == 1 ? "has" : "have",
                   list.superseded == 1 ? "that" : "those");
        }
        pseq_probe_list_free(&list);
    }
    pseq_reader_close(&r);
    return status;
}
