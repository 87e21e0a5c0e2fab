// The float dense layer for the build's baseline flags (the ISA table: kernel_dispatch.cpp).

#include <stdexcept>
#include <string>

#include "earshot/core/float_kernels.hpp"
#include "float_kernel_bodies.hpp"

namespace earshot {

const FloatKernels& scalar_float_kernels() {
  static const FloatKernels kernels{"scalar", kernels::dense_body};
  return kernels;
}

}  // namespace earshot
