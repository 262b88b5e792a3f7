/* env_internal.h — what env_volume.c and env1d.c share about an opened probe
 * volume. Private to render/. Derivations: spec/environment1d.md. */
#ifndef PSEQ_RENDER_ENV_INTERNAL_H
#define PSEQ_RENDER_ENV_INTERNAL_H

#include <math.h>

#include "pseq.h"
#include "pseq_env.h"
#include "pseq_light.h"
#include "pseq_pixel.h"
#include "pseq_records.h"
#include "texel.h"

/* g(c) = σ·cos(θ/2) tabulated over c = cos(θ/2) in [0, 1] (spec/environment1d.md §3). */
#define ENV_OFFSET_TABLE 512

struct pseq_env_volume {
    pseq_reader_t *reader;
    pseq_payload_t payload;
    pseq_volume_t rec;
    uint64_t payload_hash;     /* the record's stored checksum (spec/format.md §3) */
    int mapped;
    size_t slice_texels;       /* width × height */
    size_t slice_bytes;
    const unsigned char *pixels;
    double *z;                 /* [count] slice positions, metres along the axis */
    double (*camera)[3];       /* [count] unit direction towards each probe's camera (rig +z in world) */
    double *camera_axial;      /* [count] camera · axis */
    int uniform_camera;        /* every camera direction within 1e-6 rad of camera_mean */
    double camera_mean[3];
    double camera_mean_axial;
    int uniform_spacing;       /* z_k = z_0 + k·dz to 1e-9 of the range */
    double dz_inverse;
    double offset_g[ENV_OFFSET_TABLE + 1];
    int probe_set;             /* a probe set (kind 13): entries lie anywhere, not on the axis */
    char message[512];
};

/* IEEE half → float without a table (a 256 KiB table would crowd the cache
 * the texels need): Giesen's "half to float done quick", exact for every
 * value, denormals, infinities and NaNs included. */
static inline float env_half(uint16_t h)
{
    union {
        uint32_t u;
        float f;
    } o, magic = { 113u << 23 };
    const uint32_t shifted_exp = 0x7c00u << 13;
    o.u = (uint32_t)(h & 0x7fffu) << 13;
    uint32_t exp = shifted_exp & o.u;
    o.u += (127u - 15u) << 23;
    if (exp == shifted_exp) {
        o.u += (128u - 16u) << 23; /* Inf, NaN */
    } else if (exp == 0) {
        o.u += 1u << 23; /* zero, denormal */
        o.f -= magic.f;
    }
    o.u |= (uint32_t)(h & 0x8000u) << 16;
    return o.f;
}

#define ENV_INLINE static inline __attribute__((always_inline))

/* rgb = Σ_i w_i · ((1−t)·texel_i(k0) + t·texel_i(k1)) · scale: bilinear in
 * two slices and linear between them, with one footprint (k0 = k1 and t = 0
 * for a single slice). */
