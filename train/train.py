#!/usr/bin/python3
"""Train one of the paper's networks on prepared features and export an earshot model file.

    /usr/bin/python3 train/train.py --arch tsnn --train out/features/train \\
        --valid out/features/valid --out models/tsnn-gccfb.eshm --epochs 3 --stage1-epochs 3

Adam, MSE loss, mini-batches of 256 (the paper). TSNN-GCCFB trains in two steps: stage 1
alone against the DOA likelihood of every band position, then both stages end to end.
The learning rate halves when the validation loss has not improved for more than
--lr-patience epochs in a row (PyTorch's ReduceLROnPlateau: with 1, after the second);
training stops early after --patience end-to-end epochs without improvement.
A checkpoint is written after every epoch to --checkpoints; --resume continues from the
last one. The exported model is the end-to-end epoch with the lowest validation loss.
Features are memory-mapped, not loaded: a split of any size streams from disk. With
--train-spec instead of --train, every epoch trains on clips of its own, simulated from the
spec with the epoch's seed and prepared in --scratch (--epoch-clips clips, --passes passes
over them); --init starts from a checkpoint's weights or a model file's (a shipped model,
quantized or not: fine-tuning it). On a CPU
with bf16 units the matrix products run in bf16 (--precision; weights, Adam and the loss
stay fp32). The run is seeded: the same data, seed, precision and thread count give the
same model.

    /usr/bin/python3 train/train.py --benchmark tsnn [--compare]

prints training frames per second on a fixed synthetic batch (last line: "<N> frames/s");
--compare adds today's configurations beside it (docs/TRAINING.md "Speed").
"""

import argparse
import copy
import datetime
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from earshot_train import allocator  # noqa: E402  (standard library only)

if __name__ == "__main__":
    allocator.reexec_with_fast_allocator()  # before PyTorch: it keeps what it frees

import numpy as np  # noqa: E402
import torch  # noqa: E402

from earshot_train import (benchmark, dataset, export, metrics, model_file,  # noqa: E402
                           networks, training)
from earshot_train.fresh_data import FreshData  # noqa: E402
from earshot_train.progress import ProgressBar  # noqa: E402


def predict(model, features, batch=512, stage1=False, precision="fp32"):
    """Eval-mode outputs; in stage 1 the latent likelihood averaged over band positions."""
    model.eval()
    out = []
    with torch.no_grad(), training.autocast(precision):
        for start in range(0, len(features), batch):
            # A copy: the memory-mapped features are read-only, which torch warns about.
            x = torch.from_numpy(np.array(features[start:start + batch], dtype=np.float32))
            y = model.latent(x).mean(2) if stage1 else model(x)
            out.append(y.float().numpy())
    return np.concatenate(out)


def run_epoch(model, optimizer, features, targets, rng, batch, stage1, label, max_batches,
              precision):
    model.train()
    order = rng.permutation(len(features))
    batches = (len(order) + batch - 1) // batch
    if max_batches:
        batches = min(batches, max_batches)
    bar = ProgressBar(label, batches)
    total = 0.0
    for b in range(batches):
        index = np.sort(order[b * batch:(b + 1) * batch])
        # Sorted indices read the memory-mapped features in file order.
        x = torch.from_numpy(features[index])
        y = torch.from_numpy(targets[index])
        total += training.step(model, optimizer, x, y, stage1, precision)
        seen = (b + 1) * batch
        bar.update(b + 1, f"loss {total / (b + 1):.5f} "
                          f"{seen / max(time.monotonic() - bar.start, 1e-9):.0f} frames/s")
    return total / batches


def plateau(optimizer, patience):
    return torch.optim.lr_scheduler.ReduceLROnPlateau(optimizer, mode="min", factor=0.5,
                                                      patience=patience)


def run_benchmark(args):
    precision = training.resolve_precision(args.precision)
    if args.compare:
        benchmark.compare(args.benchmark, args.batch, args.benchmark_seconds, args.threads)
    fps = benchmark.frames_per_second(args.benchmark, precision, args.form, args.batch,
                                      args.benchmark_seconds, args.threads)
    print(f"{args.benchmark} ({args.form}, {precision}, batch {args.batch}, "
          f"{args.threads} threads, BLAS {training.blas_in_use()}, allocator "
          f"{allocator.in_use()}):", file=sys.stderr)
    print(f"{fps:.1f} frames/s")


