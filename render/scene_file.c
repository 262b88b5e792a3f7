/* scene_file.c — reading the scene file of `pseq render` (spec/scene.md)
 * with the strict JSON field readers shared with the simulator's files. */
#include <libgen.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/archive/pseq_archive.h"
#include "libformat/imageio/image_io.h"
#include "libformat/util/json_fields.h"
#include "libformat/util/vecmath.h"
#include "env_internal.h"
#include "scene_file.h"

#define SCENE_MAX_BYTES (64u << 20)
#define SCENE_MAX_ITEMS 100000

typedef struct ctx {
    json_fields_t jf;
    char dir[PATH_MAX];
    scene_file_t *sf;
    char **material_names;
    uint32_t *material_ids;
    size_t material_count;
    double axis[3]; /* the light's capture axis in the scene, for "path" motion */
} ctx_t;

/* A file named in the scene, relative to the scene file's folder. */
static void resolve(const ctx_t *c, const char *name, char out[PATH_MAX])
{
    int n = name[0] == '/' || !c->dir[0] ? snprintf(out, PATH_MAX, "%s", name)
                                          : snprintf(out, PATH_MAX, "%s/%s", c->dir, name);
    if (n >= PATH_MAX) /* too long to name: leave a path that cannot open */
        out[0] = 0;
}

/* A light's container taken from an archive by its id (spec/scene.md §2):
 * the archive folder is relative to the scene file's, like "file". */
static int archive_file(ctx_t *c, const char *archive, const char *id, char out[PATH_MAX])
{
    char dir[PATH_MAX], *path = NULL;
    resolve(c, archive, dir);
    pseq_archive_t *a = NULL;
    pseq_result_t rc = pseq_archive_open(&a, dir, 0);
    if (!rc)
        rc = pseq_archive_resolve(a, id, &path);
    int failed = rc ? jf_fail(&c->jf, "light.archive: %s", pseq_archive_message(a)) : 0;
    if (!rc && snprintf(out, PATH_MAX, "%s", path) >= PATH_MAX)
        out[0] = 0;
    free(path);
    pseq_archive_close(&a);
    return failed;
}

/* Keep the name of a file the scene reads, so that no output may replace it. */
static int remember_input(ctx_t *c, const char *full)
{
    scene_file_t *sf = c->sf;
    char **grown = realloc(sf->inputs, (sf->input_count + 1) * sizeof *grown);
    char *copy = strdup(full);
    if (!grown || !copy) {
        free(copy);
        if (grown)
            sf->inputs = grown;
        return jf_fail(&c->jf, "out of memory");
    }
    sf->inputs = grown;
    sf->inputs[sf->input_count++] = copy;
    return 0;
}

/* An optional placement: scale (number or 3 numbers), then rotate
 * [axis x, y, z, degrees], then translate, as a 3×4 matrix. */
static int transform(ctx_t *c, const json_t *o, const char *where, double m[12], int *uniform)
{
    double t[3] = { 0, 0, 0 }, r[4] = { 0, 1, 0, 0 }, s[3] = { 1, 1, 1 };
    if (jf_numbers(&c->jf, o, where, "translate", 0, 3, -1e9, 1e9, t) ||
        jf_numbers(&c->jf, o, where, "rotate", 0, 4, -1e9, 1e9, r))
        return -1;
    const json_t *js = json_object_get(o, "scale");
    *uniform = 1;
    if (js && json_is_array(js)) {
        if (jf_numbers(&c->jf, o, where, "scale", 1, 3, 1e-9, 1e9, s))
            return -1;
        *uniform = s[0] == s[1] && s[1] == s[2];
    } else if (js) {
        if (jf_number(&c->jf, o, where, "scale", 1, 1e-9, 1e9, &s[0]))
            return -1;
        s[1] = s[2] = s[0];
    }
    double axis[3] = { r[0], r[1], r[2] }, q[4], rm[9];
    if (!(pseq_normalize3(axis) > 0))
        return jf_fail(&c->jf, "%s%srotate: the axis must not be zero", where, *where ? "." : "");
    pseq_quat_from_axis_angle(axis, r[3] * PSEQ_PI / 180, q);
    pseq_quat_to_matrix(q, rm);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++)
            m[4 * i + j] = rm[3 * i + j] * s[j];
        m[4 * i + 3] = t[i];
    }
    return 0;
}

static int color(ctx_t *c, const json_t *o, const char *where, float out[3], int required, float def)
{
    double v[3] = { def, def, def };
    if (jf_numbers(&c->jf, o, where, "color", required, 3, 0, 1, v))
        return -1;
    for (int i = 0; i < 3; i++)
        out[i] = (float)v[i];
    return 0;
}

