#pragma once
// The per-element arithmetic of the int8 scheme (int8_kernels.hpp), shared by the scalar
// reference and the tails of every SIMD kernel so that both round the same way. Kernel
// files are built with -ffp-contract=off: a fused multiply-add here would round
// differently from the SIMD paths' separate multiply and add.

#include <math.h>  // nearbyintf: the C library's, not an inline C++ overload

#include <cstdint>

#include "earshot/core/int8_kernels.hpp"

namespace earshot::kernels {
// Internal linkage on purpose: every kernel file compiles this with its own ISA flags, and
// one shared out-of-line copy (say, the AVX-512 one) must never serve the scalar path.
namespace {

// max first, then min, as the SIMD paths do (std::min/max avoided: see above).
inline float clamp(float v, float lo, float hi) {
  const float above = v < lo ? lo : v;
  return above > hi ? hi : above;
}

inline float dequantize_one(std::int32_t c, std::int32_t offset, float scale, float bias) {
  return static_cast<float>(c - offset) * scale + bias;
}

inline std::uint8_t requantize_one(std::int32_t c, std::int32_t offset, float scale, float bias,
                                   float output_inverse_scale) {
  const float y = dequantize_one(c, offset, scale, bias) * output_inverse_scale;
  return static_cast<std::uint8_t>(nearbyintf(clamp(y, 0.0f, static_cast<float>(kActivationMax))));
}

inline std::uint8_t quantize_input_one(float x, float inverse_scale) {
  constexpr float kLimit = static_cast<float>(kActivationMax - kInputZeroPoint);  // 63
  const float rounded = nearbyintf(clamp(x * inverse_scale, -kLimit, kLimit));
  return static_cast<std::uint8_t>(static_cast<int>(rounded) + kInputZeroPoint);
}

// The fine byte of quantize_input_two_steps (int8_kernels.hpp): the part of x that its
// coarse byte rounded away, in 126ths of a step.
inline std::uint8_t quantize_input_fine_one(float x, float inverse_scale) {
  constexpr float kLimit = static_cast<float>(kActivationMax - kInputZeroPoint);  // 63
  const float steps = clamp(x * inverse_scale, -kLimit, kLimit);
  const float residual = steps - nearbyintf(steps);  // exact: |residual| <= 0.5
  const float fine = nearbyintf(residual * static_cast<float>(kFineInputSteps));
  return static_cast<std::uint8_t>(static_cast<int>(fine) + kInputZeroPoint);
}

}  // namespace
}  // namespace earshot::kernels
