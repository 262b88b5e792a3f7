/* lighting_quadrature.c — one voxel's integral of the incident radiance and
 * its SH projection: blocks of the volume's texels, refined texel by texel
 * where a lamp may show and where the error estimate asks
 * (lighting_quadrature.h). */
#include "lighting_quadrature.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"
#include "pseq_pixel.h"

struct lighting_rules {
    size_t blocks;
    double *block_dir;    /* [blocks][3], in refinement order (most important first) */
    double *block_omega;  /* [blocks] */
    double *block_basis;  /* [blocks][9] */
    double *checker;      /* [blocks]: weight in the embedded rule (every other block, twice) */
    size_t first_refined; /* blocks refined in every voxel: those that may hold much light */
    uint32_t (*rect)[4];  /* [blocks]: texels [x0, x1) × [y0, y1) */
    uint32_t mapping, width, height;
    size_t block_samples; /* most samples of one block: 2 × 2 per texel */
    /* The samples of the first `cached` blocks (those every voxel refines, up
     * to CACHED_SAMPLES), block by block; the others' are made when needed. */
    size_t cached;
    size_t *first_texel;  /* [cached + 1]: where block k's samples start */
    double *texel_dir;    /* [samples][3] */
    double *texel_omega;  /* [samples] */
    double *texel_basis;  /* [samples][9] */
    int estimated;        /* texel blocks: the error is estimated */
};

#define CACHED_SAMPLES (1u << 18)

struct lighting_scratch {
    float *rgb;    /* [blocks + block_samples][3] */
    double *dir;   /* [block_samples][3]: one block's samples beyond the cached ones */
    double *omega;
    double *basis;
};

void lighting_rules_free(lighting_rules_t **pr)
{
    if (!pr || !*pr)
        return;
    lighting_rules_t *r = *pr;
    free(r->block_dir);
    free(r->block_omega);
    free(r->block_basis);
    free(r->checker);
    free(r->rect);
    free(r->first_texel);
    free(r->texel_dir);
    free(r->texel_omega);
    free(r->texel_basis);
    free(r);
    *pr = NULL;
}

/* The latlong product rule alone, for radiance that is no volume's texels. */
static pseq_result_t latlong_rules(uint32_t width, uint32_t height, lighting_rules_t *r)
{
    pseq_sphere_quadrature_t q;
    pseq_result_t rc = pseq_sphere_quadrature_latlong(width, height, &q);
    if (rc)
        return rc;
    r->blocks = q.count;
    r->block_dir = q.directions;
    r->block_omega = q.weights;
    r->checker = malloc(q.count * sizeof *r->checker);
    r->first_texel = calloc(q.count + 1, sizeof *r->first_texel);
    r->block_basis = malloc(q.count * PSEQ_SH_COUNT * sizeof *r->block_basis);
    if (!r->checker || !r->first_texel || !r->block_basis)
        return PSEQ_ERR_OUT_OF_MEMORY;
    for (size_t k = 0; k < q.count; k++) {
        pseq_sh_basis(r->block_dir + 3 * k, r->block_basis + PSEQ_SH_COUNT * k);
        r->checker[k] = r->block_omega[k]; /* no embedded rule: no estimate */
    }
    return PSEQ_OK;
}

/* A block always integrated sample by sample when the light it may hold
 * (its brightest texel over every slice times its solid angle) is more than
 * this share of the volume's mean light: a lamp's track along the path. */
#define REFINE_SHARE 1e-3

typedef struct block {
    uint32_t x0, x1, y0, y1; /* texels [x0, x1) × [y0, y1) */
    int parity;              /* of the block's column + row, for the embedded rule */
    double peak;             /* brightest luminance its directions can read, over every slice */
    double omega, importance;
} block_t;

static int by_importance(const void *a, const void *b)
{
    double x = ((const block_t *)a)->importance, y = ((const block_t *)b)->importance;
    return x > y ? -1 : x < y;
}

static double luminance(const float *c)
{
    double y = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    return isfinite(y) ? fmax(y, 0) : INFINITY;
}

/* Raise block b's peak by the texels that bilinear taps from its directions
 * can reach: one texel round the block, latlong wrapping in u and, beyond a
 * pole, the whole edge row (texel.h addresses it half a turn round). An
 * octahedral block at the square's edge folds onto texels elsewhere: it is
 * always refined. */
