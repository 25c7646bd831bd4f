#!/usr/bin/python3
"""Where the visual rotation goes wrong, per clip (docs/results-real.md, "HD-EPIC kitchens").

Usage: vision_report.py TRUTH.csv VISUAL.csv EVAL.json [EVAL.json ...] [--window W OTHER.csv]

TRUTH.csv  sequence CSV with world_R_cam (qw..qz) per labelled frame
VISUAL.csv the visual track (`visual`, `extract --visual-out`): prev_R_cam per frame
EVAL.json  `eval --json` of a rotation track against TRUTH.csv (vision alone, fused, ...);
           the first one is the track the per-clip and confidence figures are about

Prints, for each EVAL.json: the pooled median error beside constant-R, the ratio, the clips worse
than constant; then, for the first: the clips in thirds by the camera's speed (median degrees per
second between labelled frames), the frame-to-frame error of the visual rotation against the labels'
(the drift per frame) by speed, and how well the visual confidence ranks that frame error (the
Spearman correlation, and the error on the least and most confident fifths of the frames).
With --window W OTHER.csv (another visual track of the same clips, e.g. another --solver): the
rotation over every W-frame window of labelled frames, VISUAL's and OTHER's against the labels', by
the labels' turn in degrees per frame (docs/experiments.md, "The turn limit of --solver select").
"""
import csv
import json
import math
import sys

import numpy as np


def quat_to_mat(w, x, y, z):
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def angle_deg(r):
    return math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(r) - 1) / 2))))


def read_rotations(path):
    """video -> {frame: (3x3 rotation, row)} for rows with qw..qz."""
    out = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if row.get("qw", "") == "":
                continue
            q = [float(row[k]) for k in ("qw", "qx", "qy", "qz")]
            out.setdefault(row["video"], {})[int(row["frame"])] = (quat_to_mat(*q), row)
    return out


def chained(visual):
    """video -> {frame: world_R_cam}, the product of the track's prev_R_cam."""
    out = {}
    for video, frames in visual.items():
        r = np.eye(3)
        for frame in sorted(frames):
            r = r @ frames[frame][0]
            out.setdefault(video, {})[frame] = r
    return out


def windows_by_turn(truth, a, b, w, names):
    """Median window error of tracks a and b by the labels' turn per frame."""
    a, b = chained(a), chained(b)
    rows = []
    for video, frames in truth.items():
        ta, tb = a.get(video, {}), b.get(video, {})
        for f in frames:
            g = f - w
            if g not in frames or not all(k in t for t in (ta, tb) for k in (f, g)):
                continue
            turn = frames[g][0].T @ frames[f][0]
            rows.append((angle_deg(turn) / w, angle_deg((ta[g].T @ ta[f]).T @ turn),
                         angle_deg((tb[g].T @ tb[f]).T @ turn)))
    rows = np.array(rows)
    print(f"-- {w}-frame windows ({len(rows)}), error against the labels' turn: {names[0]} / "
          f"{names[1]}, by the turn in deg/frame")
    edges = [0, 0.25, 0.5, 1, 1.5, 2, 3, 5, math.inf]
    for lo, hi in zip(edges, edges[1:]):
        sel = (rows[:, 0] >= lo) & (rows[:, 0] < hi)
        if sel.any():
            print(f"    {lo:4.2f}-{hi:4.2f}: {sel.sum():6d} windows, median {median(rows[sel, 1]):.3f}"
                  f" / {median(rows[sel, 2]):.3f} deg, mean difference "
                  f"{np.mean(rows[sel, 2] - rows[sel, 1]):+.3f}")


def median(values):
    return float(np.median(values)) if len(values) else float("nan")


def ranks(values):
    order = np.argsort(values, kind="stable")
    r = np.empty(len(values))
    r[order] = np.arange(len(values))
    return r


