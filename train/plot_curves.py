#!/usr/bin/python3
"""Learning curves of a training run from its checkpoint: train and validation loss per
epoch (stage 1, then end to end) and validation ACC, as an SVG for docs/TRAINING.md.

    /usr/bin/python3 train/plot_curves.py out/ckpt/tsnn-gccfb-last.pt --out docs/tsnn-curves.svg

Two runs with epochs of different sizes (a fixed split against fresh clips) compare with
--by frames: the x axis is then the frames trained on so far, and each run is named by
--labels (in the checkpoints' order).
"""

import argparse
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import torch  # noqa: E402


def x_positions(path, history, by, epoch_frames):
    """Where each epoch's point goes: its number, or the frames trained on up to its end."""
    if by == "epoch":
        return list(range(1, len(history) + 1))
    x, seen = [], 0
    for h in history:
        frames = h.get("frames", epoch_frames)
        if frames is None:
            sys.exit(f"plot_curves.py: {path}: {h['phase']} epoch {h['epoch']} has no frame "
                     "count (the checkpoint predates them): give --epoch-frames")
        seen += frames * h.get("passes", 1)
        x.append(seen)
    return x


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("checkpoint", nargs="+", help="checkpoints (*-last.pt) of train.py")
    parser.add_argument("--out", required=True, help="the plot to write: .svg or .png")
    parser.add_argument("--by", choices=("epoch", "frames"), default="epoch",
                        help="x axis: epochs, or frames trained on so far")
    parser.add_argument("--epoch-frames", type=int,
                        help="with --by frames: the frames of an epoch whose checkpoint "
                        "predates per-epoch frame counts (a fixed split's size)")
    parser.add_argument("--labels", nargs="+", help="a name for each checkpoint "
                        "(default: the file's name)")
    args = parser.parse_args()
    if args.labels and len(args.labels) != len(args.checkpoint):
        sys.exit(f"plot_curves.py: --labels: {len(args.labels)} names for "
                 f"{len(args.checkpoint)} checkpoints")
    # The format follows the name: a PNG named .svg (or the reverse) is a file that lies.
    out = pathlib.Path(args.out)
    image_format = out.suffix.lower().lstrip(".")
    if image_format not in ("svg", "png"):
        sys.exit(f"plot_curves.py: --out {out}: expected a name ending in .svg or .png")
    if args.epoch_frames is not None and args.epoch_frames <= 0:
        sys.exit(f"plot_curves.py: --epoch-frames: expected a positive count, got "
                 f"{args.epoch_frames}")
    fig, (loss_ax, acc_ax) = plt.subplots(1, 2, figsize=(10, 3.6))
    for i, path in enumerate(args.checkpoint):
        try:
            state = torch.load(path, map_location="cpu")
            history = state["history"]
        except (OSError, RuntimeError, KeyError) as error:
            sys.exit(f"plot_curves.py: {path}: not a train.py checkpoint ({error})")
        if not history:
            sys.exit(f"plot_curves.py: {path}: no finished epoch")
        name = args.labels[i] if args.labels else pathlib.Path(path).name.replace("-last.pt", "")
        x = x_positions(path, history, args.by, args.epoch_frames)
        loss_ax.plot(x, [h["train_loss"] for h in history], "o-", label=f"{name} train")
        loss_ax.plot(x, [h["valid_loss"] for h in history], "s--", label=f"{name} valid")
        acc_ax.plot(x, [h["acc"] for h in history], "o-", label=name)
        stage1 = sum(1 for h in history if h["phase"] == "stage1")
        if stage1:
            # Between the last stage-1 epoch and the first end-to-end one.
            boundary = stage1 + 0.5 if args.by == "epoch" else x[stage1 - 1]
            for ax in (loss_ax, acc_ax):
                ax.axvline(boundary, color="grey", lw=0.8, ls=":")
    x_label = ("epoch (stage 1, then end to end)" if args.by == "epoch" else
               "frames trained on (stage 1, then end to end)")
    loss_ax.set(xlabel=x_label, ylabel="MSE", yscale="log", title="loss")
    acc_ax.set(xlabel=x_label, ylabel="ACC (E_a = 5 deg)", ylim=(0, 1),
               title="validation ACC, known number of sources")
    for ax in (loss_ax, acc_ax):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    partial = out.with_suffix(f".partial.{image_format}")
    fig.savefig(partial, format=image_format)
    partial.replace(out)
    print(f"wrote {out}", file=sys.stderr)


if __name__ == "__main__":
    main()
