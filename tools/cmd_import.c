/* cmd_import.c — `pseq import OUT PATTERN --mapping M`: existing HDR probe
 * images (any format OpenImageIO reads) with a tracking CSV into a
 * container. The work is capture/importer.c; this parses options, reads the
 * tracking, writes session and provenance, and finishes the file only when
 * every image went in. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "capture/importer.h"
#include "metadata.h"
#include "pseq.h"
#include "pseq_mapping.h"
#include "pseq_pixel.h"
#include "pseq_records.h"
#include "capture/tracking_csv.h"
#include "libformat/util/utc_time.h"

static const char usage[] =
    "usage: pseq import OUT PATTERN --mapping latlong|angular|mirror-ball [OPTIONS]\n"
    "\n"
    "Store existing HDR light probe images (EXR, Radiance .hdr, TIFF, ... anything\n"
    "OpenImageIO reads) as probe records of a new container OUT, each with the rig's\n"
    "pose at its time. PATTERN is one file, a printf pattern (probe_%04d.exr: frame\n"
    "numbers from the first that exists up to the first missing one) or a glob\n"
    "('shots/*.hdr', sorted by name). Latlong images follow OpenEXR's envmap\n"
    "orientation, angular maps Debevec's light probe gallery. Mirror balls are stored\n"
    "as they are, never resampled, as sphere-view probes of camera 0 whose\n"
    "calibration holds the view and so says how the pixels map (`pseq calibrate\n"
    "sphere` finds the ball's centre and radius there when they are not known).\n"
    "OUT appears only if every image was imported.\n"
    "\n"
    "  --tracking CSV        rig poses (frame,time,x,y,z,qw,qx,qy,qz), interpolated at each\n"
    "                        image's time (linear position, SLERP orientation); without it\n"
    "                        every probe is at the origin, unrotated\n"
    "  --allow-gaps          accept tracking gaps (images inside one are still refused)\n"
    "  --fps F               image rate (default 25): frame f is at START + (f - f0)/F\n"
    "  --start-time S        time of the first image on the tracking clock, seconds\n"
    "                        (default: the first tracking sample's time, else 0)\n"
    "  --first N             first frame number (printf: where to start; glob: numbering)\n"
    "  --pixel half|float    probe pixel type (default half)\n"
    "mirror balls:\n"
    "  --view orthographic|perspective   viewing model (default orthographic)\n"
    "  --distance M          perspective: camera centre to sphere centre, metres\n"
    "  --sphere-radius M     the sphere's physical radius, metres (default 0.05)\n"
    "  --center X,Y          sphere centre in the image, pixels (default: the image centre)\n"
    "  --radius R            sphere outline radius, pixels (default: inscribed)\n"
    "  --rim-exclude F       fraction of the radius near the rim not to use (default 0)\n"
    "other:\n"
    "  --session KEY=VALUE   session metadata (repeatable)\n"
    "  --force               replace OUT if it exists, and remove a stale OUT.partial\n"
    "                        (one no running process holds: left by a killed run)\n";

struct import_cli {
    const char *out, *pattern, *tracking_path;
    uint32_t mapping, pixel_type;
    int have_mapping, allow_gaps, force, have_start, have_center;
    double fps, start_s;
    long long first;
    pseq_sphere_view_t view;
    metadata_session_t session;
};

static int parse_pair(const char *v, const char *what, double *a, double *b)
{
    char *end;
    *a = strtod(v, &end);
    if (end == v || *end != ',')
        return cli_usage_error("%s: '%s' is not X,Y", what, v);
    const char *second = end + 1;
    *b = strtod(second, &end);
    if (end == second || *end || !isfinite(*a) || !isfinite(*b))
        return cli_usage_error("%s: '%s' is not X,Y", what, v);
    return CLI_OK;
}

enum {
    OPT_MAPPING = CLI_OPT_COMMAND, OPT_TRACKING, OPT_FPS, OPT_START_TIME, OPT_FIRST, OPT_PIXEL, OPT_VIEW,
    OPT_DISTANCE, OPT_SPHERE_RADIUS, OPT_CENTER, OPT_RADIUS, OPT_RIM_EXCLUDE, OPT_SESSION, OPT_ALLOW_GAPS, OPT_FORCE
};

static const struct option options[] = {
    CLI_OPTION_HELP,
    { "mapping", required_argument, NULL, OPT_MAPPING },
    { "tracking", required_argument, NULL, OPT_TRACKING },
    { "fps", required_argument, NULL, OPT_FPS },
    { "start-time", required_argument, NULL, OPT_START_TIME },
    { "first", required_argument, NULL, OPT_FIRST },
    { "pixel", required_argument, NULL, OPT_PIXEL },
    { "view", required_argument, NULL, OPT_VIEW },
    { "distance", required_argument, NULL, OPT_DISTANCE },
    { "sphere-radius", required_argument, NULL, OPT_SPHERE_RADIUS },
    { "center", required_argument, NULL, OPT_CENTER },
    { "radius", required_argument, NULL, OPT_RADIUS },
    { "rim-exclude", required_argument, NULL, OPT_RIM_EXCLUDE },
    { "session", required_argument, NULL, OPT_SESSION },
    { "allow-gaps", no_argument, NULL, OPT_ALLOW_GAPS },
    { "force", no_argument, NULL, OPT_FORCE },
    CLI_OPTIONS_END
};

static int parse_args(struct import_cli *c, int argc, char **argv)
{
    cli_options_t args = CLI_OPTIONS(argc, argv, options);
    int opt;
    while ((opt = cli_next_option(&args)) != -1) {
        const char *v = args.value;
        int bad = 0;
        switch (opt) {
        case 'h':
            fputs(usage, stdout);
            return -1;
        case OPT_MAPPING:
            if (pseq_mapping_from_name(v, &c->mapping) != PSEQ_OK || c->mapping == PSEQ_MAP_OCTAHEDRAL)
                return cli_usage_error("--mapping: '%s' is not latlong, angular or mirror-ball", v);
            c->have_mapping = 1;
            break;
        case OPT_TRACKING: c->tracking_path = v; break;
        case OPT_FPS: bad = cli_parse_double(v, "--fps", 1e-6, 1e6, &c->fps); break;
        case OPT_START_TIME:
            bad = cli_parse_double(v, "--start-time", -1e9, 1e9, &c->start_s);
            c->have_start = 1;
            break;
        case OPT_FIRST: bad = cli_parse_int(v, "--first", 0, INT32_MAX, &c->first); break;
        case OPT_PIXEL:
            if (pseq_pixel_type_from_name(v, &c->pixel_type) != PSEQ_OK ||
                (c->pixel_type != PSEQ_PIXEL_HALF && c->pixel_type != PSEQ_PIXEL_FLOAT))
                return cli_usage_error("--pixel: '%s' is not half or float", v);
            break;
        case OPT_VIEW:
            if (strcmp(v, "orthographic") == 0)
                c->view.viewing = PSEQ_VIEW_ORTHOGRAPHIC;
            else if (strcmp(v, "perspective") == 0)
                c->view.viewing = PSEQ_VIEW_PERSPECTIVE;
            else
                return cli_usage_error("--view: '%s' is not orthographic or perspective", v);
            break;
        case OPT_DISTANCE: bad = cli_parse_double(v, "--distance", 1e-6, 1e6, &c->view.distance_m); break;
        case OPT_SPHERE_RADIUS: bad = cli_parse_double(v, "--sphere-radius", 1e-6, 1e3, &c->view.radius_m); break;
        case OPT_CENTER:
            if (parse_pair(v, "--center", &c->view.center_px[0], &c->view.center_px[1]))
                return CLI_USAGE;
            c->have_center = 1;
            break;
        case OPT_RADIUS: bad = cli_parse_double(v, "--radius", 2, 1e6, &c->view.radius_px); break;
        case OPT_RIM_EXCLUDE: bad = cli_parse_double(v, "--rim-exclude", 0, 0.5, &c->view.rim_exclude); break;
        case OPT_SESSION: bad = metadata_session_arg(&c->session, v) != 0; break;
        case OPT_ALLOW_GAPS: c->allow_gaps = 1; break;
        case OPT_FORCE: c->force = 1; break;
        case CLI_ARGUMENT:
            if (c->out && c->pattern)
                return cli_usage_error("unexpected argument '%s'", v);
            *(c->out ? &c->pattern : &c->out) = v;
            break;
        default: /* cli_next_option's usage error */
            bad = 1;
        }
        if (bad)
            return CLI_USAGE;
    }
    if (!c->out || !c->pattern)
        return cli_usage_error("OUT and PATTERN are needed");
    if (!c->have_mapping)
        return cli_usage_error("--mapping is needed (latlong, angular or mirror-ball)");
    if (c->have_center && c->view.radius_px == 0)
        return cli_usage_error("--center needs --radius");
    if (c->view.viewing == PSEQ_VIEW_PERSPECTIVE && !(c->view.distance_m > c->view.radius_m))
        return cli_usage_error("--view perspective needs --distance, larger than the sphere's radius (%g m)",
                               c->view.radius_m);
    return CLI_OK;
}

