#!/usr/bin/python3
"""docs/ACCURACY.md: the paper-style table of the three networks and the five baselines on
the simulated test split, with the precision/recall plot. One command:

    /usr/bin/python3 scripts/accuracy_report.py

It generates the test split from data/specs/test.toml when --set has none (about 2 min),
runs `earshot localize` for every method (two at a time; a method's CSV in --work, and a
network's int8-vs-float comparison, is reused when its stamp says it was made by the same
binary, its git revision aside, from the same audio and model: scripts/report_cache.py;
unless --force), and `earshot eval` on them all.
GEVD-MUSIC's noise recording is the first noise-only clip of the validation split (never
a test clip; the fan and the room, not one of the clips of digital silence or sensor noise
only).
Nothing here is tuned on the test split: thresholds are swept by `earshot eval`, and the
networks' detection threshold (what earshotd uses) is each model's own, chosen on its
validation split (scripts/choose_threshold.py) and read from the model file.
"""

import argparse
import concurrent.futures
import csv
import datetime
import os
import pathlib
import re
import subprocess
import sys
import time

import choose_threshold  # scripts/choose_threshold.py: the frames without a speaker
import eval_output  # scripts/eval_output.py
import report_cache  # scripts/report_cache.py

ROOT = pathlib.Path(__file__).resolve().parent.parent

NETWORKS = ["tsnn", "cnn", "mlp"]  # int8, the default precision
FLOAT_NETWORKS = [f"{m}-float" for m in NETWORKS]  # the float reference of the same models
MODEL_FILES = report_cache.MODEL_FILES
BASELINES = ["srp-phat", "srp-nonlin", "mvdr-snr", "sevd-music", "gevd-music"]
THRESHOLDS = {}  # method -> its detection threshold (detection_thresholds(), set by main)
AVERAGE_FRAMES = 1  # frames every method's maps are averaged over (--average-frames, set by main)
TITLES = {"tsnn": "TSNN-GCCFB", "cnn": "CNN-GCCFB", "mlp": "MLP-GCC", "srp-phat": "SRP-PHAT",
          "srp-nonlin": "SRP-NONLIN", "mvdr-snr": "MVDR-SNR", "sevd-music": "SEVD-MUSIC",
          "gevd-music": "GEVD-MUSIC", "tsnn-float": "TSNN-GCCFB (float)",
          "cnn-float": "CNN-GCCFB (float)", "mlp-float": "MLP-GCC (float)"}
# The paper's table of results with a known number of sources, loudspeaker test set
# (overall MAE/ACC, N = 1, N = 2), copied from docs/paper-he-motlicek-odobez-icra2018.tex.
PAPER = {"mlp": (4.89, 0.92, 4.18, 0.94, 9.21, 0.77), "cnn": (4.80, 0.90, 4.11, 0.93, 9.06, 0.73),
         "tsnn": (5.41, 0.91, 4.64, 0.93, 10.10, 0.77),
         "srp-phat": (21.51, 0.78, 19.00, 0.82, 36.95, 0.50),
         "srp-nonlin": (25.71, 0.73, 23.77, 0.77, 37.61, 0.51),
         "mvdr-snr": (23.17, 0.76, 21.22, 0.79, 35.19, 0.55),
         "sevd-music": (29.07, 0.66, 27.59, 0.69, 38.14, 0.47),
         "gevd-music": (25.43, 0.64, 23.18, 0.67, 39.28, 0.44)}


def detection_thresholds():
    """method -> the threshold earshotd uses for it: a network model's own (its float
    reference shares it), 0.5 for a baseline (earshotd's default, `earshot eval`'s)."""
    thresholds = {m: report_cache.DEFAULT_DETECTION_THRESHOLD for m in BASELINES}
    for m in NETWORKS:
        thresholds[m] = thresholds[f"{m}-float"] = report_cache.detection_threshold(m)
    return thresholds


def run(command, **kwargs):
    result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            **kwargs)
    if result.returncode != 0:
        sys.exit(f"accuracy_report: {' '.join(map(str, command))} failed:\n{result.stderr}")
    return result


