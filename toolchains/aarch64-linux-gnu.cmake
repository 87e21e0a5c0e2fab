# Cross build for 64-bit ARM Linux (robots and boards with a Cortex-A CPU).
#
#   cmake -S . -B build-aarch64 -DCMAKE_TOOLCHAIN_FILE=toolchains/aarch64-linux-gnu.cmake
#
# Compilers: Debian's crossbuild-essential-arm64. Target libraries: Debian multiarch
# :arm64 packages (scripts/install-deps.sh test). Tests run under qemu-aarch64 with the
# multiarch libc6:arm64 (/lib/ld-linux-aarch64.so.1): with the cross toolchain's own
# libc (-L /usr/aarch64-linux-gnu) qemu hangs as soon as a test starts a thread.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
set(EARSHOT_CROSS_TRIPLE aarch64-linux-gnu)
include(${CMAKE_CURRENT_LIST_DIR}/debian-multiarch.cmake)

set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64)
