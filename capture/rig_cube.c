/* rig_cube.c — the first resampling stage: per-channel weight tables from
 * the channels' images into the rig-frame cube, and the hole fill (see
 * rig_cube.h). */
#include "rig_cube.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/util/parallel.h"
#include "pseq_mapping.h"
#include "libformat/util/vecmath.h"

#define MAX_SUBSAMPLES 16     /* per texel axis */
#define WEIGHT_ONE 65535u     /* table weights are 16-bit fixed point */
#define MIN_COVERAGE 0.25     /* fraction of a texel's samples that must see data */
#define FILL_SEGMENTS 64
#define FILL_BLOCK 32 /* holes filled together */
/* Cube texels no larger than the output's largest: the second stage is
 * then an interpolation at about one cube texel per output texel. */
#define MARGIN 1.0
/* Bilinear samples are tents two source pixels wide, so one sample already
 * averages a footprint of up to 1.5 pixels; more are taken beyond that. */
#define SAMPLE_SLACK 0.5

uint32_t pseq_rig_cube_size_for(double texel_rad)
{
    /* A face spans π/2 along its axes, its texels (π/2)/N. */
    double n = ceil(MARGIN * (PSEQ_PI / 2) / texel_rad);
    return n < 4 ? 4 : n > 4096 ? 4096 : (uint32_t)n;
}

void pseq_rig_cube_direction(uint32_t n, uint32_t face, double x, double y, double dir[3])
{
    static const int A[3] = { 1, 2, 0 }, B[3] = { 2, 0, 1 };
    int m = (int)(face / 2);
    double alpha = (x / n - 0.5) * (PSEQ_PI / 2), beta = (y / n - 0.5) * (PSEQ_PI / 2);
    dir[m] = (face & 1) ? -1.0 : 1.0;
    dir[A[m]] = tan(alpha);
    dir[B[m]] = tan(beta);
    pseq_normalize3(dir);
}

/* ---- Where a direction falls in a channel's image ---- */

/* The image point of reference-frame direction `d_ref` in channel `s`, and
 * whether it carries reliable data (on the sphere, inside the rim). */
static int source_position(const pseq_probe_source_t *s, const double d_ref[3], double *px, double *py)
{
    double inv[4], d[3], back[3];
    pseq_quat_conjugate(s->alignment, inv);
    pseq_quat_rotate(inv, d_ref, d);
    if (s->from_sphere) {
        if (!pseq_sphere_view_position(&s->view, d, px, py))
            return 0;
        return pseq_sphere_view_direction(&s->view, *px, *py, back);
    }
    double u, v;
    pseq_mapping_position(s->mapping, d, &u, &v);
    *px = u * s->width;
    *py = v * s->height;
    return pseq_mapping_direction(s->mapping, u, v, back);
}

/* Whether source pixel (ix, iy) may be read (after wrapping): inside the
 * image and, for discs, wholly on the sphere or disc. */
static int source_pixel(const pseq_probe_source_t *s, int ix, int iy, uint32_t *index)
{
    if (!s->from_sphere && s->mapping == PSEQ_MAP_LATLONG) {
        ix %= (int)s->width;
        if (ix < 0)
            ix += (int)s->width;
        if (iy < 0)
            iy = 0;
        if (iy >= (int)s->height)
            iy = (int)s->height - 1;
    } else if (!s->from_sphere && s->mapping == PSEQ_MAP_OCTAHEDRAL) {
        ix = ix < 0 ? 0 : ix >= (int)s->width ? (int)s->width - 1 : ix;
        iy = iy < 0 ? 0 : iy >= (int)s->height ? (int)s->height - 1 : iy;
    }
    if (ix < 0 || iy < 0 || ix >= (int)s->width || iy >= (int)s->height)
        return 0;
    double cx, cy, r;
    if (s->from_sphere) {
        cx = s->view.center_px[0];
        cy = s->view.center_px[1];
        r = s->view.radius_px - 0.5;
    } else if (s->mapping == PSEQ_MAP_ANGULAR || s->mapping == PSEQ_MAP_MIRROR_BALL) {
        cx = 0.5 * s->width;
        cy = 0.5 * s->height;
        r = 0.5 * (s->width < s->height ? s->width : s->height) - 0.5;
    } else {
        *index = (uint32_t)iy * s->width + (uint32_t)ix;
        return 1;
    }
    double dx = ix + 0.5 - cx, dy = iy + 0.5 - cy;
    if (dx * dx + dy * dy > r * r)
        return 0;
    *index = (uint32_t)iy * s->width + (uint32_t)ix;
    return 1;
}

