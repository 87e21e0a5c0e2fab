#!/usr/bin/python3
"""docs/TRACKING.md: the tracker's figures (issue 18's goals) on the simulated static test
split, the moving-speaker test set and the head-turn test set, with a plot of one moving
clip's tracks. One command:

    /usr/bin/python3 scripts/tracking_report.py

It generates the data sets when --work has none (data/specs/test.toml, moving.toml and
turns.toml: about 12 minutes on two cores, most of it the head turns), runs `earshot localize` raw (every
peak, for the threshold sweep) and with --track (earshotd's [tracking] defaults at the
networks' own thresholds, from their model files, and SRP-PHAT's 0.7), in the array's
frame and, on the moving set, in the robot base's (--joints), then `earshot eval` and
scripts/motion_report.py on them.
"""

import argparse
import csv
import datetime
import pathlib
import subprocess
import sys

import choose_threshold  # scripts/choose_threshold.py: the frames without a speaker
import eval_output  # scripts/eval_output.py
import report_cache  # scripts/report_cache.py

ROOT = pathlib.Path(__file__).resolve().parent.parent
PYTHON = "/usr/bin/python3"

# SRP-PHAT's scores are not likelihoods: docs/BASELINES.md's threshold for it.
SRP_PHAT_THRESHOLD = 0.7


def threshold_of(method):
    """earshotd's detection threshold for a method: a network model's own (its model file),
    SRP-PHAT's 0.7; as text, exactly as given to `localize --threshold`."""
    if method == "srp-phat":
        return str(SRP_PHAT_THRESHOLD)
    return str(report_cache.detection_threshold(method))


def average_of(method):
    """earshotd's frames averaged for a method: a network model's own (the frames its
    threshold was chosen for), 1 for a baseline."""
    return report_cache.average_frames(method) if method in report_cache.MODEL_FILES else 1


