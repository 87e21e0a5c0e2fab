// int8 kernels for AVX2: vpmaddubsw + vpmaddwd, 8 rows per vector.
#if !defined(__AVX2__) || !defined(__FMA__)
#error "int8_kernels_avx2.cpp must be built with -mavx2 -mfma (see core/CMakeLists.txt)"
#endif

#include <immintrin.h>

#include "int8_kernel_bodies.hpp"

namespace earshot {

namespace {

struct Avx2 {
  static constexpr std::size_t kRows = 8;
  static constexpr int kPanels = 2;
  static constexpr int kColumns = 4;
  using Vec = __m256i;
  using Acc = __m256i;
  static Acc zero() { return _mm256_setzero_si256(); }
  static Vec load(const std::int8_t* p) {
    return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
  }
  static Vec broadcast(const std::uint8_t* p) {
    std::int32_t v;
    std::memcpy(&v, p, 4);
    return _mm256_set1_epi32(v);
  }
  static Acc dot(Acc acc, Vec x, Vec w) {
    return _mm256_add_epi32(acc,
                            _mm256_madd_epi16(_mm256_maddubs_epi16(x, w), _mm256_set1_epi16(1)));
  }
  static void store(Acc a, std::int32_t* dst, std::size_t valid) {
    if (valid == kRows) {
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst), a);
      return;
    }
    std::int32_t lanes[kRows];
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(lanes), a);
    for (std::size_t r = 0; r < valid; ++r) dst[r] = lanes[r];
  }

  static constexpr std::size_t kLanes = 8;
  using F = __m256;
  using I = __m256i;
  static I loadi(const std::int32_t* p) {
    return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
  }
  static F loadf(const float* p) { return _mm256_loadu_ps(p); }
  static F set1(float v) { return _mm256_set1_ps(v); }
  static I sub(I a, I b) { return _mm256_sub_epi32(a, b); }
  static F cvt(I a) { return _mm256_cvtepi32_ps(a); }
  static F mul(F a, F b) { return _mm256_mul_ps(a, b); }
  static F add(F a, F b) { return _mm256_add_ps(a, b); }
  static F min(F a, F b) { return _mm256_min_ps(a, b); }
  static F max(F a, F b) { return _mm256_max_ps(a, b); }
  static I round(F a) { return _mm256_cvtps_epi32(a); }
  static void storef(F a, float* p) { _mm256_storeu_ps(p, a); }
  static void store_u8(I a, std::uint8_t* p) {
    const __m128i words =
        _mm_packs_epi32(_mm256_castsi256_si128(a), _mm256_extracti128_si256(a, 1));
    _mm_storel_epi64(reinterpret_cast<__m128i*>(p), _mm_packus_epi16(words, words));
  }
};

}  // namespace

const Int8Kernels& avx2_int8_kernels() {
  static const Int8Kernels kernels = kernels::make_int8_kernels<Avx2>("avx2");
  return kernels;
}

}  // namespace earshot
