/* rig_config.c — the paper's rig and rig files (spec/rig.md). */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/util/json_fields.h"
#include "libformat/util/vecmath.h"
#include "rig.h"

#define RIG_MAX_FILE_BYTES (1u << 20)

static void camera(pseq_rig_camera_t *c, const char *name, uint32_t band, double sensitivity, double yaw_deg,
                   double dx, double dy)
{
    static const double y_axis[3] = { 0, 1, 0 };
    memset(c, 0, sizeof *c);
    snprintf(c->name, sizeof c->name, "%s", name);
    c->band = band;
    c->sensitivity = sensitivity;
    pseq_quat_from_axis_angle(y_axis, yaw_deg * PSEQ_PI / 180, c->rotation);
    c->center_offset_px[0] = dx;
    c->center_offset_px[1] = dy;
}

void pseq_rig_paper(pseq_rig_t *rig)
{
    memset(rig, 0, sizeof *rig);
    snprintf(rig->name, sizeof rig->name, "paper");
    pseq_sensor_paper(&rig->sensor);
    pseq_sensor_dslr(&rig->compare);
    /* Fig. 2: red and blue ≈5° either side of green, all aimed at the sphere
     * centre. Sensitivities: green set so that the default scene's
     * projector reads about 200 DN in the 2 µs readout (spec/rig.md §2.3);
     * red and blue lower, as behind colour filters. The sphere's image is
     * a little off centre, differently per camera, as on a real rig. */
    rig->camera_count = 3;
    camera(&rig->cameras[0], "red", PSEQ_BAND_RED, 3400, 5, 1.25, -0.5);
    camera(&rig->cameras[1], "green", PSEQ_BAND_GREEN, 3800, 0, -0.75, 0.25);
    camera(&rig->cameras[2], "blue", PSEQ_BAND_BLUE, 3000, -5, 0.5, 1.0);
    rig->reference_camera = 1;
    rig->sphere_radius_m = 0.025;
    rig->viewing = PSEQ_VIEW_ORTHOGRAPHIC;
    rig->distance_m = 0.6;
    rig->sphere_fill = 0.92;
    rig->rim_exclude = 0.02;
}

void pseq_rig_set_size(pseq_rig_t *rig, uint32_t width, uint32_t height)
{
    double s = (double)width / rig->sensor.width;
    for (uint32_t i = 0; i < rig->camera_count; i++) {
        rig->cameras[i].center_offset_px[0] *= s;
        rig->cameras[i].center_offset_px[1] *= s;
    }
    rig->sensor.width = width;
    rig->sensor.height = height;
}

void pseq_rig_sphere_view(const pseq_rig_t *rig, uint32_t i, pseq_sphere_view_t *v)
{
    const pseq_sensor_config_t *s = &rig->sensor;
    memset(v, 0, sizeof *v);
    v->center_px[0] = 0.5 * s->width + rig->cameras[i].center_offset_px[0];
    v->center_px[1] = 0.5 * s->height + rig->cameras[i].center_offset_px[1];
    v->radius_px = rig->sphere_fill * 0.5 * (s->width < s->height ? s->width : s->height);
    v->radius_m = rig->sphere_radius_m;
    v->viewing = rig->viewing;
    v->distance_m = rig->viewing == PSEQ_VIEW_PERSPECTIVE ? rig->distance_m : 0;
    v->rim_exclude = rig->rim_exclude;
}

