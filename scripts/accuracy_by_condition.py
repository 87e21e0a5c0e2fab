#!/usr/bin/python3
"""Where localization fails: `earshot eval`'s known-number MAE and ACC on the clips of a
simulated set split by condition (SNR, RT60, the farthest speaker's distance, speakers
behind the robot, speakers per clip), one column per method. A markdown table on stdout.

    /usr/bin/python3 scripts/accuracy_by_condition.py --set out/sim/test \\
        out/tsnn.csv out/srp-phat.csv

Prediction files are `earshot localize` CSVs of the set's clips, named by their file stem.
Every number of the first table is `earshot eval`'s own (on the subset's frames), not
recomputed here. A second table says where the misses land: how far the best-scoring peak
of each one-speaker frame is from the speaker (computed here, from the CSVs).
"""

import argparse
import collections
import csv
import math
import pathlib
import subprocess
import sys
import tempfile

import eval_output  # scripts/eval_output.py

ROOT = pathlib.Path(__file__).resolve().parent.parent


def clip_conditions(set_dir):
    """{clip: {condition: value}} from clips.csv and sources.csv."""
    sources = collections.defaultdict(list)
    with open(set_dir / "sources.csv", newline="") as f:
        for row in csv.DictReader(f):
            sources[row["clip"]].append(row)
    out = {}
    with open(set_dir / "clips.csv", newline="") as f:
        for row in csv.DictReader(f):
            speakers = sources.get(row["clip"], [])
            if not speakers:
                continue  # no source: no known-number frame to score
            out[row["clip"]] = {
                "snr_db": float(row["snr_db"]),
                "rt60_s": float(row["rt60_s"]),
                "farthest_m": max(float(s["distance_m"]) for s in speakers),
                "behind": any(abs(float(s["azimuth_deg"])) > 90.0 for s in speakers),
                "speakers": len(speakers),
            }
    return out


def bins():
    """(group, label, predicate on a clip's conditions). Within a group the bins cover every
    value (the first and last are open), so every clip is in exactly one."""
    ranges = [("SNR", "snr_db", [10, 15, 20], "dB"),
              ("RT60", "rt60_s", [0.3, 0.4, 0.5], "s"),
              ("farthest speaker", "farthest_m", [1.0, 1.5], "m")]
    out = []
    for group, key, edges, unit in ranges:
        bounds = [-math.inf] + edges + [math.inf]
        for lo, hi in zip(bounds[:-1], bounds[1:]):
            if lo == -math.inf:
                label = f"below {hi:g} {unit}"
            elif hi == math.inf:
                label = f"{lo:g} {unit} and above"
            else:
                label = f"{lo:g}–{hi:g} {unit}"
            out.append((group, label, lambda c, k=key, a=lo, b=hi: a <= c[k] < b))
    out.append(("speakers", "all in front (azimuth within ±90°)", lambda c: not c["behind"]))
    out.append(("speakers", "one or more behind", lambda c: c["behind"]))
    out.append(("speakers", "one in the clip", lambda c: c["speakers"] == 1))
    out.append(("speakers", "two or more in the clip", lambda c: c["speakers"] >= 2))
    return out


def known_numbers(text, methods):
    """{method: (MAE, ACC)} from `earshot eval`'s known-number table."""
    known, _, _ = eval_output.parse(text, methods)
    return {m: tuple(v[:2]) for m, v in known.items()}


def subset(path, clips, out_path):
    with open(path, newline="") as src, open(out_path, "w", newline="") as dst:
        reader = csv.reader(src)
        writer = csv.writer(dst)
        writer.writerow(next(reader))
        for row in reader:
            if row and row[0] in clips:
                writer.writerow(row)


ERROR_BINS = [(0, 5), (5, 10), (10, 20), (20, 45), (45, 135), (135, 180.001)]


def angular_distance(a, b):
    d = abs(a - b) % 360.0
    return min(d, 360.0 - d)


