/* test-lighting-accuracy.c — the lighting volume of `pseq export vdb
 * --lighting` (pseq_lighting.h, libformat/lighting_quadrature.c) against a
 * brute-force integral written here: a dense equal-area grid over the sphere
 * of directions (cells uniform in cos θ and φ, 6 or more per probe texel
 * along each axis) of the same reprojected environment1D radiance, with the
 * SH basis spelled out from Ramamoorthi & Hanrahan (2001) Eq. 3.
 *
 *   test-lighting-accuracy FILE.pseq
 *
 * FILE holds an assembled probe volume with a compact near lamp (the demo's
 * simulated Fig. 9 scene). The test computes the lighting volume of FILE's
 * path at the export's defaults, finds the sharpest change of light along
 * the path (a slat's shadow edge on the lamp) and the brightest point away
 * from it, and
 * requires the voxels in three layers across each — on the axis and off it
 * out to the radius — within 2% of the brute force in `color` and
 * sh_0..sh_8 (relative to the voxel's sh_0), and the export's own error
 * estimate within 2%. It also runs the latlong rule alone, as the export
 * was before, and requires it to miss by more than that somewhere, so the
 * check can tell the two apart. */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render/env_radiance.h"
#include "render/pseq_lighting.h"

#define PI 3.14159265358979323846
#define LIMIT 0.02

static env_radiance_t *lookup;
static uint32_t grid_phi, grid_theta; /* brute-force cells */

/* Real SH of order 2 without the Condon–Shortley phase (RH 2001, Eq. 3). */
static void basis(const double d[3], double y[9])
{
    double x = d[0], yy = d[1], z = d[2];
    y[0] = 0.5 * sqrt(1 / PI);
    y[1] = sqrt(3 / (4 * PI)) * yy;
    y[2] = sqrt(3 / (4 * PI)) * z;
    y[3] = sqrt(3 / (4 * PI)) * x;
    y[4] = 0.5 * sqrt(15 / PI) * x * yy;
    y[5] = 0.5 * sqrt(15 / PI) * yy * z;
    y[6] = 0.25 * sqrt(5 / PI) * (3 * z * z - 1);
    y[7] = 0.5 * sqrt(15 / PI) * x * z;
    y[8] = 0.25 * sqrt(15 / PI) * (x * x - yy * yy);
}

typedef struct truth {
    double p[3];
    double color[3], sh[9][3];
} truth_t;

/* ∫ L dω / 4 and ∫ L Y_i dω at t->p on a phi × theta equal-area grid. */
static void brute_force(truth_t *t, uint32_t phi_cells, uint32_t theta_cells)
{
    double w = 4 * PI / ((double)phi_cells * theta_cells), total[3] = { 0 };
    memset(t->sh, 0, sizeof t->sh);
    double *dirs = malloc(phi_cells * 3 * sizeof *dirs);
    float *rgb = malloc(phi_cells * 3 * sizeof *rgb);
    for (uint32_t j = 0; j < theta_cells; j++) {
        double ct = 1 - 2 * (j + 0.5) / theta_cells, st = sqrt(1 - ct * ct);
        for (uint32_t i = 0; i < phi_cells; i++) {
            double phi = 2 * PI * (i + 0.5) / phi_cells;
            dirs[3 * i] = st * cos(phi);
            dirs[3 * i + 1] = ct;
            dirs[3 * i + 2] = st * sin(phi);
        }
        env_radiance_fn(lookup, t->p, dirs, phi_cells, rgb);
        for (uint32_t i = 0; i < phi_cells; i++) {
            double y[9];
            basis(dirs + 3 * i, y);
            for (int c = 0; c < 3; c++) {
                total[c] += w * rgb[3 * i + c];
                for (int k = 0; k < 9; k++)
                    t->sh[k][c] += w * rgb[3 * i + c] * y[k];
            }
        }
    }
    for (int c = 0; c < 3; c++)
        t->color[c] = total[c] / 4;
    free(dirs);
    free(rgb);
}

