/* scene_load.c — reading a simulator scene file (spec/sim-scene.md §2–3)
 * into the immutable form the tracer uses. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/imageio/image_io.h"
#include "libformat/util/json_fields.h"
#include "libformat/util/vecmath.h"
#include "scene_internal.h"

#define SCENE_MAX_FILE_BYTES (16u << 20)
#define SCENE_MAX_OBJECTS 4096
#define SCENE_MAX_ENV_SIDE 16384
#define BIG 1e6 /* metres: anything farther is a typo */

static void grow(double lo[3], double hi[3], const double p[3])
{
    for (int k = 0; k < 3; k++) {
        lo[k] = fmin(lo[k], p[k]);
        hi[k] = fmax(hi[k], p[k]);
    }
}

static int read_albedo(json_fields_t *jf, const json_t *o, const char *where, const char *key, int required,
                       const double def[3], float out[3])
{
    double a[3] = { def[0], def[1], def[2] };
    if (jf_numbers(jf, o, where, key, required, 3, 0, 1, a))
        return -1;
    for (int k = 0; k < 3; k++)
        out[k] = (float)a[k];
    return 0;
}

static int unit(json_fields_t *jf, const char *where, const char *key, double v[3])
{
    if (!(pseq_normalize3(v) > 1e-12))
        return jf_fail(jf, "%s.%s: must not be the zero vector", where, key);
    return 0;
}

static int load_rect(json_fields_t *jf, const json_t *o, const char *where, scene_object_t *ob, double lo[3],
                     double hi[3])
{
    static const char *const keys[] = { "type", "name", "center", "u", "v", "albedo", NULL };
    if (jf_keys(jf, o, where, keys) || jf_numbers(jf, o, where, "center", 1, 3, -BIG, BIG, ob->g.rect.center) ||
        jf_numbers(jf, o, where, "u", 1, 3, -BIG, BIG, ob->g.rect.u) ||
        jf_numbers(jf, o, where, "v", 1, 3, -BIG, BIG, ob->g.rect.v) ||
        read_albedo(jf, o, where, "albedo", 1, (double[3]){ 0, 0, 0 }, ob->albedo))
        return -1;
    double *u = ob->g.rect.u, *v = ob->g.rect.v;
    double lu = pseq_length3(u), lv = pseq_length3(v);
    if (!(lu > 0 && lv > 0))
        return jf_fail(jf, "%s: u and v must not be zero", where);
    if (fabs(pseq_dot3(u, v)) > 1e-6 * lu * lv)
        return jf_fail(jf, "%s: u and v must be perpendicular", where);
    pseq_cross3(u, v, ob->g.rect.normal);
    pseq_normalize3(ob->g.rect.normal);
    /* |q·u| ≤ |u|² tests the half extent without dividing. */
    ob->g.rect.uu = lu * lu;
    ob->g.rect.vv = lv * lv;
    for (int i = -1; i <= 1; i += 2)
        for (int j = -1; j <= 1; j += 2) {
            double p[3];
            for (int k = 0; k < 3; k++)
                p[k] = ob->g.rect.center[k] + i * u[k] + j * v[k];
            grow(lo, hi, p);
        }
    return 0;
}

static int load_box(json_fields_t *jf, const json_t *o, const char *where, scene_object_t *ob, double lo[3],
                    double hi[3])
{
    static const char *const keys[] = { "type", "name", "min", "max", "albedo", NULL };
    if (jf_keys(jf, o, where, keys) || jf_numbers(jf, o, where, "min", 1, 3, -BIG, BIG, ob->g.box.lo) ||
        jf_numbers(jf, o, where, "max", 1, 3, -BIG, BIG, ob->g.box.hi) ||
        read_albedo(jf, o, where, "albedo", 1, (double[3]){ 0, 0, 0 }, ob->albedo))
        return -1;
    for (int k = 0; k < 3; k++)
        if (!(ob->g.box.lo[k] < ob->g.box.hi[k]))
            return jf_fail(jf, "%s: min must be below max in every coordinate", where);
    grow(lo, hi, ob->g.box.lo);
    grow(lo, hi, ob->g.box.hi);
    return 0;
}

