// The scalar int8 reference: plain loops over weights "packed" one row per panel (each
// row padded to a multiple of 4 depth values), the same integer maths as every SIMD path.

#include <stdexcept>
#include <string>

#include "earshot/core/int8_kernels.hpp"
#include "int8_scalar_ops.hpp"

namespace earshot {

namespace {

void pack_weights_scalar(const std::int8_t* w, std::size_t rows, std::size_t depth,
                         std::int8_t* packed) {
  const std::size_t depth4 = round_up(depth, 4);
  for (std::size_t o = 0; o < rows; ++o) {
    for (std::size_t k = 0; k < depth4; ++k)
      packed[o * depth4 + k] = k < depth ? w[o * depth + k] : 0;
  }
}

void gemm_scalar(const std::int8_t* packed, std::size_t rows, std::size_t depth,
                 const std::uint8_t* x, std::size_t ldx, std::size_t columns, std::int32_t* c,
                 std::size_t ldc) {
  const std::size_t depth4 = round_up(depth, 4);
  for (std::size_t n = 0; n < columns; ++n) {
    const std::uint8_t* column = x + n * ldx;
    for (std::size_t o = 0; o < rows; ++o) {
      const std::int8_t* w = packed + o * depth4;
      std::int32_t sum = 0;
      for (std::size_t k = 0; k < depth; ++k) sum += std::int32_t{w[k]} * std::int32_t{column[k]};
      c[n * ldc + o] = sum;
    }
  }
}

void requantize_scalar(const std::int32_t* c, const std::int32_t* offset, const float* scale,
                       const float* bias, std::size_t n, float output_inverse_scale,
                       std::uint8_t* q) {
  for (std::size_t i = 0; i < n; ++i) {
    q[i] = kernels::requantize_one(c[i], offset[i], scale[i], bias[i], output_inverse_scale);
  }
}

void dequantize_scalar(const std::int32_t* c, const std::int32_t* offset, const float* scale,
                       const float* bias, std::size_t n, float* y) {
  for (std::size_t i = 0; i < n; ++i)
    y[i] = kernels::dequantize_one(c[i], offset[i], scale[i], bias[i]);
}

void quantize_input_scalar(const float* x, std::size_t n, float inverse_scale, std::uint8_t* q) {
  for (std::size_t i = 0; i < n; ++i) q[i] = kernels::quantize_input_one(x[i], inverse_scale);
}

}  // namespace

// Scalar on every ISA: 306 values a frame, next to a GEMM of 306 x 1000.
void quantize_input_two_steps(const float* x, std::size_t n, float inverse_scale,
                              std::uint8_t* coarse, std::uint8_t* fine) {
  for (std::size_t i = 0; i < n; ++i) {
    coarse[i] = kernels::quantize_input_one(x[i], inverse_scale);
    fine[i] = kernels::quantize_input_fine_one(x[i], inverse_scale);
  }
}

const Int8Kernels& scalar_int8_kernels() {
  static const Int8Kernels kernels{"scalar",
                                   1,
                                   pack_weights_scalar,
                                   gemm_scalar,
                                   requantize_scalar,
                                   dequantize_scalar,
                                   quantize_input_scalar};
  return kernels;
}

}  // namespace earshot
