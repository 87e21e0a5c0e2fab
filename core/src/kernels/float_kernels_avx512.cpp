// The float dense layer compiled for avx512 (float_kernel_bodies.hpp).
#if !defined(__AVX512F__)
#error "float_kernels_avx512.cpp must be built with -mavx512f (see core/CMakeLists.txt)"
#endif

#include "earshot/core/float_kernels.hpp"
#include "float_kernel_bodies.hpp"

namespace earshot {

const FloatKernels& avx512_float_kernels() {
  static const FloatKernels kernels{"avx512", kernels::dense_body};
  return kernels;
}

}  // namespace earshot
