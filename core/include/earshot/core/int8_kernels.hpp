#pragma once
// The int8 kernels of the quantized networks (docs/QUANTIZATION.md), one table per
// instruction set, all bit-identical to the scalar reference.
//
// The scheme, fixed so that no path can saturate: weights are int8 in [-127, 127];
// activations are unsigned bytes in [0, 127] (7 bits: the largest sum of two products
// pmaddubsw forms, 2 * 127 * 127 = 32258, fits its int16 lanes). The network input is
// shifted by a zero point of 64; after a ReLU the zero point is 0. Sums are exact int32.
// Kernels never allocate, never throw and touch only the memory they are given.

#include <cstddef>
#include <cstdint>

#include "earshot/core/isa.hpp"

namespace earshot {

inline constexpr int kActivationMax = 127;
inline constexpr int kInputZeroPoint = 64;  // network input: q = round(x / s) + 64, |round| <= 63

struct Int8Kernels {
  const char* name;
  // Weights are packed in panels of row_block rows; each panel holds groups of 4 depth
  // values per row: panel[(k / 4) * row_block * 4 + row * 4 + k % 4].
  std::size_t row_block;

  // Packs w [rows][depth] (row-major) into packed_weight_bytes(rows, depth) bytes,
  // zero-filling the rows and depth beyond the matrix.
  void (*pack_weights)(const std::int8_t* w, std::size_t rows, std::size_t depth,
                       std::int8_t* packed);

  // c[n * ldc + o] = sum_{k < depth} w[o][k] * x[n * ldx + k] for o < rows, n < columns.
  // Reads the depth rounded up to 4 bytes of each column: the bytes past `depth`
  // meet zero weights, but must be readable (activation buffers carry slack).
  void (*gemm)(const std::int8_t* packed, std::size_t rows, std::size_t depth,
               const std::uint8_t* x, std::size_t ldx, std::size_t columns, std::int32_t* c,
               std::size_t ldc);

  // A ReLU layer's output, requantized: with y = float(c[i] - offset[i]) * scale[i] + bias[i],
  // q[i] = nearbyint(clamp(y * output_inverse_scale, 0, 127)).
  void (*requantize)(const std::int32_t* c, const std::int32_t* offset, const float* scale,
                     const float* bias, std::size_t n, float output_inverse_scale, std::uint8_t* q);

  // The last layer's output in float: y[i] = float(c[i] - offset[i]) * scale[i] + bias[i].
  void (*dequantize)(const std::int32_t* c, const std::int32_t* offset, const float* scale,
                     const float* bias, std::size_t n, float* y);

  // The network input: q[i] = nearbyint(clamp(x[i] * inverse_scale, -63, 63)) + 64.
  void (*quantize_input)(const float* x, std::size_t n, float inverse_scale, std::uint8_t* q);
};

// A network input whose values mostly lie far below its largest (MLP-GCC's plain GCC-PHAT:
// the median about one 6-bit step) is quantized in two bytes: with u = clamp(x * inverse_scale,
// -63, 63), coarse = nearbyint(u) + 64 (quantize_input's byte) and fine =
// nearbyint((u - nearbyint(u)) * 126) + 64, so that 126 * (coarse - 64) + (fine - 64) is x in
// steps of s / 126 (about 14 bits). Two GEMM columns of the same weights, summed in int32.
inline constexpr int kFineInputSteps = 126;
void quantize_input_two_steps(const float* x, std::size_t n, float inverse_scale,
                              std::uint8_t* coarse, std::uint8_t* fine);

inline std::size_t round_up(std::size_t n, std::size_t multiple) {
  return (n + multiple - 1) / multiple * multiple;
}
inline std::size_t packed_weight_bytes(const Int8Kernels& kernels, std::size_t rows,
                                       std::size_t depth) {
  return round_up(rows, kernels.row_block) * round_up(depth, 4);
}

// Plain loops on plain (unpacked: row_block 1... see int8_kernels_scalar.cpp) weights.
const Int8Kernels& scalar_int8_kernels();
// The table of an ISA; throws std::invalid_argument when it is not compiled in.
const Int8Kernels& int8_kernels(Isa isa);

}  // namespace earshot