static pseq_result_t write_metadata(pseq_writer_t *w, const struct import_cli *c, const pseq_image_sequence_t *seq,
                                    int argc, char **argv)
{
    char date[32], inputs[2048];
    pseq_utc_now(date);
    const pseq_kv_t defaults[] = { { "date", date }, { "software", pseq_version_string() }, { "rig", "imported probes" } };
    pseq_result_t rc = metadata_write_session(w, defaults, 3, &c->session);
    snprintf(inputs, sizeof inputs, "%s%s%s", c->pattern, c->tracking_path ? " " : "",
             c->tracking_path ? c->tracking_path : "");
    /* Every image and the tracking file, by digest (spec/format.md §6.1). */
    const char **paths = malloc((seq->count + 1) * sizeof *paths);
    char *digests = NULL;
    if (!paths)
        return PSEQ_ERR_OUT_OF_MEMORY;
    size_t n = 0;
    for (size_t k = 0; k < seq->count; k++)
        paths[n++] = seq->files[k].path;
    if (c->tracking_path)
        paths[n++] = c->tracking_path;
    if (!rc)
        rc = pseq_input_digests(paths, n, &digests);
    free(paths);
    if (!rc)
        rc = metadata_write_provenance_digests(w, "pseq import", "pseq", argc, argv, inputs, digests);
    free(digests);
    return rc;
}