static int load_sphere(json_fields_t *jf, const json_t *o, const char *where, scene_object_t *ob, double lo[3],
                       double hi[3])
{
    static const char *const keys[] = { "type", "name", "center", "radius", "albedo", NULL };
    if (jf_keys(jf, o, where, keys) || jf_numbers(jf, o, where, "center", 1, 3, -BIG, BIG, ob->g.sphere.center) ||
        jf_number(jf, o, where, "radius", 1, DBL_MIN, BIG, &ob->g.sphere.radius) ||
        read_albedo(jf, o, where, "albedo", 1, (double[3]){ 0, 0, 0 }, ob->albedo))
        return -1;
    double r = ob->g.sphere.radius, *c = ob->g.sphere.center;
    grow(lo, hi, (double[3]){ c[0] - r, c[1] - r, c[2] - r });
    grow(lo, hi, (double[3]){ c[0] + r, c[1] + r, c[2] + r });
    return 0;
}

static int load_projector(json_fields_t *jf, const json_t *o, const char *where, scene_object_t *ob, double lo[3],
                          double hi[3])
{
    static const char *const keys[] = { "type", "name", "position", "aim", "bar_direction", "emitter_size",
                                        "radiance", "grating_distance", "grating_size", "period", "open_fraction",
                                        "phase", "grating_albedo", "housing_albedo", "housing_depth", NULL };
    scene_projector_t *pr = &ob->g.projector;
    double esize[2], gsize[2], rad[3];
    pr->open_fraction = 0.5;
    pr->phase = 0;
    pr->depth = 0.02;
    if (jf_keys(jf, o, where, keys) || jf_numbers(jf, o, where, "position", 1, 3, -BIG, BIG, pr->position) ||
        jf_numbers(jf, o, where, "aim", 1, 3, -BIG, BIG, pr->a) ||
        jf_numbers(jf, o, where, "bar_direction", 1, 3, -BIG, BIG, pr->b) ||
        jf_numbers(jf, o, where, "emitter_size", 1, 2, DBL_MIN, BIG, esize) ||
        jf_numbers(jf, o, where, "radiance", 1, 3, 0, FLT_MAX, rad) ||
        jf_number(jf, o, where, "grating_distance", 1, DBL_MIN, BIG, &pr->distance) ||
        jf_numbers(jf, o, where, "grating_size", 1, 2, DBL_MIN, BIG, gsize) ||
        jf_number(jf, o, where, "period", 1, DBL_MIN, BIG, &pr->period) ||
        jf_number(jf, o, where, "open_fraction", 0, DBL_MIN, 1 - DBL_EPSILON, &pr->open_fraction) ||
        jf_number(jf, o, where, "phase", 0, -BIG, BIG, &pr->phase) ||
        jf_number(jf, o, where, "housing_depth", 0, 0, BIG, &pr->depth) ||
        read_albedo(jf, o, where, "grating_albedo", 0, (double[3]){ 0.1, 0.1, 0.1 }, pr->grating_albedo) ||
        read_albedo(jf, o, where, "housing_albedo", 0, (double[3]){ 0.08, 0.08, 0.08 }, pr->housing_albedo) ||
        unit(jf, where, "aim", pr->a))
        return -1;
    /* Gram–Schmidt: the bars lie in the grating plane. */
    double ab = pseq_dot3(pr->a, pr->b);
    for (int k = 0; k < 3; k++)
        pr->b[k] -= ab * pr->a[k];
    if (!(pseq_normalize3(pr->b) > 1e-9))
        return jf_fail(jf, "%s.bar_direction: must not be parallel to aim", where);
    pseq_cross3(pr->a, pr->b, pr->c);
    for (int k = 0; k < 3; k++)
        pr->radiance[k] = (float)rad[k];
    pr->emitter_half[0] = esize[0] / 2;
    pr->emitter_half[1] = esize[1] / 2;
    pr->grating_half[0] = gsize[0] / 2;
    pr->grating_half[1] = gsize[1] / 2;
    if (pr->emitter_half[0] > pr->grating_half[0] || pr->emitter_half[1] > pr->grating_half[1])
        return jf_fail(jf, "%s: the emitter must fit inside the housing (emitter_size <= grating_size)", where);
    for (int i = -1; i <= 1; i += 2)
        for (int j = -1; j <= 1; j += 2)
            for (int g = 0; g < 2; g++) {
                double p[3], gamma = g ? pr->distance : -pr->depth;
                for (int k = 0; k < 3; k++)
                    p[k] = pr->position[k] + i * pr->grating_half[0] * pr->c[k] + j * pr->grating_half[1] * pr->b[k] +
                           gamma * pr->a[k];
                grow(lo, hi, p);
            }
    memcpy(ob->albedo, pr->housing_albedo, sizeof ob->albedo);
    return 0;
}

