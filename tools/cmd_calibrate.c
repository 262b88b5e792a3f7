/* cmd_calibrate.c — `pseq calibrate sphere|rotation|dark-flat`: calibration
 * estimated from a rig's own captures (capture/calibrate.h). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "capture/calibrate.h"
#include "cli.h"
#include "libformat/util/vecmath.h"

static const char usage[] =
    "usage: pseq calibrate sphere    [OPTIONS] IN [OUT]\n"
    "       pseq calibrate rotation  [OPTIONS] IN [OUT]\n"
    "       pseq calibrate dark-flat [OPTIONS] --dark DARK.pseq --flat FLAT.pseq IN [OUT]\n"
    "\n"
    "Estimate calibration from the captures themselves and write it into OUT (every\n"
    "record of IN, the calibration records updated), or into IN when OUT is left out\n"
    "(replaced only once complete). The calibration records already in IN give the\n"
    "exposure tables and the starting guesses.\n"
    "\n"
    "  sphere     the mirror sphere's centre and radius in each camera's image, from\n"
    "             where the reflection's texture ends at its outline (frames with\n"
    "             structure behind the sphere, such as a calibration target)\n"
    "  rotation   each camera's rotation onto the reference camera, by maximising the\n"
    "             agreement of its radiance with the reference's over the sphere\n"
    "  dark-flat  dark offsets per pixel and exposure from DARK (no light, with\n"
    "             exposure stacks), and the flat field from FLAT (a uniform field)\n"
    "\n"
    "  --frames A:B     frames to use (default all)\n"
    "  --max-frames N   at most N of them, evenly spread (default 8)\n"
    "  --camera ID      sphere: only this camera\n"
    "  --search         sphere: ignore the centre and radius in the calibration and\n"
    "                   scan the images for the outline (also done when the guess\n"
    "                   lies at the image's edge, as an import's inscribed default)\n"
    "  --threads N      threads (default: every core)\n"
    "  --dry-run        print the estimates, write nothing\n"
    "  --force          replace OUT if it exists, and remove a stale OUT.partial\n"
    "                   (one no running process holds: left by a killed run)\n"
    "  --no-sync        skip the fsync before the final rename\n";

static int parse_range(const char *text, pseq_calibrate_options_t *o)
{
    char *end;
    long long a = strtoll(text, &end, 10);
    if (*end != ':')
        return -1;
    long long b = strtoll(end + 1, &end, 10);
    if (*end || b < a)
        return -1;
    o->first_frame = a;
    o->last_frame = b;
    return 0;
}

static double angle_deg(const double a[4], const double b[4])
{
    double d = fabs(a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]);
    return 2 * acos(d > 1 ? 1 : d) * 180 / PSEQ_PI;
}

int cmd_calibrate(int argc, char **argv)
{
    if (argc < 2 || cli_is_help(argv[1])) {
        fputs(usage, argc < 2 ? stderr : stdout);
        return argc < 2 ? CLI_USAGE : CLI_OK;
    }
    const char *what = argv[1];
    pseq_result_t (*run)(const char *, const char *, const pseq_calibrate_options_t *, pseq_calibrate_report_t *,
                         char *) = NULL;
    if (strcmp(what, "sphere") == 0)
        run = pseq_calibrate_sphere;
    else if (strcmp(what, "rotation") == 0)
        run = pseq_calibrate_rotation;
    else if (strcmp(what, "dark-flat") == 0)
        run = pseq_calibrate_darkflat;
    else
        return cli_usage_error("'%s' is not sphere, rotation or dark-flat", what);
    static char name[64];
    snprintf(name, sizeof name, "calibrate %s", what);
    cli_command = name;
    pseq_calibrate_options_t o;
    pseq_calibrate_options_default(&o);
    const char *paths[2] = { NULL, NULL };
    int npaths = 0;
    enum {
        OPT_FRAMES = CLI_OPT_COMMAND, OPT_MAX_FRAMES, OPT_CAMERA, OPT_THREADS, OPT_DARK, OPT_FLAT, OPT_DRY_RUN,
        OPT_SEARCH, OPT_FORCE, OPT_NO_SYNC
    };
    static const struct option options[] = {
        CLI_OPTION_HELP,
        { "frames", required_argument, NULL, OPT_FRAMES },
        { "max-frames", required_argument, NULL, OPT_MAX_FRAMES },
        { "camera", required_argument, NULL, OPT_CAMERA },
        { "threads", required_argument, NULL, OPT_THREADS },
        { "dark", required_argument, NULL, OPT_DARK },
        { "flat", required_argument, NULL, OPT_FLAT },
        { "dry-run", no_argument, NULL, OPT_DRY_RUN },
        { "search", no_argument, NULL, OPT_SEARCH },
        { "force", no_argument, NULL, OPT_FORCE },
        { "no-sync", no_argument, NULL, OPT_NO_SYNC },
        CLI_OPTIONS_END
    };
    /* argv[1] is the calibration, the options follow it */
    cli_options_t args = CLI_OPTIONS(argc - 1, argv + 1, options);
    int opt;
    while ((opt = cli_next_option(&args)) != -1) {
        const char *val = args.value;
        long long n;
        int bad = 0;
        switch (opt) {
        case 'h':
            fputs(usage, stdout);
            return CLI_OK;
        case OPT_FRAMES:
            if (parse_range(val, &o))
                return cli_usage_error("--frames: '%s' is not A:B", val);
            break;
        case OPT_MAX_FRAMES:
            if (!(bad = cli_parse_int(val, "--max-frames", 1, 100000, &n)))
                o.max_frames = (uint32_t)n;
            break;
        case OPT_CAMERA:
            if (!(bad = cli_parse_int(val, "--camera", 0, UINT32_MAX - 2, &n)))
                o.camera = (uint32_t)n;
            break;
        case OPT_THREADS:
            if (!(bad = cli_parse_int(val, "--threads", 1, 64, &n)))
                o.threads = (int)n;
            break;
        case OPT_DARK: o.dark_path = val; break;
        case OPT_FLAT: o.flat_path = val; break;
        case OPT_DRY_RUN: o.dry_run = 1; break;
        case OPT_SEARCH: o.search = 1; break;
        case OPT_FORCE: o.overwrite = 1; break;
        case OPT_NO_SYNC: o.sync_never = 1; break;
        case CLI_ARGUMENT:
            if (npaths == 2)
                return cli_usage_error("at most IN and OUT");
            paths[npaths++] = val;
            break;
        default: /* cli_next_option's usage error */
            bad = 1;
        }
        if (bad)
            return CLI_USAGE;
    }
    if (npaths == 0)
        return cli_usage_error("no IN given");
    if (run == pseq_calibrate_darkflat && !o.dark_path && !o.flat_path)
        return cli_usage_error("dark-flat needs --dark, --flat or both");
    const char *out = paths[1] ? paths[1] : paths[0];
    int distinct = paths[1] ? cli_check_distinct(paths[0], out) : CLI_OK;
    if (distinct == CLI_OK)
        distinct = cli_check_distinct(o.dark_path, out);
    if (distinct == CLI_OK)
        distinct = cli_check_distinct(o.flat_path, out);
    if (distinct != CLI_OK)
        return distinct;
    /* Without OUT, IN is replaced once the new file is complete. */
    if (!o.dry_run && (cli_check_partial(out, o.overwrite, CLI_STALE_DERIVED) != CLI_OK ||
                       cli_check_output(out, !paths[1] || o.overwrite)))
        return CLI_FAILED;
    pseq_calibrate_report_t rep;
    char message[PSEQ_MESSAGE_SIZE];
    o.command = "pseq calibrate";
    pseq_result_t rc = run(paths[0], paths[1], &o, &rep, message);
    if (rc) {
        cli_error("%s", message);
        return CLI_FAILED;
    }
    for (uint32_t k = 0; k < rep.cameras; k++) {
        const pseq_calibrate_camera_t *c = &rep.camera[k];
        if (run == pseq_calibrate_sphere)
            printf("camera %u: centre (%.3f, %.3f) radius %.3f px (was (%.3f, %.3f) %.3f), from %u frames; "
                   "unexplained %.4g (was %.4g)\n",
                   c->camera, c->after.center_px[0], c->after.center_px[1], c->after.radius_px,
                   c->before.center_px[0], c->before.center_px[1], c->before.radius_px, c->frames_used,
                   c->score_after, c->score_before);
        else if (run == pseq_calibrate_rotation)
            printf("camera %u: rotation onto camera %u (w,x,y,z) = (%.6f, %.6f, %.6f, %.6f), %.3f° (was %.3f°, "
                   "changed by %.3f°); correlation %.5f (was %.5f)\n",
                   c->camera, rep.reference_camera, c->alignment_after[0], c->alignment_after[1],
                   c->alignment_after[2], c->alignment_after[3],
                   angle_deg(c->alignment_after, (double[4]){ 1, 0, 0, 0 }),
                   angle_deg(c->alignment_before, (double[4]){ 1, 0, 0, 0 }),
                   angle_deg(c->alignment_after, c->alignment_before), -c->score_after, -c->score_before);
        else
            printf("camera %u: dark offsets changed by %.4f DN RMS, flat field by %.5f RMS, from %u frames\n",
                   c->camera, c->dark_rms_change_dn, c->flat_rms_change, c->frames_used);
    }
    if (!o.dry_run)
        printf("%s: calibration updated\n", out);
    return CLI_OK;
}
