#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to earshot's main job on its embedded
# defaults: installs what is needed, builds (Release) and runs the daemon, earshotd,
# on the bundled Pepper sample clip in real time, printing its detections (JSON lines)
# and its own per-frame processing times.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh run
cmake --preset release >/dev/null  # CMakePresets.json: build/release, no tests
cmake --build --preset release

# systemd/earshotd.toml holds the built-in defaults (the pepper array, the shipped
# TSNN-GCCFB of models/); naming it keeps a machine's /etc/earshot out of the demo.
build/release/daemon/earshotd --config systemd/earshotd.toml \
  --replay data/samples/pepper_one_speaker.wav
