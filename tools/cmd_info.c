/* cmd_info.c — `pseq info FILE [--json]`: what a container holds, read from
 * its index and a few small records (cameras, calibration, volume headers). */
#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "pseq.h"
#include "pseq_mapping.h"
#include "pseq_pixel.h"
#include "pseq_records.h"

static const char usage[] =
    "usage: pseq info FILE [--json]\n"
    "\n"
    "Show what a container holds: records by kind with their sizes, cameras,\n"
    "frames, calibration, tracking, probes and volumes, the session metadata,\n"
    "provenance and the overall compression ratio. Reads the index only, plus\n"
    "the small records it summarises. A record among those that cannot be read\n"
    "is reported as damaged (a line on stderr; \"damaged\" in the JSON) and the\n"
    "exit status is 1; pseq verify checks every record.\n"
    "\n"
    "  --json    print one JSON object instead of text\n";

#define KIND_SLOTS 256

struct kind_total {
    uint64_t count, stored, raw;
};

struct camera_frames {
    uint32_t camera;
    uint64_t frames;
    int64_t first, last;
    int64_t t_first, t_last;
};

/* Load record i's payload; on failure *why is the reader's message. */
static pseq_result_t load(pseq_reader_t *r, size_t i, pseq_payload_t *p, const char **why)
{
    pseq_result_t rc = pseq_reader_load(r, i, p);
    *why = rc ? pseq_reader_message(r) : NULL;
    return rc;
}

/* A session or provenance record as an object of its keys, appended to
 * `array`. The payload is loaded first, on its own, so that a damaged one
 * is named with the reader's message (pseq_read_kv keeps no message of its
 * own, and the reader's may be an earlier record's); a failure after that
 * is the key–value layout's (spec/format.md §6). */
static pseq_result_t kv_object(pseq_reader_t *r, size_t i, json_t *array, const char **why)
{
    pseq_payload_t p;
    pseq_result_t rc = load(r, i, &p, why);
    if (rc)
        return rc;
    pseq_payload_release(r, &p);
    pseq_kv_list_t list;
    if ((rc = pseq_read_kv(r, i, &list)))
        return rc;
    json_t *o = json_object();
    for (size_t k = 0; k < list.count; k++)
        json_object_set_new(o, list.items[k].key, json_string(list.items[k].value));
    pseq_kv_list_free(r, &list);
    json_array_append_new(array, o);
    return PSEQ_OK;
}

static const char *band_name(uint32_t band)
{
    static const char *names[] = { "mono", "red", "green", "blue" };
    return band <= PSEQ_BAND_BLUE ? names[band] : "unknown";
}

/* A record info could not read or parse is listed, so that info never
 * leaves damage out in silence: the report carries it and the command
 * fails, as verify does (issue 12). */
static void note_damaged(json_t *damaged, const pseq_record_info_t *e, pseq_result_t rc, const char *why)
{
    const char *name = pseq_kind_name(e->kind);
    char text[600];
    /* The reader's messages name the record; a parser's code does not. */
    if (why && *why)
        snprintf(text, sizeof text, "%s", why);
    else
        snprintf(text, sizeof text, "%s record at offset %llu: %s", name ? name : "unknown",
                 (unsigned long long)e->offset, pseq_strerror(rc));
    json_array_append_new(damaged, json_pack("{s:I,s:s,s:s}", "offset", (json_int_t)e->offset, "kind",
                                             name ? name : "unknown", "problem", text));
}

/* Everything `info` reports, gathered once as JSON; the text form is printed from it. */
static int by_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Per-sample 1-σ figures of tracking-uncertainty records (spec/format.md
 * §6.13): the root of the trace of each covariance, in mm and degrees. */
struct uncertainty {
    double *mm, *deg;
    size_t count, cap;
};

