/* cmd_track.c — `pseq track`: each frame's pose from the probe images
 * themselves (capture/track.h, spec/tracking.md). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "capture/track.h"
#include "cli.h"
#include "libformat/util/vecmath.h"

static const char usage[] =
    "usage: pseq track [OPTIONS] (--start X,Y,Z --end X,Y,Z | --length M) IN OUT\n"
    "\n"
    "Estimate every frame's pose from the probe images themselves and write OUT:\n"
    "every record of IN with its tracking replaced by the estimate (tracking records)\n"
    "and each sample's uncertainty (tracking-uncertainty records). Lamps and bright\n"
    "lights seen in the reference camera's image of the sphere are the landmarks;\n"
    "their directions give the orientation and their parallax across frames the\n"
    "position, by bundle adjustment (Ceres Solver). IN's own tracking, if any, is\n"
    "not read. spec/tracking.md has the method.\n"
    "\n"
    "Scale and place in the world (one of):\n"
    "  --start X,Y,Z    the first frame's sphere centre, world metres\n"
    "  --end X,Y,Z      and the last frame's: with --start, fixes the scale and\n"
    "                   the path's direction (two known points; close together, as\n"
    "                   a serpentine's ends, they fix it poorly: --length then)\n"
    "  --length M       the path's length in metres (scale only; the world is then\n"
    "                   the first frame's rig frame, at --start or the origin)\n"
    "  --sphere-scale   also print the scale the mirror's own parallax (the sphere's\n"
    "                   known radius) gives, and its σ: a check of the above, not a\n"
    "                   scale of its own (spec/tracking.md §5.1)\n"
    "  --sphere-radius-mm R  the sphere's radius, if not the calibration's\n"
    "Assumptions:\n"
    "  --up X,Y,Z       world up; the first frame's rig +y is taken as level (0,1,0)\n"
    "  --travel X,Y,Z   first guess of the direction of travel, rig frame (0,0,1)\n"
    "  --smooth M       motion prior: σ of the change of velocity per frame, metres\n"
    "                   (0.01; 0 for none)\n"
    "  --turn DEG       σ of the turn between frames (2; 0 for none)\n"
    "  --along-axis DEG the rig travels along its --travel axis, within DEG (a prior;\n"
    "                   off by default): needed where fewer than two lamps in the\n"
    "                   room are seen at once, as in the paper's Fig. 9 scene\n"
    "  --rolling        take each sighting at the time its row was exposed (the rolling\n"
    "                   shutter) rather than at its frame's time\n"
    "Detection:\n"
    "  --threshold K    a landmark is brighter than K × the image's median (30)\n"
    "  --max-extent DEG larger bright regions are not landmarks (12)\n"
    "  --gate DEG       largest move of a landmark between frames (4)\n"
    "Output:\n"
    "  --threads N      threads of the solver (1)\n"
    "  --force          replace OUT if it exists, and remove a stale OUT.partial\n"
    "  --no-sync        skip the fsync before the final rename\n"
    "  -q, --quiet      no summary\n";

static int parse_vec(const char *text, const char *what, double v[3])
{
    char extra;
    if (sscanf(text, "%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &extra) != 3 || !isfinite(v[0]) || !isfinite(v[1]) ||
        !isfinite(v[2])) {
        cli_usage_error("%s: '%s' is not X,Y,Z", what, text);
        return 1;
    }
    return 0;
}

int cmd_track(int argc, char **argv)
{
    pseq_track_options_t o;
    pseq_track_options_default(&o);
    const char *paths[2] = { NULL, NULL };
    int npaths = 0, quiet = 0;
    enum {
        OPT_START = CLI_OPT_COMMAND, OPT_END, OPT_LENGTH, OPT_UP, OPT_TRAVEL, OPT_SMOOTH, OPT_TURN, OPT_ALONG, OPT_THRESHOLD,
        OPT_MAX_EXTENT, OPT_GATE, OPT_ROLLING, OPT_THREADS, OPT_FORCE, OPT_NO_SYNC, OPT_SPHERE_SCALE, OPT_SPHERE_RADIUS
    };
    static const struct option options[] = {
        CLI_OPTION_HELP,
        { "start", required_argument, NULL, OPT_START },
        { "end", required_argument, NULL, OPT_END },
        { "length", required_argument, NULL, OPT_LENGTH },
        { "sphere-scale", no_argument, NULL, OPT_SPHERE_SCALE },
        { "sphere-radius-mm", required_argument, NULL, OPT_SPHERE_RADIUS },
        { "up", required_argument, NULL, OPT_UP },
        { "travel", required_argument, NULL, OPT_TRAVEL },
        { "smooth", required_argument, NULL, OPT_SMOOTH },
        { "turn", required_argument, NULL, OPT_TURN },
        { "along-axis", required_argument, NULL, OPT_ALONG },
        { "threshold", required_argument, NULL, OPT_THRESHOLD },
        { "max-extent", required_argument, NULL, OPT_MAX_EXTENT },
        { "gate", required_argument, NULL, OPT_GATE },
        { "rolling", no_argument, NULL, OPT_ROLLING },
        { "threads", required_argument, NULL, OPT_THREADS },
        { "force", no_argument, NULL, OPT_FORCE },
        { "no-sync", no_argument, NULL, OPT_NO_SYNC },
        { "quiet", no_argument, NULL, 'q' },
        CLI_OPTIONS_END
    };
    cli_options_t args = CLI_OPTIONS(argc, argv, options);
    int opt;
    while ((opt = cli_next_option(&args)) != -1) {
        const char *v = args.value, *a = args.name;
        long long n;
        int bad = 0;
        switch (opt) {
        case 'h':
            fputs(usage, stdout);
            return CLI_OK;
        case 'q': quiet = 1; break;
        case OPT_START: bad = parse_vec(v, a, o.start), o.have_start = 1; break;
        case OPT_END: bad = parse_vec(v, a, o.end), o.have_end = 1; break;
        case OPT_LENGTH: bad = cli_parse_double(v, a, 1e-6, 1e6, &o.length_m); break;
        case OPT_SPHERE_SCALE: o.sphere_scale = 1; break;
        case OPT_SPHERE_RADIUS: bad = cli_parse_double(v, a, 0.1, 1e4, &o.sphere_radius_mm); break;
        case OPT_UP: bad = parse_vec(v, a, o.up); break;
        case OPT_TRAVEL: bad = parse_vec(v, a, o.travel_rig); break;
        case OPT_SMOOTH: bad = cli_parse_double(v, a, 0, 10, &o.smooth_m); break;
        case OPT_TURN: bad = cli_parse_double(v, a, 0, 180, &o.turn_deg); break;
        case OPT_ALONG: bad = cli_parse_double(v, a, 0, 90, &o.along_axis_deg); break;
        case OPT_THRESHOLD: bad = cli_parse_double(v, a, 1, 1e9, &o.detect.threshold); break;
        case OPT_MAX_EXTENT: bad = cli_parse_double(v, a, 0.01, 90, &o.detect.max_extent_deg); break;
        case OPT_GATE: bad = cli_parse_double(v, a, 0.01, 90, &o.associate.gate_deg); break;
        case OPT_THREADS:
            if (!(bad = cli_parse_int(v, a, 1, 64, &n)))
                o.threads = (int)n;
            break;
        case OPT_ROLLING: o.rolling = 1; break;
        case OPT_FORCE: o.overwrite = 1; break;
        case OPT_NO_SYNC: o.sync_never = 1; break;
        case CLI_ARGUMENT:
            if (npaths == 2)
                return cli_usage_error("at most IN and OUT");
            paths[npaths++] = v;
            break;
        default:
            bad = 1;
        }
        if (bad)
            return CLI_USAGE;
    }
    if (npaths < 2)
        return cli_usage_error("IN and OUT are needed");
    if (o.have_start != o.have_end && !(o.have_start && o.length_m > 0))
        return cli_usage_error("--start and --end go together (or --start with --length)");
    if (!(o.have_start && o.have_end) && !(o.length_m > 0))
        return cli_usage_error("the scale is unknown: give --start and --end, or --length (the sphere's radius "
                               "does not fix it: spec/tracking.md §5.1)");
    if (o.sphere_radius_mm > 0 && !o.sphere_scale)
        return cli_usage_error("--sphere-radius-mm goes with --sphere-scale");
    if (o.have_start && o.have_end && o.length_m > 0)
        return cli_usage_error("--length or --start/--end, not both");
    if (cli_check_distinct(paths[0], paths[1]) != CLI_OK)
        return CLI_FAILED;
    if (cli_check_partial(paths[1], o.overwrite, CLI_STALE_DERIVED) != CLI_OK ||
        cli_check_output(paths[1], o.overwrite))
        return CLI_FAILED;
    char *command = cli_command_line(argc, argv);
    o.command = command;
    pseq_track_report_t rep;
    char message[PSEQ_MESSAGE_SIZE];
    pseq_result_t rc = pseq_track_session(paths[0], paths[1], &o, &rep, message);
    free(command);
    if (rc) {
        cli_error("%s", message);
        return CLI_FAILED;
    }
    if (rep.near_landmarks == 0)
        cli_warn("%s: no landmark at a finite distance: the positions rest on the motion prior alone "
                 "(see their uncertainty)", paths[0]);
    /* §5: two known points fix the path's heading through their chord; an
     * error where the ends are placed turns the whole path by about
     * error/chord (a serpentine's ends lie side by side). */
    double chord = o.have_start && o.have_end ? pseq_length3((double[3]){ o.end[0] - o.start[0], o.end[1] - o.start[1],
                                                                         o.end[2] - o.start[2] })
                                              : 0;
    if (chord > 0 && rep.path_m > 5 * chord)
        cli_warn("%s: the known points are %.3g m apart on a %.3g m path: its heading rests on their chord, and an "
                 "error at its ends turns all of it (see the orientations' uncertainty); --length, or points "
                 "farther apart, anchor it better (spec/tracking.md §5)",
                 paths[0], chord, rep.path_m);
    char turns[96] = "";
    if (rep.turns)
        snprintf(turns, sizeof turns, ", %zu turn%s bridged", rep.turns, rep.turns == 1 ? "" : "s");
    if (rep.jumps)
        snprintf(turns + strlen(turns), sizeof turns - strlen(turns), ", %zu jump%s bridged", rep.jumps,
                 rep.jumps == 1 ? "" : "s");
    if (!quiet)
        printf("%s: %zu frames tracked from %zu landmarks (%zu near, %zu sightings, %zu dropped as outliers%s); "
               "residual %.4f° RMS; uncertainty per frame (median) %.3f mm, %.4f°%s\n",
               paths[1], rep.frames, rep.landmarks, rep.near_landmarks, rep.sightings, rep.outliers,
               turns, rep.rms_deg,
               rep.median_sigma_mm, rep.median_sigma_deg, rep.covariance_ok ? "" : " (covariance unavailable)");
    if (o.sphere_scale && !quiet) {
        /* §5.1: the scale the mirror's parallax gives, against the one used. */
        double sd = rep.sphere_unit_sigma_m;
        printf("%s: sphere check: the mirror's parallax fits %.4g m per %s (given %.4g), its information alone "
               "±%.3g m (%.0f %%)\n", paths[1], rep.sphere_unit_m, o.length_m > 0 ? "path length" : "chord",
               rep.scale_m, sd, 100 * sd / rep.scale_m);
    }
    return CLI_OK;
}
