/* bsdf.h — the three materials of spec/scene.md §4 in a local shading frame
 * (z the shading normal, wo.z > 0). Each returns f (without the cosine) and
 * the density of its own sampling routine, so the integrator can weigh
 * light and BSDF samples by MIS. Private to render/. */
#ifndef PSEQ_RENDER_BSDF_H
#define PSEQ_RENDER_BSDF_H

#include "pseq_render.h"

typedef struct bsdf_sample {
    double wi[3];     /* local, unit */
    double weight[3]; /* f·cos θi / pdf */
    double pdf;       /* solid angle density; 0 for delta lobes */
    int delta;        /* a perfect mirror: no density, no light sampling */
} bsdf_sample_t;

/* f(wo, wi) and *pdf of bsdf_sample choosing wi; both 0 for delta lobes or
 * wi below the surface. */
void bsdf_eval(const pseq_material_t *m, const double wo[3], const double wi[3], double f[3], double *pdf);
/* Sample wi from u0, u1 in [0,1); returns 0 when the sample is lost
 * (reflected below the surface). */
int bsdf_sample(const pseq_material_t *m, const double wo[3], double u0, double u1, bsdf_sample_t *s);
/* 1 for materials with only a delta lobe. */
int bsdf_is_delta(const pseq_material_t *m);

/* GGX pieces, exposed for tests: D(h), Smith Λ(w), for α. */
double ggx_d(double alpha, const double h[3]);
double ggx_lambda(double alpha, const double w[3]);

#endif /* PSEQ_RENDER_BSDF_H */
