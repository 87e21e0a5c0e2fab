#pragma once
// The float dense layer of float_kernels.hpp, compiled once per instruction set by
// float_kernels_<isa>.cpp (internal linkage: see int8_scalar_ops.hpp).

#include <cstddef>

namespace earshot::kernels {
namespace {

inline void dense_body(const float* w, const float* bias, std::size_t out, std::size_t in,
                       const float* x, std::size_t columns, float* y, bool relu) {
  for (std::size_t o = 0; o < out; ++o) {
    const float* wo = w + o * in;
    float* row = y + o * columns;
    if (columns == 1) {
      // Eight partial sums: independent chains the compiler can keep in vector lanes.
      float s[8] = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
      std::size_t k = 0;
      for (; k + 8 <= in; k += 8) {
        for (std::size_t j = 0; j < 8; ++j) s[j] += wo[k + j] * x[k + j];
      }
      for (; k < in; ++k) s[0] += wo[k] * x[k];
      row[0] = bias[o] + (((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7])));
    } else {
      for (std::size_t n = 0; n < columns; ++n) row[n] = bias[o];
      for (std::size_t k = 0; k < in; ++k) {
        const float wk = wo[k];
        const float* xk = x + k * columns;
        for (std::size_t n = 0; n < columns; ++n) row[n] += wk * xk[n];
      }
    }
    if (relu) {
      for (std::size_t n = 0; n < columns; ++n) row[n] = row[n] > 0.0f ? row[n] : 0.0f;
    }
  }
}

}  // namespace
}  // namespace earshot::kernels
