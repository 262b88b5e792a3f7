"""tests/python/lightfield.sh: probeseq.env3d against the C API (ENV3D_POINTS)."""
import mmap
import subprocess
import sys

import numpy as np

import probeseq

points_tool = sys.argv[1]
rng = np.random.default_rng(23)
failures = 0
n = 20000
P = np.c_[rng.uniform(-0.1, 0.1, n), rng.uniform(-0.1, 0.1, n), rng.uniform(-0.4, 0.4, n)]
d = rng.normal(size=(n, 3))
np.c_[P, d].astype("<f8").tofile("in.bin")
sphere = probeseq.SphereView((16, 16), 15, 0.025, "orthographic", 0, 0.02)


def unit_quaternions(k):
    q = rng.normal(size=(k, 4))
    return q / np.linalg.norm(q, axis=1)[:, None]


def write_set(name, dtype, positions, orientations):
    k = len(positions)
    z = positions[:, 2]
    order = np.argsort(z, kind="stable")
    pixels = rng.gamma(2.0, 1.0, (k, 16, 32, 3)).astype(dtype)
    with probeseq.create(name, sync=False) as w:
        w.probe_set(pixels, z[order], positions[order], orientations=orientations[order], sphere=sphere)


def compare(name, k, focus, expect_single):
    global failures
    with probeseq.open(name) as f:
        s = f.probe_set()
        mapped = s.mapped and isinstance(s.pixels.base, mmap.mmap) and isinstance(s, probeseq.ProbeSet)
        env = probeseq.env3d(s, k=k, focus_m=focus)
        got = env(P, d)
        one = env(P[5], d[5])  # a single point and direction
        single = env.single_path
        env.close()
    subprocess.run([points_tool, name, str(k), repr(focus), "in.bin", "out.bin"], check=True)
    want = np.fromfile("out.bin", "<f4").reshape(n, 3)
    ok = (mapped and single == expect_single and got.shape == want.shape and got.tobytes() == want.tobytes()
          and one.tobytes() == want[5].tobytes() and np.isfinite(want).all() and want.mean() > 0)
    print(f"{name} k={k} focus={focus}: {n} lookups {'equal' if ok else 'DIFFER'} to the C API "
          f"(mapped {mapped}, single path {single}); mean radiance {want.mean():.4f}")
    failures += not ok


# Two passes 0.1 m apart along z (the two-pass capture), probes
# turned every which way; and one straight pass, which falls back to 1D.
K = 8
zs = np.linspace(-0.3, 0.3, K)
two = np.r_[np.c_[np.full(K, -0.05), np.zeros(K), zs], np.c_[np.full(K, 0.05), np.zeros(K), zs + 0.02]]
for dtype in (np.float32, np.float16):
    name = f"set-{np.dtype(dtype).name}.pseq"
    write_set(name, dtype, two, unit_quaternions(2 * K))
    for k, focus in ((2, 0.0), (4, 0.5)):
        compare(name, k, focus, False)
write_set("line.pseq", np.float32, np.c_[np.zeros(K), np.zeros(K), zs], np.tile([1.0, 0, 0, 0], (K, 1)))
compare("line.pseq", 2, 0.0, True)


def refused(what, call):
    global failures
    try:
        call()
    except probeseq.ProbeseqError as e:
        print(f"{what}: refused: {e}")
        return
    print(f"{what}: NOT refused")
    failures += 1


# A file with a volume but no probe set, a probe set with a non-unit
# orientation written byte for byte (the writer refuses one, so the bytes are
# patched: entry 0's quaternion w, found by its value), bad options.
with probeseq.create("volume.pseq", sync=False) as w:
    w.volume(rng.gamma(2.0, 1.0, (3, 16, 32, 3)).astype(np.float32), [0, 0.1, 0.2], sphere=sphere)
refused("no probe set", lambda: probeseq.env3d("volume.pseq"))
with probeseq.open("volume.pseq") as f:
    refused("no probe set (File.probe_set)", f.probe_set)
write_set("bad.pseq", np.float32, np.c_[np.zeros(K), zs, zs], np.tile([1.0, 0, 0, 0], (K, 1)))
raw = bytearray(open("bad.pseq", "rb").read())
one = np.float64(1.0).tobytes()
at = raw.find(one + bytes(24))  # the first identity quaternion (w = 1, x = y = z = 0)
if at < 0:
    print("could not find an entry's quaternion to patch")
    failures += 1
else:
    raw[at:at + 8] = np.float64(0.625).tobytes()
    with open("bad.pseq", "wb") as out:
        out.write(raw)
    refused("bad probe-set record (env3d)", lambda: probeseq.env3d("bad.pseq", find_sources=False))
    refused("bad probe-set record (File.probe_set)",
            lambda: probeseq.open("bad.pseq", verify_checksums=False).probe_set())
refused("k = 0", lambda: probeseq.env3d("set-float32.pseq", k=0))
with probeseq.env3d("set-float32.pseq") as env:
    refused("a zero direction", lambda: env(P[:2], np.zeros((2, 3))))
sys.exit(1 if failures else 0)
