#!/usr/bin/env bash
# Installs, with apt-get, exactly the Debian 12 packages earshot needs. Idempotent:
# packages already present are left alone, and apt-get runs only when some are missing.
#
#   scripts/install-deps.sh run    # build and run earshot on this machine
#   scripts/install-deps.sh train  # also: training the networks (PyTorch, a fast BLAS, plots)
#   scripts/install-deps.sh test   # also: training, tests, benchmarks, i386 (Pepper) and arm64 cross builds
set -euo pipefail

mode=${1:-run}

run_packages=(
  build-essential cmake ninja-build pkg-config
  libfftw3-dev        # FFT (core)
  libeigen3-dev       # linear algebra of the baselines (core)
  libsndfile1-dev     # audio files (io)
  libtomlplusplus-dev # geometry and configuration files (io)
  libcli11-dev        # command line (tools, daemon)
  libsystemd-dev      # sd_notify (io)
  libasound2-dev      # ALSA capture (io)
  cyclonedds-dev cyclonedds-tools  # DDS publishing (io); idlc generates the types
  libsamplerate0-dev  # resampling speech to 48 kHz (simulator)
  espeak-ng           # synthetic speech sources (simulator)
  flite               # more synthetic voices (simulator)
)
train_packages=(
  python3-numpy python3-torch   # train/ (Debian's Python: /usr/bin/python3)
  libopenblas0-pthread          # takes over libblas.so.3: fp32 matrix products 20x faster
                                # than the reference BLAS a fresh Debian gives PyTorch
  libjemalloc2                  # an allocator that keeps freed pages: 4-5x faster
                                # training steps (train/earshot_train/allocator.py)
  python3-matplotlib            # learning curves (docs/TRAINING.md)
)
test_packages=(
  libgtest-dev libgmock-dev libbenchmark-dev
  qemu-user                                   # runs the cross-built tests
  systemd                                     # systemd-analyze verify of the unit
  valgrind                                    # instruction counts of the latency gate
  clang-format                                # the format check (.clang-format)
  ccache                                      # the package builds reuse the test builds' objects
  clang libclang-rt-14-dev                    # libFuzzer for scripts/fuzz.sh
  crossbuild-essential-i386 crossbuild-essential-arm64
  libfftw3-dev:i386 libsndfile1-dev:i386 libsystemd-dev:i386 libasound2-dev:i386 libgtest-dev:i386
  libgmock-dev:i386 cyclonedds-dev:i386 libsamplerate0-dev:i386
  libfftw3-dev:arm64 libsndfile1-dev:arm64 libsystemd-dev:arm64 libasound2-dev:arm64
  libgtest-dev:arm64 libgmock-dev:arm64 cyclonedds-dev:arm64
  libsamplerate0-dev:arm64
  lintian                                     # the .deb checks (scripts/package.sh)
  debootstrap                                 # fresh Debian 12 roots (scripts/check-packages.sh)
  qemu-user-static busybox-static             # the Pepper bundle in an empty root
  openssh-server openssh-client               # scripts/deploy.sh against a loopback sshd
)

case "$mode" in
  run) packages=("${run_packages[@]}") ;;
  train) packages=("${run_packages[@]}" "${train_packages[@]}") ;;
  test) packages=("${run_packages[@]}" "${train_packages[@]}" "${test_packages[@]}") ;;
  *) echo "usage: $0 run|train|test" >&2; exit 2 ;;
esac

sudo=()
if [ "$(id -u)" -ne 0 ]; then sudo=(sudo); fi

if [ "$mode" = test ]; then
  # Target libraries for the cross builds come from Debian's multiarch packages.
  for arch in i386 arm64; do
    if ! dpkg --print-foreign-architectures | grep -qx "$arch"; then
      "${sudo[@]}" dpkg --add-architecture "$arch"
    fi
  done
fi

native=$(dpkg --print-architecture)
is_installed() {  # package[:arch]; an unqualified name means the native architecture
  local p=$1
  case "$p" in *:*) ;; *) p="$p:$native" ;; esac
  # Architecture-independent packages ("all") answer only to their bare name.
  [ "$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null)" = installed ] ||
    [ "$(dpkg-query -W -f='${db:Status-Status} ${Architecture}' "${p%%:*}" 2>/dev/null)" = \
      "installed all" ]
}

missing=()
for p in "${packages[@]}"; do
  is_installed "$p" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages for '$mode' are installed"
  exit 0
fi
echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}"
"${sudo[@]}" apt-get -o DPkg::Lock::Timeout=300 update -qq
DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get -o DPkg::Lock::Timeout=300 install -y -qq \
  --no-install-recommends \
  "${missing[@]}" >/dev/null
echo "install-deps: done"
