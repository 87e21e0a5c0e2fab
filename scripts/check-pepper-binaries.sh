#!/usr/bin/env bash
# Checks the Pepper (i686, Silvermont) binaries of a build folder:
#  - no AVX/AVX-512 code: qemu runs AVX even when emulating a CPU without it, so the
#    tests alone cannot catch it. Any VEX/EVEX-encoded instruction (mnemonics v*, ymm,
#    zmm or mask registers) fails the check.
#  - reports the newest GLIBC symbol version the binaries need (Pepper's NAOqi OS is
#    older than Debian 12), into <build>/glibc-report.txt.
#
#   scripts/check-pepper-binaries.sh build/pepper
#   scripts/check-pepper-binaries.sh --self-test   # proves the AVX check can fail
set -euo pipefail

objdump=i686-linux-gnu-objdump

vex_instructions() {  # file -> the offending disassembly lines
  "$objdump" -d --no-show-raw-insn "$1" |
    awk '$2 ~ /^v/ && $2 !~ /^ver[rw]$/ || /%[yz]mm[0-9]|%k[0-7]/' || true
}

if [ "${1:-}" = --self-test ]; then
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  printf 'float f(float*a,float*b){float s=0;for(int i=0;i<64;++i)s+=a[i]*b[i];return s;}\n' \
    >"$tmp/k.c"
  i686-linux-gnu-gcc -O3 -march=silvermont -c "$tmp/k.c" -o "$tmp/sse.o"
  i686-linux-gnu-gcc -O3 -march=haswell -c "$tmp/k.c" -o "$tmp/avx.o"
  [ -z "$(vex_instructions "$tmp/sse.o")" ] || { echo "self-test: false alarm on SSE code"; exit 1; }
  [ -n "$(vex_instructions "$tmp/avx.o")" ] || { echo "self-test: AVX code not caught"; exit 1; }
  echo "check-pepper-binaries: self-test passed (AVX caught, SSE clean)"
  exit 0
fi

build=${1:?usage: $0 BUILD_DIR | --self-test}
mapfile -t binaries < <(find "$build" -path '*/CMakeFiles' -prune -o \
                          -type f \( -perm -u+x -o -name '*.so*' \) \
                          -exec sh -c 'head -c 4 "$1" | grep -q ELF' _ {} \; -print | sort)
[ ${#binaries[@]} -gt 0 ] || { echo "no ELF binaries under $build" >&2; exit 1; }

status=0
report="$build/glibc-report.txt"
: >"$report"
for b in "${binaries[@]}"; do
  machine=$(i686-linux-gnu-readelf -h "$b" | awk -F: '/Machine/ {gsub(/^ +/, "", $2); print $2}')
  [ "$machine" = "Intel 80386" ] || continue
  bad=$(vex_instructions "$b")
  if [ -n "$bad" ]; then
    echo "FAIL: $b contains AVX/VEX instructions (Pepper's Atom has none):"
    echo "$bad" | head -5
    status=1
  fi
  newest=$("$objdump" -T "$b" | grep -o 'GLIBC_[0-9.]*' | sort -Vu | tail -1)
  needs=$("$objdump" -T "$b" | awk '/GLIBC_2\.(1[8-9]|[2-9][0-9])/ {print $(NF-1) " " $NF}' |
          sort -Vu | tr '\n' ' ')
  cpp_runtime=$(i686-linux-gnu-readelf -d "$b" | grep -cE 'libstdc\+\+|libgcc_s' || true)
  printf '%s: newest %s; libstdc++/libgcc_s dynamic: %s; symbols newer than 2.17: %s\n' \
    "${b#"$build"/}" "${newest:-none}" "$([ "$cpp_runtime" -eq 0 ] && echo no || echo YES)" \
    "$needs" >>"$report"
done
overall=$(grep -o 'newest GLIBC_[0-9.]*' "$report" | awk '{print $2}' | sort -Vu | tail -1)
echo "check-pepper-binaries: ${#binaries[@]} ELF files, AVX check $([ $status -eq 0 ] && echo passed || echo FAILED)"
echo "check-pepper-binaries: newest GLIBC symbol version needed: ${overall:-none} (details: $report)"
if grep -q 'dynamic: YES' "$report"; then
  echo "FAIL: some Pepper binaries link libstdc++/libgcc_s dynamically"; status=1
fi
exit $status
