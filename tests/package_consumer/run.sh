#!/usr/bin/env bash
# Installs the build under test into a scratch prefix and builds and runs the consumer
# project of this folder against it, as a downstream user would:
#   tests/package_consumer/run.sh BUILD_DIR SCRATCH_DIR
set -euo pipefail
build=$1
scratch=$2
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$scratch"
cmake --install "$build" --prefix "$scratch/prefix" --component development >/dev/null
test -f "$scratch/prefix/lib/cmake/earshot/earshotConfig.cmake" ||
  test -n "$(find "$scratch/prefix" -name earshotConfig.cmake)" ||
  { echo "no earshotConfig.cmake under $scratch/prefix" >&2; exit 1; }
cmake -S "$here" -B "$scratch/consumer" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$scratch/prefix" >/dev/null
cmake --build "$scratch/consumer" >/dev/null
"$scratch/consumer/consumer"