pseq_result_t pseq_rig_validate(const pseq_rig_t *rig, char message[512])
{
    char m[512];
    if (pseq_sensor_validate(&rig->sensor, m)) {
        snprintf(message, 512, "sensor: %.480s", m);
        return PSEQ_ERR_INVALID_ARGUMENT;
    }
    if (pseq_sensor_validate(&rig->compare, m)) {
        snprintf(message, 512, "compare: %.480s", m);
        return PSEQ_ERR_INVALID_ARGUMENT;
    }
    if (rig->camera_count < 1 || rig->camera_count > PSEQ_RIG_MAX_CAMERAS ||
        rig->reference_camera >= rig->camera_count) {
        snprintf(message, 512, "cameras: 1 to %d, and reference_camera one of them", PSEQ_RIG_MAX_CAMERAS);
        return PSEQ_ERR_INVALID_ARGUMENT;
    }
    for (uint32_t i = 0; i < rig->camera_count; i++)
        if (!(rig->cameras[i].sensitivity > 0 && isfinite(rig->cameras[i].sensitivity))) {
            snprintf(message, 512, "cameras[%u]: sensitivity must be above 0", i);
            return PSEQ_ERR_INVALID_ARGUMENT;
        }
    if (!(rig->sphere_radius_m > 0 && rig->sphere_fill > 0 && rig->sphere_fill <= 1 && rig->rim_exclude >= 0 &&
          rig->rim_exclude < 0.5) ||
        (rig->viewing == PSEQ_VIEW_PERSPECTIVE && !(rig->distance_m > 1.01 * rig->sphere_radius_m))) {
        snprintf(message, 512, "optics: need sphere_radius_m > 0, 0 < sphere_fill <= 1, 0 <= rim_exclude < 0.5, "
                               "and distance_m beyond the sphere for perspective viewing");
        return PSEQ_ERR_INVALID_ARGUMENT;
    }
    return PSEQ_OK;
}

/* ---- the file ---- */

static int load_sensor(json_fields_t *jf, const json_t *o, const char *where, pseq_sensor_config_t *s)
{
    static const char *const keys[] = { "name", "width", "height", "bits", "readouts", "pairs", "adc_row_us",
                                        "link_gbps", "link_word_bits", "black_level", "saturation", "noise", NULL };
    static const char *const noise_keys[] = { "electrons_per_dn", "read_dn", "dark_offset_dn", "dark_current_dn_s",
                                              "prnu", NULL };
    static const char *const readout_keys[] = { "time_us", "gain", NULL };
    char sub[64];
    long long w = s->width, h = s->height, bits = s->bits, word = s->link_word_bits;
    double adc_us = s->adc_row_s * 1e6, gbps = s->link_bps * 1e-9;
    const char *name = NULL;
    if (jf_keys(jf, o, where, keys) || jf_string(jf, o, where, "name", 0, &name) ||
        jf_integer(jf, o, where, "width", 0, 1, 32768, &w) || jf_integer(jf, o, where, "height", 0, 1, 32768, &h) ||
        jf_integer(jf, o, where, "bits", 0, 1, 16, &bits) ||
        jf_number(jf, o, where, "adc_row_us", 0, 1e-6, 1e6, &adc_us) ||
        jf_number(jf, o, where, "link_gbps", 0, 1e-9, 1e6, &gbps) ||
        jf_integer(jf, o, where, "link_word_bits", 0, 1, 64, &word) ||
        jf_number(jf, o, where, "black_level", 0, 0, 65535, &s->black_level_dn) ||
        jf_number(jf, o, where, "saturation", 0, 0, 65536, &s->saturation_dn))
        return -1;
    if (name)
        snprintf(s->name, sizeof s->name, "%s", name);
    s->width = (uint32_t)w;
    s->height = (uint32_t)h;
    s->bits = (uint32_t)bits;
    s->link_word_bits = (uint32_t)word;
    s->adc_row_s = adc_us * 1e-6;
    s->link_bps = gbps * 1e9;
    const json_t *noise = json_object_get(o, "noise");
    if (noise) {
        snprintf(sub, sizeof sub, "%s.noise", where);
        pseq_sensor_noise_t *n = &s->noise;
        if (jf_keys(jf, noise, sub, noise_keys) ||
            jf_number(jf, noise, sub, "electrons_per_dn", 0, 0, 1e9, &n->electrons_per_dn) ||
            jf_number(jf, noise, sub, "read_dn", 0, 0, 1e6, &n->read_dn) ||
            jf_number(jf, noise, sub, "dark_offset_dn", 0, 0, 1e6, &n->dark_offset_dn) ||
            jf_number(jf, noise, sub, "dark_current_dn_s", 0, 0, 1e9, &n->dark_current_dn_s) ||
            jf_number(jf, noise, sub, "prnu", 0, 0, 0.49, &n->prnu))
            return -1;
    }
    const json_t *ro = json_object_get(o, "readouts");
    if (ro) {
        if (!json_is_array(ro) || json_array_size(ro) < 1 || json_array_size(ro) > PSEQ_SENSOR_MAX_READOUTS)
            return jf_fail(jf, "%s.readouts: expected an array of 1 to %d readouts", where, PSEQ_SENSOR_MAX_READOUTS);
        s->readout_count = (uint32_t)json_array_size(ro);
        for (uint32_t j = 0; j < s->readout_count; j++) {
            const json_t *e = json_array_get(ro, j);
            double t_us = 0, gain = 1;
            snprintf(sub, sizeof sub, "%s.readouts[%u]", where, j);
            if (jf_keys(jf, e, sub, readout_keys) || jf_number(jf, e, sub, "time_us", 1, 1e-6, 3.6e9, &t_us) ||
                jf_number(jf, e, sub, "gain", 0, 1e-6, 1e6, &gain))
                return -1;
            s->readouts[j].time_s = t_us * 1e-6;
            s->readouts[j].gain = gain;
        }
        s->pair_count = 0; /* new readouts: pairs only if given anew */
        if (!name)
            snprintf(s->name, sizeof s->name, "%s", strcmp(where, "compare") == 0 ? "comparison" : "custom");
    }
    const json_t *pairs = json_object_get(o, "pairs");
    if (pairs) {
        if (!json_is_array(pairs) || json_array_size(pairs) > PSEQ_SENSOR_MAX_PAIRS)
            return jf_fail(jf, "%s.pairs: expected an array of at most %d [a, b] pairs", where,
                           PSEQ_SENSOR_MAX_PAIRS);
        s->pair_count = (uint32_t)json_array_size(pairs);
        for (uint32_t p = 0; p < s->pair_count; p++) {
            const json_t *e = json_array_get(pairs, p);
            if (!json_is_array(e) || json_array_size(e) != 2 || !json_is_integer(json_array_get(e, 0)) ||
                !json_is_integer(json_array_get(e, 1)))
                return jf_fail(jf, "%s.pairs[%u]: expected [a, b], two readout indices", where, p);
            for (int k = 0; k < 2; k++) {
                json_int_t v = json_integer_value(json_array_get(e, k));
                if (v < 0 || v >= (json_int_t)s->readout_count)
                    return jf_fail(jf, "%s.pairs[%u]: readout %lld does not exist", where, p, (long long)v);
                s->pairs[p][k] = (uint8_t)v;
            }
        }
    }
    char m[512];
    if (pseq_sensor_validate(s, m))
        return jf_fail(jf, "%s: %s", where, m);
    return 0;
}