/* ---- Building one channel's table ---- */

typedef struct tap {
    uint32_t index;
    float weight;
} tap_t;

/* A thread's share of a channel's table: taps of texels [begin, end). */
typedef struct piece {
    uint32_t *count;   /* [end - begin] */
    uint32_t *index;
    uint16_t *weight;
    size_t len, cap;
    float *row;        /* [end - begin] when timing rows */
    int failed;
} piece_t;

typedef struct build {
    const pseq_rig_cube_t *cube;
    const pseq_probe_source_t *src;
    int want_row;
    piece_t *pieces;
    int threads;
} build_t;

static int piece_push(piece_t *p, const tap_t *taps, size_t n)
{
    if (p->len + n > p->cap) {
        size_t cap = p->cap ? 2 * p->cap : 4096;
        while (cap < p->len + n)
            cap *= 2;
        uint32_t *ni = realloc(p->index, cap * sizeof *ni);
        if (ni)
            p->index = ni;
        uint16_t *nw = realloc(p->weight, cap * sizeof *nw);
        if (nw)
            p->weight = nw;
        if (!ni || !nw)
            return -1;
        p->cap = cap;
    }
    /* Weights in units of 1/65535, rounded so that they sum to exactly
     * 65535 (largest remainders get the spare units). */
    uint32_t q[4 * MAX_SUBSAMPLES * MAX_SUBSAMPLES], sum = 0;
    double rem[4 * MAX_SUBSAMPLES * MAX_SUBSAMPLES];
    for (size_t k = 0; k < n; k++) {
        double x = (double)taps[k].weight * WEIGHT_ONE;
        q[k] = (uint32_t)floor(x);
        rem[k] = x - q[k];
        sum += q[k];
    }
    while (sum < WEIGHT_ONE && n > 0) {
        size_t best = 0;
        for (size_t k = 1; k < n; k++)
            if (rem[k] > rem[best])
                best = k;
        q[best]++;
        rem[best] = -1; /* one spare unit each */
        sum++;
    }
    for (size_t k = 0; k < n; k++) {
        p->index[p->len + k] = taps[k].index;
        p->weight[p->len + k] = (uint16_t)(q[k] > WEIGHT_ONE ? WEIGHT_ONE : q[k]);
    }
    p->len += n;
    return 0;
}

static int by_index(const void *a, const void *b)
{
    uint32_t x = ((const tap_t *)a)->index, y = ((const tap_t *)b)->index;
    return (x > y) - (x < y);
}

/* Length (source pixels) of the image step between face positions a and b,
 * or -1 when either is not seen. */
static double step_length(const build_t *b, uint32_t face, double xa, double ya, double xb, double yb)
{
    double da[3], db[3], pxa, pya, pxb, pyb;
    pseq_rig_cube_direction(b->cube->n, face, xa, ya, da);
    pseq_rig_cube_direction(b->cube->n, face, xb, yb, db);
    if (!source_position(b->src, da, &pxa, &pya) || !source_position(b->src, db, &pxb, &pyb))
        return -1;
    return hypot(pxb - pxa, pyb - pya);
}

/* Samples per texel axis: one per source pixel the texel spans along it
 * (beyond what one tent-filtered sample covers). */