def first_noise_clip(valid_dir):
    """The first clip of the robot's and the room's noise (kind "noise"): not a clip of
    digital silence or sensor noise only, which hold no noise model."""
    with open(valid_dir / "clips.csv", newline="") as f:
        for row in csv.DictReader(f):
            if int(row["n_sources"]) == 0 and row["kind"] == "noise":
                return valid_dir / "audio" / f"{row['clip']}.wav"
    sys.exit(f"accuracy_report: {valid_dir} has no noise-only clip for gevd-music")


def localize_command(earshot, method, audio, noise):
    """`earshot localize` of one method over the audio, and the files its output depends on
    (the binary, the audio, the model of a network, the noise recording of GEVD-MUSIC)."""
    network = method[:-len("-float")] if method.endswith("-float") else method
    command = [earshot, "localize", "--method", network, "--average-frames", str(AVERAGE_FRAMES)]
    if method.endswith("-float"):
        command += ["--precision", "float"]
    inputs = report_cache.localize_inputs(earshot, method, audio)
    if method == "gevd-music":
        command += ["--noise", str(noise)]
        inputs.append(noise)
    return command + [str(p) for p in audio], inputs


def localize(earshot, method, audio, out, noise):
    command, inputs = localize_command(earshot, method, audio, noise)
    started = time.monotonic()
    result = run_to_file(command, out)
    report_cache.record(out, command, inputs)
    per_frame = re.search(r"([0-9.]+) ms per frame", result.stderr)
    return time.monotonic() - started, per_frame.group(1) if per_frame else "?"


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--earshot", default=str(ROOT / "build/host/tools/earshot"))
    parser.add_argument("--set", default=str(ROOT / "build/data/test"), help="test split")
    parser.add_argument("--valid", default=str(ROOT / "build/data/valid"),
                        help="validation split (for gevd-music's noise recording)")
    parser.add_argument("--work", default=str(ROOT / "build/accuracy"), help="per-method CSVs")
    parser.add_argument("--out", default=str(ROOT / "docs/ACCURACY.md"))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--force", action="store_true", help="recompute every method")
    parser.add_argument("--methods", default=",".join(NETWORKS + FLOAT_NETWORKS + BASELINES))
    parser.add_argument("--average-frames", type=int, choices=range(1, 17), metavar="K",
                        help="average every method's maps over K frames, baselines included "
                             "(default: what earshotd does for the shipped TSNN-GCCFB, its "
                             "model's own)")
    args = parser.parse_args()
    global THRESHOLDS, AVERAGE_FRAMES
    THRESHOLDS = detection_thresholds()
    AVERAGE_FRAMES = args.average_frames or report_cache.average_frames("tsnn")
    # The binary's path is part of every cache stamp: resolved, so that `--earshot
    # build/host/tools/earshot` and the default reuse the same CSVs.
    args.earshot = earshot = str(pathlib.Path(args.earshot).resolve())
    test_dir, valid_dir, work = pathlib.Path(args.set), pathlib.Path(args.valid), pathlib.Path(args.work)
    methods = args.methods.split(",")
    for split, directory in (("test", test_dir), ("valid", valid_dir)):
        if not (directory / "frames.csv").exists():
            print(f"generating the {split} split in {directory}", file=sys.stderr)
            subprocess.run([earshot, "sim", "--spec", str(ROOT / f"data/specs/{split}.toml"),
                            "--out", str(directory)], check=True)
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    noise = first_noise_clip(valid_dir)
    test = evaluate_set(args, methods, sorted((test_dir / "audio").glob("*.wav")),
                        test_dir / "frames.csv", noise, work,
                        out.with_name("accuracy-pr.svg"))
    # The three reference clips: made by another simulator (pyroomacoustics) with the
    # authors' feature code; never trained on.
    reference = ROOT / "tests/data"
    real = evaluate_set(args, methods, sorted(reference.glob("ref_*.wav")),
                        reference / "gt_frames.csv", reference / "ref_noise_only.wav",
                        work / "reference", out.with_name("accuracy-reference-pr.svg"))
    differences = likelihood_differences(args, methods, test_dir, work)
    phantoms = phantom_shares(methods, test_dir, work)
    # What earshotd publishes by default: the networks' tracks ([tracking] defaults, the
    # model's threshold, given explicitly so that the stamp covers it).
    for m in NETWORKS:
        if m in methods:
            tracks = work / f"{m}-tracks.csv"
            audio = sorted((test_dir / "audio").glob("*.wav"))
            command = [earshot, "localize", "--method", m, "--threshold", str(THRESHOLDS[m]),
                       "--average-frames", str(AVERAGE_FRAMES), "--track",
                       *[str(p) for p in audio]]
            inputs = report_cache.localize_inputs(earshot, m, audio)
            run_unless_fresh(args, command, inputs, tracks)
            phantoms[f"{m}-tracks"] = phantom_shares([m], test_dir, work, suffix="-tracks")[m]
    write_report(args, methods, test, real, differences, phantoms, noise)


