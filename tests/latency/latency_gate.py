#!/usr/bin/python3
"""Latency regression gate for earshotd on WAV replay (docs/PERFORMANCE.md).

Gated, deterministic: instructions per frame, counted by valgrind's callgrind while
earshotd replays each committed clip through the whole pipeline with DDS publishing on.
The gate fails when any clip's instructions per frame grow by more than the tolerance
(10 %) over the committed baseline (tests/latency/baseline.json).

Reported, not gated (these machines are shared and noisy): wall-clock end-to-end latency
per frame, from the frame's last sample becoming available to `earshot listen` in
another process receiving the detection, p50/p99 over a real-time replay; and
earshotd's own processing time per frame.

  latency_gate.py check   --earshotd B --earshot B [--report FILE] [--extra-work N]
  latency_gate.py update  --earshotd B --earshot B      # rewrite the baseline
  latency_gate.py check ... --expect-regression         # passes only if the gate fails
"""

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BASELINE = Path(__file__).with_name("baseline.json")
CLIPS = {
    "one_speaker": ROOT / "tests/data/ref_one_speaker.wav",
    "two_speakers": ROOT / "tests/data/ref_two_speakers.wav",
    "noise_only": ROOT / "tests/data/ref_noise_only.wav",
}
TOLERANCE = 0.10
# Per-frame stages, as callgrind names them (inclusive instruction counts).
STAGES = {
    "frame": r"earshot::daemon::Worker::take\(",
    "pipeline": r"earshot::FramePipeline::process\(",
    "method": r"Localizer::localize\(",
    "features": r"earshot::FeatureExtractor::compute\(",
    "network": r"Int8TsnnGccfb::forward\(",
    "decoding": r"earshot::decode_likelihood\(",
    "health": r"earshot::daemon::HealthWatch::observe\(",
    "enqueue": r"earshot::daemon::PublishQueue::publish\(",
    "dds_write": r"earshot::io::DdsPublisher::publish\(earshot::FrameResult",
}


def loopback_dds(tag):
    """A Cyclone configuration on loopback, private to this run (see docs/DDS.md)."""
    return ('<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface name="lo"/>'
            '</Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery>'
            '<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>100'
            '</MaxAutoParticipantIndex><Peers><Peer Address="127.0.0.1"/></Peers>'
            f'<Tag>{tag}</Tag></Discovery></Domain></CycloneDDS>')


def earshotd_command(args, clip, pace, scratch):
    # The shipped default (TSNN-GCCFB in int8) with the AVX2 kernels pinned: valgrind
    # runs AVX2 but not AVX-512, and a fixed ISA keeps the count comparable between machines.
    config = scratch / "tsnn-int8.toml"
    config.write_text('[localization]\nmethod = "tsnn"\nprecision = "int8"\nisa = "avx2"\n'
                      'threshold = 0.5\n')
    command = [args.earshotd, "--config", str(config), "--replay", str(clip), "--pace", pace,
               "--output", "none"]
    if args.extra_work:
        command += ["--test-extra-work", str(args.extra_work)]
    return command


def frames_of(stderr_text):
    m = re.search(r"earshotd: (\d+) frames, (\d+) hops dropped", stderr_text)
    if not m:
        sys.exit(f"latency_gate: no summary line in earshotd's output:\n{stderr_text}")
    return int(m.group(1)), int(m.group(2))


def count_instructions(args, name, clip, scratch):
    out = scratch / f"{name}.callgrind"
    run = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}"] +
                         earshotd_command(args, clip, "fast", scratch),
                         capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"latency_gate: earshotd failed under callgrind on {clip}:\n{run.stderr}")
    frames, _ = frames_of(run.stderr)
    annotate = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(out)],
                              capture_output=True, text=True, check=True).stdout
    per_frame = {}
    for stage, pattern in STAGES.items():
        best = 0
        for line in annotate.splitlines():
            m = re.match(r"\s*([\d,]+) ", line)
            if m and re.search(pattern, line) and "=>" not in line:
                best = max(best, int(m.group(1).replace(",", "")))
        per_frame[stage] = round(best / frames) if frames else 0
    return frames, per_frame


