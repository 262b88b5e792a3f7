/* obj.c — triangle meshes from Wavefront OBJ files (spec/scene.md §3.5):
 * `v` positions, `vn` normals and `f` polygons (fans) with v, v/vt, v//vn
 * or v/vt/vn corners, 1-based or negative (relative) indices. Texture
 * coordinates, groups, materials and smoothing groups are read past. When
 * faces carry normals, every face corner becomes its own vertex so that
 * positions and normals share one index. */
#include <ctype.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "pseq_render.h"

#define OBJ_MAX_ITEMS (1u << 26) /* vertices, normals or triangles in one file */

typedef struct vec {
    float *data;
    size_t count, cap; /* in floats or indices */
} vec_t;

static int push(vec_t *v, const void *item, size_t bytes)
{
    if (v->count + bytes > v->cap) {
        size_t cap = v->cap ? 2 * v->cap : 1024;
        while (cap < v->count + bytes)
            cap *= 2;
        void *n = realloc(v->data, cap);
        if (!n)
            return 0;
        v->data = n;
        v->cap = cap;
    }
    memcpy((char *)v->data + v->count, item, bytes);
    v->count += bytes;
    return 1;
}

/* One face corner "v", "v/vt", "v//vn", "v/vt/vn": indices resolved to 0-based (−1: none). */
static int corner(const char **s, long nv, long nn, long *vi, long *ni)
{
    char *end;
    long a = strtol(*s, &end, 10);
    if (end == *s)
        return 0;
    *vi = a > 0 ? a - 1 : nv + a;
    *ni = -1;
    *s = end;
    if (**s == '/') {
        (*s)++;
        if (**s != '/') /* texture coordinate: skipped */
            strtol(*s, &end, 10), *s = end;
        if (**s == '/') {
            (*s)++;
            long n = strtol(*s, &end, 10);
            if (end == *s)
                return 0;
            *ni = n > 0 ? n - 1 : nn + n;
            *s = end;
        }
    }
    return *vi >= 0 && *vi < nv && (*ni == -1 || (*ni >= 0 && *ni < nn));
}

static pseq_result_t say(char *message, pseq_result_t rc, const char *path, long line, const char *what)
{
    if (line > 0)
        snprintf(message, 256, "%s:%ld: %s", path, line, what);
    else
        snprintf(message, 256, "%s: %s", path, what);
    return rc;
}

