// Feature kernels for SSE4.1 (Pepper's Atom): 4 floats per vector, no FMA.
#if !defined(__SSE4_1__)
#error "feature_kernels_sse41.cpp must be built with -mssse3 -msse4.1 (see core/CMakeLists.txt)"
#endif

#include <immintrin.h>

#include "feature_kernel_bodies.hpp"

namespace earshot {

namespace {

struct Sse41 {
  static constexpr std::size_t kLanes = 4;
#if defined(__x86_64__)
  static constexpr std::size_t kChunksPerPass = 4;  // 8 accumulators of 16 registers
#else
  static constexpr std::size_t kChunksPerPass = 2;  // 8 registers on 32-bit x86
#endif
  using F = __m128;
  static F loadf(const float* p) { return _mm_loadu_ps(p); }
  static void storef(F a, float* p) { _mm_storeu_ps(p, a); }
  static F set1(float v) { return _mm_set1_ps(v); }
  static F add(F a, F b) { return _mm_add_ps(a, b); }
  static F sub(F a, F b) { return _mm_sub_ps(a, b); }
  static F mul(F a, F b) { return _mm_mul_ps(a, b); }
  static F fmadd(F a, F b, F c) { return _mm_add_ps(_mm_mul_ps(a, b), c); }
  static F sqrt(F a) { return _mm_sqrt_ps(a); }
  static F div(F a, F b) { return _mm_div_ps(a, b); }
  static F where_positive(F m, F v) { return _mm_and_ps(_mm_cmpgt_ps(m, _mm_setzero_ps()), v); }
  static void load_complex(const float* p, F& re, F& im) {
    const __m128 lo = _mm_loadu_ps(p), hi = _mm_loadu_ps(p + 4);
    re = _mm_shuffle_ps(lo, hi, _MM_SHUFFLE(2, 0, 2, 0));
    im = _mm_shuffle_ps(lo, hi, _MM_SHUFFLE(3, 1, 3, 1));
  }
};

}  // namespace

const FeatureKernels& sse41_feature_kernels() {
  static const FeatureKernels kernels = kernels::make_feature_kernels<Sse41>("sse41");
  return kernels;
}

}  // namespace earshot
