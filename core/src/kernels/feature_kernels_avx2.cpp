// Feature kernels for AVX2 + FMA: 8 floats per vector.
#if !defined(__AVX2__) || !defined(__FMA__)
#error "feature_kernels_avx2.cpp must be built with -mavx2 -mfma (see core/CMakeLists.txt)"
#endif

#include <immintrin.h>

#include "feature_kernel_bodies.hpp"

namespace earshot {

namespace {

struct Avx2 {
  static constexpr std::size_t kLanes = 8;
  static constexpr std::size_t kChunksPerPass = 4;
  using F = __m256;
  static F loadf(const float* p) { return _mm256_loadu_ps(p); }
  static void storef(F a, float* p) { _mm256_storeu_ps(p, a); }
  static F set1(float v) { return _mm256_set1_ps(v); }
  static F add(F a, F b) { return _mm256_add_ps(a, b); }
  static F sub(F a, F b) { return _mm256_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm256_mul_ps(a, b); }
  static F fmadd(F a, F b, F c) { return _mm256_fmadd_ps(a, b, c); }
  static F sqrt(F a) { return _mm256_sqrt_ps(a); }
  static F div(F a, F b) { return _mm256_div_ps(a, b); }
  static F where_positive(F m, F v) {
    return _mm256_and_ps(_mm256_cmp_ps(m, _mm256_setzero_ps(), _CMP_GT_OQ), v);
  }
  static void load_complex(const float* p, F& re, F& im) {
    // In-lane shuffles give [r0 r1 r4 r5 | r2 r3 r6 r7]; the 64-bit permute restores order.
    const __m256 lo = _mm256_loadu_ps(p), hi = _mm256_loadu_ps(p + 8);
    const __m256 r = _mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(2, 0, 2, 0));
    const __m256 i = _mm256_shuffle_ps(lo, hi, _MM_SHUFFLE(3, 1, 3, 1));
    re = _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(r), _MM_SHUFFLE(3, 1, 2, 0)));
    im = _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(i), _MM_SHUFFLE(3, 1, 2, 0)));
  }
};

}  // namespace

const FeatureKernels& avx2_feature_kernels() {
  static const FeatureKernels kernels = kernels::make_feature_kernels<Avx2>("avx2");
  return kernels;
}

}  // namespace earshot