static int materials(ctx_t *c, const json_t *root)
{
    const json_t *ms = json_object_get(root, "materials");
    if (!ms)
        return jf_fail(&c->jf, "materials: missing (objects need at least one)");
    if (!json_is_object(ms))
        return jf_fail(&c->jf, "materials: expected an object of named materials");
    size_t n = json_object_size(ms);
    if (n > SCENE_MAX_ITEMS)
        return jf_fail(&c->jf, "materials: more than %d", SCENE_MAX_ITEMS);
    c->material_names = calloc(n ? n : 1, sizeof *c->material_names);
    c->material_ids = calloc(n ? n : 1, sizeof *c->material_ids);
    if (!c->material_names || !c->material_ids)
        return jf_fail(&c->jf, "out of memory");
    const char *name;
    const json_t *m;
    json_object_foreach((json_t *)ms, name, m)
    {
        char where[300];
        snprintf(where, sizeof where, "materials.%s", name);
        static const char *const keys[] = { "type", "color", "roughness", NULL };
        const char *type;
        if (!json_is_object(m))
            return jf_fail(&c->jf, "%s: expected an object", where);
        if (jf_keys(&c->jf, m, where, keys) || jf_string(&c->jf, m, where, "type", 1, &type))
            return -1;
        pseq_material_t mat = { 0 };
        if (strcmp(type, "diffuse") == 0)
            mat.type = PSEQ_MATERIAL_DIFFUSE;
        else if (strcmp(type, "mirror") == 0)
            mat.type = PSEQ_MATERIAL_MIRROR;
        else if (strcmp(type, "glossy") == 0)
            mat.type = PSEQ_MATERIAL_GLOSSY;
        else
            return jf_fail(&c->jf, "%s.type: '%s' is none of diffuse, mirror, glossy", where, type);
        if (color(c, m, where, mat.color, 0, mat.type == PSEQ_MATERIAL_DIFFUSE ? 0.8f : 0.95f))
            return -1;
        double rough = 0.2;
        if (json_object_get(m, "roughness") && mat.type != PSEQ_MATERIAL_GLOSSY)
            return jf_fail(&c->jf, "%s.roughness: only glossy materials have one", where);
        if (jf_number(&c->jf, m, where, "roughness", 0, 1e-4, 1, &rough))
            return -1;
        mat.roughness = (float)rough;
        size_t k = c->material_count;
        if (pseq_render_scene_add_material(c->sf->scene, &mat, &c->material_ids[k]))
            return jf_fail(&c->jf, "%s: not a valid material", where);
        c->material_names[k] = strdup(name);
        if (!c->material_names[k])
            return jf_fail(&c->jf, "out of memory");
        c->material_count++;
    }
    return 0;
}

static int find_material(ctx_t *c, const json_t *o, const char *where, uint32_t *id)
{
    const char *name;
    if (jf_string(&c->jf, o, where, "material", 1, &name))
        return -1;
    for (size_t i = 0; i < c->material_count; i++)
        if (strcmp(c->material_names[i], name) == 0) {
            *id = c->material_ids[i];
            return 0;
        }
    return jf_fail(&c->jf, "%s.material: no material named '%s'", where, name);
}

