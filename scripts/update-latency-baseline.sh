#!/usr/bin/env bash
# Rewrites tests/latency/baseline.json from the host Release build (after an intended
# change in the per-frame cost; commit the result with the change that explains it).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh test
cmake --preset host >/dev/null  # CMakePresets.json: build/host, Release, as the gate's CI run
cmake --build --preset host
/usr/bin/python3 tests/latency/latency_gate.py update \
  --earshotd build/host/daemon/earshotd --earshot build/host/tools/earshot \
  --report build/host/latency-report.md
