#pragma once
// One body for the SIMD feature kernels (feature_kernels.hpp), compiled once per
// instruction set: each feature_kernels_<isa>.cpp defines a traits struct T and
// instantiates these templates. Required of T:
//   kLanes; F; F loadf(const float*); void storef(F, float*); F set1(float);
//   F add(F, F); F sub(F, F); F mul(F, F); F fmadd(F a, F b, F c) (a * b + c);
//   F sqrt(F); F div(F, F); F where_positive(F m, F v) (v where m > 0, else 0);
//   void load_complex(const float* interleaved, F& re, F& im) (kLanes complex values);
//   kChunksPerPass: delay chunks of kLanes accumulated per pass over a band's bins.

#include <cstddef>

#include "earshot/core/feature_kernels.hpp"
#include "feature_scalar_ops.hpp"

namespace earshot::kernels {
namespace {  // internal linkage: every kernel file compiles this with its own ISA flags

template <class T>
void phat_cross_spectrum(const std::complex<float>* x_i, const std::complex<float>* x_j,
                         std::size_t n, float* p_re, float* p_im) {
  // std::complex<float> is two floats, real first (the standard guarantees the layout).
  const float* a = reinterpret_cast<const float*>(x_i);
  const float* b = reinterpret_cast<const float*>(x_j);
  const typename T::F one = T::set1(1.0f);
  std::size_t k = 0;
  for (; k + T::kLanes <= n; k += T::kLanes) {
    typename T::F ar, ai, br, bi;
    T::load_complex(a + 2 * k, ar, ai);
    T::load_complex(b + 2 * k, br, bi);
    const typename T::F cr = T::add(T::mul(ar, br), T::mul(ai, bi));
    const typename T::F ci = T::sub(T::mul(ai, br), T::mul(ar, bi));
    const typename T::F magnitude = T::sqrt(T::add(T::mul(cr, cr), T::mul(ci, ci)));
    const typename T::F inverse = T::where_positive(magnitude, T::div(one, magnitude));
    T::storef(T::mul(cr, inverse), p_re + k);
    T::storef(T::mul(ci, inverse), p_im + k);
  }
  for (; k < n; ++k) phat_one(a + 2 * k, b + 2 * k, p_re + k, p_im + k);
}

template <class T>
void gccfb_steered_sums(const float* p_re, const float* p_im, const MelFilterbank& bank,
                        const SteeringTable& steering, float* out) {
  // As the scalar reference: sums over t >= 0 only, g(+t) = A + B, g(-t) = A - B. The
  // delays of a row are split into chunks of kLanes (the table's rows are padded to 16).
  constexpr std::size_t kMaxStride = 256 + 16;
  constexpr std::size_t G = T::kChunksPerPass;
  const std::size_t half = steering.delay_count();
  const std::size_t chunks = (half + T::kLanes - 1) / T::kLanes;
  const std::size_t max_delay = half - 1;
  const std::size_t delays = 2 * max_delay + 1;
  const float* weights = bank.weights().data();
  float cos_sum[kMaxStride];
  float sin_sum[kMaxStride];
  for (std::size_t b = 0; b < bank.band_count(); ++b) {
    const MelBand& band = bank.bands()[b];
    for (std::size_t j0 = 0; j0 < chunks; j0 += G) {
      typename T::F c_acc[G], s_acc[G];
      for (std::size_t g = 0; g < G; ++g) c_acc[g] = s_acc[g] = T::set1(0.0f);
      for (std::size_t n = 0; n < band.bin_count; ++n) {
        const std::size_t k = band.first_bin + n;
        const float w = weights[band.weight_offset + n];
        const typename T::F wr = T::set1(w * p_re[k]);
        const typename T::F wi = T::set1(w * p_im[k]);
        const float* c = steering.cos_row(k) + j0 * T::kLanes;
        const float* s = steering.sin_row(k) + j0 * T::kLanes;
        for (std::size_t g = 0; g < G; ++g) {
          if (j0 + g < chunks) {
            c_acc[g] = T::fmadd(wr, T::loadf(c + g * T::kLanes), c_acc[g]);
            s_acc[g] = T::fmadd(wi, T::loadf(s + g * T::kLanes), s_acc[g]);
          }
        }
      }
      for (std::size_t g = 0; g < G && j0 + g < chunks; ++g) {
        T::storef(c_acc[g], cos_sum + (j0 + g) * T::kLanes);
        T::storef(s_acc[g], sin_sum + (j0 + g) * T::kLanes);
      }
    }
    float* row = out + b * delays;
    for (std::size_t t = 0; t < half; ++t) {
      row[max_delay + t] = cos_sum[t] + sin_sum[t];
      row[max_delay - t] = cos_sum[t] - sin_sum[t];
    }
  }
}

template <class T>
FeatureKernels make_feature_kernels(const char* name) {
  return FeatureKernels{name, phat_cross_spectrum<T>, gccfb_steered_sums<T>};
}

}  // namespace
}  // namespace earshot::kernels
