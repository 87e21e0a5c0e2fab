#pragma once
// The float and store operations both NEON int8 kernel files share (int8_kernel_bodies.hpp).

#include <arm_neon.h>

#include <cstdint>
#include <cstring>

namespace earshot::kernels {
namespace {  // internal linkage: see int8_scalar_ops.hpp

struct NeonFloat {
  static constexpr std::size_t kLanes = 4;
  using F = float32x4_t;
  using I = int32x4_t;
  static I loadi(const std::int32_t* p) { return vld1q_s32(p); }
  static F loadf(const float* p) { return vld1q_f32(p); }
  static F set1(float v) { return vdupq_n_f32(v); }
  static I sub(I a, I b) { return vsubq_s32(a, b); }
  static F cvt(I a) { return vcvtq_f32_s32(a); }
  static F mul(F a, F b) { return vmulq_f32(a, b); }
  static F add(F a, F b) { return vaddq_f32(a, b); }
  static F min(F a, F b) { return vminq_f32(a, b); }
  static F max(F a, F b) { return vmaxq_f32(a, b); }
  static I round(F a) { return vcvtnq_s32_f32(a); }  // nearest, ties to even
  static void storef(F a, float* p) { vst1q_f32(p, a); }
  static void store_u8(I a, std::uint8_t* p) {
    const uint16x4_t words = vqmovun_s32(a);
    const uint8x8_t bytes = vqmovn_u16(vcombine_u16(words, words));
    const std::uint32_t four = vget_lane_u32(vreinterpret_u32_u8(bytes), 0);
    std::memcpy(p, &four, 4);
  }
  static int8x16_t broadcast4(const std::uint8_t* p) {
    std::uint32_t v;
    std::memcpy(&v, p, 4);
    return vreinterpretq_s8_u32(vdupq_n_u32(v));  // bytes in [0, 127]: the same as signed
  }
};

}  // namespace
}  // namespace earshot::kernels
