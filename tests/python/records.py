"""tests/python/records.sh: the package's reading of each FILE compared
with `pseq info --json FILE` (JSON), field by field; --coded CODED DECODED:
the package's decoding of a wavelet-coded volume against pseq convert's."""
import collections
import json
import sys

import numpy as np

import probeseq

failures = 0


def same(what, got, want):
    global failures
    if got != want:
        print(f"FAIL {what}: python {got!r}, pseq info {want!r}")
        failures += 1


def close(what, got, want):
    same(what, [float(x) for x in np.atleast_1d(got)], [float(x) for x in np.atleast_1d(want)])


def check_file(path, info):
    f = probeseq.open(path)
    same("records", len(f.records), info["records"])
    same("format", "%d.%d" % f.version, info["format"])
    same("bytes", f.size, info["bytes"])
    kinds = {}
    for r in f.records:
        # pseq info counts kinds of 256 and above together, as "unknown-0"
        name = "unknown-0" if r.kind_code >= 256 else r.kind
        k = kinds.setdefault(name, {"count": 0, "stored_bytes": 0, "raw_bytes": 0})
        k["count"] += 1
        k["stored_bytes"] += r.stored_size
        k["raw_bytes"] += r.raw_size
    same("kinds", kinds, info["kinds"])
    same("cameras", [{"id": c.id, "name": c.name, "band": c.band, "width": c.width, "height": c.height,
                      "bit_depth": c.bit_depth, "exposures": c.exposure_count} for c in f.cameras],
         info.get("cameras", []))
    # raw frames: per camera, count and frame range; each plane the camera's size,
    # exponents within the exposure table of the calibration in force
    frames = collections.OrderedDict()
    cams = {c.id: c for c in f.cameras}
    for fr in f.raw_frames:
        s = frames.setdefault(fr.camera, {"camera": fr.camera, "frames": 0, "first": fr.frame, "last": fr.frame,
                                          "t": [fr.time_us, fr.time_us]})
        s["frames"] += 1
        s["first"], s["last"] = min(s["first"], fr.frame), max(s["last"], fr.frame)
        s["t"] = [min(s["t"][0], fr.time_us), max(s["t"][1], fr.time_us)]
        same("raw frame plane", fr.mantissa.shape, (cams[fr.camera].height, cams[fr.camera].width))
        same("raw frame exponent plane", fr.exponent.shape, fr.mantissa.shape)
        same("exponents < N", bool(fr.exponent.max() < fr.exposure_count), True)
        if fr.exposures is not None:
            same("exposure table", len(fr.exposures), fr.exposure_count)
    for s in frames.values():
        s["seconds"] = (s["t"][1] - s["t"][0]) / 1e6
        del s["t"]
    want = sorted(info.get("raw_frames", []), key=lambda s: s["camera"])
    same("raw frames", sorted(frames.values(), key=lambda s: s["camera"]), want)
    for st in f.exposure_stacks:
        c = cams[st.camera]
        same("exposure stack shape", st.samples.shape, (c.exposure_count, c.height, c.width))
    cal = [{"camera": c.camera, "valid_from_frame": c.valid_from_frame, "exposures": len(c.exposures),
            "shortest_s": float(c.exposures["time_s"].min()), "longest_s": float(c.exposures["time_s"].max()),
            "black_level": c.black_level, "saturation_level": c.saturation_level,
            "sphere_center_px": list(c.sphere.center_px), "sphere_radius_px": c.sphere.radius_px,
            "sphere_radius_m": c.sphere.radius_m, "viewing": c.sphere.viewing, "dark": c.dark is not None,
            "flat": c.flat is not None} for c in f.calibrations]
    same("calibration", cal, info.get("calibration", []))
    for c in f.calibrations:
        if c.dark is not None:
            same("dark shape", c.dark.shape, (len(c.exposures), c.height, c.width))
    same("tracking samples", len(f.tracking), info.get("tracking_samples", 0))
    same("tracking dtype", f.tracking.dtype.names, ("frame", "time_us", "position", "orientation", "quality"))
    probes = collections.Counter()
    for p in f.probes:
        h, w, _ = p.pixels.shape
        probes[f"{p.mapping} {w}x{h} {p.pixel_type}{' ground-truth' if p.ground_truth else ''}"] += 1
    same("probes", dict(probes), info.get("probes", {}))
    for p in f.probes:
        if p.mapping == "sphere-view":  # its view: the calibration in force (one camera here)
            c = [c for c in cal if c["camera"] == p.camera][0]
            same("sphere-view probe's view", (list(p.sphere.center_px), p.sphere.radius_px, p.sphere.radius_m,
                                              p.sphere.viewing),
                 (c["sphere_center_px"], c["sphere_radius_px"], c["sphere_radius_m"], c["viewing"]))
    volumes = []
    for v in f.volumes:
        if v.coded:
            continue  # pseq info lists plain volumes; coded ones: --coded below
        volumes.append({"mapping": v.mapping, "width": v.width, "height": v.height, "pixel_type": v.pixel_type,
                        "probes": v.count, "z_first_m": float(v.z[0]), "z_last_m": float(v.z[-1]),
                        "axis_origin": list(v.axis_origin), "axis_direction": list(v.axis_direction),
                        "mapped": v.mapped})
        same("volume shape", v.pixels.shape, (v.count, v.height, v.width, v.channels))
    same("volumes", volumes, info.get("volumes", []))
    same("gaps", [{"camera": g.camera, "reason": g.reason, "first_frame": g.first_frame, "count": g.count}
                  for g in f.gaps], info.get("gaps", []))
    same("session", f.sessions, info.get("session", []))
    same("provenance", f.provenance, info.get("provenance", []))
    same("ground truth records", sum(1 for r in f.records if r.flags & 1), info.get("ground_truth_records", 0))
    same("verify", f.verify().ok, True)
    f.close()


def check_coded(coded, decoded):
    with probeseq.open(coded) as fc, probeseq.open(decoded) as fd:
        vc, vd = fc.volume(), fd.volume()
        same("coded", (vc.coded, vd.coded, vd.mapped), (True, False, True))
        same("coded shape", vc.pixels.shape, vd.pixels.shape)
        close("coded z", vc.z, vd.z)
        close("coded axis", np.r_[vc.axis_origin, vc.axis_direction], np.r_[vd.axis_origin, vd.axis_direction])
        same("coded pixels", bool(np.array_equal(vc.pixels.astype(vd.pixels.dtype), vd.pixels)), True)
        same("coded error recorded", bool(0 < vc.error < 0.05), True)


if sys.argv[1] == "--coded":
    check_coded(sys.argv[2], sys.argv[3])
else:
    for path, info_path in zip(sys.argv[1::2], sys.argv[2::2]):
        with open(info_path) as j:
            check_file(path, json.load(j))
        print(f"{path}: every kind agrees with pseq info")
sys.exit(1 if failures else 0)
