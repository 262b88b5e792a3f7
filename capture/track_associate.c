/* track_associate.c — linking blobs across frames into landmarks
 * (spec/tracking.md §3). */
#include "track_associate.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/util/vecmath.h"

void pseq_associate_options_default(pseq_associate_options_t *o)
{
    o->gate_deg = 4;
    o->flux_ratio = 100;
    o->max_missing = 30;
}

typedef struct live {
    double direction[3], flux;
    double step[3];      /* change of direction per frame between its last two sightings */
    size_t last_frame;
} live_t;

typedef struct pair {
    double angle;
    uint32_t blob, landmark;
} pair_t;

/* What one frame's linking works with: the live landmarks, the pairs'
 * buffer and which blobs and landmarks are taken, grown as needed. */
typedef struct linker {
    live_t *lm;
    size_t n_lm, cap;
    pair_t *pairs;
    size_t pcap;
    char *used_b, *used_lm;
    size_t ub_cap, ul_cap;
} linker_t;

static int by_angle(const void *a, const void *b)
{
    double x = ((const pair_t *)a)->angle, y = ((const pair_t *)b)->angle;
    return (x > y) - (x < y);
}

static double angle_between(const double a[3], const double b[3])
{
    double c = pseq_dot3(a, b);
    return acos(c > 1 ? 1 : c < -1 ? -1 : c);
}

static int flux_close(double a, double b, double ratio)
{
    double r = a / b;
    return r <= ratio && r >= 1 / ratio;
}

static int grow(void **p, size_t *cap, size_t need, size_t size)
{
    if (need <= *cap)
        return 1;
    size_t n = *cap ? *cap : 32;
    while (n < need)
        n *= 2;
    void *g = realloc(*p, n * size);
    if (!g)
        return 0;
    *p = g;
    *cap = n;
    return 1;
}

/* §3.1 for frame f: every (blob, live landmark) pair within the gate
 * (gate_rad, widened by a tenth per frame unseen) at the landmark's
 * predicted direction, nearest first, each blob and landmark once.
 * landmark_of[b] is set for the linked blobs, used_b[b] marks them. Returns
 * how many were linked, or SIZE_MAX when out of memory. */
static size_t link_frame(linker_t *k, const pseq_blob_t *blobs, size_t nb, size_t f, double gate_rad,
                         const pseq_associate_options_t *o, uint32_t *landmark_of)
{
    if (!grow((void **)&k->used_b, &k->ub_cap, nb ? nb : 1, 1) ||
        !grow((void **)&k->used_lm, &k->ul_cap, k->n_lm ? k->n_lm : 1, 1))
        return SIZE_MAX;
    memset(k->used_b, 0, nb ? nb : 1);
    memset(k->used_lm, 0, k->n_lm ? k->n_lm : 1);
    size_t np = 0;
    for (size_t b = 0; b < nb; b++)
        for (size_t l = 0; l < k->n_lm; l++) {
            const live_t *m = &k->lm[l];
            if (f - m->last_frame > o->max_missing + 1)
                continue;
            /* Predicted where its drift across the sphere would take it. */
            double gap = (double)(f - m->last_frame), pred[3];
            for (int c = 0; c < 3; c++)
                pred[c] = m->direction[c] + gap * m->step[c];
            pseq_normalize3(pred);
            double a = angle_between(blobs[b].direction, pred);
            if (a > gate_rad * (1 + 0.1 * (gap - 1)) || !flux_close(blobs[b].flux, m->flux, o->flux_ratio))
                continue;
            if (!grow((void **)&k->pairs, &k->pcap, np + 1, sizeof *k->pairs))
                return SIZE_MAX;
            k->pairs[np++] = (pair_t){ a, (uint32_t)b, (uint32_t)l };
        }
    if (np)
        qsort(k->pairs, np, sizeof *k->pairs, by_angle);
    size_t linked = 0;
    for (size_t i = 0; i < np; i++) {
        const pair_t *p = &k->pairs[i];
        if (k->used_b[p->blob] || k->used_lm[p->landmark])
            continue;
        k->used_b[p->blob] = k->used_lm[p->landmark] = 1;
        landmark_of[p->blob] = p->landmark;
        linked++;
    }
    return linked;
}

/* The rotation (row-major) taking the unit vectors a1, a2 to b1, b2 as
 * nearly as their angles allow (the TRIAD method: a1 to b1 exactly, the
 * plane of a1 and a2 onto that of b1 and b2). */
