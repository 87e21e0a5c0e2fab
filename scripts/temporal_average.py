#!/usr/bin/python3
"""What averaging a network's likelihood over the last K frames buys, measured outside
earshot before it was built in (`earshot localize --average-frames K`, earshotd's
localization.average_frames), and kept as an independent check of it (float, PyTorch) and
for the --peaks proxy. docs/TRAINING.md, "Averaging the likelihood over past frames".

The networks see one 170 ms frame at a time (the paper), so every frame's likelihood is
decided alone, and a speaker who stays put is located anew 12 times a second. This runs
the network (float, PyTorch, the model file's weights) on a prepared data set
(train/prepare.py), replaces each frame's likelihood by the mean of its own and the K - 1
before it in the same clip (causal: nothing of the future, so no added latency; a clip's
first frames average what there is), decodes the peaks as `earshot localize` does (every
local maximum within +-8 degrees above 0, at most 10, ties to the lowest bin) and scores
each K with `earshot eval` against the set's truth, at the model's own threshold:

  /usr/bin/python3 scripts/temporal_average.py --model models/tsnn-gccfb.eshm \\
      --features out/features/test --set out/sim/test --frames 1,2,3,5 --work out/temporal

K = 1 is the network as it is, for the comparison in one run. Unlike `earshot localize`,
every frame is scored (no signal gate), and the arithmetic is float, not int8.

With --peaks instead of --model, the maps are rebuilt from an `earshot localize` CSV of
any method (every local maximum, at most 10 a frame: run it without --threshold), each as
the upper envelope of its peaks, a Gaussian of the likelihood coding's width (8 degrees)
above the method's lowest score: a proxy for the methods whose maps this script cannot
compute (the classical baselines), faithful where a map is such bumps (a network's;
docs/TRAINING.md measures how faithful), an approximation elsewhere.

With --joints (a set made with a turning head: data/specs/moving.toml), each frame's
likelihood is first turned into the robot base's frame by the head's yaw at the frame's
middle (the joint states interpolated in time, the map shifted by the yaw with linear
interpolation between bins), so the average follows the room rather than the head; score
it against the base-frame truth (--truth SET/frames_base.csv). Only a level head (pitch 0,
as the moving set's) turns by a plain shift, so another pitch is refused.
"""

import argparse
import csv
import pathlib
import subprocess
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "train"))

NEIGHBOURHOOD_BINS = 8  # core/doa_coding.hpp's neighbourhood_deg, 1 degree a bin
MAX_PREDICTIONS = 10
SAMPLE_RATE_HZ, WINDOW, HOP = 48000, 8192, 4096  # core/feature_config.hpp
MAX_JOINT_GAP_S = 0.5  # earshot localize --joints: no pose farther than this from a sample


def fail(message):
    sys.exit(f"temporal_average: {message}")


