/* sim-lookup.c — environment3D and environment1D against the simulator's
 * own ground truth: the scene's radiance field pseq_scene_radiance(P, d)
 * (capture/scene.h, spec/sim-scene.md), which the simulator images and
 * which no lookup reads. For each point: the relative RMSE of each lookup
 * over a latlong grid of directions (area-weighted, 8×8 samples a texel, fine enough to resolve the lamp).
 *
 *   sim-lookup SCENE.json VOLUME-1D.pseq PROBE-SET.pseq X,Y,Z...
 * prints per point "X,Y,Z lightfield E3 reprojected E1 nearest EN" (EN:
 * environment1D's nearest mode, the naive baseline) and exits 0. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "capture/scene.h"
#include "render/pseq_env.h"
#include "render/pseq_env3d.h"

static const double PI = 3.14159265358979323846;

int main(int argc, char **argv)
{
    if (argc < 5) {
        fprintf(stderr, "usage: sim-lookup SCENE.json VOLUME.pseq SET.pseq X,Y,Z...\n");
        return 2;
    }
    char msg[512];
    pseq_scene_t *scene = NULL;
    pseq_env_volume_t *v = NULL;
    pseq_env1d_t *e1 = NULL, *en = NULL;
    pseq_env3d_t *e3 = NULL;
    pseq_env1d_config_t c1 = PSEQ_ENV1D_CONFIG, cn = PSEQ_ENV1D_CONFIG;
    cn.mode = PSEQ_ENV_NEAREST;
    pseq_env3d_config_t c3 = PSEQ_ENV3D_CONFIG;
    if (pseq_scene_load(argv[1], &scene, msg)) {
        fprintf(stderr, "sim-lookup: %s\n", msg);
        return 1;
    }
    if (pseq_env_volume_open(&v, argv[2], 0, 0) || pseq_env1d_create(&e1, v, &c1, msg) ||
        pseq_env1d_create(&en, v, &cn, msg) ||
        pseq_env3d_open(&e3, argv[3], 0, 0, &c3)) {
        fprintf(stderr, "sim-lookup: %s %s\n", pseq_env_volume_message(v), e3 ? pseq_env3d_message(e3) : "");
        return 1;
    }
    const int W = 96, H = 48, S = 8;
    for (int a = 4; a < argc; a++) {
        double P[3];
        if (sscanf(argv[a], "%lf,%lf,%lf", &P[0], &P[1], &P[2]) != 3)
            return 2;
        double n1 = 0, n3 = 0, nn = 0, den = 0;
        for (int y = 0; y < H; y++)
            for (int x = 0; x < W; x++) {
                double t[3] = { 0 }, r1[3] = { 0 }, r3[3] = { 0 }, rn[3] = { 0 }, wsum = 0;
                for (int j = 0; j < S; j++)
                    for (int i = 0; i < S; i++) {
                        double u = (x + (i + 0.5) / S) / W, w = (y + (j + 0.5) / S) / H;
                        double lam = PI * (1 - 2 * u), phi = PI * (0.5 - w);
                        double d[3] = { sin(lam) * cos(phi), sin(phi), cos(lam) * cos(phi) }, wt = cos(phi);
                        float ft[3], f1[3], f3[3], fn[3];
                        pseq_scene_radiance(scene, P, d, ft);
                        pseq_environment1d(e1, P, d, f1);
                        pseq_environment3d(e3, P, d, f3);
                        pseq_environment1d(en, P, d, fn);
                        for (int c = 0; c < 3; c++) {
                            t[c] += wt * ft[c], r1[c] += wt * f1[c], r3[c] += wt * f3[c], rn[c] += wt * fn[c];
                        }
                        wsum += wt;
                    }
                for (int c = 0; c < 3; c++) {
                    double tt = t[c] / wsum, a1 = r1[c] / wsum, a3 = r3[c] / wsum, an = rn[c] / wsum;
                    n1 += wsum * (a1 - tt) * (a1 - tt);
                    n3 += wsum * (a3 - tt) * (a3 - tt);
                    nn += wsum * (an - tt) * (an - tt);
                    den += wsum * tt * tt;
                }
            }
        printf("%s lightfield %.5f reprojected %.5f nearest %.5f\n", argv[a], sqrt(n3 / den), sqrt(n1 / den),
               sqrt(nn / den));
    }
    pseq_env3d_close(&e3);
    pseq_env1d_destroy(&e1);
    pseq_env1d_destroy(&en);
    pseq_env_volume_close(&v);
    pseq_scene_free(&scene);
    return 0;
}