typedef struct batch {
    truth_t *t;
    size_t n;
    size_t next;
    pthread_mutex_t lock;
} batch_t;

static void *brute_force_worker(void *arg)
{
    batch_t *b = arg;
    for (;;) {
        pthread_mutex_lock(&b->lock);
        size_t i = b->next++;
        pthread_mutex_unlock(&b->lock);
        if (i >= b->n)
            return NULL;
        brute_force(&b->t[i], grid_phi, grid_theta);
    }
}

static void brute_force_all(truth_t *t, size_t n)
{
    batch_t b = { t, n, 0, PTHREAD_MUTEX_INITIALIZER };
    pthread_t other;
    int started = pthread_create(&other, NULL, brute_force_worker, &b) == 0;
    brute_force_worker(&b);
    if (started)
        pthread_join(other, NULL);
}

static double luminance(const double c[3])
{
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
}

/* Worst relative difference of voxel q of L from its truth. */
static double voxel_error(const pseq_lighting_t *L, uint64_t q, const truth_t *t)
{
    double scale = 0, color_scale = 0, worst = 0;
    for (int c = 0; c < 3; c++) {
        scale = fmax(scale, fabs(t->sh[0][c]));
        color_scale = fmax(color_scale, fabs(t->color[c]));
    }
    for (int c = 0; c < 3; c++) {
        worst = fmax(worst, fabs(L->irradiance[3 * q + c] - t->color[c]) / color_scale);
        for (int i = 0; i < 9; i++)
            worst = fmax(worst, fabs(L->sh[(9 * q + i) * 3 + c] - t->sh[i][c]) / scale);
    }
    return worst;
}

/* The export's lighting volume of the file's own path and volume, at its
 * default voxel and radius: with the volume's texels (as pseq export vdb
 * computes it) or the latlong rule alone (as it did before). */
static void lighting(const pseq_volume_t *vol, int from_volume, pseq_lighting_t *L)
{
    pseq_lighting_options_t o = PSEQ_LIGHTING_OPTIONS;
    o.radiance_from_volume = from_volume;
    o.threads = 2;
    char message[512];
    if (pseq_lighting_compute(vol, &o, env_radiance_fn, lookup, L, message)) {
        fprintf(stderr, "test-lighting-accuracy: %s\n", message);
        exit(1);
    }
}

