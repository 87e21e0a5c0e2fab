// The float dense layer compiled for neon (float_kernel_bodies.hpp).
#if !defined(__ARM_NEON)
#error "float_kernels_neon.cpp must be built with aarch64 (see core/CMakeLists.txt)"
#endif

#include "earshot/core/float_kernels.hpp"
#include "float_kernel_bodies.hpp"

namespace earshot {

const FloatKernels& neon_float_kernels() {
  static const FloatKernels kernels{"neon", kernels::dense_body};
  return kernels;
}

}  // namespace earshot
