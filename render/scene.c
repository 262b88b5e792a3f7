/* scene.c — the renderer's scene: materials, objects with transforms and
 * motion, the camera and the backplate (pseq_render.h), and the world
 * geometry of one frame built from them (spec/scene.md §3, §6). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/util/vecmath.h"
#include "render_internal.h"

pseq_result_t pseq_render_scene_new(pseq_render_scene_t **s)
{
    *s = calloc(1, sizeof **s);
    return *s ? PSEQ_OK : PSEQ_ERR_OUT_OF_MEMORY;
}

void pseq_render_scene_free(pseq_render_scene_t **ps)
{
    if (!ps || !*ps)
        return;
    pseq_render_scene_t *s = *ps;
    for (size_t i = 0; i < s->object_count; i++) {
        free(s->objects[i].vertices);
        free(s->objects[i].normals);
        free(s->objects[i].triangles);
        free(s->objects[i].keys);
    }
    free(s->objects);
    free(s->materials);
    free(s->backplate_pixels);
    free(s);
    *ps = NULL;
}

static int unit_interval(float x)
{
    return x >= 0 && x <= 1;
}

pseq_result_t pseq_render_scene_add_material(pseq_render_scene_t *s, const pseq_material_t *m, uint32_t *id)
{
    if (!m || m->type < PSEQ_MATERIAL_DIFFUSE || m->type > PSEQ_MATERIAL_GLOSSY)
        return PSEQ_ERR_INVALID_ARGUMENT;
    for (int i = 0; i < 3; i++)
        if (!unit_interval(m->color[i]))
            return PSEQ_ERR_INVALID_ARGUMENT;
    if (m->type == PSEQ_MATERIAL_GLOSSY && !(m->roughness > 0 && m->roughness <= 1))
        return PSEQ_ERR_INVALID_ARGUMENT;
    pseq_material_t *n = realloc(s->materials, (s->material_count + 1) * sizeof *n);
    if (!n)
        return PSEQ_ERR_OUT_OF_MEMORY;
    s->materials = n;
    n[s->material_count] = *m;
    if (m->type == PSEQ_MATERIAL_GLOSSY && n[s->material_count].roughness < 1e-4f)
        n[s->material_count].roughness = 1e-4f; /* keeps D finite; visually a mirror */
    if (id)
        *id = (uint32_t)s->material_count;
    s->material_count++;
    return PSEQ_OK;
}

static void apply_point(const double m[12], const double p[3], double out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = m[4 * i] * p[0] + m[4 * i + 1] * p[1] + m[4 * i + 2] * p[2] + m[4 * i + 3];
}

static void apply_vector(const double m[12], const double v[3], double out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = m[4 * i] * v[0] + m[4 * i + 1] * v[1] + m[4 * i + 2] * v[2];
}

/* Inverse transpose of the linear part (for normals), up to scale. */
static void normal_matrix(const double m[12], double n[9])
{
    const double a = m[0], b = m[1], c = m[2], d = m[4], e = m[5], f = m[6], g = m[8], h = m[9], i = m[10];
    /* cofactor matrix = det · inverse transpose */
    n[0] = e * i - f * h, n[1] = f * g - d * i, n[2] = d * h - e * g;
    n[3] = c * h - b * i, n[4] = a * i - c * g, n[5] = b * g - a * h;
    n[6] = b * f - c * e, n[7] = c * d - a * f, n[8] = a * e - b * d;
}

static double determinant(const double m[12])
{
    return m[0] * (m[5] * m[10] - m[6] * m[9]) - m[1] * (m[4] * m[10] - m[6] * m[8]) +
           m[2] * (m[4] * m[9] - m[5] * m[8]);
}

/* s > 0 when the linear part is s times a rotation (or reflection). */
static double uniform_scale(const double m[12])
{
    double col[3][3];
    for (int j = 0; j < 3; j++)
        for (int i = 0; i < 3; i++)
            col[j][i] = m[4 * i + j];
    double l0 = pseq_length3(col[0]), l1 = pseq_length3(col[1]), l2 = pseq_length3(col[2]);
    double s = (l0 + l1 + l2) / 3;
    if (!(s > 0) || fabs(l0 - s) > 1e-9 * s || fabs(l1 - s) > 1e-9 * s || fabs(l2 - s) > 1e-9 * s)
        return 0;
    if (fabs(pseq_dot3(col[0], col[1])) > 1e-9 * s * s || fabs(pseq_dot3(col[1], col[2])) > 1e-9 * s * s ||
        fabs(pseq_dot3(col[0], col[2])) > 1e-9 * s * s)
        return 0;
    return s;
}