def check_same_data(checkpoint, recorded, data, names):
    """Refuse to resume on other data than the checkpoint's (dataset.fingerprint, or
    FreshData.fingerprint); names: {split: what the user gave for it}."""
    if recorded is None:
        print(f"train.py: {checkpoint} predates data fingerprints: the data it was trained on "
              f"cannot be checked", file=sys.stderr)
        return
    for split in ("train", "valid"):
        if recorded.get(split) != data[split]:
            remedy = ("use the spec, --fresh-seed and --epoch-clips it was trained with"
                      if str(data[split]).startswith("spec ") else
                      "regenerate the data from its spec")
            sys.exit(f"train.py: {checkpoint} was trained with other {split} data than "
                     f"{names[split]} (fingerprint {recorded.get(split)}, now "
                     f"{data[split]}): {remedy}, or start afresh without --resume")


CALIBRATION_FRAMES = 8192  # frames whose statistics rebuild a model file's batch norms


def is_model_file(path):
    with open(path, "rb") as f:
        return f.read(len(model_file.MAGIC)) == model_file.MAGIC


def init_from_model_file(model, path, tensors, features):
    """Weights from a model file (its checked tensors); its folded batch norms rebuilt from
    the statistics of evenly spaced frames of the first epoch's training data
    (export.load_tensors)."""
    index = np.unique(np.linspace(0, len(features) - 1, min(CALIBRATION_FRAMES, len(features)))
                      .astype(int))
    export.load_tensors(model, tensors, features[index])
    print(f"train.py: starting from {path} (batch norms from {len(index)} training frames)",
          file=sys.stderr)


