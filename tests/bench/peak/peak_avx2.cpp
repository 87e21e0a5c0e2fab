#include <immintrin.h>

#include "peak_loops.hpp"

namespace earshot::peak {

std::uint64_t int8_avx2(std::size_t iterations, std::int32_t seed) {
  constexpr int kAcc = 10;
  __m256i acc[kAcc];
  for (int i = 0; i < kAcc; ++i) acc[i] = _mm256_set1_epi32(seed + i);
  const __m256i x = _mm256_set1_epi8(static_cast<char>(seed & 0x7f)), w = _mm256_set1_epi8(3);
  const __m256i ones = _mm256_set1_epi16(1);
  for (std::size_t n = 0; n < iterations; ++n) {
    for (int i = 0; i < kAcc; ++i) {
      acc[i] = _mm256_add_epi32(acc[i], _mm256_madd_epi16(_mm256_maddubs_epi16(x, w), ones));
    }
    __asm__ volatile("" : "+x"(acc[0]), "+x"(acc[1]), "+x"(acc[2]), "+x"(acc[3]), "+x"(acc[4]));
  }
  __m256i sum = acc[0];
  for (int i = 1; i < kAcc; ++i) sum = _mm256_add_epi32(sum, acc[i]);
  volatile int sink = _mm256_extract_epi32(sum, 0);
  (void)sink;
  return static_cast<std::uint64_t>(iterations) * kAcc * 32;
}

std::uint64_t float_avx2(std::size_t iterations, float seed) {
  constexpr int kAcc = 10;
  __m256 acc[kAcc];
  for (int i = 0; i < kAcc; ++i) acc[i] = _mm256_set1_ps(seed + static_cast<float>(i));
  const __m256 a = _mm256_set1_ps(0.999f), b = _mm256_set1_ps(1e-3f);
  for (std::size_t n = 0; n < iterations; ++n) {
    for (int i = 0; i < kAcc; ++i) acc[i] = _mm256_fmadd_ps(a, b, acc[i]);
    __asm__ volatile("" : "+x"(acc[0]), "+x"(acc[1]), "+x"(acc[2]), "+x"(acc[3]), "+x"(acc[4]));
  }
  __m256 sum = acc[0];
  for (int i = 1; i < kAcc; ++i) sum = _mm256_add_ps(sum, acc[i]);
  volatile float sink = _mm256_cvtss_f32(sum);
  (void)sink;
  return static_cast<std::uint64_t>(iterations) * kAcc * 8;
}

}  // namespace earshot::peak
