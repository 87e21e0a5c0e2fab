#pragma once
// The per-bin PHAT formula, shared by the scalar reference and the tails of every SIMD
// feature kernel (internal linkage: see int8_scalar_ops.hpp).

#include <math.h>  // sqrtf: the C library's, not an inline C++ overload

namespace earshot::kernels {
namespace {

// a, b: one complex bin each (real, imaginary). p = a conj(b) / |a conj(b)|.
inline void phat_one(const float* a, const float* b, float* re, float* im) {
  const float cr = a[0] * b[0] + a[1] * b[1];
  const float ci = a[1] * b[0] - a[0] * b[1];
  const float magnitude = sqrtf(cr * cr + ci * ci);
  // A zero (or underflowed) product has no phase: leave the bin out.
  const float inverse = magnitude > 0.0f ? 1.0f / magnitude : 0.0f;
  *re = cr * inverse;
  *im = ci * inverse;
}

}  // namespace
}  // namespace earshot::kernels