def summary(name, ev):
    per_video = ev["per_video"]
    errors = [e for v in per_video for e in v.get("error_deg", [])]
    constant = [e for v in per_video for e in v.get("constant_error_deg", [])]
    worse = sorted((v["median_deg"] - v["constant_median_deg"], v["video"], v["median_deg"],
                    v["constant_median_deg"]) for v in per_video
                   if v["median_deg"] > v["constant_median_deg"])
    print(f"{name}: {median(errors):.2f} deg against constant-R {median(constant):.2f} "
          f"({median(errors) / median(constant):.2f}x), {len(per_video)} clips, "
          f"{len(worse)} worse than constant")
    for _, video, err, const in worse[::-1][:5]:
        print(f"    worse: {video} {err:.2f} against {const:.2f}")


def main(argv):
    window = None
    if "--window" in argv:
        at = argv.index("--window")
        if len(argv) < at + 3:
            sys.exit(__doc__)
        window = (int(argv[at + 1]), argv[at + 2])
        argv = argv[:at] + argv[at + 3:]
    if len(argv) < 4:
        sys.exit(__doc__)
    truth = read_rotations(argv[1])
    visual = read_rotations(argv[2])
    evals = []
    for path in argv[3:]:
        with open(path) as f:
            evals.append((path, json.load(f)))
    for path, ev in evals:
        summary(path, ev)
    per_video = {v["video"]: v for v in evals[0][1]["per_video"]}

    speed, frame_err, conf, frame_speed = {}, [], [], []
    for video, frames in truth.items():
        idx = sorted(frames)
        steps = [(a, b) for a, b in zip(idx, idx[1:]) if b == a + 1]
        if not steps:
            continue
        dt = [float(frames[b][1]["time"]) - float(frames[a][1]["time"]) for a, b in steps]
        rates = [angle_deg(frames[a][0].T @ frames[b][0]) / max(t, 1e-6) for (a, b), t in zip(steps, dt)]
        speed[video] = median(rates)
        for (a, b), rate in zip(steps, rates):
            v = visual.get(video, {}).get(b)
            if v is None or v[1].get("valid") != "1":
                continue
            truth_prev_R_cam = frames[a][0].T @ frames[b][0]
            frame_err.append(angle_deg(truth_prev_R_cam.T @ v[0]))
            conf.append(float(v[1]["confidence"]))
            frame_speed.append(rate)

    clips = sorted((s, v) for v, s in speed.items() if v in per_video)
    print(f"-- {evals[0][0]}, clips in thirds by the camera's speed (median deg/s):")
    for k in range(3):
        part = clips[k * len(clips) // 3:(k + 1) * len(clips) // 3]
        if not part:
            continue
        errs = [e for _, v in part for e in per_video[v].get("error_deg", [])]
        consts = [e for _, v in part for e in per_video[v].get("constant_error_deg", [])]
        print(f"    {part[0][0]:5.1f}-{part[-1][0]:5.1f} deg/s, {len(part)} clips: "
              f"{median(errs):.2f} against constant-R {median(consts):.2f}")

    frame_err, conf, frame_speed = map(np.array, (frame_err, conf, frame_speed))
    print(f"-- the visual rotation frame to frame against the labels' ({len(frame_err)} frames): "
          f"median {median(frame_err):.3f} deg, 90th percentile {np.percentile(frame_err, 90):.3f}")
    edges = np.percentile(frame_speed, [0, 33.3, 66.7, 100])
    for lo, hi in zip(edges, edges[1:]):
        sel = (frame_speed >= lo) & (frame_speed <= hi)
        print(f"    turning {lo:5.1f}-{hi:5.1f} deg/s: median {median(frame_err[sel]):.3f} deg")
    rho = np.corrcoef(ranks(conf), ranks(frame_err))[0, 1]
    low, high = conf <= np.percentile(conf, 20), conf >= np.percentile(conf, 80)
    print(f"    confidence against frame error: Spearman {rho:+.3f}; least confident fifth "
          f"{median(frame_err[low]):.3f} deg, most confident fifth {median(frame_err[high]):.3f}")
    if window:
        windows_by_turn(truth, visual, read_rotations(window[1]), window[0], (argv[2], window[1]))


if __name__ == "__main__":
    main(sys.argv)