def wall_clock_latency(args, clip, scratch):
    """Real-time replay with `earshot listen` as the subscriber in another process."""
    listen = subprocess.Popen([args.earshot, "listen", "--json", "--timeout", "30"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    daemon = subprocess.run(earshotd_command(args, clip, "realtime", scratch) +
                            ["--wait-for-subscriber", "30"], capture_output=True, text=True)
    time.sleep(0.5)
    listen.terminate()
    out, _ = listen.communicate(timeout=30)
    latencies = [json.loads(line)["latency_ms"] for line in out.splitlines() if line.startswith("{")]
    stages = {}
    for stage, pattern in [("waiting", r"waiting \(capture and ring\)"),
                           ("processing", r"processing per frame"),
                           ("publishing", r"publishing \(queue, DDS, stdout\)")]:
        m = re.search(pattern + r" p50 ([0-9.]+) ms, p99 ([0-9.]+) ms", daemon.stderr)
        stages[stage] = (float(m.group(1)), float(m.group(2))) if m else (float("nan"),) * 2
    return latencies, stages


def percentile(values, q):
    if not values:
        return float("nan")
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(q * len(ordered)))]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("mode", choices=["check", "update"])
    parser.add_argument("--earshotd", required=True)
    parser.add_argument("--earshot", required=True, help="the earshot binary (for listen)")
    parser.add_argument("--report", help="also write the report (Markdown) here")
    parser.add_argument("--clips", nargs="*", default=list(CLIPS), choices=list(CLIPS))
    parser.add_argument("--extra-work", type=int, default=0,
                        help="test hook: extra instructions per frame (a simulated regression)")
    parser.add_argument("--expect-regression", action="store_true",
                        help="succeed only if the gate fails (proves that it can)")
    parser.add_argument("--no-wall-clock", action="store_true")
    args = parser.parse_args()

    os.environ["CYCLONEDDS_URI"] = loopback_dds(f"earshot-latency-{os.getpid()}-{time.time_ns()}")
    baseline = json.loads(BASELINE.read_text()) if BASELINE.exists() else {}
    measured, failures, lines = {}, [], []
    with tempfile.TemporaryDirectory(prefix="earshot-latency-") as tmp:
        scratch = Path(tmp)
        for name in args.clips:
            print(f"latency_gate: {name}: counting instructions under callgrind ...", flush=True)
            frames, per_frame = count_instructions(args, name, CLIPS[name], scratch)
            measured[name] = per_frame
            reference = baseline.get(name, {}).get("frame")
            verdict = "no baseline"
            if reference:
                ratio = per_frame["frame"] / reference
                verdict = f"{ratio:.3f} of baseline"
                if ratio > 1 + TOLERANCE:
                    failures.append(f"{name}: {per_frame['frame']:,} instructions per frame, "
                                    f"{ratio:.2f}x the baseline {reference:,} (tolerance "
                                    f"{TOLERANCE:.0%})")
            stages = ", ".join(f"{k} {v / 1e3:,.1f} k" for k, v in per_frame.items())
            lines.append(f"| {name} | {frames} | {per_frame['frame'] / 1e6:.2f} M | {verdict} | {stages} |")
        wall = []
        if not args.no_wall_clock:
            for name in args.clips:
                latencies, stages = wall_clock_latency(args, CLIPS[name], scratch)
                wall.append(f"| {name} | {len(latencies)} | {percentile(latencies, 0.5):.2f} / "
                            f"{percentile(latencies, 0.99):.2f} | " +
                            " | ".join(f"{p50:.2f} / {p99:.2f}" for p50, p99 in stages.values()) + " |")

    report = ["## Latency gate (earshotd, fast replay under callgrind, DDS on)", "",
              "| clip | frames | instructions per frame | vs baseline | per stage (inclusive) |",
              "| --- | --- | --- | --- | --- |"] + lines
    if wall:
        report += ["", "## Wall clock (real-time replay, `earshot listen` in another process; not gated)",
                   "", "Milliseconds, p50 / p99. End to end: the frame's last sample available → "
                   "received by the subscriber; the stages are earshotd's own measurements: "
                   "waiting (capture period and ring), processing (features, method, decoding), "
                   "publishing (queue to DDS written); the rest of end to end is DDS delivery.", "",
                   "| clip | frames received | end to end | waiting | processing | publishing |",
                   "| --- | --- | --- | --- | --- | --- |"] + wall
    text = "\n".join(report) + "\n"
    print(text)
    if args.report:
        Path(args.report).write_text(text)

    if args.mode == "update":
        BASELINE.write_text(json.dumps(measured, indent=2, sort_keys=True) + "\n")
        print(f"latency_gate: baseline written to {BASELINE}")
        return 0
    if args.expect_regression:
        if failures:
            print("latency_gate: the injected regression was caught:\n  " + "\n  ".join(failures))
            return 0
        print("latency_gate: FAILED: an injected regression went unnoticed")
        return 1
    if failures:
        print("latency_gate: FAILED:\n  " + "\n  ".join(failures))
        return 1
    print("latency_gate: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
