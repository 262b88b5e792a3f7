/* track_associate.c — linking blobs across frames into landmarks
 * (spec/tracking.md §3). */
#include "track_associate.h"

#include <math.h>
#include <stdlib.h>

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

static int by_angle(const void *a, const void *b)
{
    double x = ((const pair_t *)a)->angle, y = ((const pair_t *)b)->angle;
    return (x > y) - (x < y);
}

pseq_result_t pseq_associate(const pseq_blob_t *const *blobs, const size_t *counts, size_t frame_count,
                             const pseq_associate_options_t *o, uint32_t **landmark_of, size_t *landmark_count)
{
    live_t *lm = NULL;
    size_t n_lm = 0, cap = 0;
    pseq_result_t rc = PSEQ_OK;
    double gate = o->gate_deg * M_PI / 180;
    for (size_t f = 0; f < frame_count && !rc; f++) {
        size_t nb = counts[f];
        /* Every (blob, live landmark) pair within the gate, nearest first;
         * taken greedily, each blob and landmark once (§3). */
        pair_t *pairs = NULL;
        size_t np = 0, pcap = 0;
        char *used_lm = calloc(n_lm ? n_lm : 1, 1), *used_b = calloc(nb ? nb : 1, 1);
        if (!used_lm || !used_b) {
            rc = PSEQ_ERR_OUT_OF_MEMORY;
            free(used_lm), free(used_b);
            break;
        }
        for (size_t b = 0; b < nb && !rc; b++)
            for (size_t l = 0; l < n_lm; l++) {
                if (f - lm[l].last_frame > o->max_missing + 1)
                    continue;
                /* Predicted where its drift across the sphere would take
                 * it; the gate widens by a tenth of itself per frame unseen. */
                double gap = (double)(f - lm[l].last_frame), pred[3];
                for (int k = 0; k < 3; k++)
                    pred[k] = lm[l].direction[k] + gap * lm[l].step[k];
                pseq_normalize3(pred);
                double c = pseq_dot3(blobs[f][b].direction, pred);
                double a = acos(c > 1 ? 1 : c < -1 ? -1 : c);
                double ratio = blobs[f][b].flux / lm[l].flux;
                if (a > gate * (1 + 0.1 * (gap - 1)) || ratio > o->flux_ratio || ratio < 1 / o->flux_ratio)
                    continue;
                if (np == pcap) {
                    pcap = pcap ? 2 * pcap : 64;
                    pair_t *g = realloc(pairs, pcap * sizeof *pairs);
                    if (!g) {
                        rc = PSEQ_ERR_OUT_OF_MEMORY;
                        break;
                    }
                    pairs = g;
                }
                pairs[np++] = (pair_t){ a, (uint32_t)b, (uint32_t)l };
            }
        if (np)
            qsort(pairs, np, sizeof *pairs, by_angle);
        for (size_t k = 0; k < np && !rc; k++) {
            if (used_b[pairs[k].blob] || used_lm[pairs[k].landmark])
                continue;
            used_b[pairs[k].blob] = used_lm[pairs[k].landmark] = 1;
            landmark_of[f][pairs[k].blob] = pairs[k].landmark;
        }
        for (size_t b = 0; b < nb && !rc; b++) {
            uint32_t l;
            if (used_b[b]) {
                l = landmark_of[f][b];
                double gap = (double)(f - lm[l].last_frame);
                for (int k = 0; k < 3; k++)
                    lm[l].step[k] = (blobs[f][b].direction[k] - lm[l].direction[k]) / gap;
            } else {
                if (n_lm == cap) {
                    cap = cap ? 2 * cap : 32;
                    live_t *g = realloc(lm, cap * sizeof *lm);
                    if (!g) {
                        rc = PSEQ_ERR_OUT_OF_MEMORY;
                        break;
                    }
                    lm = g;
                }
                l = (uint32_t)n_lm++;
                landmark_of[f][b] = l;
                lm[l].step[0] = lm[l].step[1] = lm[l].step[2] = 0;
            }
            for (int k = 0; k < 3; k++)
                lm[l].direction[k] = blobs[f][b].direction[k];
            lm[l].flux = blobs[f][b].flux;
            lm[l].last_frame = f;
        }
        free(pairs), free(used_lm), free(used_b);
    }
    free(lm);
    *landmark_count = n_lm;
    return rc;
}