static int samples_along(double len)
{
    if (len < 0)
        return 2; /* the texel meets the edge of the data: look inside it */
    double n = ceil(len - SAMPLE_SLACK);
    return n < 1 ? 1 : n > MAX_SUBSAMPLES ? MAX_SUBSAMPLES : (int)n;
}

/* The taps of one texel, merged and normalised; returns their count (0: a
 * hole). `row` gets the mean source row of the samples. */
static size_t texel_taps(const build_t *b, size_t t, tap_t *taps, float *row)
{
    const pseq_rig_cube_t *c = b->cube;
    size_t per_face = (size_t)c->side * c->side;
    uint32_t face = (uint32_t)(t / per_face);
    int j = (int)((t % per_face) / c->side) - 1, i = (int)(t % c->side) - 1;
    double x0 = i, y0 = j;
    int nx = samples_along(step_length(b, face, x0, y0 + 0.5, x0 + 1, y0 + 0.5));
    int ny = samples_along(step_length(b, face, x0 + 0.5, y0, x0 + 0.5, y0 + 1));
    size_t n = 0;
    double seen = 0, row_sum = 0, row_w = 0;
    const double w_sample = 1.0 / (nx * ny);
    for (int sy = 0; sy < ny; sy++)
        for (int sx = 0; sx < nx; sx++) {
            double d[3], px, py;
            pseq_rig_cube_direction(c->n, face, x0 + (sx + 0.5) / nx, y0 + (sy + 0.5) / ny, d);
            if (!source_position(b->src, d, &px, &py))
                continue;
            /* Bilinear: pixel centres at +0.5. */
            double fx = px - 0.5, fy = py - 0.5;
            int ix = (int)floor(fx), iy = (int)floor(fy);
            double wx = fx - ix, wy = fy - iy;
            double wts[4] = { (1 - wx) * (1 - wy), wx * (1 - wy), (1 - wx) * wy, wx * wy };
            int offs[4][2] = { { 0, 0 }, { 1, 0 }, { 0, 1 }, { 1, 1 } };
            double got = 0;
            size_t first = n;
            for (int k = 0; k < 4; k++) {
                uint32_t idx;
                if (wts[k] <= 0 || !source_pixel(b->src, ix + offs[k][0], iy + offs[k][1], &idx))
                    continue;
                taps[n++] = (tap_t){ idx, (float)wts[k] };
                got += wts[k];
            }
            if (got <= 1e-6) {
                n = first;
                continue;
            }
            /* Each sample counts once, whatever of its four pixels were usable. */
            for (size_t k = first; k < n; k++)
                taps[k].weight = (float)(taps[k].weight / got * w_sample);
            seen += w_sample;
            row_sum += w_sample * fy;
            row_w += w_sample;
        }
    *row = row_w > 0 ? (float)(row_sum / row_w) : NAN;
    if (n == 0 || seen < MIN_COVERAGE)
        return 0;
    qsort(taps, n, sizeof *taps, by_index);
    size_t m = 0;
    for (size_t k = 0; k < n; k++) {
        if (m > 0 && taps[m - 1].index == taps[k].index)
            taps[m - 1].weight += taps[k].weight;
        else
            taps[m++] = taps[k];
    }
    for (size_t k = 0; k < m; k++)
        taps[k].weight = (float)(taps[k].weight / seen);
    return m;
}

static void build_range(void *user, size_t begin, size_t end, int thread)
{
    build_t *b = user;
    piece_t *p = &b->pieces[thread];
    p->count = malloc((end - begin) * sizeof *p->count);
    p->row = b->want_row ? malloc((end - begin) * sizeof *p->row) : NULL;
    tap_t *taps = malloc(4 * MAX_SUBSAMPLES * MAX_SUBSAMPLES * sizeof *taps);
    if (!p->count || (b->want_row && !p->row) || !taps) {
        p->failed = 1;
        free(taps);
        return;
    }
    for (size_t t = begin; t < end; t++) {
        float row;
        size_t n = texel_taps(b, t, taps, &row);
        p->count[t - begin] = (uint32_t)n;
        if (p->row)
            p->row[t - begin] = row;
        if (piece_push(p, taps, n)) {
            p->failed = 1;
            break;
        }
    }
    free(taps);
}

