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
#   6. every parser of untrusted input under libFuzzer, 30 s each (scripts/fuzz.sh).
# Set EARSHOT_TEST_TARGETS="host pepper aarch64 tsan asan fuzz" (any subset) to run fewer.
set -euo pipefail
cd "$(dirname "$0")/.."

targets=${EARSHOT_TEST_TARGETS:-host pepper aarch64 tsan asan fuzz}
jobs=$(nproc)
scripts/install-deps.sh test

passed=0
failed=0
summary=()

run_ctest() {  # name build_dir [ctest args...]
  local name=$1 dir=$2 log="$2/ctest.log" status=0
  shift 2
  # qemu can hang forever on a bad binary: a hard limit per test.
  (cd "$dir" && ctest --output-on-failure -j "$jobs" --timeout 300 "$@") 2>&1 | tee "$log" ||
    status=1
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

configure_and_build() {  # build_dir [cmake args...]
  local dir=$1
  shift
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DEARSHOT_WERROR=ON "$@" \
    >/dev/null
  cmake --build "$dir" -j "$jobs"
}

status=0
for target in $targets; do
  echo "=== $target"
  case "$target" in
    host)
      # The code's format first: a cheap check that needs no build.
      run_check format scripts/check-format.sh || status=1
      configure_and_build build/host
      run_ctest host build/host || status=1
      # The benchmarks must run; their times are for docs/PERFORMANCE.md, not a verdict.
      build/host/tests/earshot_features_bench --benchmark_min_time=0.05 || status=1
      build/host/tests/earshot_baselines_bench --benchmark_min_time=0.05 || status=1
      build/host/tests/earshot_networks_bench --benchmark_min_time=0.05 || status=1
      build/host/tests/earshot_peak_bench --benchmark_min_time=0.05 || status=1
      ;;
    pepper)
      configure_and_build build/pepper -DCMAKE_TOOLCHAIN_FILE=toolchains/pepper-atom.cmake \
        -DEARSHOT_BUILD_BENCHMARKS=OFF
      run_ctest pepper build/pepper || status=1
      scripts/check-pepper-binaries.sh --self-test || status=1
      scripts/check-pepper-binaries.sh build/pepper || status=1
      ;;
    aarch64)
      configure_and_build build/aarch64 -DCMAKE_TOOLCHAIN_FILE=toolchains/aarch64-linux-gnu.cmake \
        -DEARSHOT_BUILD_BENCHMARKS=OFF
      run_ctest aarch64 build/aarch64 || status=1
      ;;
    tsan)
      # The ring and the daemon's threads (earshotd itself is built with TSan here).
      configure_and_build build/tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DEARSHOT_BUILD_TOOLS=OFF \
        -DEARSHOT_BUILD_BENCHMARKS=OFF -DCMAKE_CXX_FLAGS="-fsanitize=thread" \
        -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread"
      # Cyclone's libddsc is not instrumented: its own lock-free internals look like races
      # to TSan (tests/tsan.supp); our code around it is still checked.
      export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$PWD/tests/tsan.supp"
      run_ctest tsan build/tsan -L threads || status=1
      ;;
    asan)
      # Leaks, out-of-bounds, use-after-free and undefined behaviour: every report is fatal.
      configure_and_build build/asan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DEARSHOT_BUILD_BENCHMARKS=OFF -DEARSHOT_SANITIZE=address,undefined
      export ASAN_OPTIONS="detect_leaks=1 abort_on_error=0 strict_string_checks=1"
      export UBSAN_OPTIONS="print_stacktrace=1 halt_on_error=1"
      run_ctest asan build/asan || status=1
      ;;
    fuzz)
      # Findings, if any, are under build/fuzz/findings/.
      run_check fuzz scripts/fuzz.sh || status=1
      ;;
    *) echo "unknown target '$target' (expected host, pepper, aarch64, tsan, asan, fuzz)" >&2
       exit 2 ;;
  esac
done

echo
printf '%s\n' "${summary[@]}"
[ $status -eq 0 ] || echo "some checks FAILED (see above)"
echo "$passed passed, $failed failed"
exit $status
