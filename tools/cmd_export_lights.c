/* cmd_export_lights.c — `pseq export lights FILE -o OUT.json [--world W.exr]`:
 * the compact sources the renderer triangulates from the probe volume as
 * point lights, the far field without them as a latlong world, and the
 * volume's slices and axis, for renderers that cannot call environment1D
 * (the Blender add-on, tools/blender/). The computation is
 * render/pseq_light_export.h; this file parses, checks and writes. The JSON
 * is described in README, "Blender". */
#include <errno.h>
#include <getopt.h>
#include <jansson.h>
#include <libgen.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "cmd_export.h"
#include "libformat/export/pseq_exr.h"
#include "render/pseq_light_export.h"
#include "pseq_output.h"

static const char usage[] =
    "usage: pseq export lights FILE -o OUT.json [--world WORLD.exr] [options]\n"
    "\n"
    "Split the light of FILE's probe volume for a renderer without environment1D\n"
    "(Blender's Cycles): the compact near sources that 'pseq render' triangulates\n"
    "from the probes, as point lights (position, radius, colour, radiant intensity\n"
    "= radiance x m^2), and the far field with those sources taken out, as one\n"
    "latlong world (the mean of the probes that do not see a source in each\n"
    "direction). OUT.json also lists the volume's axis and slices (frame, z,\n"
    "position): coordinates are the volume's world frame, y up, metres. Each file\n"
    "appears only when complete.\n"
    "\n"
    "  -o, --output PATH     the JSON file\n"
    "      --world PATH      also write the far field as a float latlong OpenEXR\n"
    "      --world-size WxH  its size (default: the volume's slices, or 2:1 of their height)\n"
    "      --sources N       at most N sources (1..8, default 8)\n"
    "  -f, --force           replace outputs that exist\n"
    CLI_LIMITS_USAGE;

enum { OPT_WORLD = CLI_OPT_COMMAND, OPT_WORLD_SIZE, OPT_SOURCES };

/* Before any work: the far field's buffers and file, and the per-texel
 * tables over the volume's slices that measuring the sources needs. */
static int preflight(const cli_limits_t *limits, const pseq_volume_t *rec, const char *world, uint32_t width,
                     uint32_t height)
{
    double texels = (double)rec->width * rec->height, world_bytes = world ? 12.0 * width * height : 0;
    pseq_estimate_t e = { .memory_bytes = 2 * world_bytes + texels * (24 + 8 + 12 + 12) +
                                          (double)rec->count * PSEQ_LIGHT_MAX_SOURCES * 64,
                          .output_bytes = world_bytes, .output = world };
    return cli_preflight(limits, &e);
}

static json_t *vec3(const double v[3])
{
    return json_pack("[fff]", v[0], v[1], v[2]);
}

/* The world's name as the JSON gives it: relative to the JSON's folder when
 * they share it, else absolute (its folder resolved; the file may not exist yet). */
static json_t *world_reference(const char *world, const char *json_path)
{
    char a[PATH_MAX], b[PATH_MAX], name[PATH_MAX], wd[PATH_MAX], jd[PATH_MAX];
    snprintf(a, sizeof a, "%s", world);
    snprintf(b, sizeof b, "%s", json_path);
    snprintf(name, sizeof name, "%s", world);
    if (!realpath(dirname(a), wd) || !realpath(dirname(b), jd))
        return json_string(world);
    if (strcmp(wd, jd) == 0)
        return json_string(basename(name));
    return json_sprintf("%s/%s", strcmp(wd, "/") ? wd : "", basename(name));
}