/* "motion": [{"frames": [a, b], "path": [z0, z1]} | {"frames": [a, b], "translate": [[..], [..]]}, ...] */
static int motion(ctx_t *c, const json_t *o, const char *where, pseq_motion_key_t **keys, size_t *count)
{
    *keys = NULL;
    *count = 0;
    const json_t *ms = json_object_get(o, "motion");
    if (!ms)
        return 0;
    if (!json_is_array(ms) || json_array_size(ms) == 0 || json_array_size(ms) > SCENE_MAX_ITEMS)
        return jf_fail(&c->jf, "%s.motion: expected a non-empty array of segments", where);
    size_t n = json_array_size(ms);
    pseq_motion_key_t *k = calloc(3 * n, sizeof *k);
    if (!k)
        return jf_fail(&c->jf, "out of memory");
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
        const json_t *seg = json_array_get(ms, i);
        char w[320];
        snprintf(w, sizeof w, "%s.motion[%zu]", where, i);
        static const char *const keys_allowed[] = { "frames", "path", "translate", NULL };
        double fr[2], a[3], b[3];
        if (!json_is_object(seg) || jf_keys(&c->jf, seg, w, keys_allowed) ||
            jf_numbers(&c->jf, seg, w, "frames", 1, 2, -1e15, 1e15, fr))
            goto bad;
        if (fr[0] != floor(fr[0]) || fr[1] != floor(fr[1]) || fr[1] < fr[0]) {
            jf_fail(&c->jf, "%s.frames: two whole frame numbers, first <= last", w);
            goto bad;
        }
        const json_t *path = json_object_get(seg, "path"), *tr = json_object_get(seg, "translate");
        if (!!path == !!tr) {
            jf_fail(&c->jf, "%s: give exactly one of 'path' and 'translate'", w);
            goto bad;
        }
        if (path) {
            double z[2];
            if (jf_numbers(&c->jf, seg, w, "path", 1, 2, -1e9, 1e9, z))
                goto bad;
            for (int j = 0; j < 3; j++) { /* metres along the light's capture axis */
                a[j] = z[0] * c->axis[j];
                b[j] = z[1] * c->axis[j];
            }
        } else {
            if (!json_is_array(tr) || json_array_size(tr) != 2) {
                jf_fail(&c->jf, "%s.translate: expected [[x, y, z], [x, y, z]]", w);
                goto bad;
            }
            json_t *wrap = json_pack("{s:O,s:O}", "from", json_array_get(tr, 0), "to", json_array_get(tr, 1));
            int rc = !wrap || jf_numbers(&c->jf, wrap, w, "from", 1, 3, -1e9, 1e9, a) ||
                     jf_numbers(&c->jf, wrap, w, "to", 1, 3, -1e9, 1e9, b);
            json_decref(wrap);
            if (rc) {
                jf_fail(&c->jf, "%s.translate: expected [[x, y, z], [x, y, z]] of numbers", w);
                goto bad;
            }
        }
        int64_t f0 = (int64_t)fr[0], f1 = (int64_t)fr[1];
        if (m && f0 <= k[m - 1].frame) {
            jf_fail(&c->jf, "%s.frames: segments must follow each other without overlap", w);
            goto bad;
        }
        /* hold the last position until the frame before this segment */
        if (m && f0 - 1 > k[m - 1].frame) {
            k[m] = k[m - 1];
            k[m].frame = f0 - 1;
            m++;
        }
        k[m].frame = f0;
        memcpy(k[m].translate, a, sizeof a);
        m++;
        if (f1 > f0) {
            k[m].frame = f1;
            memcpy(k[m].translate, b, sizeof b);
            m++;
        }
    }
    *keys = k;
    *count = m;
    return 0;
bad:
    free(k);
    return -1;
}

