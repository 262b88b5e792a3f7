"""tests/python/lookups.sh: probeseq.env1d against the C API (ENV1D_POINTS)."""
import subprocess
import sys

import numpy as np

import probeseq

points_tool = sys.argv[1]
rng = np.random.default_rng(17)
failures = 0
n = 20000
P = np.c_[rng.uniform(-0.08, 0.08, n), rng.uniform(-0.08, 0.08, n), rng.uniform(-0.4, 0.4, n)]
d = rng.normal(size=(n, 3))
np.c_[P, d].astype("<f8").tofile("in.bin")

for dtype in (np.float32, np.float16):
    k = 7
    z = np.sort(rng.uniform(-0.3, 0.3, k))
    pixels = rng.gamma(2.0, 1.0, (k, 16, 32, 3)).astype(dtype)
    name = f"volume-{np.dtype(dtype).name}.pseq"
    sphere = probeseq.SphereView((16, 16), 15, 0.025, "orthographic", 0, 0.02)
    with probeseq.create(name, sync=False) as w:
        w.volume(pixels, z, axis_origin=(0, 0, 0), axis_direction=(0, 0, 1), sphere=sphere)
    with probeseq.open(name) as f:
        volume = f.volume()
        for mode in ("single", "nearest", "reprojected", "depth"):
            env = probeseq.env1d(volume, mode, probe=2)
            got = env(P, d)
            subprocess.run([points_tool, name, mode, "2", "in.bin", "out.bin"], check=True)
            want = np.fromfile("out.bin", "<f4").reshape(n, 3)
            ok = got.shape == want.shape and got.tobytes() == want.tobytes()
            one = env(P[5], d[5])  # a single point and direction
            ok = ok and one.tobytes() == want[5].tobytes()
            print(f"{name} {mode}: {n} lookups {'equal' if ok else 'DIFFER'} to the C API; "
                  f"mean radiance {want.mean():.4f}")
            if not ok:
                failures += 1
            env.close()
try:
    probeseq.env1d(name, "sideways")
    failures += 1
except probeseq.ProbeseqError as e:
    print(f"unknown mode refused: {e}")
sys.exit(1 if failures else 0)