static void widen(block_t *b, uint32_t mapping, uint32_t w, uint32_t h, const float *rgb)
{
    if (mapping != PSEQ_MAP_LATLONG && (b->x0 == 0 || b->y0 == 0 || b->x1 == w || b->y1 == h)) {
        b->peak = INFINITY;
        return;
    }
    int64_t ya = (int64_t)b->y0 - 1, yb = (int64_t)b->y1 + 1;
    for (int64_t y = ya < 0 ? 0 : ya; y < (yb > h ? h : yb); y++) {
        int whole_row = (ya < 0 && y == 0) || (yb > h && y == h - 1);
        int64_t xa = whole_row ? 0 : (int64_t)b->x0 - 1, xb = whole_row ? w : (int64_t)b->x1 + 1;
        for (int64_t x = xa; x < xb; x++)
            b->peak = fmax(b->peak, luminance(rgb + 3 * ((size_t)y * w + (size_t)((x + w) % w))));
    }
}

/* The 2 × 2 samples of texel (x, y): centres of its quarters, weighted by
 * the mapping's Jacobian and scaled to sum to the texel's solid angle. */
static void texel_samples(uint32_t mapping, uint32_t w, uint32_t h, uint32_t x, uint32_t y, double omega,
                          double dir[4][3], double weight[4])
{
    double sum = 0;
    for (int q = 0; q < 4; q++) {
        double u = (x + 0.25 + 0.5 * (q & 1)) / w, v = (y + 0.25 + 0.5 * (q >> 1)) / h;
        pseq_mapping_direction(mapping, u, v, dir[q]);
        pseq_normalize3(dir[q]);
        weight[q] = pseq_mapping_jacobian(mapping, u, v);
        sum += weight[q];
    }
    for (int q = 0; q < 4; q++)
        weight[q] = sum > 0 ? weight[q] * omega / sum : omega / 4;
}

/* The samples of block k: 2 × 2 per texel, their weights and SH basis.
 * Returns how many. */
static size_t block_samples(const lighting_rules_t *r, size_t k, double *dir, double *weight, double *basis)
{
    size_t n = 0;
    for (uint32_t y = r->rect[k][2]; y < r->rect[k][3]; y++)
        for (uint32_t x = r->rect[k][0]; x < r->rect[k][1]; x++, n += 4) {
            double omega = pseq_mapping_texel_solid_angle(r->mapping, r->width, r->height, x, y);
            texel_samples(r->mapping, r->width, r->height, x, y, omega, (double(*)[3])(dir + 3 * n), weight + n);
            for (int q = 0; q < 4; q++)
                pseq_sh_basis(dir + 3 * (n + q), basis + PSEQ_SH_COUNT * (n + q));
        }
    return n;
}

