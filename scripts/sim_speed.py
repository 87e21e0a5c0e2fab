#!/usr/bin/python3
"""How fast `earshot sim` generates a data set: seconds of audio per CPU-second, for the
first --clips clips of a spec, by one or more builds of earshot in the same run (so that
their figures compare on the same machine, docs/PERFORMANCE.md "Simulated data").

CPU time is the child's user + system time (wait4), the synthesizers it spawns
(espeak-ng, flite) included; audio seconds are the sum of clips.csv's `seconds`.

  scripts/sim_speed.py --earshot build/host/tools/earshot [--earshot OTHER ...]
      [--spec data/specs/train.toml] [--clips 40] [--jobs 2] [--repeat 1]
"""

import argparse
import csv
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def sample_spec(spec, clips, folder):
    """The spec with `clips` clips and its relative paths made absolute, written to folder."""
    text = spec.read_text()
    text, n = re.subn(r"(?m)^clips\s*=\s*\d+", f"clips = {clips}", text)
    if n != 1:
        sys.exit(f"sim_speed: {spec}: expected one 'clips = N' line, found {n}")

    def absolute(match):
        return f'{match.group(1)}"{(spec.parent / match.group(2)).resolve()}"'

    text = re.sub(r'(?m)^(speech_dir\s*=\s*)"([^"]+)"', absolute, text)
    out = Path(folder) / spec.name
    out.write_text(text)
    return out


def audio_seconds(clips_csv):
    with open(clips_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows or "seconds" not in rows[0]:
        sys.exit(f"sim_speed: {clips_csv}: no 'seconds' column")
    return sum(float(r["seconds"]) for r in rows), len(rows)


def measure(earshot, spec, jobs, scratch):
    out = Path(scratch) / "out"
    start = time.monotonic()
    proc = subprocess.Popen([str(earshot), "sim", "--spec", str(spec), "--out", str(out),
                             "--jobs", str(jobs), "--force"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.monotonic() - start
    stderr = proc.stderr.read()
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"sim_speed: {earshot} failed:\n{stderr}")
    seconds, clips = audio_seconds(out / "clips.csv")
    return {"clips": clips, "audio_s": seconds, "cpu_s": usage.ru_utime + usage.ru_stime,
            "wall_s": wall}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--earshot", action="append", type=Path, required=True,
                        help="an earshot binary (repeat to compare builds)")
    parser.add_argument("--spec", type=Path, default=ROOT / "data/specs/train.toml")
    parser.add_argument("--clips", type=int, default=40)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--repeat", type=int, default=1, help="runs per build (medians)")
    args = parser.parse_args()
    for binary in args.earshot:
        if not os.access(binary, os.X_OK):
            sys.exit(f"sim_speed: {binary}: not an executable")
    if args.clips < 1 or args.repeat < 1:
        sys.exit("sim_speed: --clips and --repeat must be at least 1")

    print(f"| build | clips | audio s | CPU s | wall s | audio s per CPU-s |")
    print(f"| --- | ---: | ---: | ---: | ---: | ---: |")
    with tempfile.TemporaryDirectory(prefix="sim-speed-") as folder:
        spec = sample_spec(args.spec, args.clips, folder)
        for binary in args.earshot:
            runs = [measure(binary, spec, args.jobs, folder) for _ in range(args.repeat)]
            runs.sort(key=lambda r: r["audio_s"] / r["cpu_s"])
            r = runs[len(runs) // 2]
            print(f"| {binary} | {r['clips']} | {r['audio_s']:.1f} | {r['cpu_s']:.1f} | "
                  f"{r['wall_s']:.1f} | {r['audio_s'] / r['cpu_s']:.2f} |", flush=True)


if __name__ == "__main__":
    main()
