#!/usr/bin/python3
"""Measures earshotd's tracker settings on a validation split: every combination of the
settings given (--confirm, --sigma, --silence, --gate) is run through earshotd itself
(`earshotd --replay CLIP --pace fast`, the shipped configuration systemd/earshotd.toml with
`--tracking.KEY VALUE` overrides, one process per clip, so each clip starts with no track),
and what it publishes is scored as `scripts/choose_threshold.py` scores tracks: every
published track counts (its score set to 1), F1 with `earshot eval`, the CLEAR-MOT and
identity figures with `earshot eval --tracks`, and the frames with a track in the split's
speaker-free clips (phantoms) and in the pauses of its speech clips.

    /usr/bin/python3 scripts/tune_tracker.py --set out/sim/valid-mixed-noise \\
        --confirm 2/3,3/4,3/3,4/5 --sigma 2,4,8 --out out/tune-tracker.md

It changes nothing: the table says which settings do best, and the shipped defaults are
changed by hand (core/include/earshot/core/speaker_tracker.hpp and systemd/earshotd.toml),
with the thresholds chosen again for them. Never tune on a test split (refused)."""

import argparse
import concurrent.futures
import csv
import itertools
import json
import pathlib
import subprocess
import sys
import tempfile
import tomllib

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import choose_threshold  # noqa: E402  scripts/choose_threshold.py: the frames without a speaker
import eval_output  # noqa: E402  scripts/eval_output.py

ROOT = pathlib.Path(__file__).resolve().parent.parent
NAME = "tracks"  # the method's name in `earshot eval`'s tables: the CSV's stem


def fail(message):
    sys.exit(f"tune_tracker: {message}")


def number_list(kind):
    def parse(text):
        try:
            values = [kind(v) for v in text.split(",")]
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{text}': expected comma-separated numbers")
        if not values or any(v <= 0 for v in values):
            raise argparse.ArgumentTypeError(f"'{text}': expected positive numbers")
        return values
    return parse


def positive_int(text):
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"'{text}': expected a whole number of at least 1")
    return value


def confirm_list(text):
    """"3/4,2/3" -> [(3, 4), (2, 3)]: heard in HITS of the first FRAMES frames."""
    pairs = []
    for part in text.split(","):
        try:
            hits, frames = (int(v) for v in part.split("/"))
        except ValueError:
            raise argparse.ArgumentTypeError(f"'{part}': expected HITS/FRAMES, e.g. 3/4")
        if not 1 <= hits <= frames <= 100:
            raise argparse.ArgumentTypeError(f"'{part}': expected 1 <= HITS <= FRAMES <= 100")
        pairs.append((hits, frames))
    return pairs


def shipped_tracking(config):
    """The [tracking] table of earshotd's shipped configuration."""
    try:
        with open(config, "rb") as f:
            return tomllib.load(f)["tracking"]
    except (OSError, tomllib.TOMLDecodeError, KeyError) as e:
        fail(f"{config}: cannot read its [tracking] table ({e})")


def replay(args, clip, overrides):
    """(clip, frame, azimuth, track id) of every track earshotd publishes for one clip."""
    command = [str(args.earshotd), "--config", str(args.config), "--replay", str(clip),
               "--pace", "fast", "--output", "jsonl", "--output.dds", "false",
               "--localization.method", args.method, *overrides]
    if args.model:
        command += ["--localization.model", str(args.model)]
    try:
        result = subprocess.run(command, capture_output=True, text=True)
    except OSError as e:
        fail(f"cannot run {args.earshotd}: {e}")
    if result.returncode != 0:
        fail(f"{' '.join(command)} failed:\n{result.stderr}")
    rows = []
    for n, line in enumerate(result.stdout.splitlines(), 1):
        try:
            frame = json.loads(line)
            for source in frame["sources"]:
                rows.append((clip.stem, int(frame["frame_index"]),
                             float(source["azimuth_deg"]), int(source["track_id"])))
        except (json.JSONDecodeError, KeyError, TypeError, ValueError) as e:
            fail(f"earshotd on {clip}: line {n} of its output is not a detection ({e})")
    return rows


def quiet_frames(split):
    """(speaker-free clips' frames, pause frames of speech clips), as (clip, frame) sets."""
    phantom, pauses = choose_threshold.quiet_frames(split)
    if not phantom:
        fail(f"{split / 'clips.csv'}: no clip without a speaker to check phantoms on")
    return phantom, pauses