static void free_pieces(piece_t *pieces, int threads)
{
    for (int k = 0; k < threads; k++) {
        free(pieces[k].count);
        free(pieces[k].index);
        free(pieces[k].weight);
        free(pieces[k].row);
    }
}

/* ---- The sliced table (rig_cube.h) ---- */

/* The build's per-texel tables (compressed rows), before slicing. */
typedef struct texel_taps {
    uint32_t *start; /* [texels + 1] into index/weight */
    uint32_t *index;
    uint16_t *weight;
} texel_taps_t;

static void free_taps(texel_taps_t *tt)
{
    free(tt->start);
    free(tt->index);
    free(tt->weight);
}

/* Which pixels of each source row the table reads: Eq. 3 is computed for
 * those only (outside the sphere and in its rim it would be wasted). */
static pseq_result_t build_spans(const texel_taps_t *tt, size_t taps, const pseq_probe_source_t *src,
                                 pseq_cube_channel_t *ch)
{
    ch->rows = src->height;
    if (!(ch->span = malloc((size_t)src->height * sizeof *ch->span)))
        return PSEQ_ERR_OUT_OF_MEMORY;
    for (uint32_t y = 0; y < src->height; y++)
        ch->span[y][0] = src->width, ch->span[y][1] = 0;
    for (size_t k = 0; k < taps; k++) {
        uint32_t y = tt->index[k] / src->width, x = tt->index[k] % src->width;
        if (x < ch->span[y][0])
            ch->span[y][0] = x;
        if (x + 1 > ch->span[y][1])
            ch->span[y][1] = x + 1;
    }
    for (uint32_t y = 0; y < src->height; y++)
        if (ch->span[y][1] == 0)
            ch->span[y][0] = 0;
    return PSEQ_OK;
}

static pseq_result_t build_slices(const pseq_rig_cube_t *c, const texel_taps_t *tt, pseq_cube_channel_t *ch)
{
    const size_t S = PSEQ_CUBE_SLICE;
    ch->slices = (c->texels + S - 1) / S;
    if (!(ch->slice_start = malloc((ch->slices + 1) * sizeof *ch->slice_start)))
        return PSEQ_ERR_OUT_OF_MEMORY;
    size_t steps = 0;
    ch->slice_start[0] = 0;
    for (size_t s = 0; s < ch->slices; s++) {
        uint32_t longest = 0;
        for (size_t t = s * S; t < (s + 1) * S && t < c->texels; t++)
            if (tt->start[t + 1] - tt->start[t] > longest)
                longest = tt->start[t + 1] - tt->start[t];
        steps += longest;
        if (steps > UINT32_MAX / S)
            return PSEQ_ERR_OUT_OF_MEMORY;
        ch->slice_start[s + 1] = (uint32_t)steps;
    }
    ch->index = calloc(steps * S + 1, sizeof *ch->index);
    ch->weight = calloc(steps * S + 1, sizeof *ch->weight);
    if (!ch->index || !ch->weight)
        return PSEQ_ERR_OUT_OF_MEMORY;
    for (size_t t = 0; t < c->texels; t++) {
        size_t s = t / S, lane = t % S;
        for (uint32_t k = tt->start[t]; k < tt->start[t + 1]; k++) {
            size_t at = ((size_t)ch->slice_start[s] + (k - tt->start[t])) * S + lane;
            ch->index[at] = tt->index[k];
            ch->weight[at] = tt->weight[k];
        }
    }
    return PSEQ_OK;
}

/* ---- Hole fill tables ---- */

static void texel_direction(const pseq_rig_cube_t *c, size_t t, double d[3])
{
    size_t per_face = (size_t)c->side * c->side;
    uint32_t face = (uint32_t)(t / per_face);
    int j = (int)((t % per_face) / c->side) - 1, i = (int)(t % c->side) - 1;
    pseq_rig_cube_direction(c->n, face, i + 0.5, j + 0.5, d);
}