static int finite_n(const double *x, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(x[i]))
            return 0;
    return 1;
}

static pseq_result_t check_shape(const pseq_shape_t *sh)
{
    switch (sh->type) {
    case PSEQ_SHAPE_SPHERE:
        return sh->radius > 0 && isfinite(sh->radius) && finite_n(sh->center, 3) ? PSEQ_OK : PSEQ_ERR_INVALID_ARGUMENT;
    case PSEQ_SHAPE_RECTANGLE: {
        double c[3];
        pseq_cross3(sh->half_u, sh->half_v, c);
        return pseq_length3(c) > 0 && finite_n(sh->half_u, 3) && finite_n(sh->half_v, 3) && finite_n(sh->center, 3)
                   ? PSEQ_OK
                   : PSEQ_ERR_INVALID_ARGUMENT;
    }
    case PSEQ_SHAPE_BOX:
        return sh->half_size[0] > 0 && sh->half_size[1] > 0 && sh->half_size[2] > 0 && finite_n(sh->half_size, 3) &&
                       finite_n(sh->center, 3)
                   ? PSEQ_OK
                   : PSEQ_ERR_INVALID_ARGUMENT;
    case PSEQ_SHAPE_CYLINDER:
        return sh->radius > 0 && sh->height > 0 && isfinite(sh->radius) && isfinite(sh->height) &&
                       pseq_length3(sh->axis) > 0 && finite_n(sh->axis, 3) && finite_n(sh->center, 3)
                   ? PSEQ_OK
                   : PSEQ_ERR_INVALID_ARGUMENT;
    case PSEQ_SHAPE_MESH:
        if (!sh->vertices || !sh->triangles || !sh->triangle_count || !sh->vertex_count)
            return PSEQ_ERR_INVALID_ARGUMENT;
        for (size_t i = 0; i < 3 * sh->triangle_count; i++)
            if (sh->triangles[i] >= sh->vertex_count)
                return PSEQ_ERR_INVALID_ARGUMENT;
        for (size_t i = 0; i < 3 * sh->vertex_count; i++)
            if (!isfinite(sh->vertices[i]) || (sh->normals && !isfinite(sh->normals[i])))
                return PSEQ_ERR_INVALID_ARGUMENT;
        return PSEQ_OK;
    default:
        return PSEQ_ERR_INVALID_ARGUMENT;
    }
}