static int objects(ctx_t *c, const json_t *root)
{
    const json_t *os = json_object_get(root, "objects");
    if (!os)
        return 0;
    if (!json_is_array(os) || json_array_size(os) > SCENE_MAX_ITEMS)
        return jf_fail(&c->jf, "objects: expected an array");
    size_t n = json_array_size(os);
    c->sf->object_names = calloc(n ? n : 1, sizeof *c->sf->object_names);
    if (!c->sf->object_names)
        return jf_fail(&c->jf, "out of memory");
    for (size_t i = 0; i < n; i++) {
        const json_t *o = json_array_get(os, i);
        char where[64];
        snprintf(where, sizeof where, "objects[%zu]", i);
        if (!json_is_object(o))
            return jf_fail(&c->jf, "%s: expected an object", where);
        const char *type, *name = "";
        if (jf_string(&c->jf, o, where, "type", 1, &type) || jf_string(&c->jf, o, where, "name", 0, &name))
            return -1;
        pseq_shape_t sh;
        memset(&sh, 0, sizeof sh);
        pseq_mesh_t mesh;
        memset(&mesh, 0, sizeof mesh);
        const char *common[] = { "type", "name", "material", "translate", "rotate", "scale", "motion" };
        const char *extra[8] = { NULL };
        if (strcmp(type, "sphere") == 0) {
            sh.type = PSEQ_SHAPE_SPHERE;
            extra[0] = "center", extra[1] = "radius";
        } else if (strcmp(type, "rectangle") == 0) {
            sh.type = PSEQ_SHAPE_RECTANGLE;
            extra[0] = "center", extra[1] = "u", extra[2] = "v";
        } else if (strcmp(type, "box") == 0) {
            sh.type = PSEQ_SHAPE_BOX;
            extra[0] = "center", extra[1] = "size";
        } else if (strcmp(type, "cylinder") == 0) {
            sh.type = PSEQ_SHAPE_CYLINDER;
            extra[0] = "center", extra[1] = "axis", extra[2] = "radius", extra[3] = "height", extra[4] = "caps";
        } else if (strcmp(type, "mesh") == 0) {
            sh.type = PSEQ_SHAPE_MESH;
            extra[0] = "file";
        } else {
            return jf_fail(&c->jf, "%s.type: '%s' is none of sphere, rectangle, box, cylinder, mesh", where, type);
        }
        const char *allowed[16];
        size_t na = 0;
        for (size_t k = 0; k < sizeof common / sizeof common[0]; k++)
            allowed[na++] = common[k];
        for (size_t k = 0; extra[k]; k++)
            allowed[na++] = extra[k];
        allowed[na] = NULL;
        if (jf_keys(&c->jf, o, where, allowed))
            return -1;
        uint32_t mat = 0;
        double m[12];
        int uniform;
        if (find_material(c, o, where, &mat) || transform(c, o, where, m, &uniform))
            return -1;
        double half[3], size[3];
        switch (sh.type) {
        case PSEQ_SHAPE_SPHERE:
            if (jf_numbers(&c->jf, o, where, "center", 0, 3, -1e9, 1e9, sh.center) ||
                jf_number(&c->jf, o, where, "radius", 1, 1e-12, 1e9, &sh.radius))
                return -1;
            break;
        case PSEQ_SHAPE_RECTANGLE:
            if (jf_numbers(&c->jf, o, where, "center", 0, 3, -1e9, 1e9, sh.center) ||
                jf_numbers(&c->jf, o, where, "u", 1, 3, -1e9, 1e9, sh.half_u) ||
                jf_numbers(&c->jf, o, where, "v", 1, 3, -1e9, 1e9, sh.half_v))
                return -1;
            pseq_cross3(sh.half_u, sh.half_v, half);
            if (!(pseq_length3(half) > 0))
                return jf_fail(&c->jf, "%s: u and v must span a rectangle", where);
            break;
        case PSEQ_SHAPE_BOX:
            if (jf_numbers(&c->jf, o, where, "center", 0, 3, -1e9, 1e9, sh.center) ||
                jf_numbers(&c->jf, o, where, "size", 1, 3, 1e-12, 1e9, size))
                return -1;
            for (int k = 0; k < 3; k++)
                sh.half_size[k] = size[k] / 2;
            break;
        case PSEQ_SHAPE_CYLINDER:
            sh.axis[1] = 1;
            sh.caps = 1;
            if (jf_numbers(&c->jf, o, where, "center", 0, 3, -1e9, 1e9, sh.center) ||
                jf_numbers(&c->jf, o, where, "axis", 0, 3, -1e9, 1e9, sh.axis) ||
                jf_number(&c->jf, o, where, "radius", 1, 1e-12, 1e9, &sh.radius) ||
                jf_number(&c->jf, o, where, "height", 1, 1e-12, 1e9, &sh.height) ||
                jf_bool(&c->jf, o, where, "caps", &sh.caps))
                return -1;
            if (!(pseq_normalize3(sh.axis) > 0))
                return jf_fail(&c->jf, "%s.axis: must not be zero", where);
            break;
        default: {
            const char *file;
            char full[PATH_MAX], msg[256];
            if (jf_string(&c->jf, o, where, "file", 1, &file))
                return -1;
            resolve(c, file, full);
            if (remember_input(c, full))
                return -1;
            if (pseq_obj_load(full, &mesh, msg))
                return jf_fail(&c->jf, "%s.file: %s", where, msg);
            sh.vertices = mesh.vertices;
            sh.normals = mesh.normals;
            sh.vertex_count = mesh.vertex_count;
            sh.triangles = mesh.triangles;
            sh.triangle_count = mesh.triangle_count;
            break;
        }
        }
        if ((sh.type == PSEQ_SHAPE_SPHERE || sh.type == PSEQ_SHAPE_CYLINDER) && !uniform) {
            pseq_mesh_free(&mesh);
            return jf_fail(&c->jf, "%s.scale: a %s takes one uniform scale", where, type);
        }
        pseq_motion_key_t *keys;
        size_t nk;
        if (motion(c, o, where, &keys, &nk)) {
            pseq_mesh_free(&mesh);
            return -1;
        }
        pseq_result_t rc = pseq_render_scene_add_object(c->sf->scene, &sh, m, mat, keys, nk, NULL);
        free(keys);
        pseq_mesh_free(&mesh);
        if (rc)
            return jf_fail(&c->jf, "%s: %s", where,
                           rc == PSEQ_ERR_OUT_OF_MEMORY ? "out of memory" : "not a valid shape (degenerate or NaN)");
        c->sf->object_names[i] = strdup(name);
        if (!c->sf->object_names[i])
            return jf_fail(&c->jf, "out of memory");
        c->sf->object_count = i + 1;
    }
    return 0;
}

