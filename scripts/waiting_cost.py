#!/usr/bin/python3
"""What waiting costs earshotd: CPU seconds per second of audio, and wake-ups per second
of each thread, for the same audio processed three ways (docs/PERFORMANCE.md):

  fast      --replay --pace fast: no waiting at all, the cost of the computation;
  realtime  --replay --pace realtime: paced like a live capture;
  alsa      live capture from a real ALSA PCM (the file plugin reading a FIFO over a
            null slave, fed in real time by this script, as tests/daemon does).

The audio is the bundled sample looped to --seconds. DDS is on, on the loopback only.
CPU time is the child's user + system time (wait4); wake-ups are each thread's voluntary
context switches (/proc/PID/task/TID/status), sampled every 0.2 s.

  scripts/waiting_cost.py --earshotd build/host/daemon/earshotd [--seconds 120]
      [--modes fast realtime alsa] [--label NAME] [--no-dds]
"""

import argparse
import os
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time
import wave
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests/latency"))
from latency_gate import loopback_dds  # noqa: E402  (one loopback-only Cyclone configuration)
SAMPLE = ROOT / "data/samples/pepper_one_speaker.wav"
RATE, CHANNELS, PERIOD = 48000, 4, 1024


def pcm16_of(path):
    """The interleaved 16-bit samples of a PCM WAV (plain or WAVE_FORMAT_EXTENSIBLE)."""
    data = path.read_bytes()
    if data[:4] != b"RIFF" or data[8:12] != b"WAVE":
        sys.exit(f"waiting_cost: '{path}' is not a WAV file")
    pos, fmt, samples = 12, None, None
    while pos + 8 <= len(data):
        tag, size = data[pos:pos + 4], struct.unpack("<I", data[pos + 4:pos + 8])[0]
        body = data[pos + 8:pos + 8 + size]
        if tag == b"fmt ":
            fmt = struct.unpack("<HHIIHH", body[:16])
        elif tag == b"data":
            samples = body
        pos += 8 + size + (size & 1)
    if fmt is None or samples is None:
        sys.exit(f"waiting_cost: '{path}' has no fmt or data chunk")
    _, channels, rate, _, _, bits = fmt
    if (channels, rate, bits) != (CHANNELS, RATE, 16):
        sys.exit(f"waiting_cost: '{path}': {channels} channels, {rate} Hz, {bits} bits; "
                 f"expected {CHANNELS}, {RATE}, 16")
    return samples


