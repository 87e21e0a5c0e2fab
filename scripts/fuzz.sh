#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang (AddressSanitizer and
# UndefinedBehaviorSanitizer on, every library instrumented for coverage) and runs each
# for EARSHOT_FUZZ_SECONDS (default 30) from its committed seeds. Any crash, leak,
# sanitizer report, timeout or unexpected exception fails the run; the input that caused
# it is kept under build/fuzz/findings/<target>/ and named on stderr. Inputs that once
# crashed a target live in tests/fuzz/regressions/<target>/ and are run first. Each
# failure is also one line of build/fuzz/failures.txt (the sanitizer's verdict and the
# input, base64 when small), which scripts/test.sh puts into its closing summary: CI
# keeps only the end of the output.
#   scripts/fuzz.sh [target ...]     (default: all seven)
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${EARSHOT_FUZZ_SECONDS:-30}
all="model_file npy_file geometry_file evaluation_files audio_file config dataset_spec"
targets=${*:-$all}
build=build/fuzz

cmake --preset fuzz >/dev/null  # CMakePresets.json: clang, the sanitizers, build/fuzz
fuzzers=()
for target in $targets; do fuzzers+=("${target}_fuzzer"); done
cmake --build "$build" -j "$(nproc)" --target "${fuzzers[@]}"

failures=$build/failures.txt
rm -f "$failures"
# One line for the summary: target, the first verdict line of the log, the input.
record_failure() {  # target log input
  local verdict input_text=""
  verdict=$(grep -m1 -E "^SUMMARY: |ERROR: libFuzzer|^==[0-9]+==ERROR|runtime error|uncaught|Timeout|out-of-memory" "$2" ||
            echo "no sanitizer verdict; see $2")
  if [ -n "$3" ] && [ -f "$3" ]; then
    input_text="; input $3 ($(stat -c %s "$3") bytes)"
    [ "$(stat -c %s "$3")" -le 1024 ] && input_text+=", base64 $(base64 -w0 <"$3")"
  fi
  echo "fuzz $1: $verdict$input_text" >>"$failures"
}

export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# One target: its regressions, then the timed run; what it prints goes to its own file so
# that targets run side by side do not interleave. Fails (1) on any finding.
fuzz_one() {  # target
  local target=$1
  local seeds=tests/fuzz/corpus/$target
  [ -d "$seeds" ] || { echo "fuzz: no seed corpus $seeds" >&2; return 2; }
  # The run's corpus grows in a scratch copy; the committed seeds stay as they are.
  local work=$build/corpus/$target findings=$build/findings/$target
  rm -rf "$work" "$findings"
  mkdir -p "$work" "$findings"
  cp "$seeds"/* "$work"/
  # Every input that once crashed a target is run again first (tests/fuzz/regressions/).
  local regressions=tests/fuzz/regressions/$target
  if [ -d "$regressions" ] && ! "$build/tests/fuzz/${target}_fuzzer" "$regressions"/* \
      >"$build/$target-regressions.log" 2>&1; then
    tail -n 40 "$build/$target-regressions.log"
    echo "fuzz $target: a regression input of $regressions fails again"
    record_failure "$target" "$build/$target-regressions.log" ""
    return 1
  fi
  echo "=== fuzz $target: ${seconds} s"
  if ! "$build/tests/fuzz/${target}_fuzzer" "$work" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=2048 -max_len=131072 -artifact_prefix="$findings/" -print_final_stats=1 \
      >"$build/$target.log" 2>&1; then
    tail -n 40 "$build/$target.log"
    echo "fuzz $target: FAILED; the input is in $findings/:"
    ls "$findings"
    record_failure "$target" "$build/$target.log" "$(find "$findings" -type f | head -n 1)"
    return 1
  fi
  grep -E "stat::number_of_executed_units|cov:" "$build/$target.log" | tail -n 2
}

# Each fuzzer is one process on one core: as many run at once as there are cores, each
# still for its full time (7 targets x 30 s take 120 s of wall time on two cores).
status=0
running=()  # "pid:target"
finish() {  # waits for the oldest running target and prints what it said
  local entry=${running[0]}
  running=("${running[@]:1}")
  wait "${entry%%:*}" || status=1
  cat "$build/${entry#*:}.out" >&2
}
for target in $targets; do
  [ "${#running[@]}" -ge "$(nproc)" ] && finish
  fuzz_one "$target" >"$build/$target.out" 2>&1 &
  running+=("$!:$target")
done
while [ "${#running[@]}" -gt 0 ]; do finish; done
exit $status
