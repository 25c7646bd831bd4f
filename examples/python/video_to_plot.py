"""A video to a plot of the camera's rotation, in a few lines of the Python API.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/video_to_plot.py VIDEO OUT.png [--fov 100]

The hand front end (`extract`), the shipped model (`Model().predict`), the rotation
seen in the background (`visual`) and the fusion of both (`fuse`) -- what
`wristcompass run` does -- then yaw, pitch and roll against time with matplotlib.
Angles are of each frame's camera relative to the first frame's camera, in that
camera's axes (OpenCV: x right, y down, z forward): yaw about y (positive turns
right), pitch about x (positive looks down), roll about z.
"""
import argparse

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt
import numpy as np

import wristcompass as wc


def yaw_pitch_roll(R0, R):
    """Degrees of the camera R relative to R0 (both world_R_cam), Y-X-Z order."""
    rel = R0.T @ R  # first-camera_R_cam
    yaw = np.degrees(np.arctan2(rel[0, 2], rel[2, 2]))
    pitch = np.degrees(np.arcsin(np.clip(-rel[1, 2], -1, 1)))
    roll = np.degrees(np.arctan2(rel[1, 0], rel[1, 1]))
    return yaw, pitch, roll


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("video")
    ap.add_argument("out", help="the figure (.png, .svg, .pdf)")
    ap.add_argument("--fov", type=float, default=90.0, help="horizontal field of view, degrees")
    args = ap.parse_args()

    hands, stats = wc.extract(args.video, fov=args.fov)
    rotations, _ = wc.Model().predict(hands)
    hands["world_R_cam"] = rotations
    track = wc.visual(args.video, fov=args.fov)
    fused = wc.fuse(track, hands)  # every frame of the track gets a rotation

    angles = np.array([yaw_pitch_roll(fused[0], R) for R in fused])
    angles = np.degrees(np.unwrap(np.radians(angles), axis=0))  # a turn past 180 stays one curve
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for k, name in enumerate(("yaw", "pitch", "roll")):
        ax.plot(track["time"], angles[:, k], label=name)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("degrees from the first frame")
    ax.set_title("%s: %d frames, both hands in %d" % (args.video.split("/")[-1], stats["frames"],
                                                      stats["with_both"]))
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out)
    span = angles.max(axis=0) - angles.min(axis=0)
    print("%s: %d frames; yaw, pitch, roll span %.1f, %.1f, %.1f deg -> %s"
          % (args.video, len(fused), span[0], span[1], span[2], args.out))


if __name__ == "__main__":
    main()
