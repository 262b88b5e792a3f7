/* track_bridge.c — matching the lamps across a jump by their solved places
 * (spec/tracking.md §3.4). */
#include "track_bridge.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "libformat/util/vecmath.h"

int pseq_lamp_flags(const pseq_tracker_obs_t *obs, size_t n_obs, const pseq_tracker_frame_t *frames,
                    size_t landmarks, uint8_t *lamp)
{
    double (*first)[3] = calloc(landmarks ? landmarks : 1, sizeof *first);
    uint8_t *have = calloc(landmarks ? landmarks : 1, 1);
    if (!first || !have) {
        free(first), free(have);
        return 0;
    }
    memset(lamp, 0, landmarks);
    for (size_t s = 0; s < n_obs; s++) {
        double d[3];
        pseq_quat_rotate(frames[obs[s].frame].orientation, obs[s].direction, d);
        uint32_t l = obs[s].landmark;
        if (!have[l])
            memcpy(first[l], d, sizeof d), have[l] = 1;
        else if (pseq_dot3(first[l], d) < cos(M_PI / 180))
            lamp[l] = 1;
    }
    free(first), free(have);
    return 1;
}

/* One side solved alone: its landmarks' homogeneous points in its own frame
 * (its first frame's rig frame, its path one unit long), by the ids of the
 * whole problem; seen[l] = 1 for the landmarks it sees. */
typedef struct side {
    double (*X)[4];
    uint8_t *seen, *lamp;
} side_t;

static void side_free(side_t *s)
{
    free(s->X), free(s->seen), free(s->lamp);
}

/* Solve frames [a, b) alone, landmarks renumbered to the ones they see. */
static int solve_side(const pseq_tracker_problem_t *pb, size_t a, size_t b, side_t *out)
{
    size_t L = pb->landmark_count, F = b - a, n = 0;
    out->X = calloc(L ? L : 1, sizeof *out->X);
    out->seen = calloc(L ? L : 1, 1);
    out->lamp = calloc(L ? L : 1, 1);
    uint32_t *id = malloc((L ? L : 1) * sizeof *id), *back = malloc((L ? L : 1) * sizeof *back);
    pseq_tracker_obs_t *obs = malloc((pb->obs_count ? pb->obs_count : 1) * sizeof *obs);
    pseq_tracker_frame_t *frames = calloc(F ? F : 1, sizeof *frames);
    double (*X)[4] = calloc(L ? L : 1, sizeof *X);
    int ok = 0;
    if (!out->X || !out->seen || !out->lamp || !id || !back || !obs || !frames || !X || F < 3)
        goto done;
    size_t nl = 0;
    for (size_t l = 0; l < L; l++)
        id[l] = UINT32_MAX;
    for (size_t s = 0; s < pb->obs_count; s++) {
        const pseq_tracker_obs_t *o = &pb->obs[s];
        if (o->frame < a || o->frame >= b)
            continue;
        if (id[o->landmark] == UINT32_MAX)
            back[nl] = o->landmark, id[o->landmark] = (uint32_t)nl++;
        obs[n] = *o;
        obs[n].frame = (uint32_t)(o->frame - a);
        obs[n].landmark = id[o->landmark];
        n++;
    }
    pseq_tracker_problem_t sub = *pb;
    sub.frame_count = F, sub.landmark_count = nl, sub.obs_count = n, sub.obs = obs;
    sub.time_s = pb->time_s + a;
    sub.turned = pb->turned ? pb->turned + a : NULL;
    sub.anchor = PSEQ_TRACKER_ANCHOR_LENGTH;
    sub.fit_scale = 0;
    pseq_tracker_report_t rep;
    char msg[PSEQ_MESSAGE_SIZE];
    if (pseq_tracker_solve(&sub, frames, X, &rep, msg))
        goto done;
    uint8_t *lamp = calloc(nl ? nl : 1, 1);
    if (!lamp || !pseq_lamp_flags(obs, n, frames, nl, lamp)) {
        free(lamp);
        goto done;
    }
    for (size_t l = 0; l < nl; l++)
        out->lamp[back[l]] = lamp[l];
    free(lamp);
    for (size_t l = 0; l < nl; l++) {
        memcpy(out->X[back[l]], X[l], sizeof X[l]);
        out->seen[back[l]] = 1;
        out->lamp[back[l]] &= X[l][3] > 1e-6;
    }
    ok = 1;
done:
    free(id), free(back), free(obs), free(frames), free(X);
    return ok;
}

static void point(const double X[4], double p[3])
{
    for (int k = 0; k < 3; k++)
        p[k] = X[k] / X[3];
}

