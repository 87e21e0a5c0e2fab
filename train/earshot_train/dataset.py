"""Features and targets of a simulated (or imported) data set.

The features are computed by `earshot features`, the C++ code that runs on the robot, one
clip at a time; this module only gathers its .npy output into one array per split and builds
the likelihood-coded targets of docs/DESIGN.md from the set's frames.csv.
"""

import concurrent.futures
import csv
import hashlib
import os
import pathlib
import subprocess

import numpy as np

from .progress import ProgressBar

AZIMUTH_BINS = 360
SIGMA_DEG = 8.0
FEATURE_KINDS = ("gccfb", "gcc")


class DataError(Exception):
    pass


def read_frames_csv(path):
    """{clip: [(n_sources, [azimuths_deg])...]} in frame order, checked."""
    clips = {}
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        expected = ["clip", "frame", "n_sources", "azimuths_deg"]
        # `earshot sim` adds the speakers' ids (for track metrics); training needs none.
        if reader.fieldnames not in (expected, expected + ["speaker_ids"]):
            raise DataError(f"{path}: header {reader.fieldnames}, expected {expected} "
                            f"(and optionally speaker_ids)")
        for line, row in enumerate(reader, start=2):
            frames = clips.setdefault(row["clip"], [])
            if int(row["frame"]) != len(frames):
                raise DataError(f"{path}:{line}: frame {row['frame']} of clip {row['clip']}, "
                                f"expected {len(frames)} (frames in order, from 0)")
            text = row["azimuths_deg"].strip()
            azimuths = [float(a) for a in text.split(";")] if text else []
            if len(azimuths) != int(row["n_sources"]):
                raise DataError(f"{path}:{line}: n_sources {row['n_sources']} but "
                                f"{len(azimuths)} azimuths")
            frames.append(azimuths)
    return clips


def encode_likelihood(azimuths_deg, bins=AZIMUTH_BINS, sigma_deg=SIGMA_DEG):
    """docs/DESIGN.md's coding: max over sources of exp(-d^2 / sigma^2), d wrapped on the circle."""
    out = np.zeros(bins, dtype=np.float32)
    grid = np.arange(bins) * (360.0 / bins)
    for a in azimuths_deg:
        d = np.abs((grid - a + 180.0) % 360.0 - 180.0)
        out = np.maximum(out, np.exp(-(d * d) / (sigma_deg * sigma_deg)).astype(np.float32))
    return out


