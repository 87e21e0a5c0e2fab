#!/usr/bin/python3
"""Train one of the paper's networks on prepared features and export an earshot model file.

    /usr/bin/python3 train/train.py --arch tsnn --train out/features/train \\
        --valid out/features/valid --out models/tsnn-gccfb.eshm --epochs 3 --stage1-epochs 3

Adam, MSE loss, mini-batches of 256 (the paper). TSNN-GCCFB trains in two steps: stage 1
alone against the DOA likelihood of every band position, then both stages end to end.
A checkpoint is written after every epoch to --checkpoints; --resume continues from the
last one. The exported model is the end-to-end epoch with the lowest validation loss.
The run is seeded: the same data, seed and thread count give the same model.
"""

import argparse
import copy
import datetime
import pathlib
import sys
import time

import numpy as np
import torch

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from earshot_train import dataset, export, metrics, networks  # noqa: E402
from earshot_train.progress import ProgressBar  # noqa: E402


def predict(model, features, batch=512, stage1=False):
    """Eval-mode outputs; in stage 1 the latent likelihood averaged over band positions."""
    model.eval()
    out = []
    with torch.no_grad():
        for start in range(0, len(features), batch):
            x = torch.from_numpy(features[start:start + batch])
            out.append((model.latent(x).mean(2) if stage1 else model(x)).numpy())
    return np.concatenate(out)