def measure(args, audio, overrides, work, quiet):
    """One setting's figures: F1, P, R of every track, MOTA, IDF1, switches, fragmentations,
    phantom frames, pause frames with a track."""
    with concurrent.futures.ThreadPoolExecutor(args.jobs) as pool:
        rows = [r for clip_rows in pool.map(lambda c: replay(args, c, overrides), audio)
                for r in clip_rows]
    predictions = work / f"{NAME}.csv"
    with open(predictions, "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(["clip", "frame", "azimuth_deg", "score", "track_id"])
        for clip, frame, azimuth, track in rows:
            writer.writerow([clip, frame, f"{azimuth:.1f}", 1, track])
    try:
        result = subprocess.run([str(args.earshot), "eval", "--gt",
                                 str(args.set / "frames.csv"), "--tracks", str(predictions)],
                                capture_output=True, text=True)
    except OSError as e:
        fail(f"cannot run {args.earshot}: {e}")
    if result.returncode != 0:
        fail(f"earshot eval on {predictions} failed:\n{result.stderr}")
    unknown = eval_output.parse(result.stdout, {NAME})[1].get(NAME)
    try:
        tracks = eval_output.parse_tracks(result.stdout, {NAME}).get(NAME)
    except ValueError as e:
        fail(str(e))
    if unknown is None or unknown[1] is None or tracks is None:
        fail(f"earshot eval gave no row for {predictions}:\n{result.stdout}")
    heard = {(clip, frame) for clip, frame, _, _ in rows}
    phantom, pauses = quiet
    return {"F1": unknown[1], "P": unknown[2], "R": unknown[3], "MOTA": tracks["MOTA"],
            "IDF1": tracks["IDF1"], "IDSW": tracks["IDSW"], "FM": tracks["FM"],
            "phantom": len(heard & phantom), "pauses": len(heard & pauses),
            "pause_frames": len(pauses)}


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--set", required=True, type=pathlib.Path,
                        help="validation split (`earshot sim` output)")
    parser.add_argument("--method", default="tsnn", help="earshotd's localization.method")
    parser.add_argument("--model", type=pathlib.Path, help="model file (default: the shipped)")
    parser.add_argument("--confirm", type=confirm_list, help="HITS/FRAMES pairs tried "
                        "(tracking.confirm_hits / confirm_frames; default: the shipped)")
    parser.add_argument("--sigma", type=number_list(float),
                        help="tracking.measurement_sigma_deg values tried (default: the shipped)")
    parser.add_argument("--silence", type=number_list(float),
                        help="tracking.silence_s values tried (default: the shipped)")
    parser.add_argument("--gate", type=number_list(float),
                        help="tracking.gate_deg values tried (default: the shipped)")
    parser.add_argument("--config", type=pathlib.Path, default=ROOT / "systemd/earshotd.toml",
                        help="earshotd configuration the overrides apply to")
    parser.add_argument("--earshotd", type=pathlib.Path,
                        default=ROOT / "build/host/daemon/earshotd")
    parser.add_argument("--earshot", type=pathlib.Path, default=ROOT / "build/host/tools/earshot")
    parser.add_argument("--jobs", type=positive_int, default=2,
                        help="earshotd processes at a time (default 2)")
    parser.add_argument("--out", type=pathlib.Path, help="also write the table (Markdown) here")
    args = parser.parse_args()
    if args.set.resolve().name == "test":
        fail(f"{args.set}: refusing to tune on a test split")
    audio = sorted((args.set / "audio").glob("*.wav"))
    if not (args.set / "frames.csv").is_file() or not audio:
        fail(f"{args.set}: expected a simulated split (frames.csv and audio/*.wav)")
    shipped = shipped_tracking(args.config)
    confirms = args.confirm or [(shipped["confirm_hits"], shipped["confirm_frames"])]
    sigmas = args.sigma or [shipped["measurement_sigma_deg"]]
    silences = args.silence or [shipped["silence_s"]]
    gates = args.gate or [shipped["gate_deg"]]
    settings = list(itertools.product(confirms, sigmas, silences, gates))
    quiet = quiet_frames(args.set)
    results = []
    with tempfile.TemporaryDirectory() as work:
        for k, ((hits, frames), sigma, silence, gate) in enumerate(settings):
            overrides = ["--tracking.confirm_hits", str(hits), "--tracking.confirm_frames",
                         str(frames), "--tracking.measurement_sigma_deg", str(sigma),
                         "--tracking.silence_s", str(silence), "--tracking.gate_deg", str(gate)]
            m = measure(args, audio, overrides, pathlib.Path(work), quiet)
            is_shipped = ((hits, frames, sigma, silence, gate) ==
                          (shipped["confirm_hits"], shipped["confirm_frames"],
                           shipped["measurement_sigma_deg"], shipped["silence_s"],
                           shipped["gate_deg"]))
            results.append(((hits, frames, sigma, silence, gate, is_shipped), m))
            print(f"[{k + 1}/{len(settings)}] confirm {hits}/{frames}, sigma {sigma:g}°, "
                  f"silence {silence:g} s, gate {gate:g}°: F1 {m['F1']:.4f} (P {m['P']:.4f}, "
                  f"R {m['R']:.4f}), MOTA {m['MOTA']:.3f}, IDF1 {m['IDF1']:.3f}, "
                  f"IDSW {m['IDSW']}, {m['phantom']} phantom frames", file=sys.stderr,
                  flush=True)
    pause_frames = results[0][1]["pause_frames"]
    lines = [f"`scripts/tune_tracker.py` on `{args.set.name}` ({len(audio)} clips), "
             f"earshotd `{args.method}` with `{args.config.name}`'s other settings; every "
             "published track counted (score 1); best F1 first.", "",
             "| confirm | sigma | silence | gate | F1 (P / R) | MOTA | IDF1 | IDSW | FM | "
             f"phantom frames | pause frames with a track (of {pause_frames}) |",
             "| --- | ---: | ---: | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for (hits, frames, sigma, silence, gate, is_shipped), m in sorted(
            results, key=lambda r: -r[1]["F1"]):
        mark = " (shipped)" if is_shipped else ""
        lines.append(f"| {hits}/{frames}{mark} | {sigma:g}° | {silence:g} s | {gate:g}° | "
                     f"{m['F1']:.3f} ({m['P']:.3f} / {m['R']:.3f}) | {m['MOTA']:.3f} | "
                     f"{m['IDF1']:.3f} | {m['IDSW']} | {m['FM']} | {m['phantom']} | "
                     f"{m['pauses']} |")
    table = "\n".join(lines) + "\n"
    print(table, end="")
    if args.out:
        tmp = args.out.with_name(args.out.name + ".tmp")
        try:
            tmp.write_text(table)
            tmp.replace(args.out)
        except OSError as e:
            fail(f"{args.out}: cannot write the table ({e})")


if __name__ == "__main__":
    main()