static int camera(ctx_t *c, const json_t *root)
{
    const json_t *o = json_object_get(root, "camera");
    if (!o || !json_is_object(o))
        return jf_fail(&c->jf, "camera: missing (an object)");
    static const char *const keys[] = { "type", "position", "look_at", "up", "fov", "height_m", "width", "height",
                                        NULL };
    const char *type = "perspective";
    pseq_camera_desc_t d = { PSEQ_CAMERA_PERSPECTIVE, { 0, 0, 1 }, { 0, 0, 0 }, { 0, 1, 0 }, 40, 1, 0, 0 };
    long long w = 0, h = 0;
    if (jf_keys(&c->jf, o, "camera", keys) || jf_string(&c->jf, o, "camera", "type", 0, &type))
        return -1;
    if (strcmp(type, "orthographic") == 0)
        d.type = PSEQ_CAMERA_ORTHOGRAPHIC;
    else if (strcmp(type, "perspective") != 0)
        return jf_fail(&c->jf, "camera.type: '%s' is neither perspective nor orthographic", type);
    if (json_object_get(o, "fov") && d.type != PSEQ_CAMERA_PERSPECTIVE)
        return jf_fail(&c->jf, "camera.fov: only perspective cameras have one (orthographic: height_m)");
    if (json_object_get(o, "height_m") && d.type != PSEQ_CAMERA_ORTHOGRAPHIC)
        return jf_fail(&c->jf, "camera.height_m: only orthographic cameras have one (perspective: fov)");
    if (jf_numbers(&c->jf, o, "camera", "position", 1, 3, -1e9, 1e9, d.position) ||
        jf_numbers(&c->jf, o, "camera", "look_at", 1, 3, -1e9, 1e9, d.look_at) ||
        jf_numbers(&c->jf, o, "camera", "up", 0, 3, -1e9, 1e9, d.up) ||
        jf_number(&c->jf, o, "camera", "fov", 0, 1e-3, 179, &d.fov_deg) ||
        jf_number(&c->jf, o, "camera", "height_m", d.type == PSEQ_CAMERA_ORTHOGRAPHIC, 1e-12, 1e9, &d.view_height_m) ||
        jf_integer(&c->jf, o, "camera", "width", 1, 1, 65536, &w) ||
        jf_integer(&c->jf, o, "camera", "height", 1, 1, 65536, &h))
        return -1;
    d.width = (uint32_t)w;
    d.height = (uint32_t)h;
    c->sf->camera = d;
    if (pseq_render_scene_set_camera(c->sf->scene, &d))
        return jf_fail(&c->jf, "camera: position, look_at and up do not give a view (same point, or up along it)");
    return 0;
}

