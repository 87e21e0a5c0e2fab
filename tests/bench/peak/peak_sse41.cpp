// Generated peak loop (see peak_loops.hpp): one asm block, so that the accumulators stay
// in registers and nothing is hoisted out of the loop. x86-64 only.
#include "peak_loops.hpp"

namespace earshot::peak {

std::uint64_t int8_sse41(std::size_t iterations, std::int32_t seed) {
  (void)seed;  // the operands are zero: the throughput does not depend on them
  std::size_t n = iterations;
  if (n == 0) return 0;
  // 8 accumulators: pmaddubsw + pmaddwd + paddd per 16 MAC
  __asm__ volatile(
      "pxor %%xmm0, %%xmm0\n\t"
      "pxor %%xmm1, %%xmm1\n\t"
      "pxor %%xmm2, %%xmm2\n\t"
      "pxor %%xmm3, %%xmm3\n\t"
      "pxor %%xmm4, %%xmm4\n\t"
      "pxor %%xmm5, %%xmm5\n\t"
      "pxor %%xmm6, %%xmm6\n\t"
      "pxor %%xmm7, %%xmm7\n\t"
      "pxor %%xmm8, %%xmm8\n\t"
      "pxor %%xmm9, %%xmm9\n\t"
      "pxor %%xmm10, %%xmm10\n\t"
      "pxor %%xmm11, %%xmm11\n\t"
      "pxor %%xmm12, %%xmm12\n\t"
      "pxor %%xmm13, %%xmm13\n\t"
      "pxor %%xmm14, %%xmm14\n\t"
      "1:\n\t"
      "movdqa %%xmm12, %%xmm8\n\t"
      "pmaddubsw %%xmm13, %%xmm8\n\t"
      "pmaddwd %%xmm14, %%xmm8\n\t"
      "paddd %%xmm8, %%xmm0\n\t"
      "movdqa %%xmm12, %%xmm9\n\t"
      "pmaddubsw %%xmm13, %%xmm9\n\t"
      "pmaddwd %%xmm14, %%xmm9\n\t"
      "paddd %%xmm9, %%xmm1\n\t"
      "movdqa %%xmm12, %%xmm10\n\t"
      "pmaddubsw %%xmm13, %%xmm10\n\t"
      "pmaddwd %%xmm14, %%xmm10\n\t"
      "paddd %%xmm10, %%xmm2\n\t"
      "movdqa %%xmm12, %%xmm11\n\t"
      "pmaddubsw %%xmm13, %%xmm11\n\t"
      "pmaddwd %%xmm14, %%xmm11\n\t"
      "paddd %%xmm11, %%xmm3\n\t"
      "movdqa %%xmm12, %%xmm8\n\t"
      "pmaddubsw %%xmm13, %%xmm8\n\t"
      "pmaddwd %%xmm14, %%xmm8\n\t"
      "paddd %%xmm8, %%xmm4\n\t"
      "movdqa %%xmm12, %%xmm9\n\t"
      "pmaddubsw %%xmm13, %%xmm9\n\t"
      "pmaddwd %%xmm14, %%xmm9\n\t"
      "paddd %%xmm9, %%xmm5\n\t"
      "movdqa %%xmm12, %%xmm10\n\t"
      "pmaddubsw %%xmm13, %%xmm10\n\t"
      "pmaddwd %%xmm14, %%xmm10\n\t"
      "paddd %%xmm10, %%xmm6\n\t"
      "movdqa %%xmm12, %%xmm11\n\t"
      "pmaddubsw %%xmm13, %%xmm11\n\t"
      "pmaddwd %%xmm14, %%xmm11\n\t"
      "paddd %%xmm11, %%xmm7\n\t"
      "dec %0\n\t"
      "jnz 1b\n\t"
      : "+r"(n)
      :
      : "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8", "xmm9", "xmm10", "xmm11", "xmm12", "xmm13", "xmm14", "cc");
  return static_cast<std::uint64_t>(iterations) * 8 * 16;
}

std::uint64_t float_sse41(std::size_t iterations, float seed) {
  (void)seed;  // the operands are zero: the throughput does not depend on them
  std::size_t n = iterations;
  if (n == 0) return 0;
  // 8 accumulators: mulps + addps per 4 MAC
  __asm__ volatile(
      "pxor %%xmm0, %%xmm0\n\t"
      "pxor %%xmm1, %%xmm1\n\t"
      "pxor %%xmm2, %%xmm2\n\t"
      "pxor %%xmm3, %%xmm3\n\t"
      "pxor %%xmm4, %%xmm4\n\t"
      "pxor %%xmm5, %%xmm5\n\t"
      "pxor %%xmm6, %%xmm6\n\t"
      "pxor %%xmm7, %%xmm7\n\t"
      "pxor %%xmm8, %%xmm8\n\t"
      "pxor %%xmm9, %%xmm9\n\t"
      "pxor %%xmm10, %%xmm10\n\t"
      "pxor %%xmm11, %%xmm11\n\t"
      "pxor %%xmm12, %%xmm12\n\t"
      "pxor %%xmm13, %%xmm13\n\t"
      "pxor %%xmm14, %%xmm14\n\t"
      "1:\n\t"
      "movaps %%xmm12, %%xmm8\n\t"
      "mulps %%xmm13, %%xmm8\n\t"
      "addps %%xmm8, %%xmm0\n\t"
      "movaps %%xmm12, %%xmm9\n\t"
      "mulps %%xmm13, %%xmm9\n\t"
      "addps %%xmm9, %%xmm1\n\t"
      "movaps %%xmm12, %%xmm10\n\t"
      "mulps %%xmm13, %%xmm10\n\t"
      "addps %%xmm10, %%xmm2\n\t"
      "movaps %%xmm12, %%xmm11\n\t"
      "mulps %%xmm13, %%xmm11\n\t"
      "addps %%xmm11, %%xmm3\n\t"
      "movaps %%xmm12, %%xmm8\n\t"
      "mulps %%xmm13, %%xmm8\n\t"
      "addps %%xmm8, %%xmm4\n\t"
      "movaps %%xmm12, %%xmm9\n\t"
      "mulps %%xmm13, %%xmm9\n\t"
      "addps %%xmm9, %%xmm5\n\t"
      "movaps %%xmm12, %%xmm10\n\t"
      "mulps %%xmm13, %%xmm10\n\t"
      "addps %%xmm10, %%xmm6\n\t"
      "movaps %%xmm12, %%xmm11\n\t"
      "mulps %%xmm13, %%xmm11\n\t"
      "addps %%xmm11, %%xmm7\n\t"
      "dec %0\n\t"
      "jnz 1b\n\t"
      : "+r"(n)
      :
      : "xmm0", "xmm1", "xmm2", "xmm3", "xmm4", "xmm5", "xmm6", "xmm7", "xmm8", "xmm9", "xmm10", "xmm11", "xmm12", "xmm13", "xmm14", "cc");
  return static_cast<std::uint64_t>(iterations) * 8 * 4;
}

}  // namespace earshot::peak