size_t pseq_bridge_jump(const pseq_tracker_problem_t *pb, pseq_tracker_obs_t *obs, size_t from, size_t jump,
                        size_t to)
{
    side_t A = { 0 }, B = { 0 };
    size_t L = pb->landmark_count, matched = 0;
    uint32_t *rename = NULL, *trial = NULL; /* the best renaming so far, and the hypothesis' */
    uint8_t *taken = NULL;                  /* A's lamps the hypothesis has used */
    double (*da)[3] = NULL, (*db)[3] = NULL;
    if (!solve_side(pb, from, jump, &A) || !solve_side(pb, jump, to, &B))
        goto done;
    /* The turn between the sides' frames from the landmarks both see (the
     * distant lights keep their ids across a jump: §3.3): B's frame to A's. */
    da = malloc((L ? L : 1) * sizeof *da), db = malloc((L ? L : 1) * sizeof *db);
    rename = malloc((L ? L : 1) * sizeof *rename);
    trial = malloc((L ? L : 1) * sizeof *trial);
    taken = malloc(L ? L : 1);
    if (!da || !db || !rename || !trial || !taken)
        goto done;
    size_t shared = 0;
    for (size_t l = 0; l < L; l++)
        if (A.seen[l] && B.seen[l]) {
            for (int k = 0; k < 3; k++)
                da[shared][k] = A.X[l][k], db[shared][k] = B.X[l][k];
            pseq_normalize3(da[shared]), pseq_normalize3(db[shared]);
            shared++;
        }
    if (shared < 2)
        goto done;
    double q[4];
    if (!pseq_tracker_rotation((const double (*)[3])db, (const double (*)[3])da, shared, q))
        goto done;
    /* Every pair of A's lamps against every pair of B's whose separations,
     * B's turned, point within 5° of each other: a scale and a shift. The
     * one that carries the most of B's lamps within 5 % of A's path length
     * (its unit) onto A's lamps, each once, wins. */
    size_t best = 0;
    for (size_t l = 0; l < L; l++)
        rename[l] = (uint32_t)l;
    for (size_t a1 = 0; a1 < L; a1++)
        for (size_t a2 = 0; a2 < L; a2++) {
            if (a1 == a2 || !A.lamp[a1] || !A.lamp[a2] || B.seen[a1] || B.seen[a2])
                continue;
            double pa1[3], pa2[3], va[3];
            point(A.X[a1], pa1), point(A.X[a2], pa2);
            for (int k = 0; k < 3; k++)
                va[k] = pa2[k] - pa1[k];
            for (size_t b1 = 0; b1 < L; b1++)
                for (size_t b2 = 0; b2 < L; b2++) {
                    if (b1 == b2 || !B.lamp[b1] || !B.lamp[b2] || A.seen[b1] || A.seen[b2])
                        continue;
                    double pb1[3], pb2[3], vb[3], rb[3];
                    point(B.X[b1], pb1), point(B.X[b2], pb2);
                    for (int k = 0; k < 3; k++)
                        vb[k] = pb2[k] - pb1[k];
                    pseq_quat_rotate(q, vb, rb);
                    double la = pseq_length3(va), lb = pseq_length3(rb);
                    if (!(la > 0 && lb > 0) || pseq_dot3(va, rb) < cos(5 * M_PI / 180) * la * lb)
                        continue;
                    double s = la / lb, t[3], rp[3];
                    pseq_quat_rotate(q, pb1, rp);
                    for (int k = 0; k < 3; k++)
                        t[k] = pa1[k] - s * rp[k];
                    /* carry every lamp of B; nearest lamp of A within the tolerance */
                    memset(taken, 0, L);
                    size_t n = 0;
                    for (size_t b = 0; b < L; b++) {
                        trial[b] = (uint32_t)b;
                        if (!B.lamp[b] || A.seen[b])
                            continue;
                        double pbb[3], m[3];
                        point(B.X[b], pbb);
                        pseq_quat_rotate(q, pbb, m);
                        size_t near = SIZE_MAX;
                        double nd = 0.05;
                        for (size_t a = 0; a < L; a++) {
                            if (!A.lamp[a] || B.seen[a] || taken[a])
                                continue;
                            double pa[3], d[3];
                            point(A.X[a], pa);
                            for (int k = 0; k < 3; k++)
                                d[k] = s * m[k] + t[k] - pa[k];
                            if (pseq_length3(d) < nd)
                                nd = pseq_length3(d), near = a;
                        }
                        if (near != SIZE_MAX)
                            trial[b] = (uint32_t)near, taken[near] = 1, n++;
                    }
                    if (n > best) {
                        best = n;
                        memcpy(rename, trial, L * sizeof *rename);
                    }
                }
        }
    /* Most of the smaller side's lamps, and at least two (with two, the
     * pair itself was the only check) */
    size_t na = 0, nb = 0;
    for (size_t l = 0; l < L; l++)
        na += A.lamp[l] && !B.seen[l], nb += B.lamp[l] && !A.seen[l];
    size_t fewer = na < nb ? na : nb;
    if (best >= 2 && 2 * best > fewer) {
        for (size_t s = 0; s < pb->obs_count; s++)
            if (obs[s].frame >= jump && obs[s].frame < to)
                obs[s].landmark = rename[obs[s].landmark];
        matched = best;
    }
done:
    side_free(&A), side_free(&B);
    free(rename), free(trial), free(taken), free(da), free(db);
    return matched;
}