static int light(ctx_t *c, const json_t *root, const char *mode_override)
{
    const json_t *o = json_object_get(root, "light");
    if (!o || !json_is_object(o))
        return jf_fail(&c->jf, "light: missing (an object naming a container with a probe volume)");
    static const char *const keys[] = { "file",      "volume",    "mode",   "probe",  "near",    "near_object",
                                        "translate", "rotate",    "scale",  "intensity", "tables", "sources",
                                        "archive",   "id",        NULL };
    const char *file = NULL, *mode = "reprojected", *near_object = NULL, *archive = NULL, *id = NULL;
    long long volume = 0, probe = -1, tables = 128;
    double intensity = 1;
    scene_file_t *sf = c->sf;
    if (jf_keys(&c->jf, o, "light", keys) || jf_string(&c->jf, o, "light", "archive", 0, &archive) ||
        jf_string(&c->jf, o, "light", "id", !!archive, &id) ||
        jf_string(&c->jf, o, "light", "file", !archive, &file) ||
        jf_string(&c->jf, o, "light", "mode", 0, &mode) ||
        jf_integer(&c->jf, o, "light", "volume", 0, 0, 1 << 30, &volume) ||
        jf_integer(&c->jf, o, "light", "probe", 0, 0, 1ll << 32, &probe) ||
        jf_string(&c->jf, o, "light", "near_object", 0, &near_object) ||
        jf_number(&c->jf, o, "light", "intensity", 0, 0, 1e30, &intensity) ||
        jf_integer(&c->jf, o, "light", "tables", 0, 1, 4096, &tables) ||
        jf_bool(&c->jf, o, "light", "sources", &sf->light_sources))
        return -1;
    if (archive && file)
        return jf_fail(&c->jf, "light: give either file or archive and id");
    if (id && !archive)
        return jf_fail(&c->jf, "light.id: names an entry of light.archive, which is missing");
    if (mode_override)
        mode = mode_override;
    pseq_env1d_config_t cfg = PSEQ_ENV1D_CONFIG;
    int lightfield = strcmp(mode, "lightfield") == 0;
    if (lightfield)
        cfg.mode = PSEQ_ENV_REPROJECTED;
    else if (pseq_env_mode_from_name(mode, &cfg.mode))
        return jf_fail(&c->jf, "light.mode: '%s' is none of single, nearest, reprojected, depth, lightfield", mode);
    int nsel = (probe >= 0) + !!json_object_get(o, "near") + !!near_object;
    if (nsel && cfg.mode != PSEQ_ENV_SINGLE && !mode_override)
        return jf_fail(&c->jf, "light: probe, near and near_object choose the probe of mode 'single'");
    if (nsel > 1)
        return jf_fail(&c->jf, "light: give at most one of probe, near, near_object");
    if (jf_numbers(&c->jf, o, "light", "near", 0, 3, -1e9, 1e9, cfg.point))
        return -1;
    cfg.probe_by_point = !!json_object_get(o, "near");
    /* placement */
    double m[12];
    int uniform;
    if (transform(c, o, "light", m, &uniform))
        return -1;
    if (!uniform)
        return jf_fail(&c->jf, "light.scale: one uniform scale");
    double r[4] = { 0, 1, 0, 0 }, axis[3];
    jf_numbers(&c->jf, o, "light", "rotate", 0, 4, -1e9, 1e9, r);
    axis[0] = r[0], axis[1] = r[1], axis[2] = r[2];
    pseq_normalize3(axis);
    pseq_quat_from_axis_angle(axis, r[3] * PSEQ_PI / 180, cfg.placement.rotate);
    pseq_quat_normalize(cfg.placement.rotate);
    cfg.placement.scale = sqrt(m[0] * m[0] + m[4] * m[4] + m[8] * m[8]);
    cfg.placement.translate[0] = m[3], cfg.placement.translate[1] = m[7], cfg.placement.translate[2] = m[11];
    cfg.intensity = (float)intensity;
    /* the container */
    char full[PATH_MAX];
    if (archive ? archive_file(c, archive, id, full) : (resolve(c, file, full), 0))
        return -1;
    if (remember_input(c, full))
        return -1;
    /* lightfield reads the probe set (kind 13, spec/environment3d.md), the
     * other modes the 1D volume */
    pseq_result_t rc = env_volume_open_kind(&sf->volume, full, (uint32_t)volume, PSEQ_ENV_ALLOW_DECODE,
                                            lightfield ? PSEQ_KIND_PROBE_SET : PSEQ_KIND_VOLUME);
    if (rc) {
        if (rc == PSEQ_ERR_NOT_FOUND)
            return jf_fail(&c->jf, "light.file: %s (mode '%s' needs a %s)", pseq_env_volume_message(sf->volume), mode,
                           lightfield ? "probe set" : "probe volume");
        return jf_fail(&c->jf, "light.file: %s", pseq_env_volume_message(sf->volume));
    }
    if (lightfield) {
        pseq_env3d_config_t lc = PSEQ_ENV3D_CONFIG;
        lc.placement = cfg.placement;
        lc.intensity = cfg.intensity;
        if (pseq_env3d_open(&sf->lightfield, full, (uint32_t)volume, PSEQ_ENV_ALLOW_DECODE, &lc))
            return jf_fail(&c->jf, "light.file: %s", pseq_env3d_message(sf->lightfield));
    }
    const pseq_volume_t *vol = pseq_env_volume_record(sf->volume);
    if (probe >= 0) {
        if (probe >= vol->count)
            return jf_fail(&c->jf, "light.probe: %lld out of range: %s has %u probes (0..%u)", probe, full, vol->count,
                           vol->count - 1);
        cfg.probe = (uint32_t)probe;
    }
    sf->light = cfg;
    sf->light_tables = (uint32_t)tables;
    sf->probe_near_look_at = cfg.mode == PSEQ_ENV_SINGLE && !nsel;
    sf->probe_near_object = -1;
    if (near_object) {
        sf->probe_near_object = -2; /* resolved once the objects are read */
        sf->light.probe_by_point = 1;
    }
    /* the axis in the scene, for motion along the path */
    pseq_env1d_t *e = NULL;
    char msg[256];
    if (pseq_env1d_create(&e, sf->volume, &sf->light, msg))
        return jf_fail(&c->jf, "light: %s", msg);
    double origin[3];
    pseq_env1d_axis(e, origin, c->axis, NULL, NULL);
    pseq_env1d_destroy(&e);
    return 0;
}