/* The active voxel nearest point x. */
static uint64_t nearest_voxel(const pseq_lighting_t *L, const double x[3])
{
    uint64_t best = 0;
    double best_d2 = INFINITY;
    for (uint64_t q = 0; q < L->count; q++) {
        double d2 = 0;
        for (int k = 0; k < 3; k++) {
            double t = L->origin[k] + L->voxel_m * L->ijk[3 * q + k] - x[k];
            d2 += t * t;
        }
        if (d2 < best_d2)
            best_d2 = d2, best = q;
    }
    return best;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test-lighting-accuracy FILE.pseq\n");
        return 2;
    }
    pseq_reader_t *r = NULL;
    char message[512];
    if (pseq_reader_open(&r, argv[1], NULL, 0) || env_radiance_open(&lookup, r, message)) {
        fprintf(stderr, "test-lighting-accuracy: %s: cannot open (%s)\n", argv[1], r ? message : "reader");
        return 1;
    }
    size_t index;
    pseq_payload_t payload;
    pseq_volume_t vol;
    if (pseq_reader_find(r, PSEQ_KIND_VOLUME, PSEQ_ANY_CAMERA, PSEQ_ANY_FRAME, 0, &index) ||
        pseq_reader_load(r, index, &payload) || pseq_parse_volume(&payload, &vol)) {
        fprintf(stderr, "test-lighting-accuracy: %s: no volume\n", argv[1]);
        return 1;
    }
    /* 6 brute-force cells per texel along each axis at the equator */
    grid_phi = 6 * vol.width;
    grid_theta = grid_phi / 2;
    const double *first = vol.entries[0].position, *last = vol.entries[vol.count - 1].position;
    double along[3], length = 0;
    for (int k = 0; k < 3; k++) {
        along[k] = last[k] - first[k];
        length += along[k] * along[k];
    }
    length = sqrt(length);
    for (int k = 0; k < 3; k++)
        along[k] /= length;
    printf("volume %ux%u, %u probes, path %.3f m; brute force %ux%u directions per voxel\n", vol.width, vol.height,
           vol.count, length, grid_phi, grid_theta);

    /* The light along the path, inside the ends (clamped there), on a
     * coarser brute-force grid: where it changes most (a shadow edge of the
     * lamp) and where it is brightest. */
    enum { SCAN = 40 };
    truth_t scan[SCAN];
    for (int i = 0; i < SCAN; i++) {
        double s = 0.1 + 0.8 * i / (SCAN - 1);
        for (int k = 0; k < 3; k++)
            scan[i].p[k] = first[k] + s * (last[k] - first[k]);
    }
    uint32_t saved_phi = grid_phi, saved_theta = grid_theta;
    grid_phi = 4 * vol.width, grid_theta = grid_phi / 2;
    brute_force_all(scan, SCAN);
    grid_phi = saved_phi, grid_theta = saved_theta;
    int edge = 1, bright = -1;
    for (int i = 1; i < SCAN; i++)
        if (fabs(luminance(scan[i].color) - luminance(scan[i - 1].color)) >
            fabs(luminance(scan[edge].color) - luminance(scan[edge - 1].color)))
            edge = i;
    for (int i = 0; i < SCAN; i++) /* a second site, away from the first */
        if (abs(i - edge) >= SCAN / 6 && (bright < 0 || luminance(scan[i].color) > luminance(scan[bright].color)))
            bright = i;
    printf("shadow edge at %.3f m along the path (color %.3f to %.3f); brightest elsewhere at %.3f m (%.3f)\n",
           (0.1 + 0.8 * (edge - 0.5) / (SCAN - 1)) * length, luminance(scan[edge - 1].color),
           luminance(scan[edge].color), (0.1 + 0.8 * bright / (SCAN - 1)) * length, luminance(scan[bright].color));

    pseq_lighting_t L, B;
    lighting(&vol, 1, &L);
    lighting(&vol, 0, &B);
    /* Voxels in three layers across each site: on the axis and off it in
     * every direction out to the radius (offsets in voxels, across the path). */
    static const double across[][2] = { { 0, 0 }, { 1, 0 }, { -2, 1 }, { 0, -4 }, { 5, 2 }, { -4, -5 }, { 0, 8 } };
    enum { ACROSS = sizeof across / sizeof across[0] };
    double e1[3] = { 1, 0, 0 }, e2[3];
    if (fabs(along[0]) > 0.9)
        e1[0] = 0, e1[1] = 1;
    double dot = e1[0] * along[0] + e1[1] * along[1] + e1[2] * along[2];
    for (int k = 0; k < 3; k++)
        e1[k] -= dot * along[k];
    double n1 = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    for (int k = 0; k < 3; k++)
        e1[k] /= n1;
    e2[0] = along[1] * e1[2] - along[2] * e1[1];
    e2[1] = along[2] * e1[0] - along[0] * e1[2];
    e2[2] = along[0] * e1[1] - along[1] * e1[0];
    const char *site_name[2] = { "shadow edge", "brightest elsewhere" };
    double site_s[2] = { 0.1 + 0.8 * (edge - 0.5) / (SCAN - 1), 0.1 + 0.8 * (double)bright / (SCAN - 1) };
    enum { PICKED = 2 * 3 * ACROSS };
    uint64_t picked[PICKED];
    truth_t *t = calloc(PICKED, sizeof *t);
    for (int site = 0, n = 0; site < 2; site++)
        for (int layer = -1; layer <= 1; layer++)
            for (int a = 0; a < ACROSS; a++, n++) {
                double x[3];
                for (int k = 0; k < 3; k++)
                    x[k] = first[k] + site_s[site] * length * along[k] + layer * L.voxel_m * along[k] +
                           L.voxel_m * (across[a][0] * e1[k] + across[a][1] * e2[k]);
                picked[n] = nearest_voxel(&L, x);
                for (int k = 0; k < 3; k++)
                    t[n].p[k] = L.origin[k] + L.voxel_m * L.ijk[3 * picked[n] + k];
            }
    brute_force_all(t, PICKED);
    double worst = 0, before = 0;
    for (int site = 0; site < 2; site++) {
        double on = 0, off = 0, base = 0;
        for (int n = site * 3 * ACROSS; n < (site + 1) * 3 * ACROSS; n++) {
            double err = voxel_error(&L, picked[n], &t[n]);
            if (n % ACROSS == 0)
                on = fmax(on, err);
            else
                off = fmax(off, err);
            base = fmax(base, voxel_error(&B, picked[n], &t[n]));
        }
        printf("%s: %d voxels: worst error on the axis %.2f%%, off it %.2f%%; the latlong rule alone %.2f%%\n",
               site_name[site], 3 * ACROSS, 100 * on, 100 * off, 100 * base);
        worst = fmax(worst, fmax(on, off));
        before = fmax(before, base);
    }
    /* the default request is symmetric about the path: radius beyond each end */
    double lo = INFINITY, hi = -INFINITY;
    for (uint64_t q = 0; q < L.count; q++) {
        double a = 0;
        for (int k = 0; k < 3; k++)
            a += (L.origin[k] + L.voxel_m * L.ijk[3 * q + k] - first[k]) * along[k];
        lo = fmin(lo, a), hi = fmax(hi, a);
    }
    int symmetric = fabs(-lo - L.radius_m) < 1e-6 && fabs(hi - length - L.radius_m) < 1e-6;
    printf("voxels from %.4f to %.4f m along the path (%.4f m long, radius %.4f m)\n", lo, hi, length, L.radius_m);
    double estimate = L.error_max;
    printf("%llu voxels: estimated error %.2f%% at most, %.3f%% on average; %.1f blocks refined per voxel\n",
           (unsigned long long)L.count, 100 * L.error_max, 100 * L.error_mean, L.refined_mean);
    free(t);
    pseq_lighting_free(&L);
    pseq_lighting_free(&B);
    pseq_payload_release(r, &payload);
    env_radiance_close(&lookup);
    pseq_reader_close(&r);
    int ok = 1;
    if (!symmetric) {
        fprintf(stderr, "FAIL: the voxels do not reach the radius beyond both ends of the path\n");
        ok = 0;
    }
    if (!(worst <= LIMIT)) {
        fprintf(stderr, "FAIL: a voxel is %.2f%% off the brute force (limit %.0f%%)\n", 100 * worst, 100 * LIMIT);
        ok = 0;
    }
    if (!(estimate <= LIMIT)) {
        fprintf(stderr, "FAIL: the estimated error %.2f%% exceeds %.0f%%\n", 100 * estimate, 100 * LIMIT);
        ok = 0;
    }
    if (!(before > LIMIT)) {
        fprintf(stderr, "FAIL: the base rule alone is within %.0f%% too (%.2f%%): this data cannot tell\n",
                100 * LIMIT, 100 * before);
        ok = 0;
    }
    printf("%s: worst %.2f%% (limit %.0f%%), estimated %.2f%%; the base rule alone %.2f%%\n", ok ? "PASS" : "FAIL",
           100 * worst, 100 * LIMIT, 100 * estimate, 100 * before);
    return ok ? 0 : 1;
}
