// Generated peak loop (see peak_loops.hpp): one asm block, so that the accumulators stay
// in registers and nothing is hoisted out of the loop. x86-64 only.
#include "peak_loops.hpp"

namespace earshot::peak {

std::uint64_t int8_avx512(std::size_t iterations, std::int32_t seed) {
  (void)seed;  // the operands are zero: the throughput does not depend on them
  std::size_t n = iterations;
  if (n == 0) return 0;
  // 16 accumulators: one vpdpbusd per 64 MAC
  __asm__ volatile(
      "vpxord %%zmm0, %%zmm0, %%zmm0\n\t"
      "vpxord %%zmm1, %%zmm1, %%zmm1\n\t"
      "vpxord %%zmm2, %%zmm2, %%zmm2\n\t"
      "vpxord %%zmm3, %%zmm3, %%zmm3\n\t"
      "vpxord %%zmm4, %%zmm4, %%zmm4\n\t"
      "vpxord %%zmm5, %%zmm5, %%zmm5\n\t"
      "vpxord %%zmm6, %%zmm6, %%zmm6\n\t"
      "vpxord %%zmm7, %%zmm7, %%zmm7\n\t"
      "vpxord %%zmm8, %%zmm8, %%zmm8\n\t"
      "vpxord %%zmm9, %%zmm9, %%zmm9\n\t"
      "vpxord %%zmm10, %%zmm10, %%zmm10\n\t"
      "vpxord %%zmm11, %%zmm11, %%zmm11\n\t"
      "vpxord %%zmm12, %%zmm12, %%zmm12\n\t"
      "vpxord %%zmm13, %%zmm13, %%zmm13\n\t"
      "vpxord %%zmm14, %%zmm14, %%zmm14\n\t"
      "vpxord %%zmm15, %%zmm15, %%zmm15\n\t"
      "vpxord %%zmm16, %%zmm16, %%zmm16\n\t"
      "vpxord %%zmm17, %%zmm17, %%zmm17\n\t"
      "1:\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm0\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm1\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm2\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm3\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm4\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm5\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm6\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm7\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm8\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm9\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm10\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm11\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm12\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm13\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm14\n\t"
      "vpdpbusd %%zmm17, %%zmm16, %%zmm15\n\t"
      "dec %0\n\t"
      "jnz 1b\n\t"
      : "+r"(n)
      :
      : "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8", "xmm9", "xmm10", "xmm11", "xmm12", "xmm13", "xmm14", "xmm15", "xmm16", "xmm17", "cc");
  return static_cast<std::uint64_t>(iterations) * 16 * 64;
}

std::uint64_t float_avx512(std::size_t iterations, float seed) {
  (void)seed;  // the operands are zero: the throughput does not depend on them
  std::size_t n = iterations;
  if (n == 0) return 0;
  // 16 accumulators: one vfmadd231ps per 16 MAC
  __asm__ volatile(
      "vpxord %%zmm0, %%zmm0, %%zmm0\n\t"
      "vpxord %%zmm1, %%zmm1, %%zmm1\n\t"
      "vpxord %%zmm2, %%zmm2, %%zmm2\n\t"
      "vpxord %%zmm3, %%zmm3, %%zmm3\n\t"
      "vpxord %%zmm4, %%zmm4, %%zmm4\n\t"
      "vpxord %%zmm5, %%zmm5, %%zmm5\n\t"
      "vpxord %%zmm6, %%zmm6, %%zmm6\n\t"
      "vpxord %%zmm7, %%zmm7, %%zmm7\n\t"
      "vpxord %%zmm8, %%zmm8, %%zmm8\n\t"
      "vpxord %%zmm9, %%zmm9, %%zmm9\n\t"
      "vpxord %%zmm10, %%zmm10, %%zmm10\n\t"
      "vpxord %%zmm11, %%zmm11, %%zmm11\n\t"
      "vpxord %%zmm12, %%zmm12, %%zmm12\n\t"
      "vpxord %%zmm13, %%zmm13, %%zmm13\n\t"
      "vpxord %%zmm14, %%zmm14, %%zmm14\n\t"
      "vpxord %%zmm15, %%zmm15, %%zmm15\n\t"
      "vpxord %%zmm16, %%zmm16, %%zmm16\n\t"
      "vpxord %%zmm17, %%zmm17, %%zmm17\n\t"
      "1:\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm0\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm1\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm2\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm3\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm4\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm5\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm6\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm7\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm8\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm9\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm10\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm11\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm12\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm13\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm14\n\t"
      "vfmadd231ps %%zmm17, %%zmm16, %%zmm15\n\t"
      "dec %0\n\t"
      "jnz 1b\n\t"
      : "+r"(n)
      :
      : "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8", "xmm9", "xmm10", "xmm11", "xmm12", "xmm13", "xmm14", "xmm15", "xmm16", "xmm17", "cc");
  return static_cast<std::uint64_t>(iterations) * 16 * 16;
}

}  // namespace earshot::peak