def run_epoch(model, optimizer, features, targets, rng, batch, stage1, label, max_batches):
    model.train()
    order = rng.permutation(len(features))
    batches = (len(order) + batch - 1) // batch
    if max_batches:
        batches = min(batches, max_batches)
    bar = ProgressBar(label, batches)
    total = 0.0
    for b in range(batches):
        index = np.sort(order[b * batch:(b + 1) * batch])
        x = torch.from_numpy(features[index])
        y = torch.from_numpy(targets[index])
        optimizer.zero_grad()
        if stage1:  # the latent per-band likelihood against the frame's likelihood
            loss = torch.mean((model.latent(x) - y[:, :, None]) ** 2)
        else:
            loss = torch.mean((model(x) - y) ** 2)
        loss.backward()
        optimizer.step()
        total += loss.item()
        bar.update(b + 1, f"loss {total / (b + 1):.5f}")
    return total / batches


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--arch", required=True, choices=sorted(networks.SHORT_NAMES))
    parser.add_argument("--train", required=True, help="prepared features (train/prepare.py)")
    parser.add_argument("--valid", required=True, help="prepared validation features")
    parser.add_argument("--out", required=True, help="model file to write (.eshm)")
    parser.add_argument("--epochs", type=int, default=10, help="(end-to-end) epochs")
    parser.add_argument("--stage1-epochs", type=int, default=4, help="TSNN stage-1 epochs")
    parser.add_argument("--batch", type=int, default=256)
    parser.add_argument("--lr", type=float, default=1e-3)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--max-batches", type=int, default=0,
                        help="stop each epoch after this many batches (smoke tests)")
    parser.add_argument("--checkpoints", help="directory for per-epoch checkpoints")
    parser.add_argument("--resume", action="store_true", help="continue from the last checkpoint")
    parser.add_argument("--array", default=str(pathlib.Path(__file__).resolve().parent.parent /
                                               "data/arrays/pepper.toml"),
                        help="geometry file of the array the data was made for")
    parser.add_argument("--golden", help="also write golden inputs/outputs (.npy) with this prefix")
    args = parser.parse_args()

    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    model = networks.make(args.arch)
    try:
        features, targets, _ = dataset.load(args.train, model.feature_kind)
        valid_x, valid_y, valid_azimuths = dataset.load(args.valid, model.feature_kind)
    except dataset.DataError as error:
        sys.exit(f"train.py: {error}")
    stage1_epochs = args.stage1_epochs if model.architecture == "tsnn-gccfb" else 0
    schedule = [("stage1", e) for e in range(stage1_epochs)] + \
               [("full", e) for e in range(args.epochs)]
    optimizer = torch.optim.Adam(model.parameters(), lr=args.lr)
    done = 0
    history = []
    best = None  # (history index, model state) of the end-to-end epoch with the lowest valid loss
    checkpoints = pathlib.Path(args.checkpoints) if args.checkpoints else None
    if checkpoints:
        checkpoints.mkdir(parents=True, exist_ok=True)
        last = checkpoints / f"{model.architecture}-last.pt"
        if args.resume and last.exists():
            state = torch.load(last)
            model.load_state_dict(state["model"])
            if state["phase"] == schedule[state["done"] - 1][0]:
                optimizer.load_state_dict(state["optimizer"])
            done, history, best = state["done"], state["history"], state.get("best")
            print(f"resumed after {done} of {len(schedule)} epochs", file=sys.stderr)
    started = time.monotonic()
    for step in range(done, len(schedule)):
        phase, epoch = schedule[step]
        if step > 0 and phase != schedule[step - 1][0]:
            optimizer = torch.optim.Adam(model.parameters(), lr=args.lr)  # new objective
        rng = np.random.default_rng([args.seed, step])
        loss = run_epoch(model, optimizer, features, targets, rng, args.batch,
                         phase == "stage1", f"{args.arch} {phase} {epoch + 1}",
                         args.max_batches)
        prediction = predict(model, valid_x, stage1=phase == "stage1")
        valid_loss = float(np.mean((prediction - valid_y) ** 2))
        numbers = metrics.summary(prediction, valid_azimuths)
        history.append({"phase": phase, "epoch": epoch + 1, "train_loss": loss,
                        "valid_loss": valid_loss, **numbers})
        print(f"{args.arch} {phase} epoch {epoch + 1}: train loss {loss:.5f}, valid loss "
              f"{valid_loss:.5f}, MAE {numbers['mae']:.2f} deg, ACC {numbers['acc']:.3f}, "
              f"P {numbers['precision']:.3f} R {numbers['recall']:.3f} (xi 0.5)",
              file=sys.stderr, flush=True)
        if phase == "full" and (best is None or valid_loss < history[best[0]]["valid_loss"]):
            best = (len(history) - 1, copy.deepcopy(model.state_dict()))
        if checkpoints:
            torch.save({"model": model.state_dict(), "optimizer": optimizer.state_dict(),
                        "phase": phase, "done": step + 1, "history": history, "best": best},
                       checkpoints / f"{model.architecture}-last.pt")
    seconds = time.monotonic() - started

    name, positions = export.array_positions(args.array)
    training = {"date": datetime.date.today().isoformat(), "train_frames": len(features),
                "valid_frames": len(valid_x), "epochs": args.epochs,
                "stage1_epochs": stage1_epochs, "batch": args.batch, "learning_rate": args.lr,
                "seed": args.seed,
                # The set by the last two parts of its path ("features/train"): the model
                # file holds no path of the machine that trained it.
                "train_data": "/".join(pathlib.Path(args.train).resolve().parts[-2:]),
                "seconds_this_run": round(seconds, 1)}
    # Early stopping on the validation split: the end-to-end epoch with the lowest loss.
    if best is not None:
        model.load_state_dict(best[1])
        chosen = history[best[0]]
        training["exported_epoch"] = chosen["epoch"]
        training["train_loss"] = round(float(chosen["train_loss"]), 5)
        training["valid_loss"] = round(float(chosen["valid_loss"]), 5)
        training.update({f"valid_{k}": round(float(chosen[k]), 5)
                         for k in ("mae", "acc", "precision", "recall")})
        print(f"exporting epoch {chosen['epoch']} (lowest validation loss)", file=sys.stderr)
    export.export(model, args.out, name, positions, training)
    print(f"wrote {args.out} ({sum(p.numel() for p in model.parameters())} parameters)",
          file=sys.stderr)
    if args.golden:
        export.write_golden(model, valid_x, args.golden)


if __name__ == "__main__":
    main()
