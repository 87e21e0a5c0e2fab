// int8 kernels for AVX-512 with VNNI: vpdpbusd (4 u8 * s8 products into each int32 lane,
// exact), 16 rows per vector.
#if !defined(__AVX512F__) || !defined(__AVX512BW__) || !defined(__AVX512VL__) || \
    !defined(__AVX512VNNI__)
#error "int8_kernels_avx512.cpp must be built with -mavx512f -mavx512bw -mavx512vl -mavx512vnni"
#endif

#include <immintrin.h>

#include "int8_kernel_bodies.hpp"

namespace earshot {

namespace {

struct Avx512 {
  static constexpr std::size_t kRows = 16;
  static constexpr int kPanels = 2;
  static constexpr int kColumns = 8;  // 16 accumulators of 32 registers
  using Vec = __m512i;
  using Acc = __m512i;
  static Acc zero() { return _mm512_setzero_si512(); }
  static Vec load(const std::int8_t* p) { return _mm512_loadu_si512(p); }
  static Vec broadcast(const std::uint8_t* p) {
    std::int32_t v;
    std::memcpy(&v, p, 4);
    return _mm512_set1_epi32(v);
  }
  static Acc dot(Acc acc, Vec x, Vec w) {
    // What _mm512_dpbusd_epi32(acc, x, w) computes, written out because GCC 12 copies every
    // accumulator to zmm0-15 and back around the intrinsic (twice the instructions of the
    // loop); vpdpbusd accumulates in place in any of the 32 registers.
    __asm__("vpdpbusd %2, %1, %0" : "+v"(acc) : "v"(x), "v"(w));
    return acc;
  }
  static void store(Acc a, std::int32_t* dst, std::size_t valid) {
    const __mmask16 mask = static_cast<__mmask16>((1u << valid) - 1u);
    _mm512_mask_storeu_epi32(dst, mask, a);
  }

  static constexpr std::size_t kLanes = 16;
  using F = __m512;
  using I = __m512i;
  static I loadi(const std::int32_t* p) { return _mm512_loadu_si512(p); }
  static F loadf(const float* p) { return _mm512_loadu_ps(p); }
  static F set1(float v) { return _mm512_set1_ps(v); }
  static I sub(I a, I b) { return _mm512_sub_epi32(a, b); }
  static F cvt(I a) { return _mm512_cvtepi32_ps(a); }
  static F mul(F a, F b) { return _mm512_mul_ps(a, b); }
  static F add(F a, F b) { return _mm512_add_ps(a, b); }
  static F min(F a, F b) { return _mm512_min_ps(a, b); }
  static F max(F a, F b) { return _mm512_max_ps(a, b); }
  static I round(F a) { return _mm512_cvtps_epi32(a); }
  static void storef(F a, float* p) { _mm512_storeu_ps(p, a); }
  static void store_u8(I a, std::uint8_t* p) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p), _mm512_cvtusepi32_epi8(a));
  }
};

}  // namespace

const Int8Kernels& avx512_int8_kernels() {
  static const Int8Kernels kernels = kernels::make_int8_kernels<Avx512>("avx512");
  return kernels;
}

}  // namespace earshot
