// The float dense layer compiled for sse41 (float_kernel_bodies.hpp).
#if !defined(__SSE4_1__)
#error "float_kernels_sse41.cpp must be built with -mssse3 -msse4.1 (see core/CMakeLists.txt)"
#endif

#include "earshot/core/float_kernels.hpp"
#include "float_kernel_bodies.hpp"

namespace earshot {

const FloatKernels& sse41_float_kernels() {
  static const FloatKernels kernels{"sse41", kernels::dense_body};
  return kernels;
}

}  // namespace earshot