static void triad(const double a1[3], const double a2[3], const double b1[3], const double b2[3], double R[9])
{
    double ta[3][3], tb[3][3];
    memcpy(ta[0], a1, sizeof ta[0]);
    memcpy(tb[0], b1, sizeof tb[0]);
    pseq_cross3(a1, a2, ta[1]);
    pseq_cross3(b1, b2, tb[1]);
    pseq_normalize3(ta[1]);
    pseq_normalize3(tb[1]);
    pseq_cross3(ta[0], ta[1], ta[2]);
    pseq_cross3(tb[0], tb[1], tb[2]);
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++)
            R[3 * r + c] = tb[0][r] * ta[0][c] + tb[1][r] * ta[1][c] + tb[2][r] * ta[2][c];
}

static void rotate(const double R[9], const double v[3], double out[3])
{
    for (int r = 0; r < 3; r++)
        out[r] = R[3 * r] * v[0] + R[3 * r + 1] * v[1] + R[3 * r + 2] * v[2];
}

#define TURN_CANDIDATES 16      /* the brightest blobs and landmarks a turn is fitted from */
#define TURN_MIN_SPREAD_RAD 0.17 /* about 10°: two directions closer fix a rotation poorly */

/* §3.3: the rotation R (row-major; last frame's rig frame → frame f's)
 * under which the most landmarks seen in frame f − 1 land within gate_rad of
 * a blob of frame f with a similar flux; ties go to the smaller sum of
 * angles. Hypotheses from every pair of the brightest landmarks and of the
 * brightest blobs whose angles apart agree within gate_rad. Returns the
 * count. */
static size_t fit_turn(const linker_t *k, const pseq_blob_t *blobs, size_t nb, size_t f, double gate_rad,
                       const pseq_associate_options_t *o, double R[9])
{
    size_t A[TURN_CANDIDATES], B[TURN_CANDIDATES], na = 0, nbb = 0;
    /* the brightest first: insertion into short sorted lists */
    for (size_t l = 0; l < k->n_lm; l++) {
        if (k->lm[l].last_frame + 1 != f)
            continue;
        size_t i = na < TURN_CANDIDATES ? na++ : TURN_CANDIDATES;
        for (; i > 0 && k->lm[A[i - 1]].flux < k->lm[l].flux; i--)
            if (i < TURN_CANDIDATES)
                A[i] = A[i - 1];
        if (i < TURN_CANDIDATES)
            A[i] = l;
    }
    for (size_t b = 0; b < nb; b++) {
        size_t i = nbb < TURN_CANDIDATES ? nbb++ : TURN_CANDIDATES;
        for (; i > 0 && blobs[B[i - 1]].flux < blobs[b].flux; i--)
            if (i < TURN_CANDIDATES)
                B[i] = B[i - 1];
        if (i < TURN_CANDIDATES)
            B[i] = b;
    }
    size_t best = 0;
    double best_sum = INFINITY;
    for (size_t i = 0; i < na; i++)
        for (size_t j = i + 1; j < na; j++) {
            const live_t *a1 = &k->lm[A[i]], *a2 = &k->lm[A[j]];
            double sep = angle_between(a1->direction, a2->direction);
            if (sep < TURN_MIN_SPREAD_RAD || sep > M_PI - TURN_MIN_SPREAD_RAD)
                continue;
            for (size_t u = 0; u < nbb; u++)
                for (size_t v = 0; v < nbb; v++) {
                    const pseq_blob_t *b1 = &blobs[B[u]], *b2 = &blobs[B[v]];
                    if (u == v || fabs(angle_between(b1->direction, b2->direction) - sep) > gate_rad ||
                        !flux_close(b1->flux, a1->flux, o->flux_ratio) || !flux_close(b2->flux, a2->flux, o->flux_ratio))
                        continue;
                    double H[9];
                    triad(a1->direction, a2->direction, b1->direction, b2->direction, H);
                    /* each landmark seen last frame to its nearest blob under H */
                    size_t n = 0;
                    double sum = 0;
                    for (size_t l = 0; l < k->n_lm; l++) {
                        if (k->lm[l].last_frame + 1 != f)
                            continue;
                        double d[3], near = gate_rad;
                        rotate(H, k->lm[l].direction, d);
                        int found = 0;
                        for (size_t b = 0; b < nb; b++) {
                            double a = angle_between(d, blobs[b].direction);
                            if (a <= near && flux_close(blobs[b].flux, k->lm[l].flux, o->flux_ratio))
                                near = a, found = 1;
                        }
                        n += found;
                        sum += found ? near : 0;
                    }
                    if (n > best || (n == best && sum < best_sum)) {
                        best = n, best_sum = sum;
                        memcpy(R, H, sizeof H);
                    }
                }
        }
    return best;
}

