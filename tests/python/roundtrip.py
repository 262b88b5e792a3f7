"""tests/python/roundtrip.sh: write PATH | check PATH INFO.json."""
import json
import os
import sys

import numpy as np

import probeseq

what, path = sys.argv[1], sys.argv[2]
rng = np.random.default_rng(5)
probe_half = rng.gamma(2, 1, (8, 16, 3)).astype(np.float16)
probe_float = rng.gamma(2, 1, (12, 12, 3)).astype(np.float32)
volume = rng.gamma(2, 1, (5, 8, 16, 3)).astype(np.float16)
z = np.array([-0.2, -0.1, 0.0, 0.05, 0.3])
tracking = np.zeros(4, probeseq._structs.TRACKING_DTYPE)
tracking["frame"] = np.arange(4)
tracking["time_us"] = np.arange(4) * 40000
tracking["position"] = rng.normal(size=(4, 3))
tracking["orientation"] = (0.5, 0.5, 0.5, 0.5)
tracking["quality"] = 0.75
session = {"name": "round trip", "notes": "from numpy"}

if what == "write":
    with probeseq.create(path, sync=False) as w:
        w.session(session)
        w.camera(0, 16, 8, band="red", exposure_count=4, name="r")
        w.tracking(tracking)
        w.probe(probe_half, frame=1, time_us=40000, position=(1, 2, 3), axis_z=0.25)
        w.probe(probe_float, mapping="octahedral", frame=2, ground_truth=True)
        w.volume(volume, z, axis_origin=(1, 0, 0), axis_direction=(0, 1, 0))
        w.gap(0, "dropped", 7, 3, time_us=280000)
    # refusals: an existing output; a failure half way leaves nothing behind
    for attempt in ("exists", "half way"):
        try:
            with probeseq.create(path if attempt == "exists" else "never.pseq", sync=False) as w:
                w.session(session)
                w.probe(np.zeros((4, 4, 2)))  # two channels: refused
            sys.exit(f"{attempt}: no error")
        except probeseq.ProbeseqError as e:
            print(f"{attempt}: {e}")
    sys.exit(1 if os.path.exists("never.pseq") else 0)

failures = []


def same(what, ok):
    if not ok:
        failures.append(what)


with open(sys.argv[3]) as j:
    info = json.load(j)
with probeseq.open(path) as f:
    same("session", f.session == session and info["session"] == [session])
    same("camera", [(c.id, c.band, c.width, c.height, c.exposure_count, c.name) for c in f.cameras] ==
         [(0, "red", 16, 8, 4, "r")])
    t = f.tracking
    same("tracking", t.dtype == tracking.dtype and t.tobytes() == tracking.tobytes()
         and info["tracking_samples"] == 4)
    p0, p1 = f.probes
    same("half probe", p0.pixels.dtype == np.float16 and np.array_equal(p0.pixels, probe_half)
         and (p0.frame, p0.time_us, p0.position, p0.axis_z) == (1, 40000, (1, 2, 3), 0.25))
    same("float probe", p1.pixels.dtype == np.float32 and np.array_equal(p1.pixels, probe_float)
         and p1.mapping == "octahedral" and p1.ground_truth)
    same("probes in pseq info", info["probes"] == {"latlong 16x8 half": 1, "octahedral 12x12 float ground-truth": 1})
    v = f.volume()
    same("volume", v.mapped and np.array_equal(v.pixels, volume) and np.array_equal(v.z, z)
         and np.array_equal(v.entries["position"], np.array([1, 0, 0]) + z[:, None] * np.array([0, 1, 0])))
    iv = info["volumes"][0]
    same("volume in pseq info", (iv["probes"], iv["pixel_type"], iv["z_first_m"], iv["z_last_m"],
                                 iv["axis_origin"], iv["axis_direction"], iv["mapped"]) ==
         (5, "half", -0.2, 0.3, [1, 0, 0], [0, 1, 0], True))
    same("gap", [(g.camera, g.reason, g.first_frame, g.count, g.time_us) for g in f.gaps] ==
         [(0, "dropped", 7, 3, 280000)])
    same("provenance", f.provenance[-1]["tool"] == "probeseq (Python)")
print("round trip:", "FAIL " + ", ".join(failures) if failures else "every record as written")
sys.exit(1 if failures else 0)