def _features_of_clip(earshot, kind, wav, out, array):
    if out.exists():
        return
    tmp = out.with_suffix(".partial.npy")
    result = subprocess.run([earshot, "features", "--kind", kind, "--array", array,
                             str(wav), "--out", str(tmp)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if result.returncode != 0:
        raise DataError(f"earshot features failed on {wav}: {result.stderr.strip()}")
    os.replace(tmp, out)


def prepare(set_dir, out_dir, earshot, array="pepper", jobs=2, kinds=FEATURE_KINDS,
            frames_csv=None):
    """Writes out_dir/{gccfb,gcc}.npy (float32 [frames]...) and the targets (write_targets)
    for the clips of frames_csv (default set_dir/frames.csv), audio in set_dir/audio/.
    Resumes: clips already computed are kept; the gathered arrays are rewritten."""
    set_dir, out_dir = pathlib.Path(set_dir), pathlib.Path(out_dir)
    frames_csv = pathlib.Path(frames_csv) if frames_csv else set_dir / "frames.csv"
    if not frames_csv.exists():
        raise DataError(f"{set_dir}: no frames.csv (not a complete data set: see "
                        f"`earshot sim` or train/sslr_import.py)")
    truth = read_frames_csv(frames_csv)
    clip_dir = out_dir / "clips"
    clip_dir.mkdir(parents=True, exist_ok=True)
    tasks = []
    for clip in truth:
        wav = set_dir / "audio" / f"{clip}.wav"
        if not wav.exists():
            raise DataError(f"{frames_csv}: clip {clip} has no audio file {wav}")
        for kind in kinds:
            tasks.append((kind, wav, clip_dir / f"{clip}.{kind}.npy"))
    bar = ProgressBar(f"features {set_dir.name}", len(tasks))
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(_features_of_clip, earshot, k, w, o, array) for k, w, o in tasks]
        for done, future in enumerate(concurrent.futures.as_completed(futures), start=1):
            future.result()
            bar.update(done)

    total = sum(len(frames) for frames in truth.values())
    for kind in kinds:
        first = np.load(clip_dir / f"{next(iter(truth))}.{kind}.npy", mmap_mode="r")
        gathered = np.lib.format.open_memmap(out_dir / f"{kind}.partial.npy", mode="w+",
                                             dtype=np.float32, shape=(total,) + first.shape[1:])
        row = 0
        for clip, frames in truth.items():
            features = np.load(clip_dir / f"{clip}.{kind}.npy")
            if features.shape[0] != len(frames):
                raise DataError(f"{clip}: earshot features gave {features.shape[0]} frames, "
                                f"frames.csv has {len(frames)}")
            gathered[row:row + len(frames)] = features
            row += len(frames)
        gathered.flush()
        del gathered
        os.replace(out_dir / f"{kind}.partial.npy", out_dir / f"{kind}.npy")

    write_targets(truth, out_dir)
    return total


def write_targets(truth, out_dir):
    """targets.npy [frames][360], n_sources.npy, azimuths.npy [frames][max N] (NaN padded),
    clips.csv (clip, first frame, frames)."""
    out_dir = pathlib.Path(out_dir)
    frames = [a for clip_frames in truth.values() for a in clip_frames]
    width = max([len(a) for a in frames] + [1])
    azimuths = np.full((len(frames), width), np.nan, dtype=np.float32)
    for f, a in enumerate(frames):
        azimuths[f, :len(a)] = a
    np.save(out_dir / "targets.npy", np.stack([encode_likelihood(a) for a in frames]))
    np.save(out_dir / "n_sources.npy", np.array([len(a) for a in frames], dtype=np.int8))
    np.save(out_dir / "azimuths.npy", azimuths)
    with open(out_dir / "clips.csv", "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["clip", "first_frame", "frames"])
        row = 0
        for clip, clip_frames in truth.items():
            writer.writerow([clip, row, len(clip_frames)])
            row += len(clip_frames)


def load(out_dir, kind):
    """(features float32 [frames]..., targets [frames][360], azimuths [frames][max N]).
    The features are memory-mapped (read-only): a split of any size streams from disk."""
    out_dir = pathlib.Path(out_dir)
    for name in (f"{kind}.npy", "targets.npy", "azimuths.npy"):
        if not (out_dir / name).exists():
            raise DataError(f"{out_dir}: no {name}; run `train/prepare.py` on the data set first")
    features = np.load(out_dir / f"{kind}.npy", mmap_mode="r")
    if features.dtype != np.float32:
        raise DataError(f"{out_dir}: {kind}.npy holds {features.dtype}, expected float32")
    targets = np.load(out_dir / "targets.npy")
    azimuths = np.load(out_dir / "azimuths.npy")
    if not (len(features) == len(targets) == len(azimuths)):
        raise DataError(f"{out_dir}: {kind}.npy, targets.npy and azimuths.npy disagree on the "
                        f"number of frames ({len(features)}, {len(targets)}, {len(azimuths)})")
    return features, targets, azimuths


def fingerprint(out_dir, kind, sample_bytes=4 << 20):
    """A digest of a prepared split for one feature kind: clips.csv and targets.npy whole, the
    feature file's size and its first and last `sample_bytes` (hashing 15 GB would take
    minutes). A checkpoint keeps it, so that resuming on data that is not the data it was
    trained on is refused instead of silently mixing two data sets."""
    out_dir = pathlib.Path(out_dir)
    digest = hashlib.sha256()
    for name in ("clips.csv", "targets.npy"):
        path = out_dir / name
        if not path.exists():
            raise DataError(f"{out_dir}: no {name}; run `train/prepare.py` on the data set first")
        with open(path, "rb") as f:
            for block in iter(lambda: f.read(1 << 20), b""):
                digest.update(block)
    features = out_dir / f"{kind}.npy"
    size = features.stat().st_size
    digest.update(str(size).encode())
    with open(features, "rb") as f:
        digest.update(f.read(sample_bytes))
        f.seek(max(0, size - sample_bytes))
        digest.update(f.read(sample_bytes))
    return digest.hexdigest()[:16]

