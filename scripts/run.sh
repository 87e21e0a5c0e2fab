#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to earshot's main job on its embedded
# defaults: installs what is needed, builds (Release) and runs earshot on the bundled
# Pepper sample clip, printing a short summary.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh run
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DEARSHOT_BUILD_TESTS=OFF -DEARSHOT_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build/release

mkdir -p build/out
build/release/tools/earshot features --kind gccfb data/samples/pepper_one_speaker.wav \
  --out build/out/pepper_one_speaker_gccfb.npy