static int is_hole(const texel_taps_t *tt, size_t t)
{
    return tt->start[t] == tt->start[t + 1];
}

static pseq_result_t build_fill(const pseq_rig_cube_t *c, const texel_taps_t *tt, pseq_cube_channel_t *ch)
{
    size_t holes = 0;
    for (size_t t = 0; t < c->texels; t++)
        holes += is_hole(tt, t);
    ch->hole_count = holes;
    if (holes == 0)
        return PSEQ_OK;
    if (holes == c->texels)
        return PSEQ_ERR_INVALID_ARGUMENT; /* the channel sees nothing */
    ch->holes = malloc(holes * sizeof *ch->holes);
    uint8_t *ring = calloc(c->texels, 1);
    if (!ch->holes || !ring) {
        free(ring);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    /* The hole's centre direction, and the border: texels with data next to
     * a hole (within a face, whose border rows stand in for its neighbours). */
    double centre[3] = { 0, 0, 0 };
    size_t h = 0, ring_count = 0;
    size_t per_face = (size_t)c->side * c->side;
    for (size_t t = 0; t < c->texels; t++) {
        if (!is_hole(tt, t))
            continue;
        ch->holes[h++] = (uint32_t)t;
        double d[3];
        texel_direction(c, t, d);
        for (int k = 0; k < 3; k++)
            centre[k] += d[k];
        size_t in_face = t % per_face;
        int x = (int)(in_face % c->side), y = (int)(in_face / c->side);
        static const int nb[4][2] = { { 1, 0 }, { -1, 0 }, { 0, 1 }, { 0, -1 } };
        for (int k = 0; k < 4; k++) {
            int xx = x + nb[k][0], yy = y + nb[k][1];
            if (xx < 0 || yy < 0 || xx >= (int)c->side || yy >= (int)c->side)
                continue;
            size_t u = t - in_face + (size_t)yy * c->side + (size_t)xx;
            if (!is_hole(tt, u) && !ring[u]) {
                ring[u] = 1;
                ring_count++;
            }
        }
    }
    if (pseq_normalize3(centre) == 0)
        centre[2] = 1;
    double e1[3], e2[3], ref[3] = { 1, 0, 0 };
    if (fabs(centre[0]) > 0.9)
        ref[0] = 0, ref[1] = 1;
    pseq_cross3(centre, ref, e1);
    pseq_normalize3(e1);
    pseq_cross3(centre, e1, e2);

    /* Border texels grouped into segments by azimuth about the centre. */
    uint32_t K = FILL_SEGMENTS;
    ch->segment_start = calloc(K + 1, sizeof *ch->segment_start);
    ch->segment_texels = malloc((ring_count ? ring_count : 1) * sizeof *ch->segment_texels);
    uint8_t *seg_of = malloc(c->texels);
    double (*seg_dir)[3] = calloc(K, sizeof *seg_dir);
    if (!ch->segment_start || !ch->segment_texels || !seg_of || !seg_dir) {
        free(ring);
        free(seg_of);
        free(seg_dir);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    for (size_t t = 0; t < c->texels; t++) {
        if (!ring[t])
            continue;
        double d[3];
        texel_direction(c, t, d);
        double az = atan2(pseq_dot3(d, e2), pseq_dot3(d, e1));
        uint32_t s = (uint32_t)floor((az + PSEQ_PI) / (2 * PSEQ_PI) * K);
        if (s >= K)
            s = K - 1;
        seg_of[t] = (uint8_t)s;
        ch->segment_start[s + 1]++;
        for (int k = 0; k < 3; k++)
            seg_dir[s][k] += d[k];
    }
    for (uint32_t s = 0; s < K; s++)
        ch->segment_start[s + 1] += ch->segment_start[s];
    uint32_t *fill_at = malloc(K * sizeof *fill_at);
    if (!fill_at) {
        free(ring);
        free(seg_of);
        free(seg_dir);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    memcpy(fill_at, ch->segment_start, K * sizeof *fill_at);
    for (size_t t = 0; t < c->texels; t++)
        if (ring[t])
            ch->segment_texels[fill_at[seg_of[t]]++] = (uint32_t)t;
    free(fill_at);
    free(ring);
    free(seg_of);
    for (uint32_t s = 0; s < K; s++)
        pseq_normalize3(seg_dir[s]);
    ch->segments = K;

    /* Each hole texel: weights 1/(θ² + ε) over the non-empty segments, in
     * blocks of FILL_BLOCK holes laid out segment by segment (so that the
     * per-frame sums run across the holes of a block in vector lanes). */
    size_t blocks = (holes + FILL_BLOCK - 1) / FILL_BLOCK;
    ch->hole_weights = calloc(blocks * K * FILL_BLOCK, sizeof *ch->hole_weights);
    if (!ch->hole_weights) {
        free(seg_dir);
        return PSEQ_ERR_OUT_OF_MEMORY;
    }
    double texel = (PSEQ_PI / 2) / c->n, eps = texel * texel;
    for (size_t k = 0; k < holes; k++) {
        double d[3], v[FILL_SEGMENTS], sum = 0;
        texel_direction(c, ch->holes[k], d);
        for (uint32_t s = 0; s < K; s++) {
            v[s] = 0;
            if (ch->segment_start[s + 1] == ch->segment_start[s])
                continue;
            double cosang = pseq_dot3(d, seg_dir[s]);
            double ang = acos(cosang > 1 ? 1 : cosang < -1 ? -1 : cosang);
            v[s] = 1.0 / (ang * ang + eps);
            sum += v[s];
        }
        uint16_t *w = ch->hole_weights + (k / FILL_BLOCK) * K * FILL_BLOCK + k % FILL_BLOCK;
        for (uint32_t s = 0; s < K; s++)
            w[s * FILL_BLOCK] = (uint16_t)lrint(v[s] / sum * WEIGHT_ONE);
    }
    free(seg_dir);
    return PSEQ_OK;
}

/* ---- Public ---- */

pseq_result_t pseq_rig_cube_build(pseq_rig_cube_t *cube, uint32_t n, const pseq_probe_source_t src[3], int threads)
{
    memset(cube, 0, sizeof *cube);
    if (n < 4 || n > 4096 || !src)
        return PSEQ_ERR_INVALID_ARGUMENT;
    cube->n = n;
    cube->side = n + 2;
    cube->texels = 6 * (size_t)cube->side * cube->side;
    if (threads < 1)
        threads = 1;
    if (threads > PSEQ_MAX_THREADS)
        threads = PSEQ_MAX_THREADS;
    int ref = 1;
    for (int c = 0; c < 3; c++)
        if (src[c].is_reference)
            ref = c;
    pseq_result_t rc = PSEQ_OK;
    for (int c = 0; c < 3 && !rc; c++) {
        piece_t pieces[PSEQ_MAX_THREADS];
        memset(pieces, 0, sizeof pieces);
        int want_row = c == ref && src[c].from_sphere;
        build_t b = { cube, &src[c], want_row, pieces, threads };
        pseq_parallel_for(threads, cube->texels, build_range, &b);
        pseq_cube_channel_t *ch = &cube->ch[c];
        texel_taps_t tt = { NULL, NULL, NULL };
        size_t total = 0;
        int failed = 0;
        for (int k = 0; k < threads; k++) {
            total += pieces[k].len;
            failed |= pieces[k].failed;
        }
        if (total > UINT32_MAX)
            failed = 1;
        tt.start = malloc((cube->texels + 1) * sizeof *tt.start);
        tt.index = malloc((total ? total : 1) * sizeof *tt.index);
        tt.weight = malloc((total ? total : 1) * sizeof *tt.weight);
        if (want_row)
            cube->row = malloc(cube->texels * sizeof *cube->row);
        if (failed || !tt.start || !tt.index || !tt.weight || (want_row && !cube->row)) {
            free_pieces(pieces, threads);
            free_taps(&tt);
            rc = PSEQ_ERR_OUT_OF_MEMORY;
            break;
        }
        size_t at = 0;
        tt.start[0] = 0;
        for (int k = 0; k < threads; k++) {
            size_t begin = cube->texels * (size_t)k / (size_t)threads, end = cube->texels * (size_t)(k + 1) / (size_t)threads;
            if (begin == end)
                continue;
            memcpy(tt.index + at, pieces[k].index, pieces[k].len * sizeof *tt.index);
            memcpy(tt.weight + at, pieces[k].weight, pieces[k].len * sizeof *tt.weight);
            for (size_t t = begin; t < end; t++)
                tt.start[t + 1] = tt.start[t] + pieces[k].count[t - begin];
            if (want_row)
                memcpy(cube->row + begin, pieces[k].row, (end - begin) * sizeof *cube->row);
            at += pieces[k].len;
        }
        free_pieces(pieces, threads);
        cube->taps += total;
        if (!(rc = build_fill(cube, &tt, ch)) && !(rc = build_spans(&tt, total, &src[c], ch)))
            rc = build_slices(cube, &tt, ch);
        free_taps(&tt);
    }
    if (rc)
        pseq_rig_cube_free(cube);
    return rc;
}

void pseq_rig_cube_free(pseq_rig_cube_t *cube)
{
    if (!cube)
        return;
    for (int c = 0; c < 3; c++) {
        pseq_cube_channel_t *ch = &cube->ch[c];
        free(ch->slice_start);
        free(ch->index);
        free(ch->weight);
        free(ch->holes);
        free(ch->segment_start);
        free(ch->segment_texels);
        free(ch->hole_weights);
        free(ch->span);
    }
    free(cube->row);
    memset(cube, 0, sizeof *cube);
}

/* Slices [s0, s1) of channel c into the RGB cube: texel t = S·s + lane gets
 * its sum at out[PSEQ_CUBE_STRIDE·t + c], in units of 1/WEIGHT_ONE scaled
 * back. Padding has weight 0 and must add 0 even where the pixel it names
 * holds Inf or NaN. */
static void apply_slices(const pseq_cube_channel_t *ch, const float *src, size_t s0, size_t s1, int c, float *out)
{
    const size_t S = PSEQ_CUBE_SLICE;
    const float unit = 1.0f / (float)WEIGHT_ONE;
    for (size_t s = s0; s < s1; s++) {
        float a[PSEQ_CUBE_SLICE] = { 0 };
        for (uint32_t k = ch->slice_start[s]; k < ch->slice_start[s + 1]; k++) {
            const uint32_t *ix = ch->index + (size_t)k * S;
            const uint16_t *wt = ch->weight + (size_t)k * S;
            for (size_t lane = 0; lane < S; lane++)
                a[lane] += wt[lane] ? (float)wt[lane] * src[ix[lane]] : 0.0f;
        }
        for (size_t lane = 0; lane < S; lane++)
            out[PSEQ_CUBE_STRIDE * (s * S + lane) + (size_t)c] = a[lane] * unit;
    }
}

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
/* The same eight lanes at a time: the same products and sums in the same
 * order, so the same result. The eight pixels are scalar loads: AVX2's
 * gather instruction is slower than them on AMD Zen (2.3 against 1.8 ms a
 * frame of 3 × 512² in bench-assemble's pipeline). */
__attribute__((target("avx2"))) static void apply_slices_avx2(const pseq_cube_channel_t *ch, const float *src,
                                                                size_t s0, size_t s1, int c, float *out)
{
    const __m256 zero = _mm256_setzero_ps(), unit = _mm256_set1_ps(1.0f / (float)WEIGHT_ONE);
    for (size_t s = s0; s < s1; s++) {
        __m256 a = zero;
        for (uint32_t k = ch->slice_start[s]; k < ch->slice_start[s + 1]; k++) {
            const uint32_t *q = ch->index + (size_t)k * PSEQ_CUBE_SLICE;
            __m128i w16 = _mm_loadu_si128((const __m128i *)(const void *)(ch->weight + (size_t)k * PSEQ_CUBE_SLICE));
            __m256 w = _mm256_cvtepi32_ps(_mm256_cvtepu16_epi32(w16));
            __m256 x = _mm256_setr_ps(src[q[0]], src[q[1]], src[q[2]], src[q[3]], src[q[4]], src[q[5]], src[q[6]],
                                      src[q[7]]);
            __m256 p = _mm256_and_ps(_mm256_mul_ps(w, x), _mm256_cmp_ps(w, zero, _CMP_NEQ_OQ));
            a = _mm256_add_ps(a, p);
        }
        float v[PSEQ_CUBE_SLICE];
        _mm256_storeu_ps(v, _mm256_mul_ps(a, unit));
        float *o = out + PSEQ_CUBE_STRIDE * s * PSEQ_CUBE_SLICE + c;
        for (int lane = 0; lane < PSEQ_CUBE_SLICE; lane++)
            o[PSEQ_CUBE_STRIDE * lane] = v[lane];
    }
}
#define HAVE_APPLY_AVX2 1
#endif

void pseq_rig_cube_apply(const pseq_rig_cube_t *cube, const float *const planes[3], size_t t0, size_t t1, float *out)
{
    const size_t S = PSEQ_CUBE_SLICE;
#if HAVE_APPLY_AVX2
    int avx2 = __builtin_cpu_supports("avx2");
#endif
    /* Channel by channel: one source plane at a time stays in the cache
     * while its slices gather from it. */
    size_t s0 = t0 / S, s1 = (t1 + S - 1) / S;
    for (int c = 0; c < 3; c++) {
#if HAVE_APPLY_AVX2
        if (avx2)
            apply_slices_avx2(&cube->ch[c], planes[c], s0, s1, c, out);
        else
#endif
            apply_slices(&cube->ch[c], planes[c], s0, s1, c, out);
    }
    /* The row timing each texel (world_map.c reads it with the colour). */
    for (size_t t = t0; t < t1; t++)
        out[PSEQ_CUBE_STRIDE * t + 3] = cube->row ? cube->row[t] : 0.0f;
}

PSEQ_VECTOR_KERNEL
void pseq_rig_cube_fill(const pseq_rig_cube_t *cube, float *out)
{
    for (int c = 0; c < 3; c++) {
        const pseq_cube_channel_t *ch = &cube->ch[c];
        if (ch->hole_count == 0)
            continue;
        float seg[FILL_SEGMENTS];
        for (uint32_t s = 0; s < ch->segments; s++) {
            double sum = 0;
            uint32_t a = ch->segment_start[s], b = ch->segment_start[s + 1];
            for (uint32_t k = a; k < b; k++)
                sum += out[PSEQ_CUBE_STRIDE * (size_t)ch->segment_texels[k] + (size_t)c];
            seg[s] = b > a ? (float)(sum / (b - a)) : 0.0f;
        }
        for (size_t k0 = 0; k0 < ch->hole_count; k0 += FILL_BLOCK) {
            const uint16_t *w = ch->hole_weights + (k0 / FILL_BLOCK) * ch->segments * FILL_BLOCK;
            float v[FILL_BLOCK] = { 0 };
            for (uint32_t s = 0; s < ch->segments; s++)
                for (size_t j = 0; j < FILL_BLOCK; j++)
                    v[j] += (float)w[s * FILL_BLOCK + j] * seg[s];
            size_t n = ch->hole_count - k0 < FILL_BLOCK ? ch->hole_count - k0 : FILL_BLOCK;
            for (size_t j = 0; j < n; j++)
                out[PSEQ_CUBE_STRIDE * (size_t)ch->holes[k0 + j] + (size_t)c] = v[j] * (1.0f / (float)WEIGHT_ONE);
        }
    }
}
