// int8 kernels for SSSE3 + SSE4.1 (Pepper's Atom): pmaddubsw + pmaddwd, 4 rows per vector.
#if !defined(__SSSE3__) || !defined(__SSE4_1__)
#error "int8_kernels_sse41.cpp must be built with -mssse3 -msse4.1 (see core/CMakeLists.txt)"
#endif

#include <immintrin.h>

#include "int8_kernel_bodies.hpp"

namespace earshot {

namespace {

struct Sse41 {
  static constexpr std::size_t kRows = 4;
#if defined(__x86_64__)
  static constexpr int kPanels = 2;  // 8 accumulators of 16 registers
#else
  static constexpr int kPanels = 1;  // 32-bit x86 has 8 vector registers
#endif
  static constexpr int kColumns = 4;
  using Vec = __m128i;
  using Acc = __m128i;
  static Acc zero() { return _mm_setzero_si128(); }
  static Vec load(const std::int8_t* p) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  }
  static Vec broadcast(const std::uint8_t* p) {
    std::int32_t v;
    std::memcpy(&v, p, 4);
    return _mm_set1_epi32(v);
  }
  static Acc dot(Acc acc, Vec x, Vec w) {
    // Pairs of u8 * s8 into int16 (at most 2 * 127 * 127: never saturates), then pairs into int32.
    return _mm_add_epi32(acc, _mm_madd_epi16(_mm_maddubs_epi16(x, w), _mm_set1_epi16(1)));
  }
  static void store(Acc a, std::int32_t* dst, std::size_t valid) {
    if (valid == kRows) {
      _mm_storeu_si128(reinterpret_cast<__m128i*>(dst), a);
      return;
    }
    std::int32_t lanes[kRows];
    _mm_storeu_si128(reinterpret_cast<__m128i*>(lanes), a);
    for (std::size_t r = 0; r < valid; ++r) dst[r] = lanes[r];
  }

  static constexpr std::size_t kLanes = 4;
  using F = __m128;
  using I = __m128i;
  static I loadi(const std::int32_t* p) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  }
  static F loadf(const float* p) { return _mm_loadu_ps(p); }
  static F set1(float v) { return _mm_set1_ps(v); }
  static I sub(I a, I b) { return _mm_sub_epi32(a, b); }
  static F cvt(I a) { return _mm_cvtepi32_ps(a); }
  static F mul(F a, F b) { return _mm_mul_ps(a, b); }
  static F add(F a, F b) { return _mm_add_ps(a, b); }
  static F min(F a, F b) { return _mm_min_ps(a, b); }
  static F max(F a, F b) { return _mm_max_ps(a, b); }
  static I round(F a) { return _mm_cvtps_epi32(a); }  // MXCSR default: nearest even
  static void storef(F a, float* p) { _mm_storeu_ps(p, a); }
  static void store_u8(I a, std::uint8_t* p) {
    const __m128i words = _mm_packs_epi32(a, a);
    const std::int32_t bytes = _mm_cvtsi128_si32(_mm_packus_epi16(words, words));
    std::memcpy(p, &bytes, 4);
  }
};

}  // namespace

const Int8Kernels& sse41_int8_kernels() {
  static const Int8Kernels kernels = kernels::make_int8_kernels<Sse41>("sse41");
  return kernels;
}

}  // namespace earshot
