/* integrator.c — unidirectional path tracing with next-event estimation
 * (spec/scene.md §7). At every non-specular vertex the light is sampled
 * (pseq_light_sample) and the BSDF is sampled; both estimate the same
 * direct light and are combined by the power heuristic (Veach 1997, β = 2)
 * using each strategy's density for the other's direction. Paths that
 * leave the scene after a specular bounce take the light at full weight.
 * Russian roulette from the fourth vertex keeps the estimate unbiased.
 * Synthetic objects shadow and reflect each other; the light is what
 * arrives from outside them (environment1D(P, d) or any radiance field).
 * The light's radiance only multiplies a contribution, so its lookups may
 * be queued and made later in a batch (lookup_queue.h). */
#include <math.h>

#include "bsdf.h"
#include "libformat/util/vecmath.h"
#include "render_internal.h"

/* Duff et al. 2017, "Building an Orthonormal Basis, Revisited". */
static void basis(const double n[3], double t[3], double b[3])
{
    double sign = copysign(1.0, n[2]);
    double a = -1 / (sign + n[2]), c = n[0] * n[1] * a;
    t[0] = 1 + sign * n[0] * n[0] * a;
    t[1] = sign * c;
    t[2] = -sign * n[0];
    b[0] = c;
    b[1] = sign + n[1] * n[1] * a;
    b[2] = -n[1];
}

static void to_local(const double t[3], const double b[3], const double n[3], const double w[3], double out[3])
{
    out[0] = pseq_dot3(w, t);
    out[1] = pseq_dot3(w, b);
    out[2] = pseq_dot3(w, n);
}

static void to_world(const double t[3], const double b[3], const double n[3], const double w[3], double out[3])
{
    for (int i = 0; i < 3; i++)
        out[i] = w[0] * t[i] + w[1] * b[i] + w[2] * n[i];
}

static double power_heuristic(double a, double b)
{
    double a2 = a * a, b2 = b * b;
    if (!isfinite(a2)) /* a dominates */
        return 1;
    return a2 + b2 > 0 ? a2 / (a2 + b2) : 0;
}

/* A point just off the surface on the side of ng: ray origins. */
static void offset(const double p[3], const double ng[3], double out[3])
{
    double m = fmax(fabs(p[0]), fmax(fabs(p[1]), fabs(p[2])));
    double eps = 1e-7 * (1 + m);
    for (int i = 0; i < 3; i++)
        out[i] = p[i] + eps * ng[i];
}

int integrate_path(const integrator_t *it, const double o_in[3], const double d_in[3], sampler_t *smp, double L[3],
                   lookup_queue_t *queue)
{
    const pseq_light_t *light = it->light;
    const bvh_t *bvh = &it->geometry->bvh;
    int can_sample = pseq_light_can_sample(light);
    double o[3] = { o_in[0], o_in[1], o_in[2] }, d[3] = { d_in[0], d_in[1], d_in[2] };
    double beta[3] = { 1, 1, 1 }, prev_pdf = 0, prev_p[3] = { o[0], o[1], o[2] };
    int prev_delta = 1;
    pseq_light_point_t lp; /* the light's view of the current (then previous) vertex */
    L[0] = L[1] = L[2] = 0;
    for (uint32_t depth = 0;; depth++) {
        hit_t h;
        if (!bvh_intersect(bvh, o, d, INFINITY, &h)) {
            if (depth == 0)
                return 0;
            double w = prev_delta || !can_sample ? 1 : power_heuristic(prev_pdf, pseq_light_pdf_at(light, &lp, d));
            if (queue) { /* (β·w)·L, as below */
                double a[3] = { beta[0] * w, beta[1] * w, beta[2] * w };
                lookup_queue_push(queue, prev_p, d, a, 1);
                break;
            }
            float le[3];
            light->radiance(light->ctx, prev_p, d, le);
            for (int i = 0; i < 3; i++)
                L[i] += beta[i] * w * le[i];
            break;
        }
        if (depth >= it->max_depth)
            break;
        surface_t s;
        prim_surface(&bvh->prims[h.prim], &h, o, d, &s);
        const pseq_material_t *m = &it->scene->materials[s.material];
        /* two-sided: face the geometric normal towards the viewer; a shading
         * normal on the far side falls back to the geometric one */
        double wo_w[3] = { -d[0], -d[1], -d[2] };
        if (pseq_dot3(s.ng, wo_w) < 0)
            for (int i = 0; i < 3; i++)
                s.ng[i] = -s.ng[i], s.ns[i] = -s.ns[i];
        if (pseq_dot3(s.ns, wo_w) <= 0)
            for (int i = 0; i < 3; i++)
                s.ns[i] = s.ng[i];
        double t[3], b[3], wo[3], p_off[3];
        basis(s.ns, t, b);
        to_local(t, b, s.ns, wo_w, wo);
        offset(s.p, s.ng, p_off);

        /* next-event estimation: light sampling, weighed against the BSDF */
        /* each 2-D decision takes one stratified pair: the light's direction,
         * the BSDF's direction, then the light's strategy and the roulette */
        double ul[3], u0, u1, urr;
        sampler_2d(smp, &ul[0], &ul[1]);
        sampler_2d(smp, &u0, &u1);
        sampler_2d(smp, &ul[2], &urr);
        if (can_sample && !bsdf_is_delta(m)) {
            double wi_w[3], pdf_l;
            pseq_light_prepare(light, s.p, &lp);
            if (pseq_light_sample_at(light, &lp, ul, wi_w, &pdf_l) && pseq_dot3(wi_w, s.ng) > 0) {
                double wi[3], f[3], pdf_b;
                to_local(t, b, s.ns, wi_w, wi);
                bsdf_eval(m, wo, wi, f, &pdf_b);
                if ((f[0] > 0 || f[1] > 0 || f[2] > 0) && !bvh_occluded(bvh, p_off, wi_w, INFINITY)) {
                    double w = power_heuristic(pdf_l, pdf_b) * wi[2] / pdf_l;
                    if (queue) { /* ((β·f)·L)·w, as below */
                        double a[3] = { beta[0] * f[0], beta[1] * f[1], beta[2] * f[2] };
                        lookup_queue_push(queue, s.p, wi_w, a, w);
                    } else {
                        float le[3];
                        light->radiance(light->ctx, s.p, wi_w, le);
                        for (int i = 0; i < 3; i++)
                            L[i] += beta[i] * f[i] * le[i] * w;
                    }
                }
            }
        }

        /* continue the path by BSDF sampling */
        bsdf_sample_t bs;
        if (!bsdf_sample(m, wo, u0, u1, &bs))
            break;
        double wi_w[3];
        to_world(t, b, s.ns, bs.wi, wi_w);
        if (pseq_dot3(wi_w, s.ng) <= 0) /* shading normal sent it below the surface */
            break;
        for (int i = 0; i < 3; i++)
            beta[i] *= bs.weight[i];
        if (depth >= 3) { /* Russian roulette */
            double q = fmax(0.05, 1 - fmax(beta[0], fmax(beta[1], beta[2])));
            if (urr < q)
                break;
            for (int i = 0; i < 3; i++)
                beta[i] /= 1 - q;
        }
        if (!(beta[0] > 0 || beta[1] > 0 || beta[2] > 0))
            break;
        prev_pdf = bs.pdf;
        prev_delta = bs.delta;
        for (int i = 0; i < 3; i++) {
            prev_p[i] = s.p[i];
            o[i] = p_off[i];
            d[i] = wi_w[i];
        }
    }
    return 1;
}
