#!/usr/bin/python3
"""The hands as a gyro: the camera's turn between two frames read from the hands alone.

Usage: hand_gyro.py TRUTH.csv DATA.csv

TRUTH.csv  sequence CSV with world_R_cam (qw..qz) per labelled frame
DATA.csv   the tracks joined with the labels (`join`): the 21 landmarks of each hand in metres

Were the hands still in the world, the rotation that carries the landmarks' bearings in one frame
onto those in the next (Kabsch over the landmarks both frames have, at least 21) would be the camera's
turn cam_t_R_cam_t+1. Prints its error against the labels' turn beside the error of no turn at all
(the labels' turn itself), by the labels' turn per frame (docs/experiments.md, "The hand model").
"""
import csv
import os
import sys
from collections import defaultdict

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from vision_report import angle_deg, read_rotations  # noqa: E402


def labels(path):
    """video -> {frame: world_R_cam}."""
    return {v: {f: r for f, (r, _) in frames.items()} for v, frames in read_rotations(path).items()}


def landmarks(path):
    """video -> frame -> 42 unit bearings (None where a landmark is missing)."""
    out = defaultdict(dict)
    names = [f"{side}{j}_{a}" for side in "rl" for j in range(21) for a in "xyz"]
    with open(path) as f:
        for row in csv.DictReader(f):
            points = []
            for i in range(0, len(names), 3):
                v = [row.get(n, "") for n in names[i:i + 3]]
                p = None if "" in v or "nan" in v else np.array([float(x) for x in v])
                points.append(None if p is None else p / np.linalg.norm(p))
            out[row["video"]][int(row["frame"])] = points
    return out


def kabsch(A, B):
    """R minimising |A - R B| over rows of unit vectors."""
    U, _, Vt = np.linalg.svd(B.T @ A)
    d = np.sign(np.linalg.det(Vt.T @ U.T))
    return Vt.T @ np.diag([1, 1, d]) @ U.T


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    truth, hands = labels(sys.argv[1]), landmarks(sys.argv[2])
    err, turn = [], []
    for video, frames in hands.items():
        L = truth.get(video, {})
        for f, a in frames.items():
            b = frames.get(f + 1)
            if b is None or f not in L or f + 1 not in L:
                continue
            both = [i for i in range(42) if a[i] is not None and b[i] is not None]
            if len(both) < 21:
                continue
            R = kabsch(np.array([a[i] for i in both]), np.array([b[i] for i in both]))
            label_turn = L[f].T @ L[f + 1]
            err.append(angle_deg(label_turn.T @ R))
            turn.append(angle_deg(label_turn))
    err, turn = np.array(err), np.array(turn)
    print(f"{len(err)} frame pairs: the hands' turn off the labels' by {np.median(err):.2f} deg "
          f"(median); no turn at all {np.median(turn):.2f}")
    for lo, hi in [(0, 0.5), (0.5, 1), (1, 2), (2, 4), (4, 180)]:
        m = (turn >= lo) & (turn < hi)
        if m.any():
            print(f"  labels' turn {lo}-{hi} deg/frame: {m.sum():6d} pairs, hands {np.median(err[m]):.2f}, "
                  f"no turn {np.median(turn[m]):.2f}")


if __name__ == "__main__":
    main()
