#!/usr/bin/python3
"""Learning curves of a training run from its checkpoint: train and validation loss per
epoch (stage 1, then end to end) and validation ACC, as an SVG for docs/TRAINING.md.

    /usr/bin/python3 train/plot_curves.py out/ckpt/tsnn-gccfb-last.pt --out docs/tsnn-curves.svg
"""

import argparse
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402
import torch  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("checkpoint", nargs="+", help="checkpoints (*-last.pt) of train.py")
    parser.add_argument("--out", required=True, help="SVG to write")
    args = parser.parse_args()
    fig, (loss_ax, acc_ax) = plt.subplots(1, 2, figsize=(10, 3.6))
    for path in args.checkpoint:
        try:
            state = torch.load(path, map_location="cpu")
            history = state["history"]
        except (OSError, RuntimeError, KeyError) as error:
            sys.exit(f"plot_curves.py: {path}: not a train.py checkpoint ({error})")
        if not history:
            sys.exit(f"plot_curves.py: {path}: no finished epoch")
        name = pathlib.Path(path).name.replace("-last.pt", "")
        x = list(range(1, len(history) + 1))
        loss_ax.plot(x, [h["train_loss"] for h in history], "o-", label=f"{name} train")
        loss_ax.plot(x, [h["valid_loss"] for h in history], "s--", label=f"{name} valid")
        acc_ax.plot(x, [h["acc"] for h in history], "o-", label=name)
        stage1 = sum(1 for h in history if h["phase"] == "stage1")
        if stage1:
            for ax in (loss_ax, acc_ax):
                ax.axvline(stage1 + 0.5, color="grey", lw=0.8, ls=":")
    loss_ax.set(xlabel="epoch (stage 1, then end to end)", ylabel="MSE", yscale="log",
                title="loss")
    acc_ax.set(xlabel="epoch (stage 1, then end to end)", ylabel="ACC (E_a = 5 deg)",
               ylim=(0, 1), title="validation ACC, known number of sources")
    for ax in (loss_ax, acc_ax):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    out = pathlib.Path(args.out)
    partial = out.with_suffix(".partial.svg")
    fig.savefig(partial, format="svg")
    partial.replace(out)
    print(f"wrote {out}", file=sys.stderr)


if __name__ == "__main__":
    main()
