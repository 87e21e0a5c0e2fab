#!/usr/bin/python3
"""Known-count accuracy on a moving-speaker data set (`earshot sim` with [motion]), split by
what moves in each frame: nobody, the head (a still speaker while the head turns), or the
speaker (walking). One-speaker frames only; the method's best peak of each frame against
the truth, in the robot base's frame (predictions from `earshot localize --joints`) and, for
comparison, in the array's (predictions without it).

    /usr/bin/python3 scripts/motion_report.py --set DIR --base BASE.csv [--head HEAD.csv]

prints a Markdown table: frames, MAE and ACC (error <= --ea degrees) per case. A frame's
head turns when its yaw changes faster than 5 deg/s at the frame's middle; a speaker walks
while its clip time is below its walk_s (motion.csv).
"""

import argparse
import csv
import sys
from pathlib import Path

HOP, WINDOW, RATE = 4096, 8192, 48000.0


def fail(message):
    sys.exit(f"motion_report: {message}")


def read_csv(path):
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError as e:
        fail(f"{path}: {e.strerror}")


def one_speaker_truth(path):
    """{(clip, frame): (azimuth, speaker id)} of the frames with exactly one speaker."""
    truth = {}
    for row in read_csv(path):
        if row["n_sources"] == "1":
            truth[(row["clip"], int(row["frame"]))] = (float(row["azimuths_deg"]),
                                                       row["speaker_ids"])
    return truth


def best_peaks(path):
    """{(clip, frame): azimuth of the highest-scoring row}."""
    best = {}
    for row in read_csv(path):
        key = (row["clip"], int(row["frame"]))
        score = float(row["score"])
        if key not in best or score > best[key][1]:
            best[key] = (float(row["azimuth_deg"]), score)
    return {k: a for k, (a, _) in best.items()}


def yaw_rate_deg_s(samples, t):
    """|d yaw / dt| at t (deg/s) from 100 Hz joint samples [(t, yaw rad)], over +-50 ms."""
    def yaw_at(x):
        i = min(max(int(round(x * 100)), 0), len(samples) - 1)
        return samples[i][1]
    return abs(yaw_at(t + 0.05) - yaw_at(t - 0.05)) / 0.1 * 57.29577951308232


def distance(a, b):
    d = abs(a - b) % 360.0
    return 360.0 - d if d > 180.0 else d


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--set", required=True, type=Path, help="the data set's folder")
    parser.add_argument("--base", required=True, type=Path, help="predictions, base frame")
    parser.add_argument("--head", type=Path, help="predictions, the array's frame")
    parser.add_argument("--ea", type=float, default=5.0, help="admissible error (degrees)")
    args = parser.parse_args()
    for name in ("frames_base.csv", "frames.csv", "motion.csv", "joints"):
        if not (args.set / name).exists():
            fail(f"{args.set / name}: missing; is this a data set made with [motion]?")

    walks = {(r["clip"], r["source_id"]): float(r["walk_s"])
             for r in read_csv(args.set / "motion.csv")}
    joints = {}
    for path in sorted((args.set / "joints").glob("*.csv")):
        joints[path.stem] = [(float(r["time_s"]), float(r["HeadYaw"])) for r in read_csv(path)]

    runs = [("base", one_speaker_truth(args.set / "frames_base.csv"), best_peaks(args.base))]
    if args.head:
        runs.append(("array", one_speaker_truth(args.set / "frames.csv"), best_peaks(args.head)))
    cases = ["nothing moves", "the head turns (speaker still)", "the speaker walks"]
    print(f"| frame | case | frames | MAE (deg) | ACC (<= {args.ea:g} deg) | no peak |")
    print("| --- | --- | ---: | ---: | ---: | ---: |")
    for frame_name, truth, peaks in runs:
        errors = {c: [] for c in cases}
        missing = {c: 0 for c in cases}
        for (clip, frame), (azimuth, speaker) in sorted(truth.items()):
            if clip not in joints:
                fail(f"{args.set / 'joints' / (clip + '.csv')}: missing")
            middle = (frame * HOP + (WINDOW - 1) / 2) / RATE
            if middle < walks.get((clip, speaker), 0.0):
                case = cases[2]
            elif yaw_rate_deg_s(joints[clip], middle) > 5.0:
                case = cases[1]
            else:
                case = cases[0]
            if (clip, frame) in peaks:
                errors[case].append(distance(peaks[(clip, frame)], azimuth))
            else:
                missing[case] += 1
        for case in cases:
            e = errors[case]
            n = len(e) + missing[case]
            mae = sum(e) / len(e) if e else float("nan")
            acc = sum(1 for x in e if x <= args.ea) / n if n else float("nan")
            print(f"| {frame_name} | {case} | {n} | {mae:.2f} | {acc:.3f} | {missing[case]} |")


if __name__ == "__main__":
    main()
