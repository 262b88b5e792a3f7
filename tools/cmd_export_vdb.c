/* cmd_export_vdb.c — `pseq export vdb FILE -o OUTPUT`: the probe volume, or
 * a world lighting volume around the path, as OpenVDB (libformat/export's
 * pseq_export.h writes it; the renderer bakes the lighting volume with its
 * reprojected lookup, render/env_radiance.h). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli.h"
#include "cmd_export.h"
#include "render/env_radiance.h"
#include "libformat/export/pseq_export.h"
#include "range.h"

static const char usage[] =
    "usage: pseq export vdb FILE -o OUTPUT.vdb [options]\n"
    "\n"
    "Write the probe volume of FILE as OpenVDB. By default one Vec3f grid\n"
    "'radiance' over (u, v, z) index space: x the pixel column, y the row from the\n"
    "bottom, z the slice; the transform maps x, y to u, v in [0, 1] and z to metres\n"
    "along the capture axis (uniform slices; others are resampled). With\n"
    "--lighting, a world-space lighting volume around the capture path instead,\n"
    "for Houdini and Blender: 'color' (irradiance) and 'sh_0'..'sh_8' (order-2\n"
    "spherical-harmonic coefficients), computed with the reprojected\n"
    "environment1D lookup. The file appears only when complete.\n"
    "\n"
    "  -o, --output PATH     the .vdb file\n"
    "      --lighting        the world lighting volume instead of the probe volume; prints\n"
    "                        the estimated quadrature error of each voxel's 'color'\n"
    "      --spacing M       probe volume: slice spacing of the grid in metres\n"
    "      --frames A:B      probe volume: slices of frames A to B\n"
    "      --z A:B           probe volume: slices whose axis position (metres) is in [A, B]\n"
    "      --voxel M         lighting: voxel edge in metres (default: a 32nd of the path)\n"
    "      --radius M        lighting: how far around the path (default: 8 voxels)\n"
    "      --directions WxH  lighting: coarse directions per voxel, blocks of the volume's\n"
    "                        texels (default 64x32); blocks that may hold much light, and\n"
    "                        more where a voxel's error estimate asks, are integrated\n"
    "                        texel by texel\n"
    "      --tolerance E     lighting: refine each voxel until its estimated error of\n"
    "                        'color' is at most E (relative; default 0.005)\n"
    "      --threads N       lighting: threads (default: one per core)\n"
    "      --density D       lighting: also a float grid 'density' of D (per metre) in\n"
    "                        every active voxel, so that default volume materials\n"
    "                        (Blender's Principled Volume, Houdini's) render it\n"
    "      --half            store values as half floats\n"
    "  -f, --force           replace OUTPUT if it exists\n"
    CLI_LIMITS_USAGE;

int cmd_export_vdb(int argc, char **argv)
{
    const char *path = NULL;
    pseq_export_vdb_options_t o = PSEQ_EXPORT_VDB_OPTIONS;
    pseq_lighting_options_t lighting = PSEQ_LIGHTING_OPTIONS;
    int cropped = 0;
    cli_limits_t limits = { 0 };
    enum {
        OPT_LIGHTING = CLI_OPT_COMMAND, OPT_SPACING, OPT_FRAMES, OPT_Z, OPT_VOXEL, OPT_RADIUS, OPT_DIRECTIONS,
        OPT_TOLERANCE, OPT_THREADS, OPT_HALF, OPT_DENSITY
    };
    static const struct option options[] = {
        CLI_OPTION_HELP,
        { "output", required_argument, NULL, 'o' },
        { "force", no_argument, NULL, 'f' },
        { "lighting", no_argument, NULL, OPT_LIGHTING },
        { "spacing", required_argument, NULL, OPT_SPACING },
        { "frames", required_argument, NULL, OPT_FRAMES },
        { "z", required_argument, NULL, OPT_Z },
        { "voxel", required_argument, NULL, OPT_VOXEL },
        { "radius", required_argument, NULL, OPT_RADIUS },
        { "directions", required_argument, NULL, OPT_DIRECTIONS },
        { "tolerance", required_argument, NULL, OPT_TOLERANCE },
        { "threads", required_argument, NULL, OPT_THREADS },
        { "half", no_argument, NULL, OPT_HALF },
        { "density", required_argument, NULL, OPT_DENSITY },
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
        case OPT_LIGHTING: o.lighting = 1; break;
        case OPT_SPACING: bad = cli_parse_double(v, a, 1e-9, 1e6, &o.spacing_m); break;
        case OPT_FRAMES:
            bad = range_parse_frames(v, a, &o.frame_first, &o.frame_last);
            cropped = 1;
            break;
        case OPT_Z:
            bad = range_parse_metres(v, a, &o.z_first_m, &o.z_last_m);
            cropped = 1;
            break;
        case OPT_VOXEL: bad = cli_parse_double(v, a, 1e-6, 1e6, &lighting.voxel_m); break;
        case OPT_RADIUS: bad = cli_parse_double(v, a, 1e-6, 1e6, &lighting.radius_m); break;
        case OPT_DIRECTIONS:
            bad = cli_parse_size(v, a, 1, 32768, &lighting.directions_w, &lighting.directions_h);
            break;
        case OPT_TOLERANCE: bad = cli_parse_double(v, a, 1e-6, 1, &lighting.tolerance); break;
        case OPT_THREADS:
            if (!(bad = cli_parse_int(v, a, 1, 64, &n)))
                lighting.threads = (uint32_t)n;
            break;
        case OPT_HALF: o.flags |= PSEQ_VDB_HALF; break;
        case OPT_DENSITY: bad = cli_parse_double(v, a, 1e-9, 1e6, &o.density); break;
        case 'f': o.flags |= PSEQ_VDB_OVERWRITE; break;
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
    if (!o.lighting && (lighting.tolerance > 0 || lighting.directions_w))
        return cli_usage_error("--directions and --tolerance are for --lighting");
    if (!o.lighting && o.density > 0)
        return cli_usage_error("--density is for --lighting");
    if (o.lighting && (cropped || o.spacing_m > 0))
        return cli_usage_error("--frames, --z and --spacing are for the probe volume, not --lighting");
    if (cli_check_output(o.output, (o.flags & PSEQ_VDB_OVERWRITE) != 0))
        return CLI_FAILED;

    int distinct = cli_check_distinct(path, o.output);
    if (distinct != CLI_OK)
        return distinct;
    cli_remove_stale_temps(o.output);
    pseq_reader_t *r = NULL;
    if (open_input(path, 0, &r) != CLI_OK)
        return CLI_FAILED;
    pseq_result_t rc;
    char message[512];
    o.source = path;
    o.preflight = cli_preflight_check;
    o.preflight_user = &limits;
    o.progress = cmd_export_progress;
    o.progress_user = o.lighting ? "lighting volume" : "probe volume";
    pseq_lighting_t grid = { 0 };
    rc = PSEQ_OK;
    if (o.lighting) {
        /* The renderer bakes the grid (environment1D over the sphere); export writes it. */
        lighting.preflight = o.preflight;
        lighting.preflight_user = o.preflight_user;
        lighting.progress = o.progress;
        lighting.progress_user = o.progress_user;
        rc = pseq_lighting_bake(r, &lighting, &grid, message);
        o.lighting_grid = &grid;
    }
    pseq_export_vdb_report_t rep;
    if (!rc)
        rc = pseq_export_vdb(r, &o, &rep, message);
    pseq_lighting_free(&grid);
    pseq_reader_close(&r);
    if (rc) {
        cli_progress_done();
        cli_error("%s", message);
        return CLI_FAILED;
    }
    if (o.lighting && rep.error_estimated) {
        cli_progress_done();
        printf("%s: %llu voxels; estimated quadrature error of color %.2f%% at most, %.3f%% on average "
               "(tolerance %.2f%%",
               o.output, (unsigned long long)rep.active_voxels, 100 * rep.error_max, 100 * rep.error_mean,
               100 * rep.tolerance);
        if (rep.above_tolerance)
            printf("; %llu voxels above it with every block refined", (unsigned long long)rep.above_tolerance);
        printf(")\n");
    }
    return CLI_OK;
}