static int render_settings(ctx_t *c, const json_t *root)
{
    scene_file_t *sf = c->sf;
    pseq_render_options_t o = PSEQ_RENDER_OPTIONS;
    o.samples = 64;
    o.max_depth = 5;
    sf->frame_first = sf->frame_last = 0;
    sf->tonemap = TONEMAP_FILMIC;
    const json_t *r = json_object_get(root, "render");
    if (r) {
        static const char *const keys[] = { "samples", "max_depth", "seed", "threads", "frames", "exposure", "tonemap",
                                            NULL };
        long long spp = o.samples, depth = o.max_depth, seed = 1, threads = 0;
        double frames[2] = { 0, 0 };
        const char *tm = "filmic";
        if (!json_is_object(r) || jf_keys(&c->jf, r, "render", keys) ||
            jf_integer(&c->jf, r, "render", "samples", 0, 1, 1 << 24, &spp) ||
            jf_integer(&c->jf, r, "render", "max_depth", 0, 1, 1024, &depth) ||
            jf_integer(&c->jf, r, "render", "seed", 0, 0, (1ll << 53), &seed) ||
            jf_integer(&c->jf, r, "render", "threads", 0, 0, 4096, &threads) ||
            jf_numbers(&c->jf, r, "render", "frames", 0, 2, -1e15, 1e15, frames) ||
            jf_number(&c->jf, r, "render", "exposure", 0, -100, 100, &sf->exposure) ||
            jf_string(&c->jf, r, "render", "tonemap", 0, &tm))
            return json_is_object(r) ? -1 : jf_fail(&c->jf, "render: expected an object");
        if (frames[0] != floor(frames[0]) || frames[1] != floor(frames[1]) || frames[1] < frames[0])
            return jf_fail(&c->jf, "render.frames: two whole frame numbers, first <= last");
        if (strcmp(tm, "clamp") == 0)
            sf->tonemap = TONEMAP_CLAMP;
        else if (strcmp(tm, "reinhard") == 0)
            sf->tonemap = TONEMAP_REINHARD;
        else if (strcmp(tm, "filmic") != 0)
            return jf_fail(&c->jf, "render.tonemap: '%s' is none of clamp, reinhard, filmic", tm);
        o.samples = (uint32_t)spp;
        o.max_depth = (uint32_t)depth;
        o.seed = (uint64_t)seed;
        o.threads = (int)threads;
        sf->frame_first = (int64_t)frames[0];
        sf->frame_last = (int64_t)frames[1];
    } else {
        o.threads = 0;
    }
    sf->render = o;
    return 0;
}

static int backplate(ctx_t *c, const json_t *root)
{
    const json_t *b = json_object_get(root, "backplate");
    if (!b)
        return 0;
    if (json_is_string(b)) {
        const char *s = json_string_value(b);
        if (strcmp(s, "environment") == 0)
            return pseq_render_scene_set_backplate(c->sf->scene, PSEQ_BACKPLATE_ENVIRONMENT, NULL, 0, 0) ? -1 : 0;
        if (strcmp(s, "none") == 0)
            return 0;
        return jf_fail(&c->jf, "backplate: '%s' is neither \"environment\" nor \"none\" (an image: {\"image\": FILE})",
                       s);
    }
    static const char *const keys[] = { "image", NULL };
    const char *file;
    if (!json_is_object(b) || jf_keys(&c->jf, b, "backplate", keys) ||
        jf_string(&c->jf, b, "backplate", "image", 1, &file))
        return json_is_object(b) ? -1 : jf_fail(&c->jf, "backplate: \"environment\", \"none\" or {\"image\": FILE}");
    char full[PATH_MAX], msg[512];
    resolve(c, file, full);
    if (remember_input(c, full))
        return -1;
    pseq_raster_t img;
    if (pseq_raster_read(full, 3, 32768, &img, msg))
        return jf_fail(&c->jf, "backplate.image: %s", msg);
    pseq_result_t rc = pseq_render_scene_set_backplate(c->sf->scene, PSEQ_BACKPLATE_IMAGE, img.pixels, img.width,
                                                       img.height);
    pseq_raster_free(&img);
    return rc ? jf_fail(&c->jf, "backplate.image: out of memory") : 0;
}

