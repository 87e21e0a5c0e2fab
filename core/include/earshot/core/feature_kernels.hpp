#pragma once
// The hot loops of GCC-PHAT and GCCFB behind a table of function pointers, one table per
// instruction set (core/src/kernels/feature_kernels_<isa>.cpp), the scalar one the reference.
// Kernels never allocate, never throw and touch only the memory they are given.

#include <complex>
#include <cstddef>

#include "earshot/core/isa.hpp"
#include "earshot/core/mel_filterbank.hpp"
#include "earshot/core/steering_table.hpp"

namespace earshot {

struct FeatureKernels {
  const char* name;

  // p = x_i conj(x_j) / |x_i conj(x_j)| for n bins, split into real and imaginary
  // parts; p = 0 where the product is zero (digital silence).
  void (*phat_cross_spectrum)(const std::complex<float>* x_i, const std::complex<float>* x_j,
                              std::size_t n, float* p_re, float* p_im);

  // For every band b and delay tau = -D..D (D = steering.delay_count() - 1):
  //   out[b * (2D+1) + tau + D] = sum_k w_b(k) Re(p(k) exp(-2 pi i k tau / N)).
  void (*gccfb_steered_sums)(const float* p_re, const float* p_im, const MelFilterbank& bands,
                             const SteeringTable& steering, float* out);
};

// The reference implementation: plain loops, the baseline for every other ISA.
const FeatureKernels& scalar_feature_kernels();
// The table of an ISA (neon-dotprod shares neon's); throws std::invalid_argument when it
// is not compiled in.
const FeatureKernels& feature_kernels(Isa isa);

}  // namespace earshot
