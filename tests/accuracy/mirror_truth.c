/* mirror_truth.c — the brute-force rig model of mirror_truth.h. */
#include "mirror_truth.h"

#include <math.h>
#include <string.h>

static const double PI = 3.14159265358979323846;

static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

void truth_rotate(const double q[4], const double v[3], double out[3])
{
    /* v' = v + 2w(u×v) + 2u×(u×v), u the vector part. */
    double u[3] = { q[1], q[2], q[3] }, t[3], c[3];
    t[0] = 2 * (u[1] * v[2] - u[2] * v[1]);
    t[1] = 2 * (u[2] * v[0] - u[0] * v[2]);
    t[2] = 2 * (u[0] * v[1] - u[1] * v[0]);
    c[0] = u[1] * t[2] - u[2] * t[1];
    c[1] = u[2] * t[0] - u[0] * t[2];
    c[2] = u[0] * t[1] - u[1] * t[0];
    for (int k = 0; k < 3; k++)
        out[k] = v[k] + q[0] * t[k] + c[k];
}

/* (angle from world +z, azimuth about it from +x towards +y), degrees: spread
 * over the sphere, none beyond 130° from +z (the camera side), so that
 * each spot and its window lie where every rig sees the environment well, where the sphere hides the view. */
static const double spots[TRUTH_SPOTS][2] = { { 0, 0 },     { 45, 30 },   { 45, 210 },  { 75, 100 }, { 75, 280 },
                                              { 100, 0 },   { 100, 170 }, { 115, 60 },  { 115, 240 },
                                              { 125, 130 }, { 125, 310 }, { 128, 20 },  { 130, 200 }, { 60, 150 } };

void truth_spot_direction(int k, double d[3])
{
    double t = spots[k][0] * PI / 180, p = spots[k][1] * PI / 180;
    d[0] = sin(t) * cos(p);
    d[1] = sin(t) * sin(p);
    d[2] = cos(t);
}

void truth_env_base(const double d[3], double rgb[3])
{
    rgb[0] = 0.5 + 0.2 * d[1] + 0.1 * d[0];
    rgb[1] = 0.45 + 0.15 * d[1] - 0.1 * d[2];
    rgb[2] = 0.4 + 0.25 * d[1] + 0.05 * d[0] * d[2];
}

/* Bilinear lookup of a latlong image, pixel centres at ((x+½)/W, (y+½)/H),
 * longitude λ = π(1 − 2u) with D = (sin λ cos φ, sin φ, cos λ cos φ),
 * latitude φ = π(½ − v) (spec/conventions.md §4.1). */
static void latlong_lookup(const truth_env_t *e, const double d[3], double rgb[3])
{
    double lam = atan2(d[0], d[2]), phi = asin(fmax(-1.0, fmin(1.0, d[1])));
    double u = 0.5 * (1 - lam / PI), v = 0.5 - phi / PI;
    double x = u * e->width - 0.5, y = v * e->height - 0.5;
    double fx = floor(x), fy = floor(y), ax = x - fx, ay = y - fy;
    long x0 = (long)fx, y0 = (long)fy;
    rgb[0] = rgb[1] = rgb[2] = 0;
    for (int j = 0; j < 2; j++)
        for (int i = 0; i < 2; i++) {
            long xx = ((x0 + i) % (long)e->width + (long)e->width) % (long)e->width;
            long yy = y0 + j < 0 ? 0 : y0 + j >= (long)e->height ? (long)e->height - 1 : y0 + j;
            double wgt = (i ? ax : 1 - ax) * (j ? ay : 1 - ay);
            const float *p = e->latlong + ((size_t)yy * e->width + (size_t)xx) * 3;
            for (int c = 0; c < 3; c++)
                rgb[c] += wgt * p[c];
        }
}

void truth_env(const truth_env_t *e, const double d[3], double rgb[3])
{
    if (e->latlong) {
        latlong_lookup(e, d, rgb);
        return;
    }
    truth_env_base(d, rgb);
    /* The target leaves a smooth cap straight behind the sphere, as a wall
     * far behind a real ball would: what a camera sees just past the
     * outline is then smooth, as pseq calibrate sphere expects. */
    if (e->target && d[2] > -cos(TRUTH_TARGET_CAP_DEG * PI / 180)) {
        double cell = 5 * PI / 180, lam = atan2(d[0], d[2]), phi = asin(fmax(-1.0, fmin(1.0, d[1])));
        int odd = ((long)floor(lam / cell) + (long)floor(phi / cell)) & 1;
        for (int c = 0; c < 3; c++)
            rgb[c] *= odd ? 1.6 : 0.4;
        return;
    }
    if (e->target)
        return;
    double s = TRUTH_SPOT_SIGMA_DEG * PI / 180;
    for (int k = 0; k < TRUTH_SPOTS; k++) {
        double a[3];
        truth_spot_direction(k, a);
        double cosang = dot3(a, d);
        if (cosang < cos(4 * s))
            continue;
        double ang = acos(fmin(1.0, cosang));
        double g = TRUTH_SPOT_PEAK * exp(-0.5 * ang * ang / (s * s));
        rgb[0] += g;
        rgb[1] += 0.8 * g;
        rgb[2] += 0.6 * g;
    }
}

void truth_near_default(truth_near_t *n)
{
    memset(n, 0, sizeof *n);
    n->on = 1;
    /* A lamp above and beside the path, slats between it and the path. */
    n->lamp_centre[0] = 0.06;
    n->lamp_centre[1] = 0.30;
    n->lamp_centre[2] = 0.02;
    n->lamp_radius = 0.02;
    n->lamp_radiance = 40;
    n->slat_y0 = 0.15;
    n->slat_y1 = 0.16;
    n->slat_z0 = -0.30;
    n->slat_pitch = 0.06;
    n->slat_width = 0.03;
    n->slat_count = 10;
}