static int band_from_name(const char *n, uint32_t *band)
{
    static const char *const names[] = { "mono", "red", "green", "blue" };
    for (uint32_t b = 0; b < 4; b++)
        if (strcmp(n, names[b]) == 0) {
            *band = b;
            return 0;
        }
    return -1;
}

static int load_cameras(json_fields_t *jf, const json_t *arr, pseq_rig_t *rig)
{
    static const char *const keys[] = { "name", "band", "sensitivity", "rotation_deg", "rotation_axis",
                                        "center_offset_px", NULL };
    if (!json_is_array(arr) || json_array_size(arr) < 1 || json_array_size(arr) > PSEQ_RIG_MAX_CAMERAS)
        return jf_fail(jf, "cameras: expected an array of 1 to %d cameras", PSEQ_RIG_MAX_CAMERAS);
    rig->camera_count = (uint32_t)json_array_size(arr);
    for (uint32_t i = 0; i < rig->camera_count; i++) {
        const json_t *o = json_array_get(arr, i);
        pseq_rig_camera_t *c = &rig->cameras[i];
        char where[32];
        snprintf(where, sizeof where, "cameras[%u]", i);
        const char *name = NULL, *band = NULL;
        double deg = 0, axis[3] = { 0, 1, 0 }, off[2] = { 0, 0 }, sens = 0;
        if (jf_keys(jf, o, where, keys) || jf_string(jf, o, where, "name", 1, &name) ||
            jf_string(jf, o, where, "band", 1, &band) ||
            jf_number(jf, o, where, "sensitivity", 1, DBL_MIN, 1e30, &sens) ||
            jf_number(jf, o, where, "rotation_deg", 0, -180, 180, &deg) ||
            jf_numbers(jf, o, where, "rotation_axis", 0, 3, -1e6, 1e6, axis) ||
            jf_numbers(jf, o, where, "center_offset_px", 0, 2, -1e6, 1e6, off))
            return -1;
        memset(c, 0, sizeof *c);
        snprintf(c->name, sizeof c->name, "%s", name);
        if (band_from_name(band, &c->band))
            return jf_fail(jf, "%s.band: '%s' is not mono, red, green or blue", where, band);
        if (!(pseq_normalize3(axis) > 0))
            return jf_fail(jf, "%s.rotation_axis: must not be zero", where);
        c->sensitivity = sens;
        pseq_quat_from_axis_angle(axis, deg * PSEQ_PI / 180, c->rotation);
        c->center_offset_px[0] = off[0];
        c->center_offset_px[1] = off[1];
    }
    return 0;
}

