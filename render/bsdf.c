/* bsdf.c — diffuse, mirror and glossy reflection (spec/scene.md §4).
 *
 * Glossy is single-scattering GGX (Trowbridge–Reitz) microfacet reflection
 * (Walter et al. 2007) with Smith's height-correlated masking–shadowing
 * G2 = 1/(1 + Λ(wo) + Λ(wi)) (Heitz 2014) and Schlick's Fresnel with F0 =
 * color. It is sampled from the distribution of visible normals (Heitz 2018),
 * whose density is G1(wo)·D(h)/(4·cos θo) and whose weight f·cos/pdf is
 * F·G2/G1(wo) ≤ 1: no material returns more energy than it receives. */
#include <math.h>

#include "bsdf.h"
#include "libformat/util/vecmath.h"

int bsdf_is_delta(const pseq_material_t *m)
{
    return m->type == PSEQ_MATERIAL_MIRROR;
}

double ggx_d(double alpha, const double h[3])
{
    if (h[2] <= 0)
        return 0;
    double a2 = alpha * alpha, c2 = h[2] * h[2];
    double k = c2 * (a2 - 1) + 1;
    return a2 / (PSEQ_PI * k * k);
}

double ggx_lambda(double alpha, const double w[3])
{
    double c2 = w[2] * w[2], s2 = 1 - c2;
    if (s2 <= 0)
        return 0;
    double t2 = s2 / c2;
    return 0.5 * (-1 + sqrt(1 + alpha * alpha * t2));
}

static void schlick(const float f0[3], double cos_h, double out[3])
{
    double m = 1 - (cos_h < 0 ? 0 : cos_h > 1 ? 1 : cos_h), m5 = m * m * m * m * m;
    for (int i = 0; i < 3; i++)
        out[i] = f0[i] + (1 - f0[i]) * m5;
}

void bsdf_eval(const pseq_material_t *m, const double wo[3], const double wi[3], double f[3], double *pdf)
{
    f[0] = f[1] = f[2] = 0;
    *pdf = 0;
    if (wo[2] <= 0 || wi[2] <= 0)
        return;
    switch (m->type) {
    case PSEQ_MATERIAL_DIFFUSE:
        for (int i = 0; i < 3; i++)
            f[i] = m->color[i] / PSEQ_PI;
        *pdf = wi[2] / PSEQ_PI;
        return;
    case PSEQ_MATERIAL_GLOSSY: {
        double h[3] = { wo[0] + wi[0], wo[1] + wi[1], wo[2] + wi[2] };
        if (!(pseq_normalize3(h) > 0))
            return;
        double a = m->roughness, D = ggx_d(a, h), lo = ggx_lambda(a, wo), li = ggx_lambda(a, wi);
        double G2 = 1 / (1 + lo + li), G1 = 1 / (1 + lo), F[3];
        schlick(m->color, pseq_dot3(wo, h), F);
        for (int i = 0; i < 3; i++)
            f[i] = D * G2 * F[i] / (4 * wo[2] * wi[2]);
        *pdf = G1 * D / (4 * wo[2]);
        return;
    }
    default: /* mirror: delta */
        return;
    }
}

/* Heitz 2018, "Sampling the GGX Distribution of Visible Normals", listing 1. */
static void sample_vndf(double alpha, const double wo[3], double u0, double u1, double h[3])
{
    double vh[3] = { alpha * wo[0], alpha * wo[1], wo[2] };
    pseq_normalize3(vh);
    double len2 = vh[0] * vh[0] + vh[1] * vh[1];
    double t1v[3] = { 1, 0, 0 }, t2v[3];
    if (len2 > 0) {
        double inv = 1 / sqrt(len2);
        t1v[0] = -vh[1] * inv;
        t1v[1] = vh[0] * inv;
        t1v[2] = 0;
    }
    pseq_cross3(vh, t1v, t2v);
    double r = sqrt(u0), phi = 2 * PSEQ_PI * u1;
    double t1 = r * cos(phi), t2 = r * sin(phi), s = 0.5 * (1 + vh[2]);
    t2 = (1 - s) * sqrt(fmax(0.0, 1 - t1 * t1)) + s * t2;
    double t3 = sqrt(fmax(0.0, 1 - t1 * t1 - t2 * t2));
    double nh[3];
    for (int i = 0; i < 3; i++)
        nh[i] = t1 * t1v[i] + t2 * t2v[i] + t3 * vh[i];
    h[0] = alpha * nh[0];
    h[1] = alpha * nh[1];
    h[2] = fmax(1e-12, nh[2]);
    pseq_normalize3(h);
}

int bsdf_sample(const pseq_material_t *m, const double wo[3], double u0, double u1, bsdf_sample_t *s)
{
    s->delta = 0;
    s->pdf = 0;
    s->weight[0] = s->weight[1] = s->weight[2] = 0;
    if (wo[2] <= 0)
        return 0;
    switch (m->type) {
    case PSEQ_MATERIAL_DIFFUSE: {
        /* cosine-weighted hemisphere via Shirley–Chiu's concentric disc */
        double a = 2 * u0 - 1, b = 2 * u1 - 1, r, phi;
        if (a == 0 && b == 0) {
            r = 0, phi = 0;
        } else if (fabs(a) > fabs(b)) {
            r = a, phi = PSEQ_PI / 4 * (b / a);
        } else {
            r = b, phi = PSEQ_PI / 2 - PSEQ_PI / 4 * (a / b);
        }
        s->wi[0] = r * cos(phi);
        s->wi[1] = r * sin(phi);
        s->wi[2] = sqrt(fmax(0.0, 1 - s->wi[0] * s->wi[0] - s->wi[1] * s->wi[1]));
        if (s->wi[2] <= 0)
            return 0;
        s->pdf = s->wi[2] / PSEQ_PI;
        for (int i = 0; i < 3; i++)
            s->weight[i] = m->color[i];
        return 1;
    }
    case PSEQ_MATERIAL_MIRROR:
        s->wi[0] = -wo[0];
        s->wi[1] = -wo[1];
        s->wi[2] = wo[2];
        s->delta = 1;
        for (int i = 0; i < 3; i++)
            s->weight[i] = m->color[i];
        return 1;
    default: {
        double a = m->roughness, h[3];
        sample_vndf(a, wo, u0, u1, h);
        double oh = pseq_dot3(wo, h);
        for (int i = 0; i < 3; i++)
            s->wi[i] = 2 * oh * h[i] - wo[i];
        if (s->wi[2] <= 0 || oh <= 0)
            return 0;
        double lo = ggx_lambda(a, wo), li = ggx_lambda(a, s->wi), F[3];
        schlick(m->color, oh, F);
        double g = (1 + lo) / (1 + lo + li); /* G2 / G1(wo) */
        for (int i = 0; i < 3; i++)
            s->weight[i] = F[i] * g;
        s->pdf = ggx_d(a, h) / (4 * wo[2] * (1 + lo));
        return s->pdf > 0;
    }
    }
}
