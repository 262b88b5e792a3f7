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
# apparent_viewpoint: in the single mode one point for every P, on the axis
# within the sphere's radius of the slice (the mirror sphere's virtual
# viewpoint lies inside it); in the reprojected mode the fixed point of Eq. 5
# — V on the axis, and the ray from P along X − V passes closest to the axis
# at V's own z (the closest point of a line to the z axis, computed here),
# except where the lookup clamps to an end slice (V within a sphere radius of
# the first or last slice, left out).
X = np.array([0.05, -0.03, 0.1])
with probeseq.open(name) as f:
    volume = f.volume()
    z_single, radius = volume.z[2], volume.sphere.radius_m
    single = probeseq.env1d(volume, "single", probe=2)
    V = single.apparent_viewpoint(P[:200], X)
    ok = (np.allclose(V[:, :2], 0, atol=1e-12) and np.ptp(V[:, 2]) == 0 and abs(V[0, 2] - z_single) < radius
          and np.array_equal(single.apparent_viewpoint(P[0], X), V[0]))
    print(f"apparent viewpoint, single: one axis point {V[0, 2] - z_single:+.4f} m from the slice "
          f"{'ok' if ok else 'FAIL'}")
    failures += not ok
    single.close()
    reprojected = probeseq.env1d(volume, "reprojected")
    V = reprojected.apparent_viewpoint(P[:200], X)
    u = X - V
    # line P + t u closest to the z axis: minimise |(P + t u)_xy|²
    t = -np.einsum("ij,ij->i", P[:200, :2], u[:, :2]) / np.einsum("ij,ij->i", u[:, :2], u[:, :2])
    z_closest = P[:200, 2] + t * u[:, 2]
    inside = (V[:, 2] > volume.z[0] + radius) & (V[:, 2] < volume.z[-1] - radius)
    err = np.abs(z_closest - V[:, 2])[inside].max()
    ok = np.allclose(V[:, :2], 0, atol=1e-12) and inside.sum() > 50 and err < 1e-6
    print(f"apparent viewpoint, reprojected: on the axis, Eq. 5's fixed point to {err:.2e} m "
          f"({inside.sum()} of 200 away from the end slices) {'ok' if ok else 'FAIL'}")
    failures += not ok
    reprojected.close()
try:
    probeseq.env1d(name, "sideways")
    failures += 1
except probeseq.ProbeseqError as e:
    print(f"unknown mode refused: {e}")
sys.exit(1 if failures else 0)