pseq_result_t pseq_rig_parse(const char *text, const char *name, pseq_rig_t *rig, char message[512])
{
    json_fields_t jf = { name ? name : "rig", message };
    static const char *const keys[] = { "probeseq_rig", "name", "sensor", "compare", "optics", "cameras",
                                        "reference_camera", NULL };
    static const char *const optics_keys[] = { "sphere_radius_m", "viewing", "distance_m", "sphere_fill",
                                               "rim_exclude", NULL };
    message[0] = 0;
    pseq_rig_paper(rig);
    json_t *root = jf_parse(&jf, text);
    if (!root)
        return PSEQ_ERR_CORRUPT;
    long long version = 0, ref = rig->reference_camera;
    const char *title = NULL, *viewing = NULL;
    const json_t *v;
    int bad = jf_keys(&jf, root, "", keys) || jf_integer(&jf, root, "", "probeseq_rig", 1, 1, 1, &version) ||
              jf_string(&jf, root, "", "name", 0, &title);
    if (!bad && (v = json_object_get(root, "sensor")))
        bad = load_sensor(&jf, v, "sensor", &rig->sensor);
    if (!bad && (v = json_object_get(root, "compare")))
        bad = load_sensor(&jf, v, "compare", &rig->compare);
    if (!bad && (v = json_object_get(root, "optics")))
        bad = jf_keys(&jf, v, "optics", optics_keys) ||
              jf_number(&jf, v, "optics", "sphere_radius_m", 0, 1e-6, 100, &rig->sphere_radius_m) ||
              jf_string(&jf, v, "optics", "viewing", 0, &viewing) ||
              jf_number(&jf, v, "optics", "distance_m", 0, 1e-6, 1e6, &rig->distance_m) ||
              jf_number(&jf, v, "optics", "sphere_fill", 0, 0.01, 1, &rig->sphere_fill) ||
              jf_number(&jf, v, "optics", "rim_exclude", 0, 0, 0.49, &rig->rim_exclude);
    if (!bad && viewing) {
        if (strcmp(viewing, "orthographic") == 0)
            rig->viewing = PSEQ_VIEW_ORTHOGRAPHIC;
        else if (strcmp(viewing, "perspective") == 0)
            rig->viewing = PSEQ_VIEW_PERSPECTIVE;
        else
            bad = jf_fail(&jf, "optics.viewing: '%s' is not orthographic or perspective", viewing);
    }
    if (!bad && (v = json_object_get(root, "cameras")))
        bad = load_cameras(&jf, v, rig);
    if (!bad)
        bad = jf_integer(&jf, root, "", "reference_camera", 0, 0, PSEQ_RIG_MAX_CAMERAS - 1, &ref);
    if (!bad && title)
        snprintf(rig->name, sizeof rig->name, "%s", title);
    rig->reference_camera = (uint32_t)ref;
    json_decref(root);
    char m[512];
    if (!bad && pseq_rig_validate(rig, m))
        bad = jf_fail(&jf, "%s", m);
    return bad ? PSEQ_ERR_CORRUPT : PSEQ_OK;
}

pseq_result_t pseq_rig_load(const char *path, pseq_rig_t *rig, char message[512])
{
    json_fields_t jf = { path, message };
    char *text = jf_slurp(&jf, path, RIG_MAX_FILE_BYTES);
    if (!text)
        return PSEQ_ERR_IO;
    pseq_result_t rc = pseq_rig_parse(text, path, rig, message);
    free(text);
    return rc;
}