/* Returns PSEQ_OK, PSEQ_ERR_CORRUPT for a bad field, or the image reader's code. */
static pseq_result_t load_environment(json_fields_t *jf, const json_t *e, const char *base_dir,
                                      scene_environment_t *env)
{
    static const char *const keys[] = { "file", "color", "scale", "rotate_deg", NULL };
    const char *file = NULL;
    double color[3] = { 0, 0, 0 }, scale = 1, rot = 0;
    if (jf_keys(jf, e, "environment", keys) || jf_string(jf, e, "environment", "file", 0, &file) ||
        jf_numbers(jf, e, "environment", "color", 0, 3, 0, FLT_MAX, color) ||
        jf_number(jf, e, "environment", "scale", 0, DBL_MIN, 1e30, &scale) ||
        jf_number(jf, e, "environment", "rotate_deg", 0, -1e6, 1e6, &rot))
        return PSEQ_ERR_CORRUPT;
    int has_color = json_object_get(e, "color") != NULL;
    if (!!file == has_color) {
        jf_fail(jf, "environment: give exactly one of file and color");
        return PSEQ_ERR_CORRUPT;
    }
    env->cos_rot = cos(-rot * PSEQ_PI / 180);
    env->sin_rot = sin(-rot * PSEQ_PI / 180);
    if (has_color) {
        for (int k = 0; k < 3; k++)
            env->color[k] = (float)(color[k] * scale);
    } else {
        char path[4096];
        if (file[0] == '/' || !base_dir || !*base_dir)
            snprintf(path, sizeof path, "%s", file);
        else
            snprintf(path, sizeof path, "%s/%s", base_dir, file);
        pseq_raster_t img = { 0 };
        char msg[512];
        pseq_result_t rc = pseq_raster_read(path, 3, SCENE_MAX_ENV_SIDE, &img, msg);
        if (rc) {
            jf_fail(jf, "environment.file: %s", msg);
            return rc;
        }
        size_t n = (size_t)img.width * img.height * 3;
        for (size_t i = 0; i < n; i++) {
            float v = img.pixels[i];
            img.pixels[i] = isfinite(v) && v > 0 ? (float)(v * scale) : 0.0f;
        }
        env->width = img.width;
        env->height = img.height;
        env->pixels = img.pixels;
    }
    scene_env_project_sh(env);
    return PSEQ_OK;
}

static int load_object(json_fields_t *jf, const json_t *o, size_t i, scene_object_t *ob, double lo[3], double hi[3])
{
    char where[48];
    snprintf(where, sizeof where, "objects[%zu]", i);
    const char *type = NULL, *name = NULL;
    if (!json_is_object(o))
        return jf_fail(jf, "%s: expected an object", where);
    if (jf_string(jf, o, where, "type", 1, &type) || jf_string(jf, o, where, "name", 0, &name))
        return -1;
    snprintf(ob->name, sizeof ob->name, "%s", name ? name : type);
    if (strcmp(type, "rect") == 0) {
        ob->type = SCENE_RECT;
        return load_rect(jf, o, where, ob, lo, hi);
    } else if (strcmp(type, "box") == 0) {
        ob->type = SCENE_BOX;
        return load_box(jf, o, where, ob, lo, hi);
    } else if (strcmp(type, "sphere") == 0) {
        ob->type = SCENE_SPHERE;
        return load_sphere(jf, o, where, ob, lo, hi);
    } else if (strcmp(type, "projector") == 0) {
        ob->type = SCENE_PROJECTOR;
        return load_projector(jf, o, where, ob, lo, hi);
    }
    return jf_fail(jf, "%s.type: '%s' is not rect, box, sphere or projector", where, type);
}