pseq_result_t pseq_associate(const pseq_blob_t *const *blobs, const size_t *counts, size_t frame_count,
                             const pseq_associate_options_t *o, uint32_t **landmark_of, size_t *landmark_count,
                             uint8_t *turned)
{
    linker_t k = { 0 };
    pseq_result_t rc = PSEQ_OK;
    double gate = o->gate_deg * M_PI / 180;
    for (size_t f = 0; f < frame_count && !rc; f++) {
        size_t nb = counts[f], linked = link_frame(&k, blobs[f], nb, f, gate, o, landmark_of[f]);
        if (linked == SIZE_MAX) {
            rc = PSEQ_ERR_OUT_OF_MEMORY;
            break;
        }
        /* §3.3: most of last frame's landmarks and of this frame's blobs
         * unlinked — the rig turned between them faster than the gate
         * follows (a pass change). Where one rotation carries most of them
         * (at least three: with two, any pair as far apart fits one) onto
         * blobs, and more than the links found, the live
         * landmarks are turned by it and the frame linked again, with twice
         * the gate for the jump in position that came with the turn. */
        size_t seen_last = 0;
        for (size_t l = 0; l < k.n_lm; l++)
            seen_last += k.lm[l].last_frame + 1 == f;
        size_t fewer = nb < seen_last ? nb : seen_last;
        double R[9];
        int turn = 0;
        if (f > 0 && fewer >= 3 && 2 * linked < fewer) {
            size_t carried = fit_turn(&k, blobs[f], nb, f, 2 * gate, o, R);
            if (carried >= 3 && 2 * carried > fewer && carried > linked) {
                for (size_t l = 0; l < k.n_lm; l++) {
                    double d[3];
                    rotate(R, k.lm[l].direction, d);
                    memcpy(k.lm[l].direction, d, sizeof d);
                    k.lm[l].step[0] = k.lm[l].step[1] = k.lm[l].step[2] = 0;
                }
                if ((linked = link_frame(&k, blobs[f], nb, f, 2 * gate, o, landmark_of[f])) == SIZE_MAX) {
                    rc = PSEQ_ERR_OUT_OF_MEMORY;
                    break;
                }
                turn = 1;
            }
        }
        /* a jump: at least two of last frame's landmarks lost and two
         * blobs starting new ones at once, unexplained by a turn */
        size_t lost = 0, born = nb - linked;
        for (size_t l = 0; l < k.n_lm; l++)
            lost += k.lm[l].last_frame + 1 == f && !k.used_lm[l];
        if (turned)
            turned[f] = (uint8_t)(turn ? PSEQ_ASSOCIATE_TURN : f > 0 && lost >= 2 && born >= 2 ? PSEQ_ASSOCIATE_JUMP : 0);
        for (size_t b = 0; b < nb; b++) {
            uint32_t l;
            if (k.used_b[b]) {
                /* a turn's jump in position is no drift to carry on */
                l = landmark_of[f][b];
                double gap = (double)(f - k.lm[l].last_frame);
                for (int c = 0; c < 3; c++)
                    k.lm[l].step[c] = turn ? 0 : (blobs[f][b].direction[c] - k.lm[l].direction[c]) / gap;
            } else {
                if (!grow((void **)&k.lm, &k.cap, k.n_lm + 1, sizeof *k.lm)) {
                    rc = PSEQ_ERR_OUT_OF_MEMORY;
                    break;
                }
                l = (uint32_t)k.n_lm++;
                landmark_of[f][b] = l;
                k.lm[l].step[0] = k.lm[l].step[1] = k.lm[l].step[2] = 0;
            }
            for (int c = 0; c < 3; c++)
                k.lm[l].direction[c] = blobs[f][b].direction[c];
            k.lm[l].flux = blobs[f][b].flux;
            k.lm[l].last_frame = f;
        }
    }
    free(k.lm), free(k.pairs), free(k.used_b), free(k.used_lm);
    *landmark_count = k.n_lm;
    return rc;
}