static void add_uncertainty(struct uncertainty *u, const pseq_tracking_uncertainty_list_t *t)
{
    if (u->count + t->count > u->cap) {
        size_t cap = (u->count + t->count) * 2;
        double *mm = realloc(u->mm, cap * sizeof *mm);
        if (!mm)
            return;
        u->mm = mm;
        double *deg = realloc(u->deg, cap * sizeof *deg);
        if (!deg)
            return;
        u->deg = deg;
        u->cap = cap;
    }
    for (size_t i = 0; i < t->count; i++) {
        const pseq_tracking_uncertainty_t *s = &t->samples[i];
        u->mm[u->count] = 1e3 * sqrt(fmax(0, s->position_cov[0] + s->position_cov[3] + s->position_cov[5]));
        u->deg[u->count++] = 180 / M_PI * sqrt(fmax(0, s->rotation_cov[0] + s->rotation_cov[3] + s->rotation_cov[5]));
    }
}

static json_t *uncertainty_json(struct uncertainty *u)
{
    if (!u->count)
        return json_null();
    qsort(u->mm, u->count, sizeof *u->mm, by_double);
    qsort(u->deg, u->count, sizeof *u->deg, by_double);
    json_t *j = json_pack("{s:I,s:f,s:f,s:f,s:f}", "samples", (json_int_t)u->count, "median_position_mm",
                          u->mm[u->count / 2], "max_position_mm", u->mm[u->count - 1], "median_rotation_deg",
                          u->deg[u->count / 2], "max_rotation_deg", u->deg[u->count - 1]);
    free(u->mm), free(u->deg);
    return j;
}

