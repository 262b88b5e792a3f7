"""tests/bench/bench-python's Python side: VOLUME ROWS RUNS → the median CPU
seconds of env1d over ROWS (n×6 doubles: P, d), arrays as a caller has them."""
import sys
import time

import numpy as np

import probeseq

volume, rows, runs = sys.argv[1], sys.argv[2], int(sys.argv[3])
data = np.fromfile(rows, "<f8").reshape(-1, 6)
P, d = np.ascontiguousarray(data[:, :3]), np.ascontiguousarray(data[:, 3:])
with probeseq.open(volume) as f:
    env = probeseq.env1d(f.volume(), "reprojected")
    times = []
    for _ in range(runs):
        t0 = time.process_time()
        env(P, d)
        times.append(time.process_time() - t0)
print(sorted(times)[runs // 2])
