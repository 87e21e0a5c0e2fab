#!/usr/bin/env bash
# One command from a fresh Debian 12 machine to a passing test suite: installs what is
# needed, then builds and tests
#   1. the format of the C++ files (.clang-format), then the host build (x86-64): every
#      suite, plus a short run of the benchmarks;
#   2. the Pepper build (32-bit x86, Silvermont, toolchains/pepper-atom.cmake) under
#      qemu-i386, plus the no-AVX and GLIBC checks of its binaries;
#   3. the aarch64 build (toolchains/aarch64-linux-gnu.cmake) under qemu-aarch64;
#   4. the lock-free and threaded code under ThreadSanitizer (host);
#   5. the whole host suite under AddressSanitizer and UndefinedBehaviorSanitizer (the
#      binaries the tests start are instrumented too; any report fails the test);
#   6. every parser of untrusted input under libFuzzer, 30 s each (scripts/fuzz.sh);
#   7. the release packages (scripts/package.sh: the amd64, i386 and arm64 .debs and the
#      bundles), each .deb installed, run and purged in a fresh Debian 12 root, the Pepper
#      bundle run in an empty root, and scripts/deploy.sh against a loopback sshd
#      (scripts/check-packages.sh; root only).
# Set EARSHOT_TEST_TARGETS="host pepper aarch64 tsan asan fuzz packages" (any subset) to
# run fewer.
set -euo pipefail
cd "$(dirname "$0")/.."

targets=${EARSHOT_TEST_TARGETS:-host pepper aarch64 tsan asan fuzz packages}
jobs=$(nproc)
scripts/install-deps.sh test

# Every compile goes through ccache, its cache inside the build folder. The package builds
# (scripts/package.sh) compile the same sources with the same flags as the host, Pepper and
# aarch64 builds, so they take their objects from the cache instead of compiling everything
# a second time; base_dir makes the commands of build/host and build/package-amd64 alike.
export CCACHE_DIR="$PWD/build/ccache" CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
export CCACHE_MAXSIZE=${CCACHE_MAXSIZE:-8G}
export CMAKE_C_COMPILER_LAUNCHER=ccache CMAKE_CXX_COMPILER_LAUNCHER=ccache

passed=0
failed=0
summary=()

# Builds and tests go through CMakePresets.json: the same settings a user gets from
# `cmake --preset NAME`; the test presets carry the per-test time limit (qemu can hang
# forever on a bad binary), the sanitizers' options and the TSan label.
run_ctest() {  # preset: build/<preset>
  local name=$1 log="build/$1/ctest.log" status=0
  ctest --preset "$name" -j "$jobs" 2>&1 | tee "$log" || status=1
  local total fails
  total=$(sed -n 's/.*tests passed, \([0-9]*\) tests failed out of \([0-9]*\).*/\2/p' "$log")
  fails=$(sed -n 's/.*tests passed, \([0-9]*\) tests failed out of \([0-9]*\).*/\1/p' "$log")
  total=${total:-0}
  fails=${fails:-1}
  passed=$((passed + total - fails))
  failed=$((failed + fails))
  summary+=("$name: $((total - fails)) of $total tests passed")
  return $status
}

run_check() {  # name command...: a check that is one verdict, not a ctest suite
  local name=$1
  shift
  if "$@"; then
    passed=$((passed + 1))
    summary+=("$name: passed")
  else
    failed=$((failed + 1))
    summary+=("$name: FAILED")
    return 1
  fi
}

configure_and_build() {  # preset: build/<preset>
  cmake --preset "$1" >/dev/null
  cmake --build --preset "$1" -j "$jobs"
}

status=0
timings=()
for target in $targets; do
  echo "=== $target"
  started=$SECONDS
  case "$target" in
    host)
      # The code's format first: a cheap check that needs no build.
      run_check format scripts/check-format.sh || status=1
      configure_and_build host
      run_ctest host || status=1
      # The benchmarks must run; their times are for docs/PERFORMANCE.md, not a verdict.
      build/host/tests/earshot_features_bench --benchmark_min_time=0.05 || status=1
      build/host/tests/earshot_baselines_bench --benchmark_min_time=0.05 || status=1
      build/host/tests/earshot_average_bench --benchmark_min_time=0.05 || status=1
      build/host/tests/earshot_networks_bench --benchmark_min_time=0.05 || status=1
      build/host/tests/earshot_peak_bench --benchmark_min_time=0.05 || status=1
      ;;
    pepper)
      configure_and_build pepper
      run_ctest pepper || status=1
      scripts/check-pepper-binaries.sh --self-test || status=1
      scripts/check-pepper-binaries.sh build/pepper || status=1
      ;;
    aarch64)
      configure_and_build aarch64
      run_ctest aarch64 || status=1
      ;;
    tsan)
      # The ring and the daemon's threads (earshotd itself is built with TSan here): the
      # build preset builds only the suites that hold tests labelled threads.
      configure_and_build tsan
      # Cyclone's libddsc is not instrumented: its own lock-free internals look like races
      # to TSan (tests/tsan.supp, named in the tsan test preset); our code is still checked.
      run_ctest tsan || status=1
      ;;
    asan)
      # Leaks, out-of-bounds, use-after-free and undefined behaviour: every report is fatal
      # (ASAN_OPTIONS and UBSAN_OPTIONS in the asan test preset). Built -O1 -g1 (the
      # optimization ASan's authors suggest, and line tables for the reports): half the
      # compile time of -O2 -g (music_localizers.cpp: 72 s -> 34 s).
      configure_and_build asan
      run_ctest asan || status=1
      ;;
    fuzz)
      # Findings, if any, are under build/fuzz/findings/.
      if ! run_check fuzz scripts/fuzz.sh; then
        status=1
        # What failed, in the summary: CI keeps only the end of the output.
        if [ -f build/fuzz/failures.txt ]; then
          while IFS= read -r line; do summary+=("  $line"); done <build/fuzz/failures.txt
        fi
      fi
      ;;
    packages)
      run_check packages-build scripts/package.sh || status=1
      run_check packages-install \
        scripts/check-packages.sh bundle deb-amd64 deb-i386 deb-arm64 deploy || status=1
      ;;
    *) echo "unknown target '$target' (expected host, pepper, aarch64, tsan, asan, fuzz," \
         "packages)" >&2
       exit 2 ;;
  esac
  timings+=("$target $((SECONDS - started)) s")
done

echo
printf '%s\n' "${summary[@]}"
# Where CI's time goes (it has 90 minutes for all of this).
echo "time per target: $(IFS=,; echo "${timings[*]}" | sed 's/,/, /g'); total ${SECONDS} s"
[ $status -eq 0 ] || echo "some checks FAILED (see above)"
echo "$passed passed, $failed failed"
exit $status