static json_t *gather(pseq_reader_t *r)
{
    json_t *root = json_object();
    size_t n = pseq_reader_count(r);
    uint16_t major, minor;
    pseq_reader_version(r, &major, &minor);
    json_object_set_new(root, "file", json_string(pseq_reader_path(r)));
    json_object_set_new(root, "format", json_sprintf("%u.%u", major, minor));
    json_object_set_new(root, "bytes", json_integer((json_int_t)pseq_reader_file_size(r)));
    json_object_set_new(root, "records", json_integer((json_int_t)n));

    static struct kind_total totals[KIND_SLOTS];
    memset(totals, 0, sizeof totals);
    struct camera_frames frames[64];
    size_t frame_cams = 0;
    uint64_t stored = 0, raw = 0, tracking_samples = 0, ground_truth = 0;
    struct uncertainty unc = { NULL, NULL, 0, 0 };
    json_t *cameras = json_array(), *calibrations = json_array(), *volumes = json_array();
    json_t *sessions = json_array(), *provenance = json_array(), *gaps = json_array();
    json_t *probe_maps = json_object(), *damaged = json_array();

    for (size_t i = 0; i < n; i++) {
        pseq_record_info_t e;
        pseq_reader_info(r, i, &e);
        totals[e.kind < KIND_SLOTS ? e.kind : 0].count++;
        totals[e.kind < KIND_SLOTS ? e.kind : 0].stored += e.stored_size;
        totals[e.kind < KIND_SLOTS ? e.kind : 0].raw += e.raw_size;
        stored += e.stored_size;
        raw += e.raw_size;
        if (e.flags & PSEQ_RECORD_GROUND_TRUTH)
            ground_truth++;
        pseq_payload_t p;
        pseq_result_t rc = PSEQ_OK;
        const char *problem = NULL;
        switch (e.kind) {
        case PSEQ_KIND_RAW_FRAME: {
            size_t c = 0;
            while (c < frame_cams && frames[c].camera != e.camera)
                c++;
            if (c == frame_cams && frame_cams < 64)
                frames[frame_cams++] = (struct camera_frames){ e.camera, 0, e.frame, e.frame, e.time_us, e.time_us };
            if (c < frame_cams) {
                struct camera_frames *f = &frames[c];
                f->frames++;
                f->first = e.frame < f->first ? e.frame : f->first;
                f->last = e.frame > f->last ? e.frame : f->last;
                f->t_first = e.time_us < f->t_first ? e.time_us : f->t_first;
                f->t_last = e.time_us > f->t_last ? e.time_us : f->t_last;
            }
            break;
        }
        case PSEQ_KIND_CAMERA: {
            pseq_camera_t c;
            if ((rc = pseq_read_camera(r, i, &c)) == PSEQ_OK)
                json_array_append_new(cameras, json_pack("{s:i,s:s,s:s,s:i,s:i,s:i,s:i}", "id", (json_int_t)c.id,
                                                         "name", c.name, "band", band_name(c.band), "width",
                                                         (json_int_t)c.width, "height", (json_int_t)c.height,
                                                         "bit_depth", (json_int_t)c.bit_depth, "exposures",
                                                         (json_int_t)c.exposure_count));
            break;
        }
        case PSEQ_KIND_CALIBRATION:
            if ((rc = load(r, i, &p, &problem)) == PSEQ_OK) {
                pseq_calibration_t c;
                if ((rc = pseq_parse_calibration(&p, &c)) == PSEQ_OK) {
                    double tmin = INFINITY, tmax = 0;
                    for (uint32_t j = 0; j < c.exposure_count; j++) {
                        tmin = fmin(tmin, c.exposures[j].time_s);
                        tmax = fmax(tmax, c.exposures[j].time_s);
                    }
                    json_array_append_new(
                        calibrations,
                        json_pack("{s:i,s:I,s:i,s:f,s:f,s:f,s:f,s:[f,f],s:f,s:f,s:s,s:b,s:b}", "camera",
                                  (json_int_t)c.camera, "valid_from_frame", (json_int_t)c.valid_from_frame,
                                  "exposures", (json_int_t)c.exposure_count, "shortest_s", tmin, "longest_s", tmax,
                                  "black_level", c.black_level, "saturation_level", c.saturation_level,
                                  "sphere_center_px", c.sphere.center_px[0], c.sphere.center_px[1],
                                  "sphere_radius_px", c.sphere.radius_px, "sphere_radius_m", c.sphere.radius_m,
                                  "viewing", c.sphere.viewing == PSEQ_VIEW_PERSPECTIVE ? "perspective" : "orthographic",
                                  "dark", c.dark != NULL, "flat", c.flat != NULL));
                }
                pseq_payload_release(r, &p);
            }
            break;
        case PSEQ_KIND_TRACKING:
            if ((rc = load(r, i, &p, &problem)) == PSEQ_OK) {
                pseq_tracking_t t;
                if ((rc = pseq_parse_tracking(&p, &t)) == PSEQ_OK)
                    tracking_samples += t.count;
                pseq_payload_release(r, &p);
            }
            break;
        case PSEQ_KIND_TRACKING_UNCERTAINTY:
            if ((rc = load(r, i, &p, &problem)) == PSEQ_OK) {
                pseq_tracking_uncertainty_list_t t;
                if ((rc = pseq_parse_tracking_uncertainty(&p, &t)) == PSEQ_OK)
                    add_uncertainty(&unc, &t);
                pseq_payload_release(r, &p);
            }
            break;
        case PSEQ_KIND_PROBE:
            /* The fixed part of a probe is small; the pixels are not touched
             * when the record is mapped, but compressed ones must be decoded. */
            if ((rc = load(r, i, &p, &problem)) == PSEQ_OK) {
                pseq_probe_t pr;
                if ((rc = pseq_parse_probe(&p, &pr)) == PSEQ_OK) {
                    char key[96];
                    snprintf(key, sizeof key, "%s %ux%u %s%s", pseq_mapping_name(pr.mapping), pr.width, pr.height,
                             pseq_pixel_type_name(pr.pixel_type),
                             (pr.flags & PSEQ_PROBE_GROUND_TRUTH) ? " ground-truth" : "");
                    json_t *cnt = json_object_get(probe_maps, key);
                    json_object_set_new(probe_maps, key,
                                        json_integer(cnt ? json_integer_value(cnt) + 1 : 1));
                }
                pseq_payload_release(r, &p);
            }
            break;
        case PSEQ_KIND_VOLUME:
            if ((rc = load(r, i, &p, &problem)) == PSEQ_OK) {
                pseq_volume_t v;
                if ((rc = pseq_parse_volume(&p, &v)) == PSEQ_OK)
                    json_array_append_new(
                        volumes, json_pack("{s:s,s:i,s:i,s:s,s:i,s:f,s:f,s:[f,f,f],s:[f,f,f],s:b}", "mapping",
                                           pseq_mapping_name(v.mapping), "width", (json_int_t)v.width, "height",
                                           (json_int_t)v.height, "pixel_type", pseq_pixel_type_name(v.pixel_type),
                                           "probes", (json_int_t)v.count, "z_first_m", v.entries[0].z, "z_last_m",
                                           v.entries[v.count - 1].z, "axis_origin", v.axis_origin[0],
                                           v.axis_origin[1], v.axis_origin[2], "axis_direction",
                                           v.axis_direction[0], v.axis_direction[1], v.axis_direction[2],
                                           "mapped", e.codec == PSEQ_CODEC_NONE));
                pseq_payload_release(r, &p);
            }
            break;
        case PSEQ_KIND_SESSION:
            rc = kv_object(r, i, sessions, &problem);
            break;
        case PSEQ_KIND_PROVENANCE:
            rc = kv_object(r, i, provenance, &problem);
            break;
        case PSEQ_KIND_GAP:
            if ((rc = load(r, i, &p, &problem)) == PSEQ_OK) {
                pseq_gap_t g;
                static const char *why[] = { "", "dropped", "duplicate", "out-of-order", "truncated" };
                if ((rc = pseq_parse_gap(&p, &g)) == PSEQ_OK)
                    json_array_append_new(gaps, json_pack("{s:i,s:s,s:I,s:I}", "camera", (json_int_t)g.camera,
                                                          "reason", why[g.reason], "first_frame",
                                                          (json_int_t)g.first_frame, "count", (json_int_t)g.count));
                pseq_payload_release(r, &p);
            }
            break;
        }
        if (rc == PSEQ_OK)
            continue;
        if (e.kind == PSEQ_KIND_CAMERA)
            problem = pseq_reader_message(r);
        note_damaged(damaged, &e, rc, problem);
    }

    json_t *kinds = json_object();
    for (int k = 0; k < KIND_SLOTS; k++) {
        if (!totals[k].count)
            continue;
        const char *name = pseq_kind_name((uint16_t)k);
        char unknown[32];
        if (!name) {
            snprintf(unknown, sizeof unknown, "unknown-%d", k);
            name = unknown;
        }
        json_object_set_new(kinds, name, json_pack("{s:I,s:I,s:I}", "count", (json_int_t)totals[k].count, "stored_bytes",
                                                   (json_int_t)totals[k].stored, "raw_bytes", (json_int_t)totals[k].raw));
    }
    json_object_set_new(root, "kinds", kinds);
    json_t *fr = json_array();
    for (size_t c = 0; c < frame_cams; c++)
        json_array_append_new(fr, json_pack("{s:i,s:I,s:I,s:I,s:f}", "camera", (json_int_t)frames[c].camera, "frames",
                                            (json_int_t)frames[c].frames, "first", (json_int_t)frames[c].first, "last",
                                            (json_int_t)frames[c].last, "seconds",
                                            (double)(frames[c].t_last - frames[c].t_first) / 1e6));
    json_object_set_new(root, "cameras", cameras);
    json_object_set_new(root, "raw_frames", fr);
    json_object_set_new(root, "calibration", calibrations);
    json_object_set_new(root, "tracking_samples", json_integer((json_int_t)tracking_samples));
    json_object_set_new(root, "tracking_uncertainty", uncertainty_json(&unc));
    json_object_set_new(root, "probes", probe_maps);
    json_object_set_new(root, "volumes", volumes);
    json_object_set_new(root, "gaps", gaps);
    json_object_set_new(root, "damaged", damaged);
    json_object_set_new(root, "ground_truth_records", json_integer((json_int_t)ground_truth));
    json_object_set_new(root, "session", sessions);
    json_object_set_new(root, "provenance", provenance);
    json_object_set_new(root, "stored_bytes", json_integer((json_int_t)stored));
    json_object_set_new(root, "raw_bytes", json_integer((json_int_t)raw));
    json_object_set_new(root, "compression_ratio", json_real(stored ? (double)raw / (double)stored : 1.0));
    return root;
}

