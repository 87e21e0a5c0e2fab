// int8 kernels for Advanced SIMD without the dot product: widening multiplies (smull) and
// pairwise accumulation (sadalp), 4 rows per vector.
#if !defined(__ARM_NEON)
#error "int8_kernels_neon.cpp is for aarch64"
#endif

#include "int8_kernel_bodies.hpp"
#include "int8_neon_traits.hpp"

namespace earshot {

namespace {

struct Neon : kernels::NeonFloat {
  static constexpr std::size_t kRows = 4;
  static constexpr int kPanels = 2;
  static constexpr int kColumns = 4;
  using Vec = int8x16_t;  // 4 rows x 4 depth values
  // lo: rows 0-1, hi: rows 2-3, each as [row 2k: depth 0+1, depth 2+3, row 2k+1: ...].
  struct Acc {
    int32x4_t lo, hi;
  };
  static Acc zero() { return {vdupq_n_s32(0), vdupq_n_s32(0)}; }
  static Vec load(const std::int8_t* p) { return vld1q_s8(p); }
  static Vec broadcast(const std::uint8_t* p) { return broadcast4(p); }
  static Acc dot(Acc acc, Vec x, Vec w) {
    // u7 * s8 products fit int16; pairs of them are summed into int32.
    acc.lo = vpadalq_s16(acc.lo, vmull_s8(vget_low_s8(w), vget_low_s8(x)));
    acc.hi = vpadalq_s16(acc.hi, vmull_s8(vget_high_s8(w), vget_high_s8(x)));
    return acc;
  }
  static void store(Acc a, std::int32_t* dst, std::size_t valid) {
    const int32x4_t rows = vpaddq_s32(a.lo, a.hi);
    if (valid == kRows) {
      vst1q_s32(dst, rows);
      return;
    }
    std::int32_t lanes[kRows];
    vst1q_s32(lanes, rows);
    for (std::size_t r = 0; r < valid; ++r) dst[r] = lanes[r];
  }
};

}  // namespace

const Int8Kernels& neon_int8_kernels() {
  static const Int8Kernels kernels = kernels::make_int8_kernels<Neon>("neon");
  return kernels;
}

}  // namespace earshot