/* Nearest t > 0 at which the ray enters the box [lo, hi] (slab method), or −1. */
static double box_hit(const double o[3], const double d[3], const double lo[3], const double hi[3])
{
    double t0 = -INFINITY, t1 = INFINITY;
    for (int k = 0; k < 3; k++) {
        if (fabs(d[k]) < 1e-300) {
            if (o[k] < lo[k] || o[k] > hi[k])
                return -1;
            continue;
        }
        double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
        if (a > b) {
            double t = a;
            a = b;
            b = t;
        }
        t0 = fmax(t0, a);
        t1 = fmin(t1, b);
    }
    return t1 >= t0 && t1 > 0 ? (t0 > 0 ? t0 : 0) : -1;
}

/* Nearest t > 0 where o + t·d (d unit) meets the sphere |x − c| = r, or −1. */
static double sphere_hit(const double o[3], const double d[3], const double c[3], double r)
{
    double oc[3] = { o[0] - c[0], o[1] - c[1], o[2] - c[2] };
    double b = dot3(oc, d), q = dot3(oc, oc) - r * r, disc = b * b - q;
    if (disc < 0)
        return -1;
    double s = sqrt(disc), t = -b - s;
    if (t > 0)
        return t;
    t = -b + s;
    return t > 0 ? t : -1;
}

void truth_trace(const truth_env_t *e, const truth_near_t *n, const double o[3], const double d[3], double rgb[3])
{
    if (n && n->on) {
        double best = INFINITY;
        int what = 0; /* 1 lamp, 2 slat */
        double t = sphere_hit(o, d, n->lamp_centre, n->lamp_radius);
        if (t > 0) {
            best = t;
            what = 1;
        }
        for (int k = 0; k < n->slat_count; k++) {
            double lo[3] = { -0.5, n->slat_y0, n->slat_z0 + k * n->slat_pitch };
            double hi[3] = { 0.5, n->slat_y1, lo[2] + n->slat_width };
            double s = box_hit(o, d, lo, hi);
            if (s >= 0 && s < best) {
                best = s;
                what = 2;
            }
        }
        if (what == 1) {
            rgb[0] = rgb[1] = rgb[2] = n->lamp_radiance;
            return;
        }
        if (what == 2) {
            rgb[0] = rgb[1] = rgb[2] = 0;
            return;
        }
    }
    truth_env(e, d, rgb);
}

int truth_camera_ray(const truth_camera_t *c, double px, double py, double origin[3], double dir[3])
{
    /* image point in units of the outline radius, x right, y up */
    double a = (px - c->cx) / c->r, b = -(py - c->cy) / c->r;
    double o[3], d[3];
    if (c->perspective) {
        double tan_limb = c->R / sqrt(c->D * c->D - c->R * c->R);
        o[0] = 0;
        o[1] = 0;
        o[2] = c->D;
        d[0] = a * tan_limb;
        d[1] = b * tan_limb;
        d[2] = -1;
    } else {
        o[0] = a * c->R;
        o[1] = b * c->R;
        o[2] = 10 * c->R;
        d[0] = d[1] = 0;
        d[2] = -1;
    }
    double len = sqrt(dot3(d, d));
    for (int k = 0; k < 3; k++)
        d[k] /= len;
    /* ray–sphere: |o + t·d|² = R² */
    double bb = dot3(o, d), cc = dot3(o, o) - c->R * c->R, disc = bb * bb - cc;
    if (!(disc > 0)) { /* past the sphere: the camera sees the scene behind it */
        memcpy(origin, o, 3 * sizeof *o);
        memcpy(dir, d, 3 * sizeof *d);
        return 0;
    }
    double t = -bb - sqrt(disc), p[3], n[3];
    for (int k = 0; k < 3; k++) {
        p[k] = o[k] + t * d[k];
        n[k] = p[k] / c->R;
    }
    double dn = dot3(d, n);
    for (int k = 0; k < 3; k++) {
        origin[k] = p[k];
        dir[k] = d[k] - 2 * dn * n[k]; /* mirror reflection */
    }
    return 1;
}

void truth_render(const truth_camera_t *c, const truth_env_t *e, const truth_near_t *n, const double pos[3],
                  const double q[4], float *out)
{
    int ss = c->supersample > 0 ? c->supersample : 1;
    for (uint32_t y = 0; y < c->height; y++)
        for (uint32_t x = 0; x < c->width; x++) {
            double sum[3] = { 0, 0, 0 };
            for (int j = 0; j < ss; j++)
                for (int i = 0; i < ss; i++) {
                    double start[3], dir[3], ow[3], dw[3], rgb[3];
                    truth_camera_ray(c, x + (i + 0.5) / ss, y + (j + 0.5) / ss, start, dir);
                    truth_rotate(q, start, ow);
                    truth_rotate(q, dir, dw);
                    for (int k = 0; k < 3; k++)
                        ow[k] += pos[k];
                    double l = sqrt(dot3(dw, dw));
                    for (int k = 0; k < 3; k++)
                        dw[k] /= l;
                    truth_trace(e, n, ow, dw, rgb);
                    for (int k = 0; k < 3; k++)
                        sum[k] += rgb[k];
                }
            for (int k = 0; k < 3; k++)
                out[((size_t)y * c->width + x) * 3 + k] = (float)(sum[k] / (ss * ss));
        }
}