static void print_kv_block(const char *title, json_t *array)
{
    size_t i;
    json_t *o;
    json_array_foreach(array, i, o)
    {
        printf("%s:\n", title);
        const char *key;
        json_t *value;
        json_object_foreach(o, key, value) printf("  %-12s %s\n", key, json_string_value(value));
    }
}

static void print_text(json_t *j)
{
    printf("%s: probeseq container, format %s, %lld bytes, %lld records\n",
           json_string_value(json_object_get(j, "file")), json_string_value(json_object_get(j, "format")),
           (long long)json_integer_value(json_object_get(j, "bytes")),
           (long long)json_integer_value(json_object_get(j, "records")));
    printf("records by kind:\n");
    const char *key;
    json_t *v;
    json_object_foreach(json_object_get(j, "kinds"), key, v)
    {
        printf("  %-15s %8lld  %12lld bytes stored  %12lld unpacked\n", key,
               (long long)json_integer_value(json_object_get(v, "count")),
               (long long)json_integer_value(json_object_get(v, "stored_bytes")),
               (long long)json_integer_value(json_object_get(v, "raw_bytes")));
    }
    size_t i;
    json_array_foreach(json_object_get(j, "cameras"), i, v)
    {
        printf("camera %lld: %s (%s), %lldx%lld, %lld-bit mantissa, %lld exposures\n",
               (long long)json_integer_value(json_object_get(v, "id")), json_string_value(json_object_get(v, "name")),
               json_string_value(json_object_get(v, "band")), (long long)json_integer_value(json_object_get(v, "width")),
               (long long)json_integer_value(json_object_get(v, "height")),
               (long long)json_integer_value(json_object_get(v, "bit_depth")),
               (long long)json_integer_value(json_object_get(v, "exposures")));
    }
    json_array_foreach(json_object_get(j, "raw_frames"), i, v)
    {
        printf("frames of camera %lld: %lld (numbers %lld..%lld, %.3f s)\n",
               (long long)json_integer_value(json_object_get(v, "camera")),
               (long long)json_integer_value(json_object_get(v, "frames")),
               (long long)json_integer_value(json_object_get(v, "first")),
               (long long)json_integer_value(json_object_get(v, "last")), json_real_value(json_object_get(v, "seconds")));
    }
    json_array_foreach(json_object_get(j, "calibration"), i, v)
    {
        json_t *c = json_object_get(v, "sphere_center_px");
        printf("calibration of camera %lld from frame %lld: %lld exposures %.3g..%.3g s, black %.2f, saturation "
               "%.1f, sphere (%.2f, %.2f) r %.2f px, %.4f m, %s%s%s\n",
               (long long)json_integer_value(json_object_get(v, "camera")),
               (long long)json_integer_value(json_object_get(v, "valid_from_frame")),
               (long long)json_integer_value(json_object_get(v, "exposures")),
               json_real_value(json_object_get(v, "shortest_s")), json_real_value(json_object_get(v, "longest_s")),
               json_real_value(json_object_get(v, "black_level")),
               json_real_value(json_object_get(v, "saturation_level")), json_real_value(json_array_get(c, 0)),
               json_real_value(json_array_get(c, 1)), json_real_value(json_object_get(v, "sphere_radius_px")),
               json_real_value(json_object_get(v, "sphere_radius_m")), json_string_value(json_object_get(v, "viewing")),
               json_is_true(json_object_get(v, "dark")) ? ", dark frames" : "",
               json_is_true(json_object_get(v, "flat")) ? ", flat field" : "");
    }
    long long ts = (long long)json_integer_value(json_object_get(j, "tracking_samples"));
    if (ts)
        printf("tracking: %lld samples\n", ts);
    json_t *tu = json_object_get(j, "tracking_uncertainty");
    if (json_is_object(tu))
        printf("tracking uncertainty: %lld samples, 1-σ position %.3f mm (median; max %.3f), orientation %.4f° "
               "(median; max %.4f)\n",
               (long long)json_integer_value(json_object_get(tu, "samples")),
               json_real_value(json_object_get(tu, "median_position_mm")),
               json_real_value(json_object_get(tu, "max_position_mm")),
               json_real_value(json_object_get(tu, "median_rotation_deg")),
               json_real_value(json_object_get(tu, "max_rotation_deg")));
    json_object_foreach(json_object_get(j, "probes"), key, v)
        printf("probes: %lld %s\n", (long long)json_integer_value(v), key);
    json_array_foreach(json_object_get(j, "volumes"), i, v)
    {
        printf("volume: %lld probes, %s %lldx%lld %s, z %.4f..%.4f m%s\n",
               (long long)json_integer_value(json_object_get(v, "probes")),
               json_string_value(json_object_get(v, "mapping")), (long long)json_integer_value(json_object_get(v, "width")),
               (long long)json_integer_value(json_object_get(v, "height")),
               json_string_value(json_object_get(v, "pixel_type")), json_real_value(json_object_get(v, "z_first_m")),
               json_real_value(json_object_get(v, "z_last_m")),
               json_is_true(json_object_get(v, "mapped")) ? ", mappable" : ", compressed");
    }
    json_array_foreach(json_object_get(j, "gaps"), i, v)
    {
        printf("gap: camera %lld, %s, %lld frame(s) from %lld\n", (long long)json_integer_value(json_object_get(v, "camera")),
               json_string_value(json_object_get(v, "reason")), (long long)json_integer_value(json_object_get(v, "count")),
               (long long)json_integer_value(json_object_get(v, "first_frame")));
    }
    long long gt = (long long)json_integer_value(json_object_get(j, "ground_truth_records"));
    if (gt)
        printf("ground truth: %lld records (simulator)\n", gt);
    print_kv_block("session", json_object_get(j, "session"));
    print_kv_block("provenance", json_object_get(j, "provenance"));
    printf("payload: %lld bytes stored, %lld unpacked, compression ratio %.2f\n",
           (long long)json_integer_value(json_object_get(j, "stored_bytes")),
           (long long)json_integer_value(json_object_get(j, "raw_bytes")),
           json_real_value(json_object_get(j, "compression_ratio")));
}

