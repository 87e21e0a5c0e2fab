#!/usr/bin/python3
"""What a gate on the level above the noise floor would cost: each frame of a simulated set
is closed (no prediction) unless its level is at least MARGIN dB above the lowest level of
the last WINDOW frames (itself included: a causal floor, as earshotd could track it). For
each (window, margin), `earshot eval`'s known-number MAE and ACC, its AP and best F1, and
the frames of noise-only clips with a detection at --threshold (default 0.5, earshotd's for
a model without its own; give a shipped model's `[detection] threshold` to count what
earshotd would publish with it). A markdown table on stdout.

    /usr/bin/python3 scripts/noise_floor_gate.py --set out/sim/test out/tsnn.csv out/mlp.csv

Prediction files are `earshot localize` CSVs of the set's clips, named by their file stem.
The set's audio must be 16-bit PCM WAV (`earshot sim` writes it). The first row of each
method is the set as localized, with no gate.
"""

import argparse
import collections
import csv
import math
import pathlib
import subprocess
import sys
import tempfile
import wave

import numpy as np

import eval_output  # scripts/eval_output.py
import report_cache  # scripts/report_cache.py

ROOT = pathlib.Path(__file__).resolve().parent.parent
WINDOW_SAMPLES, HOP_SAMPLES = 8192, 4096  # docs/DESIGN.md, "Frames and timing"
WINDOWS = [12, 24, 47]  # frames: 1, 2 and 4 s
MARGINS_DB = [0.5, 1.0, 2.0, 3.0]


def fail(message):
    sys.exit(f"noise_floor_gate: {message}")


def number_list(kind):
    """An argparse type: a comma-separated list of `kind`."""
    def parse(text):
        try:
            return [kind(v) for v in text.split(",")]
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got '{text}'")
    return parse


