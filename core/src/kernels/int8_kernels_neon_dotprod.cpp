// int8 kernels for Armv8.2 dot product (sdot): 4 products into each int32 lane, 4 rows
// per vector. Chosen only when the CPU reports it (HWCAP_ASIMDDP).
#if !defined(__ARM_FEATURE_DOTPROD)
#error "int8_kernels_neon_dotprod.cpp must be built with -march=armv8.2-a+dotprod"
#endif

#include "int8_kernel_bodies.hpp"
#include "int8_neon_traits.hpp"

namespace earshot {

namespace {

struct NeonDotprod : kernels::NeonFloat {
  static constexpr std::size_t kRows = 4;
  static constexpr int kPanels = 2;
  static constexpr int kColumns = 8;
  using Vec = int8x16_t;
  using Acc = int32x4_t;
  static Acc zero() { return vdupq_n_s32(0); }
  static Vec load(const std::int8_t* p) { return vld1q_s8(p); }
  static Vec broadcast(const std::uint8_t* p) { return broadcast4(p); }
  static Acc dot(Acc acc, Vec x, Vec w) { return vdotq_s32(acc, w, x); }
  static void store(Acc a, std::int32_t* dst, std::size_t valid) {
    if (valid == kRows) {
      vst1q_s32(dst, a);
      return;
    }
    std::int32_t lanes[kRows];
    vst1q_s32(lanes, a);
    for (std::size_t r = 0; r < valid; ++r) dst[r] = lanes[r];
  }
};

}  // namespace

const Int8Kernels& neon_dotprod_int8_kernels() {
  static const Int8Kernels kernels = kernels::make_int8_kernels<NeonDotprod>("neon-dotprod");
  return kernels;
}

}  // namespace earshot