pseq_result_t pseq_scene_parse(const char *text, const char *base_dir, const char *name, pseq_scene_t **out,
                               char message[512])
{
    json_fields_t jf = { name ? name : "scene", message };
    *out = NULL;
    message[0] = 0;
    json_t *root = jf_parse(&jf, text);
    if (!root)
        return PSEQ_ERR_CORRUPT;
    pseq_scene_t *s = calloc(1, sizeof *s);
    if (!s) {
        json_decref(root);
        jf_fail(&jf, "out of memory");
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    pseq_result_t rc = PSEQ_ERR_CORRUPT;
    static const char *const keys[] = { "probeseq_scene", "name", "environment", "path", "objects", NULL };
    static const char *const path_keys[] = { "start", "end", NULL };
    long long version = 0;
    const char *title = NULL;
    const json_t *path = json_object_get(root, "path");
    const json_t *objects = json_object_get(root, "objects");
    for (int k = 0; k < 3; k++) {
        s->lo[k] = INFINITY;
        s->hi[k] = -INFINITY;
    }
    if (jf_keys(&jf, root, "", keys) || jf_integer(&jf, root, "", "probeseq_scene", 1, 1, 1, &version) ||
        jf_string(&jf, root, "", "name", 0, &title))
        goto fail;
    if (!json_object_get(root, "environment")) {
        jf_fail(&jf, "environment: missing");
        goto fail;
    }
    if (!path) {
        jf_fail(&jf, "path: missing");
        goto fail;
    }
    if (jf_keys(&jf, path, "path", path_keys) || jf_numbers(&jf, path, "path", "start", 1, 3, -BIG, BIG, s->path_start) ||
        jf_numbers(&jf, path, "path", "end", 1, 3, -BIG, BIG, s->path_end))
        goto fail;
    if (objects && !json_is_array(objects)) {
        jf_fail(&jf, "objects: expected an array");
        goto fail;
    }
    s->count = objects ? json_array_size(objects) : 0;
    if (s->count > SCENE_MAX_OBJECTS) {
        jf_fail(&jf, "objects: more than %d", SCENE_MAX_OBJECTS);
        rc = PSEQ_ERR_LIMIT;
        goto fail;
    }
    s->objects = calloc(s->count ? s->count : 1, sizeof *s->objects);
    if (!s->objects) {
        jf_fail(&jf, "out of memory");
        rc = PSEQ_ERR_OUT_OF_MEMORY;
        goto fail;
    }
    for (size_t i = 0; i < s->count; i++)
        if (load_object(&jf, json_array_get(objects, i), i, &s->objects[i], s->lo, s->hi))
            goto fail;
    /* Last: the environment may be a large image. */
    rc = load_environment(&jf, json_object_get(root, "environment"), base_dir, &s->env);
    if (rc)
        goto fail;
    snprintf(s->name, sizeof s->name, "%s", title ? title : "");
    if (s->count == 0)
        for (int k = 0; k < 3; k++)
            s->lo[k] = s->hi[k] = 0;
    json_decref(root);
    *out = s;
    return PSEQ_OK;
fail:
    json_decref(root);
    pseq_scene_free(&s);
    return rc;
}

pseq_result_t pseq_scene_load(const char *path, pseq_scene_t **out, char message[512])
{
    json_fields_t jf = { path, message };
    *out = NULL;
    message[0] = 0;
    char *text = jf_slurp(&jf, path, SCENE_MAX_FILE_BYTES);
    if (!text)
        return PSEQ_ERR_IO;
    char dir[4096];
    snprintf(dir, sizeof dir, "%s", path);
    char *slash = strrchr(dir, '/');
    if (slash)
        *slash = 0;
    else
        snprintf(dir, sizeof dir, ".");
    pseq_result_t rc = pseq_scene_parse(text, dir, path, out, message);
    free(text);
    return rc;
}

void pseq_scene_free(pseq_scene_t **s)
{
    if (!s || !*s)
        return;
    free((*s)->env.pixels);
    free((*s)->objects);
    free(*s);
    *s = NULL;
}
