/* env_sources.c — small bright light sources found in a probe volume and
 * placed in space by triangulation (spec/environment1d.md §7.2).
 *
 * A near, compact source (a lamp, a projector's lens) is a bright spot in
 * every probe that sees it, in a direction that changes along the path:
 * probe k sees it along u_k from its virtual viewpoint V_k, so the source
 * lies where those lines meet. The least-squares point of the lines,
 * X = (Σ (I − u uᵀ))⁻¹ Σ (I − u uᵀ) V, is refitted on the inliers. Sources at
 * infinity (parallel lines) are left to the direction tables: they have no
 * parallax. The renderer then aims light samples at X from the viewpoint
 * environment1D uses for each shading point (pseq_env1d_apparent_viewpoint),
 * which direction tables at axis points cannot do for points off the axis. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "env_internal.h"
#include "pseq_env_light.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "pseq_pixel.h"

#define MAX_SCANNED 128
#define MAX_CANDIDATES (1u << 20)

typedef struct candidate {
    uint32_t slice; /* index into the scanned list */
    uint32_t texel;
    float y;        /* luminance */
    int assigned;
} candidate_t;

typedef struct record {
    uint32_t slice;
    double u[3];    /* centroid direction */
    double V[3];    /* virtual viewpoint */
    double power;   /* ∫ Y dω of the spot */
    double radius;  /* angular radius */
    int inlier;
} record_t;

typedef struct scan {
    const pseq_volume_t *rec;
    const pseq_env_volume_t *v;
    uint32_t count, slices[MAX_SCANNED + 1];
    double *omega;  /* [texels] texel solid angles */
    double (*dir)[3]; /* [texels] texel centre directions */
    double texel_angle;
} scan_t;

/* Decode slice k's luminance into y[texels]. */
static int slice_luminance(const scan_t *s, uint32_t k, float *rgb, float *y)
{
    size_t texels = (size_t)s->rec->width * s->rec->height;
    size_t bytes = pseq_volume_slice_bytes(s->rec);
    if (pseq_pixels_decode(s->rec->pixel_type, 3, (const unsigned char *)s->rec->pixels + (size_t)k * bytes, texels,
                           rgb))
        return 0;
    for (size_t i = 0; i < texels; i++) {
        double l = pseq_luminance(rgb + 3 * i);
        y[i] = (float)(l > 0 && isfinite(l) ? l : 0);
    }
    return 1;
}

/* Solve the symmetric 3×3 system m·x = b; 0 when nearly singular relative
 * to its own scale (lines nearly parallel). */
static int solve3(const double m[9], const double b[3], double x[3])
{
    double c[9];
    c[0] = m[4] * m[8] - m[5] * m[7];
    c[1] = m[2] * m[7] - m[1] * m[8];
    c[2] = m[1] * m[5] - m[2] * m[4];
    c[3] = m[5] * m[6] - m[3] * m[8];
    c[4] = m[0] * m[8] - m[2] * m[6];
    c[5] = m[2] * m[3] - m[0] * m[5];
    c[6] = m[3] * m[7] - m[4] * m[6];
    c[7] = m[1] * m[6] - m[0] * m[7];
    c[8] = m[0] * m[4] - m[1] * m[3];
    double det = m[0] * c[0] + m[1] * c[3] + m[2] * c[6];
    double tr = (m[0] + m[4] + m[8]) / 3;
    if (!(fabs(det) > 1e-9 * tr * tr * tr))
        return 0;
    for (int i = 0; i < 3; i++)
        x[i] = (c[3 * i] * b[0] + c[3 * i + 1] * b[1] + c[3 * i + 2] * b[2]) / det;
    return 1;
}

/* Least-squares meeting point of the inlier lines V + t·u. */
static int triangulate(const record_t *r, size_t n, double X[3])
{
    double m[9] = { 0 }, b[3] = { 0 };
    size_t used = 0;
    for (size_t k = 0; k < n; k++) {
        if (!r[k].inlier)
            continue;
        const double *u = r[k].u;
        double p[9];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                p[3 * i + j] = (i == j) - u[i] * u[j];
        for (int i = 0; i < 9; i++)
            m[i] += p[i];
        for (int i = 0; i < 3; i++)
            b[i] += p[3 * i] * r[k].V[0] + p[3 * i + 1] * r[k].V[1] + p[3 * i + 2] * r[k].V[2];
        used++;
    }
    return used >= 3 && solve3(m, b, X);
}

/* Angle between the line V + t·u (t > 0) and the point X, seen from V. */
static double angular_residual(const record_t *r, const double X[3])
{
    double w[3] = { X[0] - r->V[0], X[1] - r->V[1], X[2] - r->V[2] };
    double len = pseq_normalize3(w);
    if (!(len > 0))
        return PSEQ_PI;
    return acos(fmax(-1.0, fmin(1.0, pseq_dot3(w, r->u))));
}

