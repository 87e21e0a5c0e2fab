#!/usr/bin/python3
"""Chooses a network model's detection threshold on a validation split and stores it in the
model (`earshot model --set-threshold`), so that earshotd and `localize --track` use it.

The threshold is the one of best F1 (`earshot eval`'s unknown-number table) over every frame
of the split, with the model run as it ships (int8 unless --precision float). Each network's
likelihoods have their own scale, so one fixed 0.5 for all of them is too high for some.

  scripts/choose_threshold.py --model models/tsnn-gccfb.eshm --method tsnn \\
      --set out/sim/valid-mixed-noise --out models/tsnn-gccfb.eshm

Never choose it on the test split: the reports score the model there.
"""

import argparse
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


def best_f1(earshot, model, method, precision, split, work):
    """(threshold, F1, precision, recall) of best F1 of the model on the split."""
    truth = split / "frames.csv"
    audio = sorted((split / "audio").glob("*.wav"))
    if not truth.is_file() or not audio:
        fail(f"{split}: expected a simulated split (frames.csv and audio/*.wav)")
    predictions = work / f"{method}.csv"
    run([earshot, "localize", "--method", method, "--model", model, "--precision", precision,
         "--out", predictions, *audio])
    _, unknown, _ = eval_output.parse(run([earshot, "eval", "--gt", truth, predictions]),
                                      {method})
    if method not in unknown or unknown[method][4] is None:
        fail(f"earshot eval gave no best-F1 threshold for {predictions}")
    f1, p, r, threshold = unknown[method][1:5]
    if not 0.0 < threshold < 1.0:
        fail(f"the best-F1 threshold on {split} is {threshold}: not a likelihood in (0, 1); "
             "is this a network?")
    return threshold, f1, p, r


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--earshot", default=str(ROOT / "build/host/tools/earshot"))
    parser.add_argument("--model", required=True, type=pathlib.Path, help="model file (.eshm)")
    parser.add_argument("--method", required=True, choices=["tsnn", "cnn", "mlp"],
                        help="the model's network")
    parser.add_argument("--precision", default="int8", choices=["int8", "float"])
    parser.add_argument("--set", required=True, type=pathlib.Path,
                        help="validation split (`earshot sim` output)")
    parser.add_argument("--chosen-on", help="the split's name in the model (default: the "
                                            "folder's name)")
    parser.add_argument("--out", required=True, type=pathlib.Path,
                        help="model file to write (may be --model)")
    args = parser.parse_args()
    if args.set.resolve().name == "test":
        fail(f"{args.set}: refusing to choose a threshold on a test split")
    with tempfile.TemporaryDirectory() as work:
        threshold, f1, p, r = best_f1(args.earshot, args.model, args.method, args.precision,
                                      args.set, pathlib.Path(work))
    # Four decimals, as eval prints it: the model's metadata says what eval said.
    chosen_on = args.chosen_on or args.set.resolve().name
    print(f"{args.model} on {args.set}: best F1 {f1:.4f} (precision {p:.4f}, recall {r:.4f}) "
          f"at threshold {threshold:.4f}")
    print(run([args.earshot, "model", args.model, "--set-threshold", f"{threshold:.4f}",
               "--chosen-on", f"{chosen_on} (best F1, {args.precision})", "--out", args.out]),
          end="")


if __name__ == "__main__":
    main()
