// The float dense layer for the build's baseline flags, and the table of every ISA.

#include <stdexcept>
#include <string>

#include "earshot/core/float_kernels.hpp"
#include "float_kernel_bodies.hpp"

namespace earshot {

const FloatKernels& scalar_float_kernels() {
  static const FloatKernels kernels{"scalar", kernels::dense_body};
  return kernels;
}

// Defined in float_kernels_<isa>.cpp when that file is part of the build.
const FloatKernels& sse41_float_kernels();
const FloatKernels& avx2_float_kernels();
const FloatKernels& avx512_float_kernels();
const FloatKernels& neon_float_kernels();

const FloatKernels& float_kernels(Isa isa) {
  switch (isa) {
    case Isa::scalar:
      return scalar_float_kernels();
#ifdef EARSHOT_KERNELS_SSE41
    case Isa::sse41:
      return sse41_float_kernels();
#endif
#ifdef EARSHOT_KERNELS_AVX2
    case Isa::avx2:
      return avx2_float_kernels();
#endif
#ifdef EARSHOT_KERNELS_AVX512
    case Isa::avx512:
      return avx512_float_kernels();
#endif
#ifdef EARSHOT_KERNELS_NEON
    case Isa::neon:
    case Isa::neon_dotprod:
      return neon_float_kernels();
#endif
    default:
      break;
  }
  throw std::invalid_argument(std::string("no float kernels for '") + to_string(isa) +
                              "' in this build");
}

}  // namespace earshot