static int by_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

double env_percentile(double *x, size_t n, double q)
{
    qsort(x, n, sizeof *x, by_double);
    size_t i = (size_t)(q * (n - 1) + 0.5);
    return x[i < n ? i : n - 1];
}

/* One spot per scanned slice: the brightest unassigned candidate and the
 * candidates within `reach` of it. */
static size_t collect_spots(const scan_t *s, candidate_t *c, size_t nc, double reach, record_t *rec)
{
    size_t n = 0;
    size_t begin = 0;
    const pseq_env_volume_t *v = s->v;
    for (uint32_t j = 0; j < s->count; j++) {
        size_t end = begin;
        while (end < nc && c[end].slice == j)
            end++;
        size_t best = SIZE_MAX;
        for (size_t i = begin; i < end; i++)
            if (!c[i].assigned && (best == SIZE_MAX || c[i].y > c[best].y))
                best = i;
        if (best != SIZE_MAX) {
            double cr = cos(reach), u[3] = { 0, 0, 0 }, power = 0;
            const double *peak = s->dir[c[best].texel];
            for (size_t i = begin; i < end; i++) {
                const double *d = s->dir[c[i].texel];
                if (c[i].assigned || pseq_dot3(d, peak) < cr)
                    continue;
                double w = c[i].y * s->omega[c[i].texel];
                for (int k = 0; k < 3; k++)
                    u[k] += w * d[k];
                power += w;
            }
            if (power > 0 && pseq_normalize3(u) > 0) {
                record_t *r = &rec[n++];
                memset(r, 0, sizeof *r);
                r->slice = j;
                memcpy(r->u, u, sizeof u);
                r->power = power;
                double rad = 0;
                for (size_t i = begin; i < end; i++) {
                    const double *d = s->dir[c[i].texel];
                    if (!c[i].assigned && pseq_dot3(d, peak) >= cr)
                        rad = fmax(rad, acos(fmin(1.0, pseq_dot3(d, u))));
                }
                r->radius = rad + 0.5 * s->texel_angle;
                /* the virtual viewpoint of that ray (spec/environment1d.md §3) */
                uint32_t k = s->slices[j];
                double zv = s->rec->entries[k].z;
                double sigma = pseq_env_volume_offset(v, k, u);
                double cam[3] = { 0, 0, 1 }, q[4];
                memcpy(q, s->rec->entries[k].orientation, sizeof q);
                if (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] > 0.5) {
                    pseq_quat_normalize(q);
                    pseq_quat_rotate(q, cam, cam);
                }
                zv += sigma * pseq_dot3(cam, s->rec->axis_direction);
                for (int i = 0; i < 3; i++) /* a probe set's probes lie off the axis: their own places */
                    r->V[i] = v->probe_set ? s->rec->entries[k].position[i] + sigma * cam[i]
                                           : s->rec->axis_origin[i] + zv * s->rec->axis_direction[i];
                r->inlier = 1;
            }
        }
        begin = end;
    }
    return n;
}

