#!/usr/bin/python3
"""Chooses a network model's detection threshold on a validation split and stores it in the
model (`earshot model --set-threshold`), so that earshotd and `localize --track` use it.

Each network's likelihoods have their own scale, so one fixed 0.5 for all of them is too
high for some. The model is run as it ships (int8 unless --precision float), and the
threshold is the one that makes the best of what earshotd publishes:

  --for tracks (the default: earshotd publishes tracks): every threshold of --grid is
      tried with `localize --track` (earshotd's [tracking] defaults); of those that publish
      no track in any frame of the split's speaker-free clips (issue 16's "no phantom
      speakers", kept on the validation split), and whose --margin (1) neighbours below
      publish none either (a threshold next to one with phantoms is on the edge: the MLP-GCC
      at 0.25, K = 3, had a phantom track on the test split), the highest whose tracks,
      all of them, have an F1 within --tolerance (0.005) of the best: F1 is flat near its
      peak (its differences there are within the split's noise), and a higher threshold keeps fewer
      phantoms in the raw peaks (earshotd with tracking off). All of them:
      earshotd publishes every track it hears, whatever its score, so the F1 is taken with
      every track's score set to 1 before `earshot eval` (one point, no sweep). The swept
      "tracked best F1" of docs/TRACKING.md would favour ever lower thresholds, cutting
      the extra tracks by a score earshotd never applies.
  --for peaks (earshotd with tracking off): the threshold of best F1 of the raw peaks.

With --average-frames K the maps are averaged over K frames as they are scored
(`localize --average-frames`), and K is stored with the threshold: earshotd and
`localize` then average as many by default (an average peaks lower than one frame, so a
threshold chosen for one does not suit the other). Without it: single frames, and the
model's K, if it had one, is dropped with its old threshold.

  scripts/choose_threshold.py --model models/tsnn-gccfb.eshm --method tsnn \\
      --set out/sim/valid-mixed-noise --average-frames 3 --out models/tsnn-gccfb.eshm

Never choose it on the test split: the reports score the model there.
"""

import argparse
import csv
import pathlib
import subprocess
import sys
import tempfile

import eval_output  # scripts/eval_output.py

ROOT = pathlib.Path(__file__).resolve().parent.parent


def fail(message):
    sys.exit(f"choose_threshold: {message}")