def frame_counts(text):
    """'1,2,3' -> [1, 2, 3]: positive, distinct, in the order given."""
    try:
        counts = [int(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': expected frame counts such as 1,2,3")
    if not counts or min(counts) < 1 or len(set(counts)) != len(counts):
        raise argparse.ArgumentTypeError(f"'{text}': expected distinct counts of at least 1")
    return counts


def read_clips(features_dir, frames):
    """[(clip, first frame, frame count)] of a prepared set's clips.csv, checked to cover
    its `frames` rows in order."""
    path = pathlib.Path(features_dir) / "clips.csv"
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        fail(f"{path}: cannot read it ({e.strerror}); run train/prepare.py on the set first")
    clips, next_frame = [], 0
    for line, row in enumerate(rows, start=2):
        try:
            clip, first, count = row["clip"], int(row["first_frame"]), int(row["frames"])
        except (KeyError, TypeError, ValueError):
            fail(f"{path}:{line}: expected clip,first_frame,frames with whole numbers")
        if first != next_frame or count < 1:
            fail(f"{path}:{line}: clip {clip} starts at frame {first} with {count} frames; "
                 f"expected to start at {next_frame} with at least one")
        clips.append((clip, first, count))
        next_frame = first + count
    if next_frame != frames:
        fail(f"{path}: its clips hold {next_frame} frames, the features {frames}")
    return clips


def causal_average(likelihood, clips, count):
    """Each frame's row replaced by the mean of its own and the count - 1 before it in the
    same clip (fewer at a clip's start)."""
    result = np.empty_like(likelihood)
    for _, first, frames in clips:
        rows = likelihood[first:first + frames].astype(np.float64)
        sums = np.cumsum(rows, axis=0)
        lagged = np.zeros_like(sums)
        lagged[count:] = sums[:-count]
        taken = np.minimum(np.arange(1, frames + 1), count)[:, None]
        result[first:first + frames] = ((sums - lagged) / taken).astype(likelihood.dtype)
    return result


def peak_mask(likelihood, threshold=0.0):
    """[frames][bins] True where a bin is above threshold and the largest within +-8 bins
    on the circle, among equal values the lowest bin: core/doa_coding.hpp's rule."""
    bins = likelihood.shape[1]
    index = np.arange(bins)
    mask = likelihood > threshold
    for d in range(1, NEIGHBOURHOOD_BINS + 1):
        for shift in (d, -d):
            other_index = (index - shift) % bins
            other = likelihood[:, other_index]
            mask &= ~((other > likelihood) | ((other == likelihood) & (other_index < index)))
    return mask


def decode(likelihood, threshold=0.0):
    """Per frame, [(bin, score)] of its peaks (peak_mask), best first (ties to the lowest
    bin), at most 10: `earshot localize`'s decoding."""
    mask = peak_mask(likelihood, threshold)
    result = []
    for row, peaks in zip(likelihood, mask):
        bins = np.flatnonzero(peaks)
        order = np.lexsort((bins, -row[bins]))[:MAX_PREDICTIONS]
        result.append([(int(bins[i]), float(row[bins[i]])) for i in order])
    return result


def frame_middle_s(frame):
    """core/framing.cpp's frame_middle_s: the middle of frame `frame`'s window."""
    return (frame * HOP + 0.5 * (WINDOW - 1)) / SAMPLE_RATE_HZ


def read_yaws(path, frames):
    """The head's yaw in degrees at the middle of each of `frames` frames, linearly
    interpolated in a joint-state file (time_s,HeadYaw,HeadPitch; radians)."""
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        times = np.array([float(r["time_s"]) for r in rows])
        yaws = np.array([float(r["HeadYaw"]) for r in rows])
        pitches = np.array([float(r["HeadPitch"]) for r in rows])
    except OSError as e:
        fail(f"{path}: cannot read it ({e.strerror})")
    except (KeyError, TypeError, ValueError):
        fail(f"{path}: expected rows time_s,HeadYaw,HeadPitch of numbers")
    if len(times) < 2 or np.any(np.diff(times) <= 0) or not np.all(np.isfinite(yaws)):
        fail(f"{path}: expected at least two joint states, in increasing time, finite yaws")
    if np.any(pitches != 0.0):
        fail(f"{path}: the head pitches; only a level head turns the map by a shift")
    middles = np.array([frame_middle_s(k) for k in range(frames)])
    gaps = np.abs(middles[:, None] - times[None, :]).min(axis=1)
    if gaps.max() > MAX_JOINT_GAP_S:
        k = int(np.flatnonzero(gaps > MAX_JOINT_GAP_S)[0])
        fail(f"{path}: no joint state within {MAX_JOINT_GAP_S} s of frame {k} "
             f"({middles[k]:.3f} s)")
    return np.degrees(np.interp(middles, times, yaws))


def turn(likelihood, yaws_deg):
    """Each row's map turned by its yaw: a source heard at head bin b is at base bin b +
    yaw (level head), so base bin c takes the head map at c - yaw, linearly between bins."""
    bins = likelihood.shape[1]
    index = np.arange(bins)
    result = np.empty_like(likelihood)
    for row, (values, yaw) in enumerate(zip(likelihood, yaws_deg)):
        source = (index - yaw) % bins
        low = np.floor(source).astype(int) % bins
        weight = (source - np.floor(source)).astype(np.float32)
        result[row] = values[low] * (1 - weight) + values[(low + 1) % bins] * weight
    return result


def read_truth_clips(path):
    """[(clip, first frame, frame count)] of a per-frame truth CSV, read and checked by
    train/'s reader (dataset.read_frames_csv), the clips in their order there."""
    from earshot_train import dataset
    try:
        clips = dataset.read_frames_csv(path)
    except OSError as e:
        fail(f"{path}: cannot read it ({e.strerror})")
    except dataset.DataError as e:
        fail(str(e))
    except ValueError as e:
        fail(f"{path}: expected rows clip,frame,n_sources,azimuths_deg of numbers ({e})")
    if not clips:
        fail(f"{path}: no frames")
    result, first = [], 0
    for clip, frames in clips.items():
        result.append((clip, first, len(frames)))
        first += len(frames)
    return result


def maps_from_peaks(path, clips):
    """(maps [frames][bins], floor) rebuilt from a localize CSV: per frame the upper envelope
    of (score - floor) times the likelihood coding of its azimuth (dataset.encode_likelihood:
    exp(-d^2 / sigma^2), sigma 8 degrees) over its peaks, floor just below the lowest score
    (and 0), so that every peak stands above the empty bins at 0. Add the floor back to a decoded score for the method's scale."""
    where = {clip: (first, frames) for clip, first, frames in clips}
    rows = []
    try:
        with open(path, newline="") as f:
            for line, row in enumerate(csv.DictReader(f), start=2):
                try:
                    clip, frame = row["clip"], int(row["frame"])
                    azimuth, score = float(row["azimuth_deg"]), float(row["score"])
                except (KeyError, TypeError, ValueError):
                    fail(f"{path}:{line}: expected clip,frame,azimuth_deg,score with numbers")
                if clip not in where or not 0 <= frame < where[clip][1]:
                    fail(f"{path}:{line}: clip {clip} frame {frame} is not in the truth")
                if not (np.isfinite(azimuth) and np.isfinite(score) and -180 < azimuth <= 180):
                    fail(f"{path}:{line}: expected an azimuth in (-180, 180] and a finite score")
                rows.append((where[clip][0] + frame, azimuth, score))
    except OSError as e:
        fail(f"{path}: cannot read it ({e.strerror})")
    if not rows:
        fail(f"{path}: no peaks")
    floor = min(0.0, min(r[2] for r in rows)) - 1e-6
    from earshot_train import dataset
    total = clips[-1][1] + clips[-1][2]
    maps = np.zeros((total, dataset.AZIMUTH_BINS), dtype=np.float32)
    for frame, azimuth, score in rows:
        bump = np.float32(score - floor) * dataset.encode_likelihood([azimuth])
        np.maximum(maps[frame], bump, out=maps[frame])
    return maps, floor


def azimuth_of_bin(b):
    """Bin b (b degrees) as an azimuth in (-180, 180], as `earshot localize` writes it."""
    return float(b) if b <= 180 else float(b - 360)


def write_predictions(path, likelihood, clips, offset=0.0):
    """`earshot localize`'s CSV (clip,frame,azimuth_deg,score) of the decoded peaks, each
    score plus `offset`."""
    with open(path, "w", newline="") as f:
        f.write("clip,frame,azimuth_deg,score\n")
        for clip, first, frames in clips:
            for frame, peaks in enumerate(decode(likelihood[first:first + frames])):
                for b, score in peaks:
                    f.write(f"{clip},{frame},{azimuth_of_bin(b):g},{score + offset:.6f}\n")


def network_output(model_path, features_dir):
    """The model's float likelihoods [frames][360] on a prepared set."""
    import torch
    from earshot_train import dataset, export, model_file, networks

    try:
        architecture = model_file.read_metadata(model_path)["architecture"]
        network = networks.make(architecture)
        features, _, _ = dataset.load(features_dir, network.feature_kind)
        # The batch norms are rebuilt on the set's first frames (export.load_tensors): in
        # eval mode the network then computes the file's function whatever frames are used.
        export.load(network, model_path, np.array(features[:4000]))
    except (KeyError, ValueError, dataset.DataError) as e:
        fail(f"{model_path} on {features_dir}: {e}")
    network.eval()
    out = []
    with torch.no_grad():
        for start in range(0, len(features), 1024):
            batch = torch.from_numpy(np.array(features[start:start + 1024]))
            out.append(network(batch).numpy())
            print(f"\r{model_path}: {min(start + 1024, len(features))}/{len(features)} frames",
                  end="", file=sys.stderr, flush=True)
    print(file=sys.stderr)
    return np.concatenate(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--model", help="network model file (.eshm): its float maps")
    source.add_argument("--peaks", help="an `earshot localize` CSV: maps rebuilt from its peaks")
    parser.add_argument("--features", help="the set's prepared features (with --model)")
    parser.add_argument("--set", required=True, help="the set (frames.csv, the truth)")
    parser.add_argument("--truth", help="per-frame truth (default: SET/frames.csv)")
    parser.add_argument("--threshold", type=float,
                        help="earshot eval's xi (default: the model's own; with --peaks 0.5)")
    parser.add_argument("--frames", type=frame_counts, default=[1, 2, 3, 5],
                        help="frame counts K to average over (default 1,2,3,5)")
    parser.add_argument("--joints", help="folder of <clip>.csv head joint states: average in "
                        "the robot base's frame (score with --truth SET/frames_base.csv)")
    parser.add_argument("--work", required=True, help="folder for the prediction CSVs")
    parser.add_argument("--earshot", default=ROOT / "build/host/tools/earshot")
    args = parser.parse_args()

    from earshot_train import model_file
    truth = pathlib.Path(args.truth or pathlib.Path(args.set) / "frames.csv")
    if not truth.is_file():
        fail(f"{truth}: no such file (the set's per-frame truth)")
    offset = 0.0
    if args.model:
        if not args.features:
            fail("--model needs --features (the set prepared by train/prepare.py)")
        try:
            threshold = model_file.detection_threshold(args.model)
        except (OSError, ValueError) as e:
            fail(f"{args.model}: {e}")
        likelihood = network_output(args.model, args.features)
        clips = read_clips(args.features, len(likelihood))
        stem, what = pathlib.Path(args.model).stem.split("-")[0], "float maps"
    else:
        threshold = 0.5
        clips = read_truth_clips(truth)
        likelihood, offset = maps_from_peaks(args.peaks, clips)
        stem, what = pathlib.Path(args.peaks).stem, "maps rebuilt from its peaks"
    if args.threshold is not None:
        threshold = args.threshold
    if args.joints:
        for clip, first, frames in clips:
            yaws = read_yaws(pathlib.Path(args.joints) / f"{clip}.csv", frames)
            likelihood[first:first + frames] = turn(likelihood[first:first + frames], yaws)
    work = pathlib.Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    files = []
    for count in args.frames:
        path = work / f"{stem}-k{count}.csv"
        write_predictions(path, causal_average(likelihood, clips, count), clips, offset)
        files.append(path)
    command = [str(args.earshot), "eval", "--gt", str(truth), "--threshold", str(threshold),
               *map(str, files)]
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if result.returncode != 0:
        fail(f"{' '.join(command)} failed:\n{result.stderr}")
    frame_of = "the robot base's frame" if args.joints else "the array's frame"
    print(f"{args.model or args.peaks} on {args.set}, {what}, averaged over the last K "
          f"frames in {frame_of} (rows {stem}-kK), threshold {threshold}:")
    print(result.stdout, end="")


if __name__ == "__main__":
    main()