def init_from(model, checkpoint):
    """Weights from a checkpoint of the same architecture (its best end-to-end epoch, else
    its last); the optimizer starts afresh."""
    try:
        state = torch.load(checkpoint)
        weights = state["best"][1] if state.get("best") else state["model"]
        model.load_state_dict(weights)
    except (OSError, KeyError, RuntimeError) as error:
        sys.exit(f"train.py: --init {checkpoint}: not a checkpoint of {model.architecture} "
                 f"({error})")
    print(f"train.py: starting from {checkpoint}", file=sys.stderr)


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--arch", choices=sorted(networks.SHORT_NAMES))
    parser.add_argument("--train", help="prepared features (train/prepare.py)")
    parser.add_argument("--init", help="start from this checkpoint's weights (its best "
                                       "end-to-end epoch, else its last) or this model "
                                       "file's (.eshm): fine-tuning")
    parser.add_argument("--valid", help="prepared validation features")
    parser.add_argument("--out", help="model file to write (.eshm)")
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
    parser.add_argument("--precision", default="auto", choices=training.PRECISIONS,
                        help="bf16 mixed precision or fp32 (auto: bf16 where the CPU has it)")
    parser.add_argument("--lr-patience", type=int, default=1,
                        help="halve the learning rate when more than this many epochs in "
                             "a row bring no better validation loss")
    parser.add_argument("--patience", type=int, default=3,
                        help="stop after this many end-to-end epochs without a better "
                             "validation loss (0: never)")
    fresh_options = parser.add_argument_group(
        "fresh clips every epoch", "--train-spec SPEC instead of --train: every epoch "
        "simulates and prepares clips of its own from the spec")
    fresh_options.add_argument("--train-spec", help="a data-set spec (TOML)")
    fresh_options.add_argument("--epoch-clips", type=int, default=1000,
                               help="clips simulated for each epoch (default: %(default)s)")
    fresh_options.add_argument("--passes", type=int, default=1,
                               help="passes over each epoch's clips (default: %(default)s)")
    fresh_options.add_argument("--fresh-seed", type=int, default=1000,
                               help="epoch k's clips are seeded this + k; keep it apart from "
                                    "the valid and test specs' seeds (default: %(default)s)")
    fresh_options.add_argument("--scratch", default="out/fresh",
                               help="folder for the epoch's clips and features, replaced every "
                                    "epoch, removed at the end (default: %(default)s)")
    fresh_options.add_argument("--earshot", default="build/host/tools/earshot",
                               help="the earshot CLI (default: %(default)s)")
    parser.add_argument("--export-only", action="store_true",
                        help="with --checkpoints and --resume: export the best epoch so far "
                             "of an unfinished run, train nothing")
    parser.add_argument("--benchmark", metavar="ARCH", choices=sorted(networks.SHORT_NAMES),
                        help="print training frames/s on a synthetic batch, train nothing")
    parser.add_argument("--compare", action="store_true",
                        help="with --benchmark: today's configurations beside the default")
    parser.add_argument("--form", default="matrix", choices=("matrix", "conv"),
                        help="with --benchmark: TSNN as matrix products or as convolutions")
    parser.add_argument("--benchmark-seconds", type=float, default=20.0)
    args = parser.parse_args()
    if args.benchmark:
        run_benchmark(args)
        return
    missing = [f"--{name}" for name in ("arch", "valid", "out") if getattr(args, name) is None]
    if (args.train is None) == (args.train_spec is None):
        missing.append("exactly one of --train and --train-spec")
    if missing:
        parser.error(f"the following arguments are required: {', '.join(missing)}")
    for name in ("epoch_clips", "passes"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} must be at least 1")
    if args.train and args.passes != 1:
        parser.error("--passes is for --train-spec: an epoch of --train is one pass")
    precision = training.resolve_precision(args.precision)
    training.warn_about_slow_blas(lambda line: print(line, file=sys.stderr))
    print(f"train.py: {precision} on {args.threads} threads, BLAS: {training.blas_in_use()}, "
          f"allocator: {allocator.in_use()}", file=sys.stderr)
    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    model = networks.make(args.arch)
    fresh = None
    try:
        if args.train_spec:
            fresh = FreshData(args.train_spec, args.epoch_clips, args.fresh_seed, args.scratch,
                              args.earshot, args.array, model.feature_kind, args.threads)
            features = targets = None  # made by every epoch
            train_fingerprint, train_name = fresh.fingerprint(), fresh.describe()
        else:
            features, targets, _ = dataset.load(args.train, model.feature_kind)
            train_fingerprint = dataset.fingerprint(args.train, model.feature_kind)
            train_name = args.train
        valid_x, valid_y, valid_azimuths = dataset.load(args.valid, model.feature_kind)
        data = {"train": train_fingerprint,
                "valid": dataset.fingerprint(args.valid, model.feature_kind)}
    except dataset.DataError as error:
        sys.exit(f"train.py: {error}")
    stage1_epochs = args.stage1_epochs if model.architecture == "tsnn-gccfb" else 0
    schedule = [("stage1", e) for e in range(stage1_epochs)] + \
               [("full", e) for e in range(args.epochs)]
    optimizer = torch.optim.Adam(model.parameters(), lr=args.lr)
    scheduler = plateau(optimizer, args.lr_patience)
    done = 0
    stale = 0  # end-to-end epochs since the best validation loss
    history = []
    best = None  # (history index, model state) of the end-to-end epoch with the lowest valid loss
    checkpoints = pathlib.Path(args.checkpoints) if args.checkpoints else None
    if checkpoints:
        checkpoints.mkdir(parents=True, exist_ok=True)
        last = checkpoints / f"{model.architecture}-last.pt"
        if args.resume and last.exists():
            state = torch.load(last)
            check_same_data(last, state.get("data"), data,
                            {"train": train_name, "valid": args.valid})
            model.load_state_dict(state["model"])
            if state["phase"] == schedule[state["done"] - 1][0]:
                optimizer.load_state_dict(state["optimizer"])
                if "scheduler" in state:
                    scheduler.load_state_dict(state["scheduler"])
            done, history, best = state["done"], state["history"], state.get("best")
            stale = state.get("stale", 0)
            print(f"resumed after {done} of {len(schedule)} epochs", file=sys.stderr)
    init_tensors = None  # a model file's, loaded once the first epoch's frames are at hand
    if args.init and done == 0:
        try:
            from_file = is_model_file(args.init)
            if from_file:  # checked now, not after the first epoch's clips are made
                init_tensors = export.checked_tensors(model, args.init)
        except OSError as error:
            sys.exit(f"train.py: --init {args.init}: {error.strerror}")
        except ValueError as error:
            sys.exit(f"train.py: --init {args.init}: {error}")
        if not from_file:
            init_from(model, args.init)
    started = time.monotonic()
    if args.export_only:
        if not checkpoints or not args.resume:
            sys.exit("train.py: --export-only needs --checkpoints DIR --resume")
        print(f"exporting after {done} of {len(schedule)} epochs", file=sys.stderr)
        if best is None:
            print("train.py: no end-to-end epoch yet: exporting the network as it is",
                  file=sys.stderr)
        done = len(schedule)
    for step in range(done, len(schedule)):
        phase, epoch = schedule[step]
        if phase == "full" and args.patience and stale >= args.patience:
            print(f"stopping early: no better validation loss for {stale} epochs",
                  file=sys.stderr)
            break
        if step > 0 and phase != schedule[step - 1][0]:
            optimizer = torch.optim.Adam(model.parameters(), lr=args.lr)  # new objective
            scheduler = plateau(optimizer, args.lr_patience)
        epoch_started = time.monotonic()
        if fresh:
            try:
                features, targets = fresh.data_for(step)
            except dataset.DataError as error:
                sys.exit(f"train.py: epoch {step + 1}'s data: {error}")
        if init_tensors is not None:
            init_from_model_file(model, args.init, init_tensors, features)
            init_tensors = None
        passes = args.passes  # 1 with --train (checked above)
        losses = []
        for p in range(passes):
            # The first pass's order is the one a run without --passes had.
            rng = np.random.default_rng([args.seed, step] + ([p] if p else []))
            label = f"{args.arch} {phase} {epoch + 1}" + (f" pass {p + 1}" if passes > 1 else "")
            losses.append(run_epoch(model, optimizer, features, targets, rng, args.batch,
                                    phase == "stage1", label, args.max_batches, precision))
        loss = float(np.mean(losses))
        epoch_seconds = time.monotonic() - epoch_started
        prediction = predict(model, valid_x, stage1=phase == "stage1", precision=precision)
        valid_loss = float(np.mean((prediction - valid_y) ** 2))
        scheduler.step(valid_loss)
        numbers = metrics.summary(prediction, valid_azimuths)
        history.append({"phase": phase, "epoch": epoch + 1, "train_loss": loss,
                        "valid_loss": valid_loss, "lr": optimizer.param_groups[0]["lr"],
                        "seconds": round(epoch_seconds, 1), "frames": len(features),
                        "passes": passes,
                        **({"seed": fresh.seed_of(step)} if fresh else {}), **numbers})
        print(f"{args.arch} {phase} epoch {epoch + 1}: train loss {loss:.5f}, valid loss "
              f"{valid_loss:.5f}, MAE {numbers['mae']:.2f} deg, ACC {numbers['acc']:.3f}, "
              f"P {numbers['precision']:.3f} R {numbers['recall']:.3f} (xi 0.5), "
              f"{epoch_seconds:.0f} s", file=sys.stderr, flush=True)
        if phase == "full":
            if best is None or valid_loss < history[best[0]]["valid_loss"]:
                best = (len(history) - 1, copy.deepcopy(model.state_dict()))
                stale = 0
            else:
                stale += 1
        if checkpoints:
            # Written whole, then renamed: an interrupted save never replaces a good one.
            last = checkpoints / f"{model.architecture}-last.pt"
            partial = last.with_suffix(".partial")
            torch.save({"model": model.state_dict(), "optimizer": optimizer.state_dict(),
                        "scheduler": scheduler.state_dict(), "phase": phase,
                        "done": step + 1, "history": history, "best": best, "stale": stale,
                        "precision": precision, "data": data}, partial)
            partial.replace(last)
    seconds = time.monotonic() - started
    if fresh:
        fresh.remove()
        # Distinct frames over every epoch of the run (each epoch's are new).
        train_frames = sum(h.get("frames", 0) for h in history)
        train_data = ("/".join(pathlib.Path(args.train_spec).resolve().parts[-2:]) +
                      f", seeds {args.fresh_seed}+, {args.epoch_clips} clips an epoch")
    else:
        train_frames = len(features)
        # The set by the last two parts of its path ("features/train"): the model file
        # holds no path of the machine that trained it.
        train_data = "/".join(pathlib.Path(args.train).resolve().parts[-2:])

    name, positions = export.array_positions(args.array)
    # The epochs this model has been through (fewer than asked when it stopped early or
    # was exported from an unfinished run).
    record = {"date": datetime.date.today().isoformat(), "train_frames": train_frames,
                "valid_frames": len(valid_x),
                "epochs": sum(1 for h in history if h["phase"] == "full"),
                "stage1_epochs": sum(1 for h in history if h["phase"] == "stage1"),
                "batch": args.batch, "learning_rate": args.lr,
                "seed": args.seed, "precision": precision,
                "train_data": train_data,
                "seconds_this_run": round(seconds, 1),
                # The epochs' own time over every session of a resumed run (0 above for
                # an --export-only run, which trains nothing).
                "training_seconds": round(sum(h.get("seconds", 0.0) for h in history), 1)}
    if args.init:
        record["initialized_from"] = pathlib.Path(args.init).name  # a name, not a path
    # Early stopping on the validation split: the end-to-end epoch with the lowest loss.
    if best is not None:
        model.load_state_dict(best[1])
        chosen = history[best[0]]
        record["exported_epoch"] = chosen["epoch"]
        record["train_loss"] = round(float(chosen["train_loss"]), 5)
        record["valid_loss"] = round(float(chosen["valid_loss"]), 5)
        record.update({f"valid_{k}": round(float(chosen[k]), 5)
                         for k in ("mae", "acc", "precision", "recall")})
        print(f"exporting epoch {chosen['epoch']} (lowest validation loss)", file=sys.stderr)
    export.export(model, args.out, name, positions, record)
    print(f"wrote {args.out} ({sum(p.numel() for p in model.parameters())} parameters)",
          file=sys.stderr)
    if args.golden:
        export.write_golden(model, valid_x, args.golden)


if __name__ == "__main__":
    main()