int scene_file_load(const char *path, const char *mode_override, scene_file_t *sf, char message[512])
{
    memset(sf, 0, sizeof *sf);
    sf->probe_near_object = -1;
    sf->light_sources = 1;
    ctx_t c;
    memset(&c, 0, sizeof c);
    c.jf.file = path;
    c.jf.message = message;
    c.sf = sf;
    snprintf(sf->path, sizeof sf->path, "%s", path);
    char tmp[PATH_MAX];
    snprintf(tmp, sizeof tmp, "%s", path);
    snprintf(c.dir, sizeof c.dir, "%s", dirname(tmp));
    char *text = jf_slurp(&c.jf, path, SCENE_MAX_BYTES);
    if (!text)
        return -1;
    /* strlen is the file's length: a NUL byte is no JSON, and parsing refuses it */
    sf->bytes_hash = pseq_hash64(text, strlen(text));
    json_t *root = jf_parse(&c.jf, text);
    free(text);
    if (!root)
        return -1;
    int rc = -1;
    static const char *const keys[] = { "probeseq_render", "camera", "light",  "backplate",
                                        "materials",       "objects", "render", "output",    NULL };
    long long version = 0;
    const char *output = NULL;
    if (pseq_render_scene_new(&sf->scene)) {
        jf_fail(&c.jf, "out of memory");
        goto done;
    }
    if (jf_keys(&c.jf, root, "", keys) || jf_integer(&c.jf, root, "", "probeseq_render", 1, 1, 1000, &version))
        goto done;
    if (version != 1) {
        jf_fail(&c.jf, "probeseq_render: version %lld is not known (this is version 1)", version);
        goto done;
    }
    if (render_settings(&c, root) || light(&c, root, mode_override) || camera(&c, root) || materials(&c, root) ||
        objects(&c, root) || backplate(&c, root) || jf_string(&c.jf, root, "", "output", 0, &output))
        goto done;
    if (output)
        resolve(&c, output, sf->output);
    if (sf->probe_near_object == -2) {
        const char *want = json_string_value(json_object_get(json_object_get(root, "light"), "near_object"));
        for (size_t i = 0; i < sf->object_count; i++)
            if (strcmp(sf->object_names[i], want) == 0)
                sf->probe_near_object = (int)i;
        if (sf->probe_near_object < 0) {
            jf_fail(&c.jf, "light.near_object: no object named '%s'", want);
            goto done;
        }
    }
    rc = 0;
done:
    json_decref(root);
    for (size_t i = 0; i < c.material_count; i++)
        free(c.material_names[i]);
    free(c.material_names);
    free(c.material_ids);
    if (rc)
        scene_file_free(sf);
    return rc;
}

void scene_file_free(scene_file_t *sf)
{
    pseq_render_scene_free(&sf->scene);
    pseq_env_volume_close(&sf->volume);
    pseq_env3d_close(&sf->lightfield);
    for (size_t i = 0; i < sf->object_count; i++)
        free(sf->object_names[i]);
    free(sf->object_names);
    sf->object_names = NULL;
    sf->object_count = 0;
    for (size_t i = 0; i < sf->input_count; i++)
        free(sf->inputs[i]);
    free(sf->inputs);
    sf->inputs = NULL;
    sf->input_count = 0;
}

static void lightfield_radiance(const void *ctx, const double P[3], const double d[3], float rgb[3])
{
    pseq_environment3d(ctx, P, d, rgb);
}

int scene_file_frame_light(const scene_file_t *sf, int64_t frame, int threads, pseq_env1d_t **e, pseq_env_light_t **l,
                           char message[512])
{
    pseq_env1d_config_t cfg = sf->light;
    if (cfg.mode == PSEQ_ENV_SINGLE && sf->probe_near_object >= 0) {
        double lo[3], hi[3];
        pseq_render_scene_object_bounds(sf->scene, (uint32_t)sf->probe_near_object, frame, lo, hi);
        for (int i = 0; i < 3; i++)
            cfg.point[i] = 0.5 * (lo[i] + hi[i]);
        cfg.probe_by_point = 1;
    } else if (sf->probe_near_look_at) {
        /* no probe chosen: the one nearest where the camera looks */
        memcpy(cfg.point, sf->camera.look_at, sizeof cfg.point);
        cfg.probe_by_point = 1;
    }
    char msg[256];
    if (pseq_env1d_create(e, sf->volume, &cfg, msg)) {
        snprintf(message, 512, "%.240s: light: %s", sf->path, msg);
        return -1;
    }
    pseq_env_light_options_t lo = PSEQ_ENV_LIGHT_OPTIONS;
    lo.max_tables = sf->light_tables;
    lo.find_sources = sf->light_sources;
    lo.threads = threads;
    if (sf->lightfield) {
        lo.radiance = lightfield_radiance;
        lo.radiance_ctx = sf->lightfield;
    }
    pseq_result_t rc = pseq_env_light_create(l, *e, &lo);
    if (rc) {
        snprintf(message, 512, "%.400s: light: %s", sf->path, pseq_strerror(rc));
        pseq_env1d_destroy(e);
        return -1;
    }
    return 0;
}