static int write_world(const char *path, const char *source, const pseq_env_volume_t *v,
                       const pseq_exported_source_t *sources, size_t n, uint32_t width, uint32_t height, int force)
{
    float *rgb = malloc((size_t)width * height * 3 * sizeof *rgb);
    if (!rgb) {
        cli_error("%s: out of memory for a %ux%u world", path, width, height);
        return CLI_FAILED;
    }
    pseq_result_t rc = pseq_light_export_far_field(v, sources, n, width, height, rgb);
    if (rc) {
        free(rgb);
        cli_error("%s: far field: %s", source, pseq_strerror(rc));
        return CLI_FAILED;
    }
    const pseq_volume_t *rec = pseq_env_volume_record(v);
    pseq_probe_t header = { .frame = 0, .camera = PSEQ_NO_CAMERA, .mapping = PSEQ_MAP_LATLONG, .width = width,
                            .height = height, .channels = 3, .pixel_type = PSEQ_PIXEL_FLOAT,
                            .orientation = { 1, 0, 0, 0 }, .axis_z = NAN };
    double mid = 0.5 * (rec->entries[0].z + rec->entries[rec->count - 1].z);
    for (int i = 0; i < 3; i++)
        header.position[i] = rec->axis_origin[i] + mid * rec->axis_direction[i];
    char comments[1024];
    snprintf(comments, sizeof comments, "%s: pseq export lights --world from %s (far field, sources removed)",
             pseq_version_string(), source);
    pseq_exr_options_t eo = PSEQ_EXR_OPTIONS;
    eo.pixel_type = PSEQ_PIXEL_FLOAT;
    eo.flags = force ? PSEQ_EXR_OVERWRITE : 0;
    eo.comments = comments;
    pseq_exr_writer_t *w = NULL;
    rc = pseq_exr_open(&w, path, &header, NULL, 1, &eo);
    if (!rc)
        rc = pseq_exr_write_part(w, 0, rgb, PSEQ_PIXEL_FLOAT);
    if (!rc)
        rc = pseq_exr_finish(w);
    free(rgb);
    if (rc)
        cli_error("%s", w && *pseq_exr_message(w) ? pseq_exr_message(w) : pseq_strerror(rc));
    pseq_exr_close(&w);
    return rc ? CLI_FAILED : CLI_OK;
}

static json_t *lights_json(const char *source, const pseq_env_volume_t *v, const pseq_exported_source_t *s,
                           size_t n)
{
    const pseq_volume_t *rec = pseq_env_volume_record(v);
    json_t *root = json_object(), *slices = json_array(), *list = json_array();
    json_object_set_new(root, "probeseq_lights", json_integer(1));
    json_object_set_new(root, "source", json_string(source));
    json_object_set_new(root, "up", json_string("y"));
    json_object_set_new(root, "units", json_string("metres; intensity in radiance x m^2 (radiant intensity)"));
    json_object_set_new(root, "axis", json_pack("{s:o,s:o,s:f,s:f}", "origin", vec3(rec->axis_origin), "direction",
                                                vec3(rec->axis_direction), "z_first", rec->entries[0].z, "z_last",
                                                rec->entries[rec->count - 1].z));
    for (uint32_t k = 0; k < rec->count; k++)
        json_array_append_new(slices, json_pack("{s:I,s:f,s:o}", "frame", (json_int_t)rec->entries[k].frame, "z",
                                                rec->entries[k].z, "position", vec3(rec->entries[k].position)));
    json_object_set_new(root, "slices", slices);
    for (size_t i = 0; i < n; i++)
        json_array_append_new(list, json_pack("{s:o,s:f,s:f,s:f,s:o,s:i}", "position", vec3(s[i].position),
                                              "radius_m", s[i].radius_m, "angular_radius_rad",
                                              s[i].angular_radius_rad, "distance_m", s[i].distance_m,
                                              "intensity", vec3(s[i].intensity), "seen_by", (int)s[i].seen_by));
    json_object_set_new(root, "sources", list);
    return root;
}

/* The JSON written to its temporary `out`; the caller commits it (last, so
 * that a failed world leaves no JSON naming it) or aborts it. */
static int json_begin(pseq_output_t *out, const char *path, json_t *root, int force)
{
    char message[PSEQ_MESSAGE_SIZE];
    char *text = json_dumps(root, JSON_INDENT(2) | JSON_PRESERVE_ORDER | JSON_REAL_PRECISION(9));
    if (!text) {
        cli_error("%s: out of memory", path);
        return CLI_FAILED;
    }
    pseq_result_t rc = pseq_output_begin(out, path, force, 0, message);
    if (!rc && (rc = pseq_output_open(out, message)))
        pseq_output_abort(out);
    /* a disk that fails now fails before the world is computed (the
     * commit checks the close again) */
    if (!rc && (pseq_output_write(out, text, strlen(text)) || pseq_output_write(out, "\n", 1) ||
                fflush(out->file) != 0)) {
        snprintf(message, sizeof message, "%s: %s", path, strerror(out->error ? out->error : errno));
        pseq_output_abort(out);
        rc = PSEQ_ERR_IO;
    }
    free(text);
    if (rc)
        cli_error("%s", message);
    return rc ? CLI_FAILED : CLI_OK;
}