def evaluate_set(args, methods, audio, ground_truth, noise, work, plot):
    """(known, unknown, eval text, plot) of every method on one set; CSVs cached in work."""
    work.mkdir(parents=True, exist_ok=True)
    todo = [m for m in methods
            if args.force or not report_cache.fresh(work / f"{m}.csv",
                                                    *localize_command(args.earshot, m, audio, noise))]
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(localize, args.earshot, m, audio, work / f"{m}.csv", noise): m
                   for m in todo}
        for future in concurrent.futures.as_completed(futures):
            seconds, per_frame = future.result()
            print(f"{futures[future]} on {ground_truth}: {seconds:.0f} s "
                  f"({per_frame} ms per frame)", file=sys.stderr)
    evaluation = run([args.earshot, "eval", "--gt", str(ground_truth), "--plot", str(plot)]
                     + [str(work / f"{m}.csv") for m in methods]).stdout
    # The report names files relative to the repository, never the machine's own paths.
    evaluation = evaluation.replace(str(ROOT) + "/", "")
    known, unknown, quiet = eval_output.parse(evaluation, TITLES)
    # The source-free frames with a detection at each network's own threshold (eval
    # takes one threshold for all its files, 0.5 by default: the baselines').
    for m in methods:
        if THRESHOLDS[m] != report_cache.DEFAULT_DETECTION_THRESHOLD and m in quiet:
            own = run([args.earshot, "eval", "--gt", str(ground_truth), "--threshold",
                       str(THRESHOLDS[m]), str(work / f"{m}.csv")]).stdout
            quiet[m][0] = eval_output.parse(own, {m})[2][m][0]
    return known, unknown, quiet, evaluation, plot


def run_to_file(command, out):
    """Runs command, its stdout written to out whole or not at all; returns the run."""
    result = run(command)
    tmp = out.with_suffix(".partial")
    tmp.write_text(result.stdout)
    os.replace(tmp, out)
    return result


def run_unless_fresh(args, command, inputs, out):
    """Runs command into out (whole, then its stamp) unless out's stamp says it was made by
    this command from these inputs as they are, or --force asks for it again."""
    if args.force or not report_cache.fresh(out, command, inputs):
        run_to_file(command, out)
        report_cache.record(out, command, inputs)


def phantom_shares(methods, test_dir, work, suffix=""):
    """method -> (share of frames of noise-only clips, share of the source-free frames of
    speech clips (pauses), with a prediction scoring at least the method's threshold, or
    with a track), from the CSVs work/<method><suffix>.csv."""
    noise_only, pauses = choose_threshold.quiet_frames(test_dir)
    shares = {}
    for m in methods:
        # Every track row is published; raw peaks count from the method's threshold, >= as
        # in `earshot eval`'s table.
        at = 0.0 if suffix == "-tracks" else THRESHOLDS[m]
        detected = set()
        with open(work / f"{m}{suffix}.csv", newline="") as f:
            for r in csv.DictReader(f):
                if float(r["score"]) >= at:
                    detected.add((r["clip"], int(r["frame"])))
        shares[m] = tuple(len(frames & detected) / len(frames) if frames else 0.0
                          for frames in (noise_only, pauses)) + (len(noise_only), len(pauses))
    return shares