pseq_result_t pseq_render_scene_add_object(pseq_render_scene_t *s, const pseq_shape_t *sh, const double transform[12],
                                           uint32_t material, const pseq_motion_key_t *keys, size_t key_count,
                                           uint32_t *id)
{
    static const double identity[12] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
    const double *m = transform ? transform : identity;
    if (!sh || material >= s->material_count || check_shape(sh) || !finite_n(m, 12) || !(fabs(determinant(m)) > 0))
        return PSEQ_ERR_INVALID_ARGUMENT;
    double scale = uniform_scale(m);
    if ((sh->type == PSEQ_SHAPE_SPHERE || sh->type == PSEQ_SHAPE_CYLINDER) && !(scale > 0))
        return PSEQ_ERR_INVALID_ARGUMENT;
    for (size_t i = 0; i < key_count; i++)
        if ((i && keys[i].frame <= keys[i - 1].frame) || !finite_n(keys[i].translate, 3))
            return PSEQ_ERR_INVALID_ARGUMENT;
    object_t *n = realloc(s->objects, (s->object_count + 1) * sizeof *n);
    if (!n)
        return PSEQ_ERR_OUT_OF_MEMORY;
    s->objects = n;
    object_t *o = &n[s->object_count];
    memset(o, 0, sizeof *o);
    o->shape = *sh;
    memcpy(o->m, m, sizeof o->m);
    o->scale = scale;
    o->material = material;
    if (key_count) {
        o->keys = malloc(key_count * sizeof *o->keys);
        if (!o->keys)
            return PSEQ_ERR_OUT_OF_MEMORY;
        memcpy(o->keys, keys, key_count * sizeof *keys);
        o->key_count = key_count;
    }
    if (sh->type == PSEQ_SHAPE_MESH) {
        size_t nv = sh->vertex_count * 3, nt = sh->triangle_count * 3;
        o->vertices = malloc(nv * sizeof *o->vertices);
        o->normals = sh->normals ? malloc(nv * sizeof *o->normals) : NULL;
        o->triangles = malloc(nt * sizeof *o->triangles);
        if (!o->vertices || !o->triangles || (sh->normals && !o->normals)) {
            free(o->vertices);
            free(o->normals);
            free(o->triangles);
            free(o->keys);
            return PSEQ_ERR_OUT_OF_MEMORY;
        }
        memcpy(o->vertices, sh->vertices, nv * sizeof *o->vertices);
        if (sh->normals)
            memcpy(o->normals, sh->normals, nv * sizeof *o->normals);
        memcpy(o->triangles, sh->triangles, nt * sizeof *o->triangles);
        o->shape.vertices = o->vertices;
        o->shape.normals = o->normals;
        o->shape.triangles = o->triangles;
    } else {
        o->shape.vertices = o->shape.normals = NULL;
        o->shape.triangles = NULL;
    }
    if (id)
        *id = (uint32_t)s->object_count;
    s->object_count++;
    return PSEQ_OK;
}

void object_motion(const object_t *o, int64_t frame, double t[3])
{
    t[0] = t[1] = t[2] = 0;
    if (!o->key_count)
        return;
    const pseq_motion_key_t *k = o->keys;
    size_t n = o->key_count;
    if (frame <= k[0].frame) {
        memcpy(t, k[0].translate, 3 * sizeof *t);
        return;
    }
    if (frame >= k[n - 1].frame) {
        memcpy(t, k[n - 1].translate, 3 * sizeof *t);
        return;
    }
    size_t i = 1;
    while (k[i].frame < frame)
        i++;
    double a = (double)(frame - k[i - 1].frame) / (double)(k[i].frame - k[i - 1].frame);
    for (int c = 0; c < 3; c++)
        t[c] = k[i - 1].translate[c] + a * (k[i].translate[c] - k[i - 1].translate[c]);
}

/* The object's transform at a frame: its placement, then its motion. */
static void frame_transform(const object_t *o, int64_t frame, double m[12])
{
    double t[3];
    object_motion(o, frame, t);
    memcpy(m, o->m, 12 * sizeof *m);
    m[3] += t[0];
    m[7] += t[1];
    m[11] += t[2];
}

static size_t prim_count(const object_t *o)
{
    switch (o->shape.type) {
    case PSEQ_SHAPE_BOX:
        return 6;
    case PSEQ_SHAPE_CYLINDER:
        return o->shape.caps ? 3 : 1;
    case PSEQ_SHAPE_MESH:
        return o->shape.triangle_count;
    default:
        return 1;
    }
}