def frame_levels_db(path):
    """Each frame's level, 10 log10 of the mean square over every channel and sample (full
    scale 1), as the signal gate measures it; -inf for digital silence."""
    try:
        with wave.open(str(path), "rb") as w:
            if w.getsampwidth() != 2 or w.getcomptype() != "NONE":
                fail(f"{path}: expected 16-bit PCM WAV, got {8 * w.getsampwidth()}-bit "
                     f"{w.getcomptype()}")
            if w.getframerate() != 48000:
                fail(f"{path}: expected 48 kHz, got {w.getframerate()} Hz")
            channels = w.getnchannels()
            data = w.readframes(w.getnframes())
    except (wave.Error, EOFError) as error:
        fail(f"{path}: not a WAV file this script reads (16-bit PCM, 48 kHz): {error}")
    if len(data) != 2 * channels * (len(data) // (2 * channels)):
        fail(f"{path}: truncated: {len(data)} bytes of audio is not whole samples")
    x = np.frombuffer(data, dtype="<i2")
    x = x.reshape(-1, channels).astype(np.float64) / 32768.0
    frames = 0 if len(x) < WINDOW_SAMPLES else (len(x) - WINDOW_SAMPLES) // HOP_SAMPLES + 1
    power = np.array([np.mean(x[k * HOP_SAMPLES:k * HOP_SAMPLES + WINDOW_SAMPLES] ** 2)
                      for k in range(frames)])
    with np.errstate(divide="ignore"):
        return 10.0 * np.log10(power)


def open_frames(levels_db, window, margin_db):
    """Whether each frame passes: its level at least margin_db above the lowest of the last
    `window` frames, itself included. Digital silence (-inf) never passes (the signal gate
    closes it anyway); sound within `window` frames after it always does (its floor is -inf).
    margin_db 0 passes every other frame."""
    out = []
    for k, level in enumerate(levels_db):
        floor = min(levels_db[max(0, k - window + 1):k + 1])
        out.append(bool(math.isfinite(level) and level >= floor + margin_db))
    return out


def read_predictions(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader, None)
        if header != ["clip", "frame", "azimuth_deg", "score"]:
            fail(f"{path}: expected an `earshot localize` CSV (clip,frame,azimuth_deg,score), "
                 f"got header {header}")
        return [row for row in reader if row]


def noise_only_detections(rows, noise_clips, threshold):
    """Frames of noise-only clips with a prediction scoring >= threshold."""
    return len({(r[0], r[1]) for r in rows
                if r[0] in noise_clips and r[3] and float(r[3]) >= threshold})


def eval_numbers(earshot, truth, path, method):
    """(MAE, ACC, AP, best F1) of one method from `earshot eval`'s output."""
    result = subprocess.run([earshot, "eval", "--gt", str(truth), str(path)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if result.returncode != 0:
        fail(f"earshot eval failed on {path}:\n{result.stderr}")
    known, unknown, _ = eval_output.parse(result.stdout, {method})
    if method not in known or method not in unknown:
        fail(f"no row for {method} in earshot eval's output:\n{result.stdout}")
    return tuple(known[method][:2] + unknown[method][:2])


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--set", required=True, help="simulated set (audio/, clips.csv, "
                                                      "frames.csv)")
    parser.add_argument("--earshot", default=str(ROOT / "build/host/tools/earshot"))
    parser.add_argument("--windows", type=number_list(int), default=WINDOWS,
                        help="floor windows in frames, comma-separated (default: 12,24,47)")
    parser.add_argument("--margins", type=number_list(float), default=MARGINS_DB,
                        help="margins above the floor in dB, comma-separated "
                             "(default: 0.5,1,2,3)")
    parser.add_argument("--threshold", type=float,
                        default=report_cache.DEFAULT_DETECTION_THRESHOLD,
                        help="detection threshold for the noise-only count (default: "
                             "%(default)s, earshotd's for a model without its own)")
    parser.add_argument("predictions", nargs="+", help="earshot localize CSVs")
    args = parser.parse_args()
    set_dir = pathlib.Path(args.set)
    for name in ("clips.csv", "frames.csv", "audio"):
        if not (set_dir / name).exists():
            fail(f"{set_dir / name}: no such file (a set made by `earshot sim`)")
    if any(w < 1 for w in args.windows) or any(m < 0 for m in args.margins):
        fail("--windows must be 1 or more frames and --margins 0 dB or more")
    if not 0.0 < args.threshold < 1.0:
        fail(f"--threshold {args.threshold}: expected a likelihood between 0 and 1")
    with open(set_dir / "clips.csv", newline="") as f:
        clips = list(csv.DictReader(f))
    # Clips without a speaker: the noise, and the silence and near-silence that the signal
    # gate closes already.
    noise_clips = {c["clip"] for c in clips if int(c["n_sources"]) == 0}
    levels = {}
    for c in clips:
        audio = set_dir / "audio" / f"{c['clip']}.wav"
        if not audio.exists():
            fail(f"{audio}: no such file (clips.csv lists {c['clip']})")
        levels[c["clip"]] = frame_levels_db(audio)
    with open(set_dir / "frames.csv", newline="") as f:
        truth = list(csv.DictReader(f))
    with_source = {(r["clip"], r["frame"]) for r in truth if int(r["n_sources"]) > 0}
    listed_frames = collections.Counter(r["clip"] for r in truth)
    for clip, lv in levels.items():
        listed = listed_frames[clip]
        if listed != len(lv):
            fail(f"{set_dir / 'frames.csv'}: {listed} frames of {clip}, its audio has {len(lv)}")
    noise_frames = sum(len(levels[c]) for c in noise_clips)
    print("| method | floor window | margin | frames closed | with a source | MAE | ACC | AP "
          f"| best F1 | noise-only frames with a detection at {args.threshold:g} "
          f"(of {noise_frames}) |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    # The frames each setting closes: the same for every method.
    settings = [(None, None)] + [(w, m) for w in args.windows for m in args.margins]
    closed_by_setting = {(None, None): set()}
    for window, margin in settings[1:]:
        closed_by_setting[(window, margin)] = {
            (clip, str(k)) for clip, lv in levels.items()
            for k, ok in enumerate(open_frames(lv, window, margin)) if not ok}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        for path in args.predictions:
            method = pathlib.Path(path).stem
            rows = read_predictions(path)
            for window, margin in settings:
                closed = closed_by_setting[(window, margin)]
                kept = [r for r in rows if (r[0], r[1]) not in closed]
                gated = tmp / f"{method}.csv"
                with open(gated, "w", newline="") as f:
                    writer = csv.writer(f)
                    writer.writerow(["clip", "frame", "azimuth_deg", "score"])
                    writer.writerows(kept)
                mae, acc, ap, f1 = eval_numbers(args.earshot, set_dir / "frames.csv", gated,
                                                method)
                label = (", no gate", "", "") if window is None else \
                    ("", f"{window} ({window * HOP_SAMPLES / 48000:.1f} s)", f"{margin:g} dB")
                print(f"| {method}{label[0]} | {label[1]} | {label[2]} | {len(closed)} | "
                      f"{len(closed & with_source)} | {mae:.2f}° | {acc:.3f} | {ap:.3f} | "
                      f"{f1:.3f} | {noise_only_detections(kept, noise_clips, args.threshold)} |")


if __name__ == "__main__":
    main()
