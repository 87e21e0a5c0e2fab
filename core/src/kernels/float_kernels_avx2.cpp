// The float dense layer compiled for avx2 (float_kernel_bodies.hpp).
#if !defined(__AVX2__) || !defined(__FMA__)
#error "float_kernels_avx2.cpp must be built with -mavx2 -mfma (see core/CMakeLists.txt)"
#endif

#include "earshot/core/float_kernels.hpp"
#include "float_kernel_bodies.hpp"

namespace earshot {

const FloatKernels& avx2_float_kernels() {
  static const FloatKernels kernels{"avx2", kernels::dense_body};
  return kernels;
}

}  // namespace earshot