static pseq_result_t texel_rules(const pseq_volume_t *v, uint32_t width, uint32_t height, lighting_rules_t *r)
{
    uint32_t w = v->width, h = v->height;
    uint32_t side = (uint32_t)fmax(1.0, round((double)w / width)), side_y = (uint32_t)fmax(1.0, round((double)h / height));
    side = side < side_y ? side : side_y; /* square blocks of texels, at most the requested spacing */
    uint32_t bw = (w + side - 1) / side, bh = (h + side - 1) / side;
    size_t nb = (size_t)bw * bh, texels = (size_t)w * h;
    block_t *blocks = malloc(nb * sizeof *blocks);
    float *rgb = malloc(texels * 3 * sizeof *rgb);
    double *omega = malloc(texels * sizeof *omega), mean_light = 0;
    pseq_result_t rc = PSEQ_ERR_OUT_OF_MEMORY;
    if (!blocks || !rgb || !omega)
        goto done;
    for (uint32_t y = 0; y < h; y++)
        for (uint32_t x = 0; x < w; x++)
            omega[(size_t)y * w + x] = pseq_mapping_texel_solid_angle(v->mapping, w, h, x, y);
    for (uint32_t by = 0; by < bh; by++)
        for (uint32_t bx = 0; bx < bw; bx++) {
            block_t *b = &blocks[(size_t)by * bw + bx];
            b->x0 = bx * side, b->y0 = by * side;
            b->x1 = b->x0 + side < w ? b->x0 + side : w;
            b->y1 = b->y0 + side < h ? b->y0 + side : h;
            b->parity = (int)((bx + by) % 2);
            b->omega = 0;
            for (uint32_t y = b->y0; y < b->y1; y++)
                for (uint32_t x = b->x0; x < b->x1; x++)
                    b->omega += omega[(size_t)y * w + x];
            b->peak = 0;
        }
    size_t slice = pseq_volume_slice_bytes(v);
    for (uint32_t s = 0; s < v->count; s++) {
        if (pseq_pixels_decode(v->pixel_type, 3, (const unsigned char *)v->pixels + (size_t)s * slice, texels, rgb)) {
            rc = PSEQ_ERR_UNSUPPORTED;
            goto done;
        }
        for (size_t i = 0; i < texels; i++)
            mean_light += luminance(rgb + 3 * i) * omega[i] / v->count;
        for (size_t i = 0; i < nb; i++)
            widen(&blocks[i], v->mapping, w, h, rgb);
    }
    r->first_refined = 0;
    for (size_t i = 0; i < nb; i++) {
        blocks[i].importance = blocks[i].peak * blocks[i].omega;
        r->first_refined += !(blocks[i].importance <= REFINE_SHARE * mean_light);
    }
    qsort(blocks, nb, sizeof *blocks, by_importance);
    r->blocks = nb;
    r->mapping = v->mapping, r->width = w, r->height = h;
    r->block_samples = 4 * (size_t)side * side;
    r->cached = 0;
    for (size_t i = 0, n = 0; i < nb && i < r->first_refined; i++) {
        n += 4 * (size_t)(blocks[i].x1 - blocks[i].x0) * (blocks[i].y1 - blocks[i].y0);
        if (n > CACHED_SAMPLES)
            break;
        r->cached = i + 1;
    }
    size_t samples = 0;
    for (size_t i = 0; i < r->cached; i++)
        samples += 4 * (size_t)(blocks[i].x1 - blocks[i].x0) * (blocks[i].y1 - blocks[i].y0);
    r->block_dir = malloc(nb * 3 * sizeof *r->block_dir);
    r->block_omega = malloc(nb * sizeof *r->block_omega);
    r->block_basis = malloc(nb * PSEQ_SH_COUNT * sizeof *r->block_basis);
    r->checker = malloc(nb * sizeof *r->checker);
    r->rect = malloc(nb * sizeof *r->rect);
    r->first_texel = malloc((r->cached + 1) * sizeof *r->first_texel);
    r->texel_dir = malloc((samples ? samples : 1) * 3 * sizeof *r->texel_dir);
    r->texel_omega = malloc((samples ? samples : 1) * sizeof *r->texel_omega);
    r->texel_basis = malloc((samples ? samples : 1) * PSEQ_SH_COUNT * sizeof *r->texel_basis);
    if (!r->block_dir || !r->block_omega || !r->block_basis || !r->checker || !r->rect || !r->first_texel ||
        !r->texel_dir || !r->texel_omega || !r->texel_basis)
        goto done;
    size_t t = 0;
    for (size_t i = 0; i < nb; i++) {
        const block_t *b = &blocks[i];
        pseq_mapping_direction(v->mapping, 0.5 * (b->x0 + b->x1) / w, 0.5 * (b->y0 + b->y1) / h,
                               r->block_dir + 3 * i);
        pseq_normalize3(r->block_dir + 3 * i);
        r->block_omega[i] = b->omega;
        r->checker[i] = b->parity ? 0 : 2 * b->omega;
        pseq_sh_basis(r->block_dir + 3 * i, r->block_basis + PSEQ_SH_COUNT * i);
        r->rect[i][0] = b->x0, r->rect[i][1] = b->x1, r->rect[i][2] = b->y0, r->rect[i][3] = b->y1;
        if (i < r->cached) {
            r->first_texel[i] = t;
            t += block_samples(r, i, r->texel_dir + 3 * t, r->texel_omega + t, r->texel_basis + PSEQ_SH_COUNT * t);
        }
    }
    r->first_texel[r->cached] = t;
    r->estimated = 1;
    rc = PSEQ_OK;
done:
    free(blocks);
    free(rgb);
    free(omega);
    return rc;
}

pseq_result_t lighting_rules_create(const pseq_volume_t *v, uint32_t width, uint32_t height, lighting_rules_t **out)
{
    *out = NULL;
    if (!width || !height || (v && (!v->pixels || v->channels != 3 || !v->width || !v->height || !v->count)))
        return PSEQ_ERR_INVALID_ARGUMENT;
    lighting_rules_t *r = calloc(1, sizeof *r);
    if (!r)
        return PSEQ_ERR_OUT_OF_MEMORY;
    pseq_result_t rc = v ? texel_rules(v, width, height, r) : latlong_rules(width, height, r);
    if (rc) {
        lighting_rules_free(&r);
        return rc;
    }
    *out = r;
    return PSEQ_OK;
}

uint32_t lighting_rules_directions(const lighting_rules_t *r)
{
    return (uint32_t)r->blocks;
}

int lighting_rules_estimated(const lighting_rules_t *r)
{
    return r->estimated;
}

void lighting_scratch_free(lighting_scratch_t **ps)
{
    if (!ps || !*ps)
        return;
    free((*ps)->rgb);
    free((*ps)->dir);
    free((*ps)->omega);
    free((*ps)->basis);
    free(*ps);
    *ps = NULL;
}