/* Append object o's primitives at `frame` to prims (and mesh normals). */
static size_t emit(const object_t *o, uint32_t index, int64_t frame, prim_t *prims, float *normals)
{
    double m[12];
    frame_transform(o, frame, m);
    const pseq_shape_t *sh = &o->shape;
    prim_t base;
    memset(&base, 0, sizeof base);
    base.material = o->material;
    base.object = index;
    switch (sh->type) {
    case PSEQ_SHAPE_SPHERE:
        prims[0] = base;
        prims[0].type = PRIM_SPHERE;
        apply_point(m, sh->center, prims[0].p);
        prims[0].r = sh->radius * o->scale;
        return 1;
    case PSEQ_SHAPE_RECTANGLE:
        prims[0] = base;
        prims[0].type = PRIM_PARALLELOGRAM;
        apply_point(m, sh->center, prims[0].p);
        apply_vector(m, sh->half_u, prims[0].u);
        apply_vector(m, sh->half_v, prims[0].v);
        return 1;
    case PSEQ_SHAPE_BOX: {
        size_t n = 0;
        for (int axis = 0; axis < 3; axis++)
            for (int side = -1; side <= 1; side += 2) {
                int a = (axis + 1) % 3, b = (axis + 2) % 3;
                double c[3] = { sh->center[0], sh->center[1], sh->center[2] }, hu[3] = { 0, 0, 0 },
                       hv[3] = { 0, 0, 0 };
                c[axis] += side * sh->half_size[axis];
                hu[a] = sh->half_size[a];
                hv[b] = sh->half_size[b];
                prim_t *p = &prims[n++];
                *p = base;
                p->type = PRIM_PARALLELOGRAM;
                apply_point(m, c, p->p);
                apply_vector(m, hu, p->u);
                apply_vector(m, hv, p->v);
            }
        return n;
    }
    case PSEQ_SHAPE_CYLINDER: {
        double axis[3];
        apply_vector(m, sh->axis, axis);
        pseq_normalize3(axis);
        double h = sh->height * o->scale, r = sh->radius * o->scale, c[3];
        apply_point(m, sh->center, c);
        prims[0] = base;
        prims[0].type = PRIM_TUBE;
        memcpy(prims[0].p, c, sizeof c);
        memcpy(prims[0].u, axis, sizeof axis);
        prims[0].r = r;
        prims[0].h = h;
        if (!sh->caps)
            return 1;
        for (int k = 0; k < 2; k++) {
            prim_t *p = &prims[1 + k];
            *p = base;
            p->type = PRIM_DISC;
            for (int i = 0; i < 3; i++) {
                p->p[i] = c[i] + k * h * axis[i];
                p->u[i] = k ? axis[i] : -axis[i];
            }
            p->r = r;
        }
        return 3;
    }
    default: { /* mesh */
        double nm[9];
        normal_matrix(m, nm);
        for (size_t t = 0; t < sh->triangle_count; t++) {
            double v[3][3];
            for (int k = 0; k < 3; k++) {
                const float *src = sh->vertices + 3 * (size_t)sh->triangles[3 * t + k];
                double x[3] = { src[0], src[1], src[2] };
                apply_point(m, x, v[k]);
            }
            prim_t *p = &prims[t];
            *p = base;
            p->type = PRIM_TRIANGLE;
            for (int i = 0; i < 3; i++) {
                p->p[i] = v[0][i];
                p->u[i] = v[1][i] - v[0][i];
                p->v[i] = v[2][i] - v[0][i];
            }
            if (sh->normals) {
                float *dst = normals + 9 * t;
                for (int k = 0; k < 3; k++) {
                    const float *src = sh->normals + 3 * (size_t)sh->triangles[3 * t + k];
                    double n[3];
                    for (int i = 0; i < 3; i++)
                        n[i] = nm[3 * i] * src[0] + nm[3 * i + 1] * src[1] + nm[3 * i + 2] * src[2];
                    pseq_normalize3(n);
                    for (int i = 0; i < 3; i++)
                        dst[3 * k + i] = (float)n[i];
                }
                p->normals = dst;
            }
        }
        return sh->triangle_count;
    }
    }
}

int frame_geometry_build(const pseq_render_scene_t *s, int64_t frame, frame_geometry_t *g)
{
    memset(g, 0, sizeof *g);
    size_t total = 0, normal_floats = 0;
    for (size_t i = 0; i < s->object_count; i++) {
        total += prim_count(&s->objects[i]);
        if (s->objects[i].shape.type == PSEQ_SHAPE_MESH && s->objects[i].shape.normals)
            normal_floats += 9 * s->objects[i].shape.triangle_count;
    }
    prim_t *prims = malloc((total ? total : 1) * sizeof *prims);
    g->normals = normal_floats ? malloc(normal_floats * sizeof *g->normals) : NULL;
    if (!prims || (normal_floats && !g->normals)) {
        free(prims);
        free(g->normals);
        g->normals = NULL;
        return 0;
    }
    size_t n = 0, nf = 0;
    for (size_t i = 0; i < s->object_count; i++) {
        const object_t *o = &s->objects[i];
        n += emit(o, (uint32_t)i, frame, prims + n, g->normals ? g->normals + nf : NULL);
        if (o->shape.type == PSEQ_SHAPE_MESH && o->shape.normals)
            nf += 9 * o->shape.triangle_count;
    }
    if (!bvh_build(&g->bvh, prims, n)) {
        free(g->normals);
        g->normals = NULL;
        return 0;
    }
    return 1;
}