pseq_result_t pseq_env1d_find_sources(const pseq_env1d_t *e, pseq_point_source_t *out, size_t max, size_t *found)
{
    *found = 0;
    const pseq_env_volume_t *v = pseq_env1d_volume(e);
    const pseq_volume_t *rec = pseq_env_volume_record(v);
    if (rec->count < 3 || !max)
        return PSEQ_OK; /* triangulation needs a baseline */
    scan_t s;
    memset(&s, 0, sizeof s);
    s.rec = rec;
    s.v = v;
    uint32_t step = (rec->count + MAX_SCANNED - 1) / MAX_SCANNED;
    for (uint32_t k = 0; k < rec->count; k += step)
        s.slices[s.count++] = k;
    if (s.slices[s.count - 1] != rec->count - 1)
        s.slices[s.count++] = rec->count - 1;
    size_t texels = (size_t)rec->width * rec->height;
    s.omega = malloc(texels * sizeof *s.omega);
    s.dir = malloc(texels * sizeof *s.dir);
    float *rgb = malloc(texels * 3 * sizeof *rgb), *y = malloc(texels * sizeof *y);
    candidate_t *cand = NULL;
    record_t *recs = malloc(s.count * sizeof *recs);
    pseq_result_t rc = PSEQ_ERR_OUT_OF_MEMORY;
    if (!s.omega || !s.dir || !rgb || !y || !recs)
        goto done;
    for (uint32_t yy = 0; yy < rec->height; yy++)
        for (uint32_t x = 0; x < rec->width; x++) {
            size_t i = (size_t)yy * rec->width + x;
            s.omega[i] = pseq_mapping_texel_solid_angle(rec->mapping, rec->width, rec->height, x, yy);
            pseq_mapping_direction(rec->mapping, (x + 0.5) / rec->width, (yy + 0.5) / rec->height, s.dir[i]);
        }
    s.texel_angle = sqrt(4 * PSEQ_PI / texels);
    /* pass 1: the path's mean luminance and the brightest texel */
    double mean = 0, peak = 0;
    for (uint32_t j = 0; j < s.count; j++) {
        if (!slice_luminance(&s, s.slices[j], rgb, y)) {
            rc = PSEQ_ERR_UNSUPPORTED;
            goto done;
        }
        for (size_t i = 0; i < texels; i++) {
            mean += y[i] * s.omega[i];
            peak = fmax(peak, y[i]);
        }
    }
    mean /= 4 * PSEQ_PI * s.count;
    rc = PSEQ_OK;
    if (!(peak > 50 * mean))
        goto done; /* nothing stands out */
    /* pass 2: candidates brighter than the threshold, slice by slice */
    double tau = fmax(0.02 * peak, 20 * mean);
    size_t nc = 0, cap = 0;
    for (uint32_t j = 0; j < s.count; j++) {
        slice_luminance(&s, s.slices[j], rgb, y);
        for (size_t i = 0; i < texels; i++) {
            if (!(y[i] > tau))
                continue;
            if (nc == cap) {
                if (cap >= MAX_CANDIDATES)
                    goto enough; /* large bright areas are no compact source */
                size_t ncap = cap ? 2 * cap : 4096;
                candidate_t *g = realloc(cand, ncap * sizeof *g);
                if (!g) {
                    rc = PSEQ_ERR_OUT_OF_MEMORY;
                    goto done;
                }
                cand = g;
                cap = ncap;
            }
            cand[nc++] = (candidate_t){ j, (uint32_t)i, y[i], 0 };
        }
    }
enough:;
    double reach = 4 * s.texel_angle;
    for (int attempt = 0; attempt < 8 && *found < max; attempt++) {
        size_t n = collect_spots(&s, cand, nc, reach, recs);
        if (n < 3)
            break;
        double X[3];
        int ok = triangulate(recs, n, X);
        double *res = malloc(n * sizeof *res);
        if (!res) {
            rc = PSEQ_ERR_OUT_OF_MEMORY;
            goto done;
        }
        for (int round = 0; ok && round < 3; round++) {
            for (size_t k = 0; k < n; k++)
                res[k] = angular_residual(&recs[k], X);
            double *tmp = malloc(n * sizeof *tmp);
            if (!tmp)
                break;
            memcpy(tmp, res, n * sizeof *tmp);
            double med = env_percentile(tmp, n, 0.5);
            free(tmp);
            double limit = fmax(3 * med, 2 * s.texel_angle);
            for (size_t k = 0; k < n; k++)
                recs[k].inlier = res[k] <= limit;
            ok = triangulate(recs, n, X);
        }
        size_t inliers = 0;
        double *radii = malloc(n * sizeof *radii), power = 0;
        if (!radii) {
            free(res);
            rc = PSEQ_ERR_OUT_OF_MEMORY;
            goto done;
        }
        if (ok)
            for (size_t k = 0; k < n; k++)
                if (recs[k].inlier && angular_residual(&recs[k], X) < 2 * s.texel_angle) {
                    radii[inliers++] = recs[k].radius;
                    power += recs[k].power;
                }
        /* a source needs several consistent views with a real baseline */
        int accepted = ok && inliers >= 3 && inliers * 4 >= n;
        double radius = accepted ? env_percentile(radii, inliers, 0.9) + s.texel_angle : 0;
        free(radii);
        if (accepted) {
            pseq_point_source_t *src = &out[(*found)++];
            const pseq_placement_t *pl = &pseq_env1d_config(e)->placement;
            double xs[3];
            pseq_quat_rotate(pl->rotate, X, xs);
            for (int i = 0; i < 3; i++)
                src->position[i] = pl->translate[i] + pl->scale * xs[i];
            src->radius_rad = radius;
            src->power = power / inliers; /* while it is seen */
        }
        /* retire what this source (or the failed spot) explains */
        for (size_t i = 0; i < nc; i++) {
            if (cand[i].assigned)
                continue;
            const double *d = s.dir[cand[i].texel];
            for (size_t k = 0; k < n; k++) {
                if (recs[k].slice != cand[i].slice)
                    continue;
                double axis[3];
                if (accepted) {
                    for (int c = 0; c < 3; c++)
                        axis[c] = X[c] - recs[k].V[c];
                    pseq_normalize3(axis);
                } else {
                    memcpy(axis, recs[k].u, sizeof axis);
                }
                if (pseq_dot3(d, axis) >= cos((accepted ? radius : recs[k].radius) + 2 * s.texel_angle))
                    cand[i].assigned = 1;
            }
        }
        free(res);
    }
done:
    free(s.omega);
    free(s.dir);
    free(rgb);
    free(y);
    free(cand);
    free(recs);
    return rc;
}