def run(command):
    result = subprocess.run([str(c) for c in command], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    if result.returncode != 0:
        fail(f"{' '.join(map(str, command))} failed:\n{result.stderr}")
    return result.stdout


def grid(text):
    """FIRST:LAST:STEP -> the thresholds from FIRST to LAST (included), each in (0, 1)."""
    try:
        first, last, step = (float(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"'{text}': expected FIRST:LAST:STEP, e.g. 0.3:0.6:0.025")
    if not (0.0 < first <= last < 1.0 and step > 0.0):
        raise argparse.ArgumentTypeError(f"'{text}': expected 0 < FIRST <= LAST < 1 and STEP > 0")
    count = int(round((last - first) / step)) + 1
    return [round(first + k * step, 6) for k in range(count) if first + k * step <= last + 1e-9]


def unknown_row(earshot, truth, predictions, method):
    """(AP, best F1, precision, recall, threshold, predictions) of one CSV."""
    _, unknown, _ = eval_output.parse(run([earshot, "eval", "--gt", truth, predictions]),
                                      {method})
    if method not in unknown or unknown[method][4] is None:
        fail(f"earshot eval gave no best-F1 point for {predictions}")
    return unknown[method]


def best_for_peaks(args, truth, audio, work):
    """(threshold, F1, precision, recall) of the raw peaks' best F1."""
    predictions = work / f"{args.method}.csv"
    run([args.earshot, "localize", "--method", args.method, "--model", args.model,
         "--precision", args.precision, "--average-frames", args.average_frames,
         "--out", predictions, *audio])
    f1, p, r, threshold = unknown_row(args.earshot, truth, predictions, args.method)[1:5]
    if not 0.0 < threshold < 1.0:
        fail(f"the best-F1 threshold on {args.set} is {threshold}: not a likelihood in (0, 1); "
             "is this a network?")
    return threshold, f1, p, r


def speaker_free_clips(split):
    """The clips of the split with no speaker at all (clips.csv n_sources 0)."""
    with open(split / "clips.csv", newline="") as f:
        return {r["clip"] for r in csv.DictReader(f) if int(r["n_sources"]) == 0}


def quiet_frames(split):
    """The split's frames without an active speaker (frames.csv n_sources 0), as (clip,
    frame) sets: (those of its speaker-free clips, those in the pauses of its speech clips)."""
    no_speaker = speaker_free_clips(split)
    with open(split / "frames.csv", newline="") as f:
        quiet = {(r["clip"], int(r["frame"])) for r in csv.DictReader(f)
                 if int(r["n_sources"]) == 0}
    speaker_free = {k for k in quiet if k[0] in no_speaker}
    return speaker_free, quiet - speaker_free


def every_track_counts(tracks, out, no_speaker):
    """`localize --track`'s CSV with every score 1, so that `earshot eval` scores them all;
    returns the frames of the clips in no_speaker that have a track (phantoms)."""
    phantoms = set()
    with open(tracks, newline="") as f, open(out, "w", newline="") as g:
        reader, writer = csv.reader(f), csv.writer(g, lineterminator="\n")
        writer.writerow(next(reader))
        for row in reader:
            writer.writerow(row[:3] + ["1"] + row[4:])
            if row[0] in no_speaker:
                phantoms.add((row[0], row[1]))
    return len(phantoms)


def best_for_tracks(args, truth, audio, work):
    """(threshold, F1, precision, recall) of the grid's threshold whose tracks score best."""
    rows = []  # (threshold, F1, precision, recall, phantom frames), in the grid's order
    no_speaker = speaker_free_clips(args.set)
    if not no_speaker:
        fail(f"{args.set / 'clips.csv'}: no clip without a speaker to check phantoms on")
    for k, threshold in enumerate(args.grid):
        tracks, predictions = work / "tracks.csv", work / f"{args.method}.csv"
        run([args.earshot, "localize", "--method", args.method, "--model", args.model,
             "--precision", args.precision, "--average-frames", args.average_frames,
             "--threshold", threshold, "--track", "--out", tracks, *audio])
        phantoms = every_track_counts(tracks, predictions, no_speaker)
        f1, p, r = unknown_row(args.earshot, truth, predictions, args.method)[1:4]
        print(f"[{k + 1}/{len(args.grid)}] threshold {threshold:.4g}: F1 of every track {f1:.4f} "
              f"(precision {p:.4f}, recall {r:.4f}), {phantoms} speaker-free frames with a "
              f"track", file=sys.stderr, flush=True)
        rows.append((threshold, f1, p, r, phantoms))
    try:
        return pick_for_tracks(rows, args.tolerance, args.margin)
    except ValueError as e:
        fail(f"{args.set}: {e}")


def pick_for_tracks(rows, tolerance, margin):
    """(threshold, F1, precision, recall) chosen from rows (threshold, F1, precision, recall,
    phantom frames) in the grid's order: a threshold is a candidate when neither it nor the
    `margin` thresholds just below it publish a track in a speaker-free clip (one next to a
    threshold with phantoms is on the edge, and another split's noise crosses it); of the
    candidates, the highest whose F1 is within `tolerance` of their best. ValueError when
    none is."""
    candidates = [row[:4] for k, row in enumerate(rows)
                  if all(below[4] == 0 for below in rows[max(0, k - margin):k + 1])]
    if not candidates:
        raise ValueError("every threshold of the grid publishes tracks in the speaker-free "
                         f"clips, or is within {margin} of the grid's steps of one that does")
    best_f1 = max(f1 for _, f1, _, _ in candidates)
    if best_f1 <= 0.0:
        raise ValueError("no threshold of the grid without phantom tracks finds a speaker")
    return max((r for r in candidates if r[1] >= best_f1 - tolerance), key=lambda r: r[0])


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--earshot", default=str(ROOT / "build/host/tools/earshot"))
    parser.add_argument("--model", required=True, type=pathlib.Path, help="model file (.eshm)")
    parser.add_argument("--method", required=True, choices=["tsnn", "cnn", "mlp"],
                        help="the model's network")
    parser.add_argument("--precision", default="int8", choices=["int8", "float"])
    parser.add_argument("--for", dest="output", default="tracks", choices=["tracks", "peaks"],
                        help="what the threshold is chosen for (default: tracks, earshotd's "
                             "default output)")
    parser.add_argument("--grid", type=grid, default=grid("0.1:0.6:0.025"),
                        help="with --for tracks: the thresholds tried, FIRST:LAST:STEP "
                             "(default 0.1:0.6:0.025)")
    parser.add_argument("--tolerance", type=float, default=0.005,
                        help="with --for tracks: the highest threshold within this much F1 of "
                             "the best wins (default 0.005; 0: the best)")
    parser.add_argument("--margin", type=int, default=1,
                        help="with --for tracks: this many thresholds of the grid just below "
                             "the chosen one must publish no phantom track either (default 1; "
                             "0: the chosen one alone)")
    parser.add_argument("--average-frames", type=int, default=1, choices=range(1, 17),
                        metavar="K", help="average the maps over K frames (1..16) as they are "
                                          "scored, and store K with the threshold (default 1: "
                                          "each frame alone)")
    parser.add_argument("--set", required=True, type=pathlib.Path,
                        help="validation split (`earshot sim` output)")
    parser.add_argument("--chosen-on", help="the split's name in the model (default: the "
                                            "folder's name)")
    parser.add_argument("--out", required=True, type=pathlib.Path,
                        help="model file to write (may be --model)")
    args = parser.parse_args()
    if args.set.resolve().name == "test":
        fail(f"{args.set}: refusing to choose a threshold on a test split")
    truth = args.set / "frames.csv"
    audio = sorted((args.set / "audio").glob("*.wav"))
    if not truth.is_file() or not audio:
        fail(f"{args.set}: expected a simulated split (frames.csv and audio/*.wav)")
    with tempfile.TemporaryDirectory() as work:
        choose = best_for_tracks if args.output == "tracks" else best_for_peaks
        threshold, f1, p, r = choose(args, truth, audio, pathlib.Path(work))
    chosen_on = args.chosen_on or args.set.resolve().name
    what = "F1 of every track" if args.output == "tracks" else "best F1 of the peaks"
    averaged = (f", maps averaged over {args.average_frames} frames"
                if args.average_frames > 1 else "")
    print(f"{args.model} on {args.set}: {what} {f1:.4f} (precision {p:.4f}, recall {r:.4f}) "
          f"at threshold {threshold:.4g}{averaged}")
    # Four decimals at most, as eval prints its thresholds.
    frames = ["--average-frames", args.average_frames] if args.average_frames > 1 else []
    written = run([args.earshot, "model", args.model, "--set-threshold", f"{threshold:.4g}",
                   *frames, "--chosen-on", f"{chosen_on} ({what}, {args.precision})",
                   "--out", args.out])
    print(written.strip().splitlines()[-1])  # "OUT: detection threshold ... (chosen on ...)"


if __name__ == "__main__":
    main()