int cmd_info(int argc, char **argv)
{
    enum { OPT_JSON = CLI_OPT_COMMAND };
    static const struct option table[] = { CLI_OPTION_HELP, { "json", no_argument, NULL, OPT_JSON }, CLI_OPTIONS_END };
    cli_options_t args = CLI_OPTIONS(argc, argv, table);
    const char *path = NULL;
    int as_json = 0, c;
    while ((c = cli_next_option(&args)) != -1) {
        if (c == 'h') {
            fputs(usage, stdout);
            return CLI_OK;
        } else if (c == OPT_JSON) {
            as_json = 1;
        } else if (c != CLI_ARGUMENT) {
            return CLI_USAGE;
        } else if (path) {
            return cli_usage_error("one FILE only");
        } else {
            path = args.value;
        }
    }
    if (!path)
        return cli_usage_error("no FILE given");
    pseq_reader_t *r = NULL;
    pseq_result_t rc = pseq_reader_open(&r, path, NULL, 0);
    if (rc) {
        int status = cli_fail(path, rc, pseq_reader_message(r));
        pseq_reader_close(&r);
        return status;
    }
    json_t *j = gather(r);
    pseq_reader_close(&r);
    if (as_json) {
        char *s = json_dumps(j, JSON_INDENT(2) | JSON_PRESERVE_ORDER);
        puts(s);
        free(s);
    } else {
        print_text(j);
    }
    /* After the report, so what could be read is still shown. */
    size_t k;
    json_t *d;
    json_t *damaged = json_object_get(j, "damaged");
    json_array_foreach(damaged, k, d)
        cli_error("%s: damaged: %s", path, json_string_value(json_object_get(d, "problem")));
    int status = json_array_size(damaged) ? CLI_FAILED : CLI_OK;
    json_decref(j);
    return status;
}
