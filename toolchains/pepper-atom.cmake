# Cross build for the Pepper robot's head: 32-bit x86 userland on an Intel Atom
# (Silvermont, E3845): SSE up to 4.2 and SSSE3, no AVX.
#
#   cmake -S . -B build-pepper -DCMAKE_TOOLCHAIN_FILE=toolchains/pepper-atom.cmake
#
# Compilers: Debian's crossbuild-essential-i386 (i686-linux-gnu-g++, already 32-bit).
# Target libraries: Debian multiarch :i386 packages (scripts/install-deps.sh cross).
# Tests run under qemu-i386 with the multiarch libc6:i386: this kernel cannot run
# 32-bit binaries itself, and qemu with the cross toolchain's own libc hangs at the
# first pthread_create.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR i686)
set(CMAKE_LIBRARY_ARCHITECTURE i386-linux-gnu)
set(EARSHOT_CROSS_TRIPLE i686-linux-gnu)
include(${CMAKE_CURRENT_LIST_DIR}/debian-multiarch.cmake)

# -m32 is implied by the i686 compiler; -mfpmath=sse keeps float maths off the x87.
set(CMAKE_C_FLAGS_INIT "-m32 -march=silvermont -mtune=silvermont -mfpmath=sse")
set(CMAKE_CXX_FLAGS_INIT "-m32 -march=silvermont -mtune=silvermont -mfpmath=sse")

# The target fixes the SIMD kernels: SSE4.1 only (no AVX on the Atom).
set(EARSHOT_KERNEL_ISAS sse41 CACHE STRING "" FORCE)

# NAOqi OS is older than Debian 12: carry libstdc++ and libgcc inside the binaries.
set(EARSHOT_STATIC_RUNTIME ON CACHE BOOL "" FORCE)

# ctest and gtest_discover_tests run every test binary through qemu.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-i386)