void frame_geometry_free(frame_geometry_t *g)
{
    bvh_free(&g->bvh);
    free(g->normals);
    g->normals = NULL;
}

pseq_result_t pseq_render_scene_object_bounds(const pseq_render_scene_t *s, uint32_t id, int64_t frame, double lo[3],
                                              double hi[3])
{
    if (id >= s->object_count)
        return PSEQ_ERR_INVALID_ARGUMENT;
    const object_t *o = &s->objects[id];
    size_t n = prim_count(o);
    prim_t *prims = malloc(n * sizeof *prims);
    float *normals = o->shape.type == PSEQ_SHAPE_MESH && o->shape.normals
                         ? malloc(9 * o->shape.triangle_count * sizeof *normals)
                         : NULL;
    if (!prims || (o->shape.type == PSEQ_SHAPE_MESH && o->shape.normals && !normals)) {
        free(prims);
        free(normals);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    emit(o, id, frame, prims, normals);
    for (int i = 0; i < 3; i++) {
        lo[i] = INFINITY;
        hi[i] = -INFINITY;
    }
    for (size_t i = 0; i < n; i++) {
        double a[3], b[3];
        prim_bounds(&prims[i], a, b);
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], a[k]);
            hi[k] = fmax(hi[k], b[k]);
        }
    }
    free(prims);
    free(normals);
    return PSEQ_OK;
}

pseq_result_t pseq_render_scene_set_camera(pseq_render_scene_t *s, const pseq_camera_desc_t *c)
{
    if (!c || c->width == 0 || c->height == 0 || c->width > 65536 || c->height > 65536 ||
        (c->type != PSEQ_CAMERA_PERSPECTIVE && c->type != PSEQ_CAMERA_ORTHOGRAPHIC) || !finite_n(c->position, 3) ||
        !finite_n(c->look_at, 3) || !finite_n(c->up, 3))
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (c->type == PSEQ_CAMERA_PERSPECTIVE && !(c->fov_deg > 0 && c->fov_deg < 180))
        return PSEQ_ERR_INVALID_ARGUMENT;
    if (c->type == PSEQ_CAMERA_ORTHOGRAPHIC && !(c->view_height_m > 0 && isfinite(c->view_height_m)))
        return PSEQ_ERR_INVALID_ARGUMENT;
    double f[3] = { c->look_at[0] - c->position[0], c->look_at[1] - c->position[1], c->look_at[2] - c->position[2] };
    double r[3];
    pseq_cross3(f, c->up, r);
    if (!(pseq_length3(f) > 0) || !(pseq_length3(r) > 1e-12 * pseq_length3(f) * pseq_length3(c->up)))
        return PSEQ_ERR_INVALID_ARGUMENT; /* no direction, or up along the view */
    s->camera = *c;
    s->has_camera = 1;
    return PSEQ_OK;
}

pseq_result_t pseq_render_scene_set_backplate(pseq_render_scene_t *s, int type, const float *pixels, uint32_t width,
                                              uint32_t height)
{
    if (type < PSEQ_BACKPLATE_NONE || type > PSEQ_BACKPLATE_IMAGE)
        return PSEQ_ERR_INVALID_ARGUMENT;
    float *copy = NULL;
    if (type == PSEQ_BACKPLATE_IMAGE) {
        if (!pixels || !width || !height)
            return PSEQ_ERR_INVALID_ARGUMENT;
        size_t n = (size_t)width * height * 3;
        copy = malloc(n * sizeof *copy);
        if (!copy)
            return PSEQ_ERR_OUT_OF_MEMORY;
        memcpy(copy, pixels, n * sizeof *copy);
    }
    free(s->backplate_pixels);
    s->backplate = type;
    s->backplate_pixels = copy;
    s->backplate_width = width;
    s->backplate_height = height;
    return PSEQ_OK;
}