int cmd_export_lights(int argc, char **argv)
{
    static const struct option options[] = {
        CLI_OPTION_HELP,
        { "output", required_argument, NULL, 'o' },
        { "force", no_argument, NULL, 'f' },
        { "world", required_argument, NULL, OPT_WORLD },
        { "world-size", required_argument, NULL, OPT_WORLD_SIZE },
        { "sources", required_argument, NULL, OPT_SOURCES },
        CLI_LIMITS_OPTIONS,
        CLI_OPTIONS_END
    };
    cli_limits_t limits = { 0 };
    const char *path = NULL, *output = NULL, *world = NULL;
    uint32_t width = 0, height = 0;
    long long max_sources = PSEQ_LIGHT_MAX_SOURCES;
    int force = 0, opt;
    cli_options_t args = CLI_OPTIONS(argc, argv, options);
    while ((opt = cli_next_option(&args)) != -1) {
        const char *a = args.name, *v = args.value;
        int bad = 0;
        switch (opt) {
        case 'h':
            fputs(usage, stdout);
            return CLI_OK;
        case 'o': output = v; break;
        case 'f': force = 1; break;
        case OPT_WORLD: world = v; break;
        case OPT_WORLD_SIZE: bad = cli_parse_size(v, a, 1, 32768, &width, &height); break;
        case OPT_SOURCES: bad = cli_parse_int(v, a, 1, PSEQ_LIGHT_MAX_SOURCES, &max_sources); break;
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
    if (!output)
        return cli_usage_error("no output given (-o)");
    if (world && strcmp(world, output) == 0)
        return cli_usage_error("--world and -o name the same file");
    const char *outs[2] = { output, world };
    if (cli_check_output(output, force) || (world && cli_check_output(world, force)))
        return CLI_FAILED;
    int distinct = cli_check_distinct_all(&path, 1, outs, 2);
    if (distinct != CLI_OK)
        return distinct;
    cli_remove_stale_temps(output);
    if (world)
        cli_remove_stale_temps(world);

    pseq_env_volume_t *v = NULL;
    pseq_result_t rc = pseq_env_volume_open(&v, path, 0, PSEQ_ENV_ALLOW_DECODE);
    if (rc) {
        const char *why = v && *pseq_env_volume_message(v) ? pseq_env_volume_message(v) : pseq_strerror(rc);
        if (strstr(why, path))
            cli_error("%s", why);
        else
            cli_error("%s: %s", path, why);
        pseq_env_volume_close(&v);
        return CLI_FAILED;
    }
    const pseq_volume_t *rec = pseq_env_volume_record(v);
    if (!width) {
        height = rec->height;
        width = rec->mapping == PSEQ_MAP_LATLONG ? rec->width : 2 * rec->height;
    }
    pseq_exported_source_t sources[PSEQ_LIGHT_MAX_SOURCES];
    size_t n = 0;
    int status = preflight(&limits, rec, world, width, height);
    if (status == CLI_OK && (rc = pseq_light_export_sources(v, sources, (size_t)max_sources, &n))) {
        cli_error("%s: compact sources: %s", path, pseq_strerror(rc));
        status = CLI_FAILED;
    }
    if (status == CLI_OK) {
        json_t *root = lights_json(path, v, sources, n);
        if (world)
            json_object_set_new(root, "world", world_reference(world, output));
        pseq_output_t out;
        status = json_begin(&out, output, root, force);
        json_decref(root);
        if (status == CLI_OK && world && (status = write_world(world, path, v, sources, n, width, height, force)))
            pseq_output_abort(&out);
        char message[PSEQ_MESSAGE_SIZE];
        if (status == CLI_OK && pseq_output_commit(&out, 1, message)) {
            cli_error("%s", message);
            status = CLI_FAILED;
        }
    }
    if (status == CLI_OK)
        printf("%s: %zu compact source%s, %u slices%s%s\n", output, n, n == 1 ? "" : "s", rec->count,
               world ? "; far field in " : "", world ? world : "");
    pseq_env_volume_close(&v);
    return status;
}