pseq_result_t pseq_obj_load(const char *path, pseq_mesh_t *mesh, char message[256])
{
    memset(mesh, 0, sizeof *mesh);
    FILE *f = fopen(path, "r");
    if (!f)
        return say(message, PSEQ_ERR_IO, path, 0, strerror(errno));
    vec_t pos = { 0 }, nrm = { 0 }, verts = { 0 }, norms = { 0 }, tris = { 0 };
    /* corners of the faces, kept until we know whether normals are used */
    vec_t corners = { 0 }; /* pairs of long (v, n) per triangle corner */
    char line[4096];
    long lineno = 0;
    int any_normals = 0;
    pseq_result_t rc = PSEQ_OK;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        size_t len = strlen(line);
        if (len == sizeof line - 1 && line[len - 1] != '\n' && !feof(f)) {
            rc = say(message, PSEQ_ERR_CORRUPT, path, lineno, "line longer than 4095 bytes");
            goto out; /* not on to "no faces", which would replace the message */
        }
        const char *s = line;
        while (isspace((unsigned char)*s))
            s++;
        if (s[0] == 'v' && (s[1] == ' ' || s[1] == '\t')) {
            float p[3];
            char *end;
            s += 2;
            for (int i = 0; i < 3; i++) {
                p[i] = strtof(s, &end);
                if (end == s) {
                    rc = say(message, PSEQ_ERR_CORRUPT, path, lineno, "vertex needs three numbers");
                    goto out;
                }
                s = end;
            }
            if (pos.count / sizeof p >= OBJ_MAX_ITEMS || !push(&pos, p, sizeof p))
                goto oom;
        } else if (s[0] == 'v' && s[1] == 'n' && (s[2] == ' ' || s[2] == '\t')) {
            float p[3];
            char *end;
            s += 3;
            for (int i = 0; i < 3; i++) {
                p[i] = strtof(s, &end);
                if (end == s) {
                    rc = say(message, PSEQ_ERR_CORRUPT, path, lineno, "normal needs three numbers");
                    goto out;
                }
                s = end;
            }
            if (nrm.count / sizeof p >= OBJ_MAX_ITEMS || !push(&nrm, p, sizeof p))
                goto oom;
        } else if (s[0] == 'f' && (s[1] == ' ' || s[1] == '\t')) {
            s += 2;
            long nv = (long)(pos.count / (3 * sizeof(float))), nn = (long)(nrm.count / (3 * sizeof(float)));
            long first[2] = { -1, -1 }, prev[2] = { -1, -1 };
            int k = 0;
            for (;;) {
                while (isspace((unsigned char)*s))
                    s++;
                if (!*s)
                    break;
                long c[2];
                if (!corner(&s, nv, nn, &c[0], &c[1])) {
                    rc = say(message, PSEQ_ERR_CORRUPT, path, lineno, "bad face corner (index out of range?)");
                    goto out;
                }
                if (c[1] >= 0)
                    any_normals = 1;
                if (k == 0) {
                    first[0] = c[0], first[1] = c[1];
                } else if (k >= 2) { /* fan */
                    if (corners.count / (6 * sizeof(long)) >= OBJ_MAX_ITEMS || !push(&corners, first, sizeof first) ||
                        !push(&corners, prev, sizeof prev) || !push(&corners, c, sizeof c))
                        goto oom;
                }
                prev[0] = c[0], prev[1] = c[1];
                k++;
            }
            if (k < 3) {
                rc = say(message, PSEQ_ERR_CORRUPT, path, lineno, "face with fewer than 3 corners");
                goto out;
            }
        }
    }
    if (ferror(f)) {
        rc = say(message, PSEQ_ERR_IO, path, 0, strerror(errno));
        goto out;
    }
    {
        size_t ncorner = corners.count / (2 * sizeof(long));
        const long *cs = (const long *)(const void *)corners.data;
        if (!ncorner) {
            rc = say(message, PSEQ_ERR_CORRUPT, path, 0, "no faces");
            goto out;
        }
        const float *P = pos.data, *N = nrm.data;
        if (any_normals) {
            /* one vertex per corner; corners without a normal take their face's geometric one */
            for (size_t i = 0; i < ncorner; i += 3) {
                float fn[3];
                const float *a = P + 3 * cs[2 * i], *b = P + 3 * cs[2 * i + 2], *c = P + 3 * cs[2 * i + 4];
                float e1[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] }, e2[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
                fn[0] = e1[1] * e2[2] - e1[2] * e2[1];
                fn[1] = e1[2] * e2[0] - e1[0] * e2[2];
                fn[2] = e1[0] * e2[1] - e1[1] * e2[0];
                for (int k = 0; k < 3; k++) {
                    long vi = cs[2 * (i + k)], ni = cs[2 * (i + k) + 1];
                    uint32_t idx = (uint32_t)(i + k);
                    if (!push(&verts, P + 3 * vi, 3 * sizeof(float)) ||
                        !push(&norms, ni >= 0 ? N + 3 * ni : fn, 3 * sizeof(float)) || !push(&tris, &idx, sizeof idx))
                        goto oom;
                }
            }
            mesh->vertices = verts.data;
            mesh->normals = norms.data;
            mesh->vertex_count = verts.count / (3 * sizeof(float));
            verts.data = norms.data = NULL;
        } else {
            for (size_t i = 0; i < ncorner; i++) {
                uint32_t idx = (uint32_t)cs[2 * i];
                if (!push(&tris, &idx, sizeof idx))
                    goto oom;
            }
            mesh->vertices = pos.data;
            mesh->vertex_count = pos.count / (3 * sizeof(float));
            pos.data = NULL;
        }
        mesh->triangles = (uint32_t *)(void *)tris.data;
        mesh->triangle_count = ncorner / 3;
        tris.data = NULL;
    }
    goto out;
oom:
    rc = say(message, PSEQ_ERR_OUT_OF_MEMORY, path, lineno, "out of memory");
out:
    fclose(f);
    free(pos.data);
    free(nrm.data);
    free(verts.data);
    free(norms.data);
    free(tris.data);
    free(corners.data);
    if (rc)
        pseq_mesh_free(mesh);
    return rc;
}

void pseq_mesh_free(pseq_mesh_t *m)
{
    if (!m)
        return;
    free(m->vertices);
    free(m->normals);
    free(m->triangles);
    memset(m, 0, sizeof *m);
}
