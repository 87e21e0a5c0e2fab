// Feature kernels for Advanced SIMD (aarch64): 4 floats per vector, fused multiply-add.
#if !defined(__ARM_NEON)
#error "feature_kernels_neon.cpp is for aarch64"
#endif

#include <arm_neon.h>

#include "feature_kernel_bodies.hpp"

namespace earshot {

namespace {

struct Neon {
  static constexpr std::size_t kLanes = 4;
  static constexpr std::size_t kChunksPerPass = 7;  // 32 vector registers
  using F = float32x4_t;
  static F loadf(const float* p) { return vld1q_f32(p); }
  static void storef(F a, float* p) { vst1q_f32(p, a); }
  static F set1(float v) { return vdupq_n_f32(v); }
  static F add(F a, F b) { return vaddq_f32(a, b); }
  static F sub(F a, F b) { return vsubq_f32(a, b); }
  static F mul(F a, F b) { return vmulq_f32(a, b); }
  static F fmadd(F a, F b, F c) { return vfmaq_f32(c, a, b); }
  static F sqrt(F a) { return vsqrtq_f32(a); }
  static F div(F a, F b) { return vdivq_f32(a, b); }
  static F where_positive(F m, F v) {
    return vreinterpretq_f32_u32(
        vandq_u32(vcgtq_f32(m, vdupq_n_f32(0.0f)), vreinterpretq_u32_f32(v)));
  }
  static void load_complex(const float* p, F& re, F& im) {
    const float32x4x2_t pairs = vld2q_f32(p);
    re = pairs.val[0];
    im = pairs.val[1];
  }
};

}  // namespace

const FeatureKernels& neon_feature_kernels() {
  static const FeatureKernels kernels = kernels::make_feature_kernels<Neon>("neon");
  return kernels;
}

}  // namespace earshot
