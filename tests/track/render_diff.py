"""render_diff.py A.exr B.exr [TRUTH.exr] — relative RMSE of render B against
render A (sqrt(mean((B − A)²)) / sqrt(mean(A²)) over the RGB of every pixel),
read through OpenImageIO, and, with TRUTH, each against TRUTH. Used to
compare renders lit by volumes assembled from estimated and from true poses
(pseq track): the same scene, samples and seed, so the Monte Carlo noise is
common to both and the difference is the tracking's."""
import sys

import numpy as np
import OpenImageIO as oiio


def rgb(path):
    buf = oiio.ImageBuf(path)
    if buf.has_error:
        sys.exit("render_diff: %s: %s" % (path, buf.geterror()))
    return buf.get_pixels(oiio.FLOAT)[..., :3].astype(np.float64)


def rel_rmse(ref, x):
    return float(np.sqrt(np.mean((x - ref) ** 2)) / np.sqrt(np.mean(ref ** 2)))


def main(a, b, truth=None):
    A, B = rgb(a), rgb(b)
    line = "est_vs_true=%.5f" % rel_rmse(A, B)
    if truth:
        T = rgb(truth)
        line += " true_vs_truth=%.5f est_vs_truth=%.5f" % (rel_rmse(T, A), rel_rmse(T, B))
    print(line)


if __name__ == "__main__":
    main(*sys.argv[1:4])
