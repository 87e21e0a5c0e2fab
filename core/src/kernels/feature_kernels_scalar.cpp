#include <stdexcept>
#include <string>

#include "earshot/core/feature_kernels.hpp"
#include "feature_scalar_ops.hpp"

namespace earshot {

namespace {

void phat_cross_spectrum_scalar(const std::complex<float>* x_i, const std::complex<float>* x_j,
                                std::size_t n, float* p_re, float* p_im) {
  // std::complex<float> is two floats, real first (the standard guarantees the layout).
  const float* a = reinterpret_cast<const float*>(x_i);
  const float* b = reinterpret_cast<const float*>(x_j);
  for (std::size_t k = 0; k < n; ++k) kernels::phat_one(a + 2 * k, b + 2 * k, p_re + k, p_im + k);
}

void gccfb_steered_sums_scalar(const float* p_re, const float* p_im, const MelFilterbank& bank,
                               const SteeringTable& steering, float* out) {
  // Re(p e^{-i w t}) = p_re cos(w t) + p_im sin(w t). cos is even and sin odd in t, so
  // accumulate both halves for t >= 0 and combine: g(+t) = A + B, g(-t) = A - B.
  constexpr std::size_t kMaxHalf = 256;
  const std::size_t half = steering.delay_count();
  const std::size_t max_delay = half - 1;
  const std::size_t delays = 2 * max_delay + 1;
  const float* weights = bank.weights().data();
  float cos_sum[kMaxHalf];
  float sin_sum[kMaxHalf];
  for (std::size_t b = 0; b < bank.band_count(); ++b) {
    const MelBand& band = bank.bands()[b];
    for (std::size_t t = 0; t < half; ++t) cos_sum[t] = sin_sum[t] = 0.0f;
    for (std::size_t n = 0; n < band.bin_count; ++n) {
      const std::size_t k = band.first_bin + n;
      const float w = weights[band.weight_offset + n];
      const float wr = w * p_re[k];
      const float wi = w * p_im[k];
      const float* c = steering.cos_row(k);
      const float* s = steering.sin_row(k);
      for (std::size_t t = 0; t < half; ++t) {
        cos_sum[t] += wr * c[t];
        sin_sum[t] += wi * s[t];
      }
    }
    float* row = out + b * delays;
    for (std::size_t t = 0; t < half; ++t) {
      row[max_delay + t] = cos_sum[t] + sin_sum[t];
      row[max_delay - t] = cos_sum[t] - sin_sum[t];
    }
  }
}

}  // namespace

const FeatureKernels& scalar_feature_kernels() {
  static const FeatureKernels kernels{"scalar", phat_cross_spectrum_scalar,
                                      gccfb_steered_sums_scalar};
  return kernels;
}

}  // namespace earshot