def likelihood_differences(args, methods, test_dir, work):
    """network -> `earshot model --int8-vs-float` line over every test frame; its output is
    cached in work like the CSVs (a few minutes a network)."""
    lines = {}
    audio = sorted((test_dir / "audio").glob("*.wav"))
    for m in NETWORKS:
        if m in methods and f"{m}-float" in methods:
            command = [args.earshot, "model", str(ROOT / "models" / MODEL_FILES[m]),
                       "--int8-vs-float", str(test_dir / "audio")]
            inputs = report_cache.localize_inputs(args.earshot, m, audio)
            out = work / f"{m}-int8-vs-float.txt"
            run_unless_fresh(args, command, inputs, out)
            found = re.search(r"int8 vs float: .*", out.read_text())
            if not found:
                sys.exit(f"accuracy_report: {out} holds no 'int8 vs float:' line")
            lines[m] = found.group(0)
            print(f"{m}: {lines[m]}", file=sys.stderr)
    return lines


def int8_lines(known, differences):
    rows = ["| network | MAE int8 | MAE float | Δ MAE | ACC int8 | ACC float | Δ ACC | largest / mean Δ likelihood |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    goals = []
    for m in NETWORKS:
        f = f"{m}-float"
        if m in known and f in known:
            d_mae, d_acc = known[m][0] - known[f][0], known[m][1] - known[f][1]
            found = re.search(r"largest ([0-9.]+) .*mean ([0-9.]+)", differences.get(m, ""))
            likelihood = f"{found.group(1)} / {found.group(2)}" if found else "?"
            rows.append(f"| {TITLES[m]} | {known[m][0]:.2f}° | {known[f][0]:.2f}° | {d_mae:+.2f}° | "
                        f"{known[m][1]:.3f} | {known[f][1]:.3f} | {d_acc:+.3f} | {likelihood} |")
            ok = abs(d_mae) <= 0.3 and abs(d_acc) <= 0.01
            goals.append(f"- {'met' if ok else '**missed**'}: {TITLES[m]} int8 within 0.3° MAE "
                         f"and 0.01 ACC of float: {d_mae:+.2f}°, {d_acc:+.3f}")
    return "\n".join(rows), "\n".join(goals)


def phantom_lines(methods, phantoms):
    first = next(iter(phantoms.values()), (0, 0, 0, 0))
    rows = [f"| method | noise-only clips ({first[2]} frames) | pauses in speech clips ({first[3]} frames) |",
            "| --- | ---: | ---: |"]
    for m in methods + [f"{n}-tracks" for n in NETWORKS]:
        if m in phantoms:
            title = f"{TITLES[m[:-len('-tracks')]]}, tracked" if m.endswith("-tracks") else TITLES[m]
            rows.append(f"| {title} | {100 * phantoms[m][0]:.2f} % | {100 * phantoms[m][1]:.2f} % |")
    return "\n".join(rows)


def goal_lines(known, unknown, quiet, phantoms):
    """Issue 16's goals, each met or missed with its figure."""
    lines = []
    def check(ok, text):
        lines.append(f"- {'met' if ok else '**missed**'}: {text}")
    if "tsnn" in known:
        k, u = known["tsnn"], unknown.get("tsnn", [0] * 6)
        check(k[0] <= 5.0, f"TSNN-GCCFB overall MAE ≤ 5°: {k[0]:.2f}°")
        check(k[1] >= 0.90, f"TSNN-GCCFB overall ACC ≥ 0.90: {k[1]:.3f}")
        check(k[5] >= 0.80, f"TSNN-GCCFB N = 2 ACC ≥ 0.80: {k[5]:.3f}")
        check(u[2] >= 0.90 and u[3] >= 0.90,
              f"TSNN-GCCFB precision and recall at best F1 ≥ 0.90: {u[2]:.3f} / {u[3]:.3f}")
    baselines = [b for b in BASELINES if b in known and b in unknown]
    for m in NETWORKS:
        if m not in known or m not in unknown or not baselines:
            continue
        for label, value, index in (("ACC", known, 1), ("AP", unknown, 0), ("best F1", unknown, 1)):
            best = max(baselines, key=lambda b: value[b][index])
            check(value[m][index] > value[best][index],
                  f"{TITLES[m]} beats every baseline on {label}: {value[m][index]:.3f} against "
                  f"{TITLES[best]}'s {value[best][index]:.3f}")
    for m in NETWORKS:
        if m in phantoms:
            frames = round(phantoms[m][0] * phantoms[m][2])
            check(frames == 0, f"{TITLES[m]}: no detection in noise-only clips at its "
                               f"ξ = {THRESHOLDS[m]:.4g}: "
                               f"{frames} of {phantoms[m][2]} frames have one")
        if f"{m}-tracks" in phantoms:
            t = phantoms[f"{m}-tracks"]
            frames = round(t[0] * t[2])
            check(frames == 0, f"{TITLES[m]}, tracked (earshotd's default output): no detection "
                               f"in noise-only clips: {frames} of {t[2]} frames have one")
    for m in NETWORKS:
        if m in quiet:
            check(quiet[m][0] == 0.0,
                  f"{TITLES[m]}: no detection in a source-free frame at its threshold "
                  f"ξ = {THRESHOLDS[m]:.4g}: {100 * quiet[m][0]:.2f} % of them have one")
    return lines


def table(methods, known, unknown, quiet):
    rows = ["| method | MAE | ACC | N = 1 MAE | ACC | N = 2 MAE | ACC | AP | best F1 | precision | recall "
            "| ξ | N = 0 with a detection, at ξ / at best F1 |",
            "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for m in methods:
        k, u, q = known.get(m), unknown.get(m), quiet.get(m)
        if k and u and q:
            rows.append(f"| {TITLES[m]} | {k[0]:.2f}° | {k[1]:.3f} | {k[2]:.2f}° | {k[3]:.3f} | "
                        f"{k[4]:.2f}° | {k[5]:.3f} | {u[0]:.3f} | {u[1]:.3f} | {u[2]:.3f} | "
                        f"{u[3]:.3f} | {THRESHOLDS[m]:.4g} | {100 * q[0]:.1f} % / {100 * q[1]:.1f} % |")
    return "\n".join(rows)


def averaging_text():
    """What the report's maps are averaged over, and how that stands to earshotd's defaults."""
    if AVERAGE_FRAMES == 1:
        return "Each frame's map is decoded alone (`localize --average-frames 1`), every method."
    own = {m: report_cache.average_frames(m) for m in NETWORKS}
    same = all(k == AVERAGE_FRAMES for k in own.values())
    return (f"Every method's likelihood map, baselines included, is averaged with the maps of "
            f"the frames before it, {AVERAGE_FRAMES} in all (`localize --average-frames "
            f"{AVERAGE_FRAMES}`, the causal average of `core/likelihood_average.hpp`), so that "
            f"all are compared alike; "
            + ("that is what earshotd does for the shipped networks, whose ξ was chosen for it "
               "(their models hold K beside ξ), " if same else
               "the shipped networks' own K: " +
               ", ".join(f"{TITLES[m]} {k}" for m, k in own.items()) + "; ")
            + "while its default for a baseline, which has no model, is 1 (`localization."
              "average_frames`; `docs/TRAINING.md`, \"Averaging the likelihood over past "
              "frames\", has every method at K = 1 and 3).")


def write_report(args, methods, test, real, differences, phantoms, noise):
    known, unknown, quiet, evaluation, plot = test
    real_known, real_unknown, real_quiet, real_evaluation, real_plot = real
    frames_line = evaluation.splitlines()[0]
    paper = [f"| {TITLES[m]} | " + " | ".join(f"{v:.2f}°" if i % 2 == 0 else f"{v:.2f}"
                                              for i, v in enumerate(PAPER[m])) + " |"
             for m in methods if m in PAPER]
    int8_table, int8_goals = int8_lines(known, differences)
    models = []
    for m in NETWORKS:
        if m in methods:
            info = run([args.earshot, "model", f"models/{MODEL_FILES[m]}"], cwd=ROOT).stdout
            models.append("    " + "\n    ".join(info.strip().splitlines()))
    text = f"""# Accuracy

Generated by `/usr/bin/python3 scripts/accuracy_report.py` on {datetime.date.today().isoformat()}
(do not edit by hand). Test data: the simulated test split, `data/specs/test.toml` (speakers,
voices, texts and seed apart from the training split). {frames_line.split(': ', 1)[1]}.
E_a = 5°; the networks are the shipped models in `models/`, in int8 (the default precision,
`docs/QUANTIZATION.md`) and as the float reference; thresholds are swept by
`earshot eval`, so no number below is tuned on the test split. GEVD-MUSIC's noise recording
is the first noise-only clip of the validation split (`{noise.name}`: the fan and the room,
not one of its clips of silence). {averaging_text()}

## Simulated test split: known number of sources (frames with N ≥ 1) and unknown (all frames)

{table(methods, known, unknown, quiet)}

Precision and recall are taken at the threshold of best F1. ξ is the detection threshold
earshotd uses: a network's own, stored in its model file, where `scripts/choose_threshold.py`
put the one that serves the model's tracks best on its validation split, never the test
split, for maps averaged over the frames stored beside it (`docs/TRAINING.md`, "A wider
noise mix" and "The average turned on"); 0.5 for the baselines, whose scores have
their own scale (earshotd's default). The last column
is the share of frames without a source (silence, noise only) in which the method reports
a speaker, at ξ and at the method's best-F1 threshold on this split. (The `earshot eval`
output at the end takes one ξ, 0.5, for every file.)

For comparison, the paper's results with a known number of sources (real recordings of
loudspeakers on Pepper, SSLR; the networks trained on 506 k real frames):

| method | MAE | ACC | N = 1 MAE | ACC | N = 2 MAE | ACC |
| --- | --- | --- | --- | --- | --- | --- |
{chr(10).join(paper)}

## Goals (issue 16, on the simulated test split)

{chr(10).join(goal_lines(known, unknown, quiet, phantoms))}

## Phantom speakers (simulated test split)

Frames without a source, with a detection at the method's ξ (the table above), split
by where they come from: clips with no speaker at all (the fan, the room, sensor noise;
digital silence and near-silence below -85 dBFS are closed by the signal gate and have no
prediction),
and the pauses of clips with speakers (between words, reverberation tails, where the
ground truth's voice activity says nobody speaks). "Tracked" is what earshotd publishes
by default: `earshot localize --track` at the model's ξ, the tracks heard in each frame (a track
is born only after enough evidence; docs/TRACKING.md):

{phantom_lines(methods, phantoms)}

## int8 versus float (simulated test split)

The same shipped models run in int8 and in float over every test frame (known number of
sources for MAE and ACC; the likelihood difference from `earshot model --int8-vs-float`
over all 360 bins of every frame):

{int8_table}

{int8_goals}

## Precision and recall on the simulated test split (unknown number of sources)

![precision/recall of every method on the simulated test split]({plot.name})

## Another simulator: the three reference clips

`tests/data/ref_*.wav` (not recordings: Pepper clips made with another simulator, pyroomacoustics,
with the authors' features, 102 frames; never seen
in training, which is simulated only). GEVD-MUSIC's noise recording is `ref_noise_only.wav`
itself, as in `docs/BASELINES.md`, which flatters it. Three short clips: a smoke test of the
transfer from simulation to the robot, not a benchmark.

{table(methods, real_known, real_unknown, real_quiet)}

![precision/recall of every method on the reference clips]({real_plot.name})

## The models

{chr(10).join(models)}

## `earshot eval` output, simulated test split

```
{evaluation.rstrip()}
```

## `earshot eval` output, reference clips

```
{real_evaluation.rstrip()}
```
"""
    tmp = pathlib.Path(args.out).with_suffix(".partial")
    tmp.write_text(text)
    os.replace(tmp, args.out)
    print(f"wrote {args.out}, {plot} and {real_plot}", file=sys.stderr)


if __name__ == "__main__":
    main()