static void show_progress(void *user, size_t done, size_t total)
{
    (void)user;
    cli_progress("importing", done, total);
}

static void show_warning(void *user, const char *message)
{
    (void)user;
    cli_progress_done();
    cli_warn("warning: %s", message);
}

static int run(struct import_cli *c, int argc, char **argv)
{
    char message[PSEQ_MESSAGE_SIZE];
    pseq_track_t track = { 0, NULL };
    pseq_image_sequence_t seq = { 0, NULL };
    pseq_writer_t *w = NULL;
    int status = CLI_FAILED;
    if (cli_check_output(c->out, c->force))
        return CLI_FAILED;
    pseq_import_options_t o;
    memset(&o, 0, sizeof o);
    o.size = sizeof o;
    o.mapping = c->mapping;
    o.view = c->view;
    o.pixel_type = c->pixel_type;
    o.fps = c->fps;
    o.warn = show_warning;
    if (c->tracking_path) {
        pseq_tracking_csv_options_t to = PSEQ_TRACKING_CSV_OPTIONS;
        to.allow_gaps = c->allow_gaps;
        if (pseq_tracking_csv_read(c->tracking_path, &to, &track, message)) {
            cli_error("%s", message);
            goto done;
        }
        o.tracking = track.samples;
        o.tracking_count = track.count;
        pseq_pose_policy_default(track.samples, track.count, &o.policy);
    }
    o.start_time_us = c->have_start ? llround(c->start_s * 1e6) : track.count ? track.samples[0].time_us : 0;
    if (pseq_image_sequence_expand(c->pattern, c->first, 1u << 24, &seq, message)) {
        cli_error("%s", message);
        goto done;
    }
    if ((status = cli_check_distinct(c->tracking_path, c->out)) != CLI_OK)
        goto done;
    for (size_t k = 0; k < seq.count; k++)
        if ((status = cli_check_distinct(seq.files[k].path, c->out)) != CLI_OK)
            goto done;
    if ((status = cli_check_partial(c->out, c->force, CLI_STALE_DERIVED)) != CLI_OK)
        goto done;
    status = CLI_FAILED;
    pseq_writer_options_t wo = PSEQ_WRITER_OPTIONS;
    if (c->force)
        wo.flags |= PSEQ_WRITE_OVERWRITE;
    pseq_result_t rc = pseq_writer_open(&w, c->out, NULL, &wo);
    if (rc || (rc = write_metadata(w, c, &seq, argc, argv))) {
        cli_fail(c->out, rc, pseq_writer_message(w));
        goto done;
    }
    rc = pseq_import_sequence(w, &seq, &o, show_progress, NULL, message);
    cli_progress_done();
    if (rc) {
        /* The writer is closed unfinished below: no output, nothing half-made. */
        cli_error("%s; nothing written to %s", message, c->out);
        goto done;
    }
    if ((rc = pseq_writer_finish(w))) {
        cli_fail(c->out, rc, pseq_writer_message(w));
        goto done;
    }
    /* Say what was stored: mirror balls become camera 0's own view (importer.c). */
    printf("%s: %zu %s %s (frames %lld..%lld)%s\n", c->out, seq.count, pseq_mapping_name(c->mapping),
           c->mapping == PSEQ_MAP_MIRROR_BALL ? "images stored as sphere-view probes of camera 0" : "probes",
           (long long)seq.files[0].frame, (long long)seq.files[seq.count - 1].frame,
           c->tracking_path ? ", poses from tracking" : "");
    status = CLI_OK;
done:
    pseq_writer_close(&w);
    pseq_image_sequence_free(&seq);
    pseq_track_free(&track);
    return status;
}

int cmd_import(int argc, char **argv)
{
    struct import_cli c;
    memset(&c, 0, sizeof c);
    c.pixel_type = PSEQ_PIXEL_HALF;
    c.fps = 25;
    c.first = -1;
    c.view.radius_m = 0.05;
    c.view.viewing = PSEQ_VIEW_ORTHOGRAPHIC;
    int rc = parse_args(&c, argc, argv);
    if (rc == 0)
        rc = run(&c, argc, argv);
    else if (rc < 0)
        rc = CLI_OK;
    metadata_free(&c.session);
    return rc;
}