def best_peak_errors(frames_csv, predictions_csv):
    """Shares of the one-speaker frames whose best-scoring peak is off by each ERROR_BINS
    range, and the share with no peak at all (the signal gate closed the frame)."""
    truth = {}
    with open(frames_csv, newline="") as f:
        for row in csv.DictReader(f):
            if int(row["n_sources"]) == 1:
                truth[(row["clip"], int(row["frame"]))] = float(row["azimuths_deg"])
    best = {}
    with open(predictions_csv, newline="") as f:
        for row in csv.DictReader(f):
            key = (row["clip"], int(row["frame"]))
            if key in truth and (key not in best or float(row["score"]) > best[key][0]):
                best[key] = (float(row["score"]), float(row["azimuth_deg"]))
    counts = [0] * (len(ERROR_BINS) + 1)
    for key, azimuth in truth.items():
        if key not in best:
            counts[-1] += 1
            continue
        error = angular_distance(azimuth, best[key][1])
        counts[next(i for i, (lo, hi) in enumerate(ERROR_BINS) if lo <= error < hi)] += 1
    return [c / len(truth) for c in counts], len(truth)


def print_error_table(set_dir, predictions, methods):
    labels = [f"{lo:g}–{hi:g}°" if hi <= 180 else f"{lo:g}° and beyond" for lo, hi in ERROR_BINS]
    labels[0] = "within 5°"
    print()
    print("| method (one-speaker frames) | " + " | ".join(labels) + " | no peak |")
    print("| --- | " + " | ".join("---:" for _ in range(len(labels) + 1)) + " |")
    for path, method in zip(predictions, methods):
        shares, frames = best_peak_errors(set_dir / "frames.csv", path)
        print(f"| {method} ({frames} frames) | " + " | ".join(f"{v:.3f}" for v in shares) + " |")


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--set", required=True, help="simulated set (clips.csv, sources.csv, "
                                                      "frames.csv)")
    parser.add_argument("--earshot", default=str(ROOT / "build/host/tools/earshot"))
    parser.add_argument("predictions", nargs="+", help="earshot localize CSVs")
    args = parser.parse_args()
    set_dir = pathlib.Path(args.set)
    for name in ("clips.csv", "sources.csv", "frames.csv"):
        if not (set_dir / name).exists():
            sys.exit(f"accuracy_by_condition: {set_dir / name}: no such file (a set made by "
                     f"`earshot sim`)")
    methods = [pathlib.Path(p).stem for p in args.predictions]
    conditions = clip_conditions(set_dir)
    print("| condition | clips | " + " | ".join(f"{m} MAE | {m} ACC" for m in methods) + " |")
    print("| --- | ---: | " + " | ".join("---: | ---:" for _ in methods) + " |")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        for group, label, keep in bins():
            clips = {c for c, values in conditions.items() if keep(values)}
            if not clips:
                continue
            subset(set_dir / "frames.csv", clips, tmp / "truth.csv")
            files = []
            for path, method in zip(args.predictions, methods):
                files.append(tmp / f"{method}.csv")
                subset(path, clips, files[-1])
            result = subprocess.run([args.earshot, "eval", "--gt", str(tmp / "truth.csv")] +
                                    [str(f) for f in files], stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True)
            if result.returncode != 0:
                sys.exit(f"accuracy_by_condition: earshot eval failed on {group} {label}:\n"
                         f"{result.stderr}")
            numbers = known_numbers(result.stdout, methods)
            missing = [m for m in methods if m not in numbers]
            if missing:
                sys.exit(f"accuracy_by_condition: no known-number row for {missing} in "
                         f"earshot eval's output:\n{result.stdout}")
            cells = " | ".join(f"{numbers[m][0]:.1f}° | {numbers[m][1]:.3f}" for m in methods)
            print(f"| {group}: {label} | {len(clips)} | {cells} |")
    print_error_table(set_dir, args.predictions, methods)


if __name__ == "__main__":
    main()
