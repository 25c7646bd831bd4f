#!/usr/bin/python3
"""A pooled median error against a baseline, with a bootstrap over clips.

Usage: bootstrap_ratio.py EVAL.json [BASELINE_EVAL.json] [--rich DEG] [--frames N]

EVAL.json           `eval --json` of a rotation track
BASELINE_EVAL.json  `eval --json` of another track on the same truth (e.g. vision holding still
                    through a gap); without it the baseline is constant-R on EVAL's own frames
--rich DEG          also the clips whose constant-R median is above DEG degrees, alone
--frames N          the number of labelled frames, for the coverage (frames evaluated / N)

Prints one line per clip set: the pooled median, the baseline's on the same frames, their ratio
and its 95% interval over 2,000 resamples of the clips (seed 1), and the clips better than the
baseline. With a baseline file both are taken on the frames both evaluate.
"""
import json
import random
import sys

import numpy as np


def per_video(path):
    with open(path) as f:
        return {v["video"]: v for v in json.load(f)["per_video"]}


def paired(a, b):
    """video -> (errors of a, errors of b) on the frames both evaluate."""
    out = {}
    for video, va in a.items():
        if not va.get("error_deg"):  # a clip without predictions: only in the coverage
            continue
        if b is None:
            out[video] = (np.array(va["error_deg"]), np.array(va["constant_error_deg"]))
            continue
        vb = b.get(video)
        if vb is None:
            continue
        eb = dict(zip(vb["frame"], vb["error_deg"]))
        frames = [i for i, f in enumerate(va["frame"]) if f in eb]
        if frames:
            out[video] = (np.array([va["error_deg"][i] for i in frames]),
                          np.array([eb[va["frame"][i]] for i in frames]))
    return out


def line(name, clips):
    videos = sorted(clips)
    if not videos:
        return f"{name}: no clips"
    def pooled(sample):
        a = np.concatenate([clips[v][0] for v in sample])
        b = np.concatenate([clips[v][1] for v in sample])
        return np.median(a), np.median(b)
    ma, mb = pooled(videos)
    rng = random.Random(1)
    ratios = []
    for _ in range(2000):
        sa, sb = pooled([rng.choice(videos) for _ in videos])
        ratios.append(sa / sb if sb > 0 else float("inf"))
    lo, hi = np.percentile(ratios, [2.5, 97.5])
    better = sum(np.median(clips[v][0]) < np.median(clips[v][1]) for v in videos)
    frames = sum(len(clips[v][0]) for v in videos)
    return (f"{name}: {ma:.2f} against {mb:.2f}, {ma / mb:.2f}x [95%: {lo:.2f}, {hi:.2f}], "
            f"better on {better} of {len(videos)} clips, {frames} frames")


def main(argv):
    args, rich, total = [], None, None
    i = 1
    while i < len(argv):
        if argv[i] in ("--rich", "--frames") and i + 1 < len(argv):
            if argv[i] == "--rich":
                rich = float(argv[i + 1])
            else:
                total = int(argv[i + 1])
            i += 2
            continue
        args.append(argv[i])
        i += 1
    if not 1 <= len(args) <= 2:
        sys.exit(__doc__)
    a = per_video(args[0])
    b = per_video(args[1]) if len(args) == 2 else None
    clips = paired(a, b)
    coverage = ""
    if total:
        coverage = f", coverage {sum(len(c[0]) for c in clips.values()) / total:.0%}"
    print(line("all clips", clips) + coverage)
    if rich is not None:
        rich_clips = {v: c for v, c in clips.items() if a[v]["constant_median_deg"] > rich}
        print(line(f"clips with constant-R above {rich:g} deg", rich_clips))


if __name__ == "__main__":
    main(sys.argv)
