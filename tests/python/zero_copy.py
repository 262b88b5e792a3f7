"""tests/python/zero-copy.sh: write PATH (a 36 MiB volume) | check PATH."""
import mmap
import sys
import tracemalloc

import numpy as np

import probeseq

K, H, W = 24, 256, 512   # 24 slices of 512×256 RGB float32: 36 MiB
what, path = sys.argv[1], sys.argv[2]


def expected_slice_sums():
    # slice k holds k + x/W in every channel: its sum is H·3·(W·k + (W−1)/2)
    return np.array([H * 3 * (W * k + (W - 1) / 2) for k in range(K)])


def resident_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * mmap.PAGESIZE


if what == "write":
    x = (np.arange(W, dtype=np.float32) / W)[None, None, :, None]
    pixels = np.broadcast_to(np.arange(K, dtype=np.float32)[:, None, None, None] + x, (K, H, W, 3))
    with probeseq.create(path, sync=False) as w:
        w.volume(np.ascontiguousarray(pixels), np.linspace(0, 1, K))
    sys.exit(0)

failures = []
size = K * H * W * 3 * 4
before = resident_bytes()
tracemalloc.start()
f = probeseq.open(path)
v = f.volume()
current, peak = tracemalloc.get_traced_memory()
tracemalloc.stop()
opened = resident_bytes()
print(f"volume {v.pixels.shape} {v.pixels.dtype}, {size / 2**20:.0f} MiB: Python allocations peak "
      f"{peak / 1024:.0f} KiB; resident set +{(opened - before) / 2**20:.1f} MiB after opening")
if peak > size / 50:
    failures.append(f"opening allocated {peak} bytes (peak) for a {size}-byte volume")
if opened - before > size / 4:
    failures.append(f"the resident set grew by {opened - before} bytes on opening")
if v.pixels.shape != (K, H, W, 3) or not v.mapped:
    failures.append(f"shape {v.pixels.shape}, mapped {v.mapped}")
if not isinstance(v.pixels.base, mmap.mmap):
    failures.append(f".base is {type(v.pixels.base)}, not the mapping")
if v.pixels.flags.writeable:
    failures.append("the view is writable")
try:
    v.pixels.flags.writeable = True
    failures.append("the view could be made writable")
except ValueError:
    pass
sums = v.pixels.sum(axis=(1, 2, 3), dtype=np.float64)
if not np.allclose(sums, expected_slice_sums(), rtol=1e-9):
    failures.append("the values are not the ones written")
f.close()
if float(v.pixels[K - 1, 0, W - 1, 0]) != np.float32(K - 1 + (W - 1) / W):
    failures.append("the view does not outlive close()")
for line in failures:
    print("FAIL", line)
sys.exit(1 if failures else 0)
