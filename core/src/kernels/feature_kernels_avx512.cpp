// Feature kernels for AVX-512F: 16 floats per vector (26 delays are two chunks).
#if !defined(__AVX512F__)
#error "feature_kernels_avx512.cpp must be built with -mavx512f (see core/CMakeLists.txt)"
#endif

#include <immintrin.h>

#include "feature_kernel_bodies.hpp"

namespace earshot {

namespace {

struct Avx512 {
  static constexpr std::size_t kLanes = 16;
  static constexpr std::size_t kChunksPerPass = 2;
  using F = __m512;
  static F loadf(const float* p) { return _mm512_loadu_ps(p); }
  static void storef(F a, float* p) { _mm512_storeu_ps(p, a); }
  static F set1(float v) { return _mm512_set1_ps(v); }
  static F add(F a, F b) { return _mm512_add_ps(a, b); }
  static F sub(F a, F b) { return _mm512_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm512_mul_ps(a, b); }
  static F fmadd(F a, F b, F c) { return _mm512_fmadd_ps(a, b, c); }
  static F sqrt(F a) { return _mm512_sqrt_ps(a); }
  static F div(F a, F b) { return _mm512_div_ps(a, b); }
  static F where_positive(F m, F v) {
    return _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(m, _mm512_setzero_ps(), _CMP_GT_OQ), v);
  }
  static void load_complex(const float* p, F& re, F& im) {
    const __m512 lo = _mm512_loadu_ps(p), hi = _mm512_loadu_ps(p + 16);
    const __m512i even =
        _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
    const __m512i odd =
        _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
    re = _mm512_permutex2var_ps(lo, even, hi);
    im = _mm512_permutex2var_ps(lo, odd, hi);
  }
};

}  // namespace

const FeatureKernels& avx512_feature_kernels() {
  static const FeatureKernels kernels = kernels::make_feature_kernels<Avx512>("avx512");
  return kernels;
}

}  // namespace earshot