ENV_INLINE void env_fetch2(const struct pseq_env_volume *v, uint32_t k0, uint32_t k1, float t,
                           const texel_footprint_t *f, float scale, float rgb[3])
{
    const unsigned char *b0 = v->pixels + (size_t)k0 * v->slice_bytes;
    const unsigned char *b1 = v->pixels + (size_t)k1 * v->slice_bytes;
    float w0 = (1 - t) * scale, w1 = t * scale, r = 0, g = 0, b = 0;
    switch (v->rec.pixel_type) {
    case PSEQ_PIXEL_HALF:
        for (int i = 0; i < 4; i++) {
            const uint16_t *p = (const uint16_t *)(const void *)b0 + f->index[i] * 3;
            const uint16_t *q = (const uint16_t *)(const void *)b1 + f->index[i] * 3;
            float a = f->weight[i] * w0, c = f->weight[i] * w1;
            r += a * env_half(p[0]) + c * env_half(q[0]);
            g += a * env_half(p[1]) + c * env_half(q[1]);
            b += a * env_half(p[2]) + c * env_half(q[2]);
        }
        break;
    case PSEQ_PIXEL_FLOAT:
        for (int i = 0; i < 4; i++) {
            const float *p = (const float *)(const void *)b0 + f->index[i] * 3;
            const float *q = (const float *)(const void *)b1 + f->index[i] * 3;
            float a = f->weight[i] * w0, c = f->weight[i] * w1;
            r += a * p[0] + c * q[0];
            g += a * p[1] + c * q[1];
            b += a * p[2] + c * q[2];
        }
        break;
    default: /* shared-exponent types: 4 bytes per RGB texel */
        for (int i = 0; i < 4; i++) {
            float p[3], q[3];
            pseq_pixels_decode(v->rec.pixel_type, 3, b0 + f->index[i] * 4, 1, p);
            pseq_pixels_decode(v->rec.pixel_type, 3, b1 + f->index[i] * 4, 1, q);
            float a = f->weight[i] * w0, c = f->weight[i] * w1;
            r += a * p[0] + c * q[0];
            g += a * p[1] + c * q[1];
            b += a * p[2] + c * q[2];
        }
        break;
    }
    rgb[0] = r;
    rgb[1] = g;
    rgb[2] = b;
}

/* One texel of slice k (texel index within the slice) as RGB. */
static inline void env_texel(const struct pseq_env_volume *v, uint32_t k, size_t index, float rgb[3])
{
    const unsigned char *b = v->pixels + (size_t)k * v->slice_bytes;
    switch (v->rec.pixel_type) {
    case PSEQ_PIXEL_HALF: {
        const uint16_t *p = (const uint16_t *)(const void *)b + index * 3;
        rgb[0] = env_half(p[0]), rgb[1] = env_half(p[1]), rgb[2] = env_half(p[2]);
        break;
    }
    case PSEQ_PIXEL_FLOAT: {
        const float *p = (const float *)(const void *)b + index * 3;
        rgb[0] = p[0], rgb[1] = p[1], rgb[2] = p[2];
        break;
    }
    default:
        pseq_pixels_decode(v->rec.pixel_type, 3, b + index * 4, 1, rgb);
        break;
    }
}

/* pseq_env_volume_open for record kind `kind`: PSEQ_KIND_VOLUME, or
 * PSEQ_KIND_PROBE_SET (env_lightfield.c), whose z may repeat, so that a
 * probe set gets the same camera directions, offset table and texel access. */
pseq_result_t env_volume_open_kind(pseq_env_volume_t **v, const char *path, uint32_t which, uint32_t flags,
                                   uint16_t kind);

/* What env_blob.c needs of a lookup (env1d.c): P and d in the volume's frame,
 * a volume-frame direction back in the scene, and the slices (k0, k1, weight
 * t of k1) environment1D reads for (P, d), all in the volume's frame. */
void env1d_to_volume(const pseq_env1d_t *e, const double P[3], const double d[3], double pv[3], double dv[3]);
void env1d_direction_to_scene(const pseq_env1d_t *e, const double dv[3], double ds[3]);
void env1d_slices(const pseq_env1d_t *e, const double pv[3], const double dv[3], uint32_t *k0, uint32_t *k1,
                  float *t);
/* The placement env1d_to_volume applies (x_v = Rᵀ(x − T)·inv_scale, R row-major). */
void env1d_frame(const pseq_env1d_t *e, const double **rot, const double **translate, double *inv_scale);

/* The depth mode's ray of the data for (pv, dv) (volume frame, dv unit):
 * the axis point A and direction u the lookup reads (depth-proxy.md §3).
 * Returns 0 (A, u untouched) in the other modes. */
int env1d_depth_ray(const pseq_env1d_t *e, const double pv[3], const double dv[3], double A[3], double u[3]);

/* env_batch.c's paths for the blend (tests run each against the scalar
 * lookup); env_batch_best_path is what this CPU runs. */