def run(command):
    result = subprocess.run([str(c) for c in command], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    if result.returncode != 0:
        sys.exit(f"tracking_report: {' '.join(map(str, command))} failed:\n{result.stderr}")
    return result.stdout


def data_set(earshot, spec, out):
    if not (out / "frames.csv").exists():
        print(f"tracking_report: generating {out} from {spec}", file=sys.stderr)
        run([earshot, "sim", "--spec", spec, "--out", out, "--force"])
    return out


def localize(earshot, method, clips, out, extra):
    """out, remade unless its stamp says it came from this binary (its revision aside),
    these clips, this model and these joint states (scripts/report_cache.py). The maps are
    averaged as earshotd averages them for the method, given explicitly for the stamp."""
    command = [earshot, "localize", "--method", method, "--average-frames",
               str(average_of(method)), *extra, "--out", out, *clips]
    inputs = report_cache.localize_inputs(earshot, method, clips)
    if "--joints" in extra:
        inputs += sorted(pathlib.Path(extra[extra.index("--joints") + 1]).glob("*.csv"))
    if not report_cache.fresh(out, command, inputs):
        run(command)
        report_cache.record(out, command, inputs)
    return out


def best_f1(eval_text, name):
    """(AP, best F1) of `name`'s row of an `earshot eval` report."""
    unknown = eval_output.parse(eval_text, {name})[1]
    if name not in unknown:
        sys.exit(f"tracking_report: earshot eval reported no unknown-count row for {name}")
    return unknown[name][0], unknown[name][1]


def track_row(eval_text, name):
    """`name`'s row of the Tracks table of an `earshot eval --tracks` report."""
    try:
        rows = eval_output.parse_tracks(eval_text, {name})
    except ValueError as error:
        sys.exit(f"tracking_report: {error}")
    if name not in rows:
        sys.exit(f"tracking_report: earshot eval --tracks reported no tracks row for {name}")
    return rows[name]


def raw_and_tracks(reports):
    """The report's lines for one motion_report.py table of raw peaks and one of tracks."""
    return ["Raw peaks:", "", reports["raw"].rstrip(), "", "Tracks:", "",
            reports["tracks"].rstrip(), ""]


def frames_with_detection(predictions, threshold):
    """The (clip, frame) pairs of a localize CSV with a row scoring >= threshold."""
    with open(predictions, newline="") as f:
        return {(r["clip"], int(r["frame"])) for r in csv.DictReader(f)
                if float(r["score"]) >= threshold}


def phantom_rows(earshot, static, clips, work):
    """Source-free frames of the static test split with a detection, raw peaks at the
    method's threshold against its tracks (what earshotd publishes by default): in the
    clips without a speaker, and in the pauses of clips with speakers."""
    no_speaker, pauses = choose_threshold.quiet_frames(static)
    rows = []
    for method in ("tsnn", "cnn", "mlp", "srp-phat"):
        threshold = threshold_of(method)
        raw = localize(earshot, method, clips, work / f"static-{method}-array-raw.csv", [])
        tracked = localize(earshot, method, clips, work / f"static-{method}-array-tracks.csv",
                           ["--threshold", threshold, "--track"])
        counts = []
        for predictions, at in ((raw, float(threshold)), (tracked, 0.0)):
            hit = frames_with_detection(predictions, at)
            counts.append((len(hit & no_speaker), len(hit & pauses)))
        rows.append((method, threshold, counts))
    return rows, len(no_speaker), len(pauses)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--earshot", default=ROOT / "build/host/tools/earshot", type=pathlib.Path)
    parser.add_argument("--work", default=ROOT / "out/tracking", type=pathlib.Path)
    parser.add_argument("--out", default=ROOT / "docs/TRACKING.md", type=pathlib.Path)
    args = parser.parse_args()
    args.earshot = args.earshot.resolve()  # part of every cache stamp (as in accuracy_report.py)
    if not args.earshot.exists():
        sys.exit(f"tracking_report: {args.earshot}: no such file; build first (cmake --preset host)")
    work = args.work
    work.mkdir(parents=True, exist_ok=True)
    static = data_set(args.earshot, ROOT / "data/specs/test.toml", work / "test")
    moving = data_set(args.earshot, ROOT / "data/specs/moving.toml", work / "moving")
    static_clips = sorted((static / "audio").glob("*.wav"))
    turns = data_set(args.earshot, ROOT / "data/specs/turns.toml", work / "turns")
    moving_clips = sorted((moving / "audio").glob("*.wav"))
    joints = ["--joints", moving / "joints"]

    rows = []  # (set, method, frame, raw AP, raw F1, tracked F1, track figures)
    for name, clips, truth, frames in [
            ("static test split", static_clips, static / "frames.csv", [("array", [])]),
            ("moving set", moving_clips, None, [("base", joints), ("array", [])])]:
        for method in ("tsnn", "srp-phat"):
            threshold = threshold_of(method)
            for frame, extra in frames:
                gt = truth or (moving / ("frames_base.csv" if frame == "base" else "frames.csv"))
                tag = f"{name.split()[0]}-{method}-{frame}"
                raw = localize(args.earshot, method, clips, work / f"{tag}-raw.csv", extra)
                tracked = localize(args.earshot, method, clips, work / f"{tag}-tracks.csv",
                                   [*extra, "--threshold", threshold, "--track"])
                raw_eval = run([args.earshot, "eval", "--gt", gt, raw])
                plot = []
                if name == "moving set" and method == "tsnn" and frame == "base":
                    plot = ["--track-plot", ROOT / "docs/tracking-moving.svg"]
                track_eval = run([args.earshot, "eval", "--gt", gt, "--tracks", *plot, tracked])
                rows.append((name, method, frame, *best_f1(raw_eval, raw.stem),
                             best_f1(track_eval, tracked.stem)[1],
                             track_row(track_eval, tracked.stem), threshold))

    phantoms = phantom_rows(args.earshot, static, static_clips, work)

    motion = {}
    for kind in ("raw", "tracks"):
        motion[kind] = run([PYTHON, ROOT / "scripts/motion_report.py", "--set", moving,
                            "--base", work / f"moving-tsnn-base-{kind}.csv",
                            "--head", work / f"moving-tsnn-array-{kind}.csv"])

    # The head-turn set: TSNN-GCCFB in the base frame only (what earshotd publishes).
    turn_clips = sorted((turns / "audio").glob("*.wav"))
    turn_joints = ["--joints", turns / "joints"]
    head_turns = {}
    for kind, extra in (("raw", []), ("tracks", ["--threshold", threshold_of("tsnn"), "--track"])):
        predictions = localize(args.earshot, "tsnn", turn_clips,
                               work / f"turns-tsnn-base-{kind}.csv", [*turn_joints, *extra])
        head_turns[kind] = run([PYTHON, ROOT / "scripts/motion_report.py", "--set", turns,
                                "--base", predictions])

    lines = [
        "# Tracking",
        "",
        f"Generated by `/usr/bin/python3 scripts/tracking_report.py` on "
        f"{datetime.date.today().isoformat()} (do not edit by hand). Data: the simulated test "
        "split (`data/specs/test.toml`, still speakers and head) and the moving-speaker test "
        "set (`data/specs/moving.toml`: the test split's speakers and rooms, 60 % of speakers "
        "walking at 0.3-1.5 m/s, the head turning at 20-60 deg/s in 60 % of clips). Tracks: "
        "`earshot localize --track` (earshotd's `[tracking]` defaults, reset at each clip) "
        "at the method's detection threshold xi, each frame's map averaged with the frames "
        "before it, K in all, as earshotd does for the method (a network's model holds the K "
        "its xi was chosen for; a baseline: 1); raw: every peak of the same maps, the "
        "threshold swept. On the "
        "moving set `base` takes the head's turns out with the clip's joint states "
        "(`--joints`, as earshotd's `output.frame = \"base\"`), `array` leaves them in. A track "
        "and a speaker correspond within 20 deg (`earshot eval --tracks`).",
        "",
        "## Raw peaks and tracks",
        "",
        "| data | method | frame | raw AP | raw best F1 | tracked best F1 | tracked >= raw | MOTA | "
        "MOTP | IDF1 | ID switches | fragmentations | tracks / speakers | false tracks | "
        "missed speakers | median switches per speaker and clip |",
        "| --- | --- | --- | ---: | ---: | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: "
        "| ---: | ---: | ---: |",
    ]
    for name, method, frame, ap, raw_f1, tracked_f1, t, threshold in rows:
        lines.append(
            f"| {name} | {method} (xi {threshold}, K {average_of(method)}) | {frame} | "
            f"{ap:.3f} | {raw_f1:.3f} | "
            f"{tracked_f1:.3f} | {'yes' if tracked_f1 >= raw_f1 else 'no'} | {t['MOTA']:.3f} | "
            f"{t['MOTP']:.2f} | {t['IDF1']:.3f} | {t['IDSW']} | {t['FM']} | "
            f"{t['tracks']} / {t['speakers']} | {t['false']} | {t['missed']} of {t['speakers']} | "
            f"{t['median']:g} |")
    lines += [
        "",
        "`tracks / speakers` near 1 with few fragmentations is ODAS's behaviour (SST: a track "
        "per speaker, kept through pauses shorter than the configured silence, here 3 s); "
        "an identity switch is a speaker taken over by another track, a fragmentation a "
        "speaker's track lost and found again (CLEAR-MOT).",
        "",
        "![one moving clip's tracks against its speakers, base frame](tracking-moving.svg)",
        "",
        "## Phantom speakers: source-free frames with a detection (static test split)",
        "",
        "Frames where nobody speaks but a speaker is reported: raw peaks at the method's "
        "detection threshold, and its tracks heard in the frame (`localize --track`'s rows; "
        "earshotd's default output, where a track is born only after enough evidence and "
        "a track kept through a pause is published as coasting, not heard). In clips "
        "without a speaker (the fan, the room, sensor noise, digital silence) any detection "
        "is a phantom; in the pauses of clips with speakers most are the edges of speech "
        "(a frame counts as speech when a speaker is active for half of it) and "
        "reverberation tails.",
        "",
        f"| method | threshold | no-speaker clips, raw ({phantoms[1]} frames) | no-speaker "
        f"clips, tracks | pauses, raw ({phantoms[2]} frames) | pauses, tracks |",
        "| --- | ---: | ---: | ---: | ---: | ---: |",
        *[f"| {method} | {threshold} | {raw[0]} | {tracked[0]} | {raw[1]} | {tracked[1]} |"
          for method, threshold, (raw, tracked) in phantoms[0]],
        "",
        "## What moves: one-speaker frames of the moving set (TSNN-GCCFB)",
        "",
        "The best peak (raw) or the strongest track (tracks) of each frame with one speaker, "
        "by what moves in it (scripts/motion_report.py); MAE over the frames with a peak, ACC "
        "over all. In the base frame the truth and the peaks are turned alike, so a raw "
        "peak's error is the same in both frames; a track's is not, since it lives in one.",
        "",
        *raw_and_tracks(motion),
        "## Head turns: a still speaker while the head turns (TSNN-GCCFB, base frame)",
        "",
        "The head-turn test set (`data/specs/turns.toml`: the moving set's speakers, rooms "
        "and noise, one still speaker per clip, the head turning at 20-60 deg/s in every "
        "clip and holding between turns), one-speaker frames split as above: issue 18 asks "
        "that a still speaker's base-frame azimuth stays within the static-head accuracy "
        "while the head turns. (The moving set above has too few such frames to tell.)",
        "",
        *raw_and_tracks(head_turns),
    ]
    args.out.write_text("\n".join(lines) + "\n")
    print(f"tracking_report: wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
