#pragma once
// The float reference networks' one hot loop, a dense layer over columns, behind a table
// per instruction set: the same plain loops compiled with each ISA's flags (and the
// compiler's auto-vectorization), so that int8 and float can be compared on the same
// instruction set. Kernels never allocate and never throw.

#include <cstddef>

#include "earshot/core/isa.hpp"

namespace earshot {

struct FloatKernels {
  const char* name;
  // y[o][n] = bias[o] + sum_k w[o][k] x[k][n] (ReLU'd if relu) for o < out, n < columns;
  // w [out][in], x [in][columns], y [out][columns].
  void (*dense)(const float* w, const float* bias, std::size_t out, std::size_t in, const float* x,
                std::size_t columns, float* y, bool relu);
};

const FloatKernels& scalar_float_kernels();
// neon-dotprod shares neon's; throws std::invalid_argument when not compiled in.
const FloatKernels& float_kernels(Isa isa);

}  // namespace earshot