def looped(samples, seconds):
    frame = CHANNELS * 2
    want = int(seconds * RATE) * frame
    whole = samples[:len(samples) - len(samples) % frame]
    return (whole * (want // len(whole) + 1))[:want]


class ThreadSampler(threading.Thread):
    """Keeps each thread's last voluntary context-switch count while the process runs."""

    def __init__(self, pid):
        super().__init__(daemon=True)
        self.pid, self.counts, self.done = pid, {}, threading.Event()

    def run(self):
        while not self.done.is_set():
            for task in Path(f"/proc/{self.pid}/task").glob("*"):
                try:
                    status = (task / "status").read_text()
                except OSError:
                    continue
                fields = dict(line.split(":\t", 1) for line in status.splitlines()
                              if ":\t" in line)
                name = fields.get("Name", "?").strip()
                switches = int(fields.get("voluntary_ctxt_switches", "0"))
                self.counts[task.name] = (name, switches)
            self.done.wait(0.2)


def run_daemon(command, env, feed=None):
    """Runs earshotd to its end; returns (cpu seconds, wall seconds, per-thread switches)."""
    start = time.monotonic()
    process = subprocess.Popen(command, env=env, stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True)
    sampler = ThreadSampler(process.pid)
    sampler.start()
    if feed:
        feed(process)
    _, status, usage = os.wait4(process.pid, 0)
    wall = time.monotonic() - start
    sampler.done.set()
    sampler.join()
    err = process.stderr.read()
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"waiting_cost: earshotd failed ({status}):\n{err}")
    threads = {}
    for name, switches in sampler.counts.values():
        threads[name] = threads.get(name, 0) + switches
    summary = [line for line in err.splitlines() if " frames, " in line]
    return usage.ru_utime + usage.ru_stime, usage.ru_stime, wall, threads, summary


def alsa_feeder(fifo, audio, seconds):
    """Writes the audio into the FIFO one period per period of time (one period ahead)."""

    def feed(process):
        deadline = time.monotonic() + 30
        fd = -1
        while fd < 0:
            try:
                fd = os.open(fifo, os.O_WRONLY | os.O_NONBLOCK)
            except OSError:
                if time.monotonic() > deadline or process.poll() is not None:
                    sys.exit("waiting_cost: earshotd never opened the ALSA device")
                time.sleep(0.01)
        os.set_blocking(fd, True)
        chunk = PERIOD * CHANNELS * 2
        start = time.monotonic()
        for k in range(len(audio) // chunk):
            if k >= 2:
                time.sleep(max(0.0, start + (k - 1) * PERIOD / RATE - time.monotonic()))
            os.write(fd, audio[k * chunk:(k + 1) * chunk])
        time.sleep(0.5)
        process.send_signal(signal.SIGTERM)
        time.sleep(0.3)
        os.close(fd)

    return feed


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--earshotd", required=True)
    parser.add_argument("--seconds", type=float, default=120.0)
    parser.add_argument("--modes", nargs="+", default=["fast", "realtime", "alsa"],
                        choices=["fast", "realtime", "alsa"])
    parser.add_argument("--label", default="")
    parser.add_argument("--no-dds", action="store_true",
                        help="output.dds = false: leaves out Cyclone's own threads")
    args = parser.parse_args()

    audio = looped(pcm16_of(SAMPLE), args.seconds)
    results = {}
    with tempfile.TemporaryDirectory(prefix="earshot-waiting-") as scratch:
        scratch = Path(scratch)
        clip = scratch / "long.wav"
        with wave.open(str(clip), "wb") as w:
            w.setnchannels(CHANNELS)
            w.setsampwidth(2)
            w.setframerate(RATE)
            w.writeframes(audio)
        env = dict(os.environ, CYCLONEDDS_URI=loopback_dds(f"waiting-{os.getpid()}"),
                   HOME=str(scratch))
        base = [args.earshotd, "--config", str(ROOT / "systemd/earshotd.toml"),
                "--output", "none", "--realtime.capture_priority", "0",
                "--realtime.worker_priority", "0", "--realtime.lock_memory", "false"]
        if args.no_dds:
            base += ["--output.dds", "false"]
        for mode in args.modes:
            feed = None
            if mode == "alsa":
                fifo = scratch / "live.raw"
                os.mkfifo(fifo, 0o600)
                (scratch / ".asoundrc").write_text(
                    'pcm.earshot_live {\n  type file\n  slave.pcm "null"\n  file "/dev/null"\n'
                    f'  infile "{fifo}"\n  format "raw"\n}}\n')
                command = base + ["--capture.device", "earshot_live", "--capture.format", "S16_LE"]
                feed = alsa_feeder(fifo, audio, args.seconds)
            else:
                command = base + ["--replay", str(clip), "--pace", mode]
            print(f"waiting_cost: {mode}, {args.seconds:.0f} s of audio ...", file=sys.stderr)
            results[mode] = run_daemon(command, env, feed)

    label = f" ({args.label})" if args.label else ""
    print(f"| run{label} | CPU-s per audio-s | system CPU-s | wall s | "
          "vs fast | wake-ups per s: capture / worker / publish / main / other threads |")
    print("| --- | --- | --- | --- | --- | --- |")
    fast_cost = results["fast"][0] / args.seconds if "fast" in results else None
    for mode, (cpu, sys_cpu, wall, threads, summary) in results.items():
        per_audio = cpu / args.seconds
        ratio = f"{per_audio / fast_cost:.2f}x" if fast_cost else "-"
        ours = ("earshot-capture", "earshot-worker", "earshot-publish", "earshotd")
        other = sum(v for k, v in threads.items() if k not in ours)  # Cyclone's, libraries'
        wakes = " / ".join(f"{threads.get(name, 0) / wall:.0f}" for name in ours)
        wakes += f" / {other / wall:.0f}"
        print(f"| {mode} | {per_audio:.4f} | {sys_cpu:.2f} | {wall:.1f} | {ratio} | {wakes} |")
    for mode, result in results.items():
        for line in result[4]:
            print(f"  {mode}: {line}", file=sys.stderr)


if __name__ == "__main__":
    main()
