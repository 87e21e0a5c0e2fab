#!/usr/bin/python3
"""Convert the SSLR data set (He, Motlicek and Odobez, Idiap) to earshot's ground truth.

SSLR ships, per subset (lsp_train_106, lsp_train_301, lsp_test_106, lsp_test_library, ...),
an audio/ folder of 4-channel 48 kHz WAV recordings from Pepper's head and a gt_frame/
folder of per-frame ground truth as Python 2 pickles, one per recording, for frames of
8192 samples every 4096 (file names ending in .w8192_o4096.pkl). Each pickle holds a
list of (frame_id, sources), a source being a tuple whose first item is its position
(x, y, z in metres, robot frame: x forward, y left, z up) and whose next items are its
type (1: speech) and speaker id. This layout follows the authors' own loading code; it
was not checked against a copy of SSLR here (none can be downloaded), only against the
fixture of tests/train/test_sslr_import.py, which mimics it.

Writes docs/DESIGN.md's per-frame CSV (clip,frame,n_sources,azimuths_deg), so that
`earshot eval --gt` and training run on SSLR unchanged:

  train/sslr_import.py SSLR_DIR/lsp_test_106 --out lsp_test_106_frames.csv [--speech-only]
"""

import argparse
import csv
import math
import os
import pickle
import sys
from pathlib import Path

FRAME_SUFFIXES = (".w8192_o4096.pkl", ".pkl", ".txt")


def azimuth_deg(position):
    x, y = float(position[0]), float(position[1])
    a = math.degrees(math.atan2(y, x))
    return 180.0 if a <= -180.0 else a  # (-180, 180], docs/DESIGN.md


def clip_name(path):
    name = path.name
    for suffix in FRAME_SUFFIXES:
        if name.endswith(suffix):
            return name[: -len(suffix)]
    return path.stem


def load_frames(path):
    with open(path, "rb") as f:
        try:
            data = pickle.load(f, encoding="latin1")  # written by Python 2
        except Exception as e:  # noqa: BLE001 - report any unpickling failure by file
            raise SystemExit(f"sslr_import: {path}: not a readable ground-truth pickle ({e})")
    if isinstance(data, dict):
        data = sorted(data.items())
    frames = []
    for k, item in enumerate(data):
        try:
            frame_id, sources = item
            frame_id = int(frame_id)
            parsed = []
            for source in sources:
                position = source[0]
                kind = int(source[1]) if len(source) > 1 else 1
                if len(position) < 2:
                    raise ValueError("a position needs x and y")
                parsed.append((azimuth_deg(position), kind))
        except (TypeError, ValueError, IndexError) as e:
            raise SystemExit(f"sslr_import: {path}: entry {k}: expected (frame_id, [(position, type, "
                             f"speaker), ...]) ({e})")
        frames.append((frame_id, parsed))
    return frames


def convert(subset, out, speech_only):
    subset = Path(subset)
    gt_dir, audio_dir = subset / "gt_frame", subset / "audio"
    if not gt_dir.is_dir():
        raise SystemExit(f"sslr_import: '{subset}': no gt_frame/ folder (is this an SSLR subset?)")
    files = sorted(p for p in gt_dir.iterdir() if p.is_file())
    if not files:
        raise SystemExit(f"sslr_import: '{gt_dir}': no ground-truth files")
    rows, missing_audio = [], []
    for path in files:
        clip = clip_name(path)
        if audio_dir.is_dir() and not (audio_dir / f"{clip}.wav").exists():
            missing_audio.append(clip)
        for frame_id, sources in load_frames(path):
            azimuths = [a for a, kind in sources if not speech_only or kind == 1]
            rows.append((clip, frame_id, len(azimuths), ";".join(f"{a:.1f}" for a in azimuths)))
    if missing_audio:
        raise SystemExit(f"sslr_import: no audio/<clip>.wav for {len(missing_audio)} clip(s), e.g. "
                         f"'{missing_audio[0]}'")
    rows.sort(key=lambda r: (r[0], r[1]))
    temporary = Path(str(out) + ".partial")
    with open(temporary, "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(["clip", "frame", "n_sources", "azimuths_deg"])
        writer.writerows(rows)
    os.replace(temporary, out)  # whole or not at all
    return len(files), len(rows)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("subset", help="an SSLR subset folder (with audio/ and gt_frame/)")
    parser.add_argument("--out", required=True, help="per-frame CSV to write")
    parser.add_argument("--speech-only", action="store_true",
                        help="keep only sources of type 1 (speech)")
    args = parser.parse_args(argv)
    clips, frames = convert(args.subset, args.out, args.speech_only)
    print(f"sslr_import: {clips} clips, {frames} frames -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