enum { ENV_BATCH_SCALAR = 0, ENV_BATCH_SSE2 = 1, ENV_BATCH_AVX2 = 2 };
int env_batch_best_path(void);
void env_batch_path(const pseq_env1d_t *e, size_t n, const double *P, const double *d, float *rgb, int path);
/* The source sampler of env_blob.c for lookup e. */
void env_blob_sampler(const pseq_env1d_t *e, pseq_source_sampler_t *s);

/* env_light_store.c: the light-tables record of a light (spec/format.md
 * §6.11). The version names what the builder makes (dir_tables.c,
 * env_sources.c, environment1D itself): bump it whenever their output
 * changes for the same volume and options, so older records are rebuilt. */
#define ENV_LIGHT_TABLES_VERSION 2
uint64_t env_light_key(const pseq_env1d_t *e, const pseq_dir_tables_options_t *t, int sources);
/* 1 with the matching record of the volume's file parsed into *rec (arrays
 * in *payload, to release with env_light_release); 0 when there is none,
 * *stale saying whether light-tables records were there but none matched
 * (another volume or options, another version, or damaged). Reads through
 * the volume's reader: not from several threads at once. */
int env_light_find_stored(const pseq_env1d_t *e, const pseq_dir_tables_options_t *t, int sources, uint64_t key,
                          pseq_payload_t *payload, pseq_light_tables_t *rec, int *stale);
void env_light_release(const pseq_env1d_t *e, pseq_payload_t *payload);

/* σ of a probe whose camera direction makes cos θ = cos_theta with the ray. */
static inline double env_offset_from_cos(const struct pseq_env_volume *v, double cos_theta)
{
    double c2 = 0.5 * (1 + cos_theta);
    double c = c2 > 0 ? sqrt(c2) : 0;
    double x = c * ENV_OFFSET_TABLE;
    int i = (int)x;
    if (i >= ENV_OFFSET_TABLE)
        i = ENV_OFFSET_TABLE - 1;
    double t = x - i;
    double g = v->offset_g[i] + t * (v->offset_g[i + 1] - v->offset_g[i]);
    /* σ = g/c grows without bound at the rim (θ → π); 1e-12 keeps it finite,
     * and such rays clamp to an end of the volume anyway. */
    return g / (c > 1e-12 ? c : 1e-12);
}

/* The slices around position z (metres along the axis): k0 ≤ k1 = k0 or k0+1
 * and weight t of k1, clamped to the ends (5.4: "the outermost sample"). */
static inline void env_bracket(const struct pseq_env_volume *v, double z, uint32_t *k0, uint32_t *k1, float *t)
{
    uint32_t n = v->rec.count;
    if (!(z > v->z[0])) { /* also NaN */
        *k0 = *k1 = 0;
        *t = 0;
        return;
    }
    if (z >= v->z[n - 1]) {
        *k0 = *k1 = n - 1;
        *t = 0;
        return;
    }
    uint32_t lo;
    if (v->uniform_spacing) {
        double x = (z - v->z[0]) * v->dz_inverse;
        lo = (uint32_t)x;
        if (lo > n - 2)
            lo = n - 2;
    } else { /* largest lo with z[lo] <= z */
        uint32_t a = 0, b = n - 1;
        while (b - a > 1) {
            uint32_t m = a + (b - a) / 2;
            if (v->z[m] <= z)
                a = m;
            else
                b = m;
        }
        lo = a;
    }
    double tt = (z - v->z[lo]) / (v->z[lo + 1] - v->z[lo]);
    *k0 = lo;
    *k1 = lo + 1;
    *t = (float)(tt < 0 ? 0 : tt > 1 ? 1 : tt);
}

/* The slice nearest position z. */
static inline uint32_t env_nearest(const struct pseq_env_volume *v, double z)
{
    uint32_t k0, k1;
    float t;
    env_bracket(v, z, &k0, &k1, &t);
    return t > 0.5f ? k1 : k0;
}

/* The q-quantile (0..1, nearest rank) of x[0..n), n > 0; sorts x
 * (env_sources.c). */
double env_percentile(double *x, size_t n, double q);

#endif /* PSEQ_RENDER_ENV_INTERNAL_H */