pseq_result_t lighting_scratch_create(const lighting_rules_t *r, lighting_scratch_t **out)
{
    *out = NULL;
    lighting_scratch_t *s = calloc(1, sizeof *s);
    if (!s)
        return PSEQ_ERR_OUT_OF_MEMORY;
    size_t n = r->block_samples + 1;
    s->rgb = malloc((r->blocks + n) * 3 * sizeof *s->rgb);
    s->dir = malloc(n * 3 * sizeof *s->dir);
    s->omega = malloc(n * sizeof *s->omega);
    s->basis = malloc(n * PSEQ_SH_COUNT * sizeof *s->basis);
    if (!s->rgb || !s->dir || !s->omega || !s->basis) {
        lighting_scratch_free(&s);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    *out = s;
    return PSEQ_OK;
}

/* sum ± L·w·Y over n directions */
static void accumulate(const float *rgb, const double *w, const double *basis, size_t n, double sign,
                       double total[3], double sh[PSEQ_SH_COUNT][3])
{
    for (size_t k = 0; k < n; k++)
        for (int c = 0; c < 3; c++) {
            double lw = sign * rgb[3 * k + c] * w[k];
            total[c] += lw;
            for (int i = 0; i < PSEQ_SH_COUNT; i++)
                sh[i][c] += lw * basis[PSEQ_SH_COUNT * k + i];
        }
}

static double largest(const double total[3])
{
    return fmax(fabs(total[0]), fmax(fabs(total[1]), fabs(total[2])));
}

pseq_result_t lighting_integrate(const lighting_rules_t *r, lighting_scratch_t *s, const double p[3],
                                 pseq_radiance_batch_fn fn, void *user, double tolerance, lighting_integral_t *out)
{
    memset(out, 0, sizeof *out);
    float *block_rgb = s->rgb, *texel_rgb = s->rgb + 3 * r->blocks;
    pseq_result_t rc = fn(user, p, r->block_dir, r->blocks, block_rgb);
    if (rc)
        return rc;
    accumulate(block_rgb, r->block_omega, r->block_basis, r->blocks, 1, out->total, out->sh);
    if (!r->estimated)
        return PSEQ_OK;
    /* Refine the blocks that may hold much light, then more, in order, while
     * the estimate exceeds the tolerance. The estimate is the difference
     * from an embedded rule of half the samples on a lattice √2 coarser (so
     * Richardson's factor for a second-order rule, (√2)² − 1, is 1): every
     * other block for the blocks not refined, the diagonal quarters of each
     * texel for those refined. */
    size_t done = 0, want = r->first_refined;
    double change[3] = { 0 };
    for (;;) {
        for (size_t k = done; k < want; k++) {
            const double *dir = s->dir, *omega = s->omega, *basis = s->basis;
            size_t n;
            if (k < r->cached) {
                size_t t0 = r->first_texel[k];
                n = r->first_texel[k + 1] - t0;
                dir = r->texel_dir + 3 * t0, omega = r->texel_omega + t0, basis = r->texel_basis + PSEQ_SH_COUNT * t0;
            } else {
                n = block_samples(r, k, s->dir, s->omega, s->basis);
            }
            if ((rc = fn(user, p, dir, n, texel_rgb)))
                return rc;
            accumulate(block_rgb + 3 * k, r->block_omega + k, r->block_basis + PSEQ_SH_COUNT * k, 1, -1, out->total,
                       out->sh);
            accumulate(texel_rgb, omega, basis, n, 1, out->total, out->sh);
            /* the embedded rule: the diagonal quarters of each texel, twice */
            for (size_t q = 0; q < n; q++) {
                double wd = q % 4 == 0 || q % 4 == 3 ? omega[q] : -omega[q];
                for (int c = 0; c < 3; c++)
                    change[c] += texel_rgb[3 * q + c] * wd;
            }
        }
        done = want;
        double rest[3] = { 0 }, estimate = 0;
        for (size_t k = done; k < r->blocks; k++)
            for (int c = 0; c < 3; c++)
                rest[c] += (r->block_omega[k] - r->checker[k]) * block_rgb[3 * k + c];
        for (int c = 0; c < 3; c++)
            estimate = fmax(estimate, fabs(rest[c]) + fabs(change[c]));
        double scale = largest(out->total);
        out->error = scale > 0 ? estimate / scale : 0;
        out->refined = (uint32_t)done;
        if (out->error <= tolerance || done == r->blocks)
            break;
        want = 2 * done + 64 < r->blocks ? 2 * done + 64 : r->blocks;
    }
    return PSEQ_OK;
}
