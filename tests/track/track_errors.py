"""track_errors.py TRUTH.pseq ESTIMATE.pseq — how far `pseq track`'s poses lie
from the simulator's true ones: the tracking records of TRUTH (the
simulator's, sampled at each frame's mid time, spec/simulator.md §3) against
those of ESTIMATE, frame by frame. Prints one line of key=value figures:
position error (mm) RMS and max, orientation error (degrees) RMS and max, and
the reported uncertainty on the same scale (the RMS over frames of
sqrt(trace Σ), from ESTIMATE's tracking-uncertainty record) for comparison. The truth comes from the
simulator's motion model, not from anything `pseq track` computes."""
import sys

import numpy as np

import probeseq


def by_frame(samples):
    return {int(s["frame"]): s for s in samples}


def main(truth_path, est_path):
    with probeseq.open(truth_path) as t, probeseq.open(est_path) as e:
        truth, est = by_frame(t.tracking), by_frame(e.tracking)
        unc = by_frame(e.tracking_uncertainty)
    frames = sorted(set(truth) & set(est))
    if len(frames) < 2:
        sys.exit("track_errors: fewer than two frames in common")
    dp, da = [], []
    for f in frames:
        a, b = truth[f], est[f]
        dp.append(1e3 * np.linalg.norm(np.asarray(a["position"]) - np.asarray(b["position"])))
        d = abs(float(np.dot(a["orientation"], b["orientation"])))
        da.append(np.degrees(2 * np.arccos(min(1.0, d))))
    dp, da = np.array(dp), np.array(da)
    # The reported uncertainty on the same scale as the errors: the RMS over
    # frames of the 3-D standard deviation sqrt(trace Σ) (what an RMS error
    # of unbiased estimates tends to), position and orientation.
    sp = [unc[f]["position_cov"][[0, 3, 5]].sum() for f in frames if f in unc]
    sa = [unc[f]["rotation_cov"][[0, 3, 5]].sum() for f in frames if f in unc]
    rep_p = 1e3 * np.sqrt(np.mean(sp)) if sp else float("nan")
    rep_a = np.degrees(np.sqrt(np.mean(sa))) if sa else float("nan")
    # What knowing only the two end points gives: constant speed from the
    # first position to the last, in time, and no turn — the figure an
    # estimate has to beat for its images to have told it anything.
    t0, t1 = truth[frames[0]], truth[frames[-1]]
    span = float(t1["time_us"] - t0["time_us"])
    naive = []
    for f in frames:
        a = truth[f]
        s = float(a["time_us"] - t0["time_us"]) / span
        guess = (1 - s) * np.asarray(t0["position"]) + s * np.asarray(t1["position"])
        naive.append(1e3 * np.linalg.norm(np.asarray(a["position"]) - guess))
    naive = np.array(naive)
    rot0 = [np.degrees(2 * np.arccos(min(1.0, abs(float(truth[f]["orientation"][0]))))) for f in frames]
    print("frames=%d pos_rms_mm=%.3f pos_max_mm=%.3f rot_rms_deg=%.4f rot_max_deg=%.4f "
          "naive_pos_rms_mm=%.3f naive_rot_rms_deg=%.4f reported_pos_mm=%.3f reported_rot_deg=%.4f" %
          (len(frames), np.sqrt(np.mean(dp ** 2)), dp.max(), np.sqrt(np.mean(da ** 2)), da.max(),
           np.sqrt(np.mean(naive ** 2)), np.sqrt(np.mean(np.square(rot0))), rep_p, rep_a))


if __name__ == "__main__":
    main(*sys.argv[1:3])
