// Every SIMD kernel against the scalar reference, for each instruction set this CPU runs
// (the others are skipped): features within 1e-5 of the frame's largest value, int8
// kernels bit for bit, on random shapes around the vector widths. Seeds are printed.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <random>
#include <vector>

#include "earshot/core/feature_kernels.hpp"
#include "earshot/core/int8_kernels.hpp"
#include "earshot/core/isa.hpp"
#include "support/test_support.hpp"

namespace earshot {
namespace {

constexpr Isa kSimdIsas[] = {Isa::sse41, Isa::avx2, Isa::avx512, Isa::neon, Isa::neon_dotprod};

class SimdKernels : public ::testing::TestWithParam<Isa> {
 protected:
  void SetUp() override {
    if (!isa_runs_here(GetParam())) {
      GTEST_SKIP() << to_string(GetParam()) << " is not compiled in or not supported here";
    }
  }
};

std::string isa_name(const ::testing::TestParamInfo<Isa>& info) {
  return testing::test_name(to_string(info.param));
}

float largest_magnitude(const std::vector<float>& v) {
  float m = 0.0f;
  for (float x : v) m = std::max(m, std::abs(x));
  return m;
}

void expect_close(const std::vector<float>& got, const std::vector<float>& reference,
                  const std::string& what) {
  const float tolerance = 1e-5f * std::max(largest_magnitude(reference), 1e-30f);
  for (std::size_t i = 0; i < got.size(); ++i) {
    ASSERT_NEAR(got[i], reference[i], tolerance) << what << ", index " << i;
  }
}

TEST_P(SimdKernels, PhatCrossSpectrumMatchesScalar) {
  const FeatureKernels& simd = feature_kernels(GetParam());
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    std::mt19937 rng = testing::seeded_rng(seed);
    std::normal_distribution<float> normal(0.0f, 1.0f);
    // Lengths below, at and past every vector width, and the real 1365 + 1.
    for (std::size_t n : {1u, 3u, 4u, 7u, 8u, 15u, 16u, 17u, 33u, 1366u}) {
      std::vector<std::complex<float>> a(n), b(n);
      for (std::size_t k = 0; k < n; ++k) {
        a[k] = {normal(rng), normal(rng)};
        b[k] = {normal(rng), normal(rng)};
      }
      a[n / 2] = {0.0f, 0.0f};  // digital silence in one bin: p must be 0 there
      std::vector<float> re(n), im(n), ref_re(n), ref_im(n);
      simd.phat_cross_spectrum(a.data(), b.data(), n, re.data(), im.data());
      scalar_feature_kernels().phat_cross_spectrum(a.data(), b.data(), n, ref_re.data(),
                                                   ref_im.data());
      const std::string what = "seed " + std::to_string(seed) + ", n " + std::to_string(n);
      expect_close(re, ref_re, what + " (real)");
      expect_close(im, ref_im, what + " (imaginary)");
      EXPECT_EQ(re[n / 2], 0.0f) << what;
      EXPECT_EQ(im[n / 2], 0.0f) << what;
    }
  }
}

TEST_P(SimdKernels, GccfbSteeredSumsMatchScalar) {
  const FeatureKernels& simd = feature_kernels(GetParam());
  for (int max_delay : {25, 7, 40}) {  // 26 delays (the design), fewer than 16, more than 32
    FeatureConfig config;
    config.max_delay = max_delay;
    const MelFilterbank bank(config);
    const SteeringTable steering(config);
    const std::size_t bins = config.gccfb_bins();
    const std::size_t size = config.mel_bands * config.delay_count();
    for (std::uint32_t seed : {4u, 5u}) {
      std::mt19937 rng = testing::seeded_rng(seed);
      std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
      std::vector<float> re(bins), im(bins);
      for (std::size_t k = 0; k < bins; ++k) {
        re[k] = uniform(rng);
        im[k] = uniform(rng);
      }
      std::vector<float> got(size), reference(size);
      simd.gccfb_steered_sums(re.data(), im.data(), bank, steering, got.data());
      scalar_feature_kernels().gccfb_steered_sums(re.data(), im.data(), bank, steering,
                                                  reference.data());
      expect_close(got, reference,
                   "max_delay " + std::to_string(max_delay) + ", seed " + std::to_string(seed));
    }
  }
}

// The reference, written here from the definition (not the scalar kernel's code).
std::vector<std::int32_t> reference_gemm(const std::vector<std::int8_t>& w, std::size_t rows,
                                         std::size_t depth, const std::vector<std::uint8_t>& x,
                                         std::size_t ldx, std::size_t columns) {
  std::vector<std::int32_t> c(rows * columns);
  for (std::size_t n = 0; n < columns; ++n) {
    for (std::size_t o = 0; o < rows; ++o) {
      std::int64_t sum = 0;
      for (std::size_t k = 0; k < depth; ++k) sum += w[o * depth + k] * x[n * ldx + k];
      c[n * rows + o] = static_cast<std::int32_t>(sum);
    }
  }
  return c;
}

void check_gemm(const Int8Kernels& kernels, std::size_t rows, std::size_t depth, std::size_t ldx,
                std::size_t columns, std::mt19937& rng, const std::string& what) {
  std::uniform_int_distribution<int> weight(-127, 127), activation(0, 127), junk(0, 255);
  std::vector<std::int8_t> w(rows * depth);
  for (std::int8_t& v : w) v = static_cast<std::int8_t>(weight(rng));
  w[0] = 127;  // the extremes, where a 16-bit pair sum would saturate if it could
  w[w.size() - 1] = -127;
  // Columns may overlap (ldx < depth, as in TSNN's stage 2); the bytes past the last
  // column's depth are junk the zero weights must cancel.
  std::vector<std::uint8_t> x((columns - 1) * ldx + round_up(depth, 4) + 64);
  for (std::uint8_t& v : x) v = static_cast<std::uint8_t>(activation(rng));
  for (std::size_t i = (columns - 1) * ldx + depth; i < x.size(); ++i) {
    x[i] = static_cast<std::uint8_t>(junk(rng));
  }
  std::vector<std::int8_t> packed(packed_weight_bytes(kernels, rows, depth));
  kernels.pack_weights(w.data(), rows, depth, packed.data());
  const std::int32_t sentinel = 0x5a5a5a5a;
  const std::size_t ldc = rows + 3;  // a padded output: the gap must stay untouched
  std::vector<std::int32_t> c(columns * ldc, sentinel);
  kernels.gemm(packed.data(), rows, depth, x.data(), ldx, columns, c.data(), ldc);
  const std::vector<std::int32_t> expected = reference_gemm(w, rows, depth, x, ldx, columns);
  for (std::size_t n = 0; n < columns; ++n) {
    for (std::size_t o = 0; o < ldc; ++o) {
      const std::int32_t want = o < rows ? expected[n * rows + o] : sentinel;
      ASSERT_EQ(c[n * ldc + o], want) << what << ": column " << n << ", row " << o;
    }
  }
}

void check_gemm_shapes(const Int8Kernels& kernels, std::uint32_t seed) {
  std::mt19937 rng = testing::seeded_rng(seed);
  // Rows around every panel height (4, 8, 16, two panels), depths around the groups of 4
  // and the vector widths, column counts around every block width.
  for (std::size_t rows : {1u, 3u, 4u, 5u, 8u, 15u, 16u, 17u, 31u, 33u, 64u}) {
    for (std::size_t depth : {1u, 2u, 4u, 5u, 31u, 64u, 65u, 255u}) {
      for (std::size_t columns : {1u, 2u, 5u, 8u, 9u, 17u}) {
        const std::string what = std::string(kernels.name) + " seed " + std::to_string(seed) +
                                 ", " + std::to_string(rows) + "x" + std::to_string(depth) +
                                 " by " + std::to_string(columns);
        check_gemm(kernels, rows, depth, depth, columns, rng, what);
      }
    }
  }
  // The networks' own shapes: TSNN stage 1 (ldx 306 < depth 1530), stage 2 (ldx 36),
  // the MLP's GEMV, and the final 1-row layer.
  check_gemm(kernels, 500, 1530, 306, 36, rng, std::string(kernels.name) + " stage 1");
  check_gemm(kernels, 500, 396, 36, 360, rng, std::string(kernels.name) + " stage 2");
  check_gemm(kernels, 1000, 306, 306, 1, rng, std::string(kernels.name) + " mlp fc1");
  check_gemm(kernels, 1, 500, 500, 360, rng, std::string(kernels.name) + " stage 2 out");
}

TEST(ScalarInt8Kernels, GemmMatchesTheDefinition) { check_gemm_shapes(scalar_int8_kernels(), 7); }

TEST(ScalarInt8Kernels, HandComputedRequantization) {
  const Int8Kernels& k = scalar_int8_kernels();
  // y = (c - offset) * scale + bias, then * 1/s_out, clamped to [0, 127], nearest even.
  const std::vector<std::int32_t> c = {10, 10, -50, 1000, 5, 7};
  const std::vector<std::int32_t> offset = {0, 4, 0, 0, 0, 0};
  const std::vector<float> scale = {0.5f, 0.5f, 1.0f, 1.0f, 0.5f, 0.5f};
  const std::vector<float> bias = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f};
  std::vector<std::uint8_t> q(6);
  k.requantize(c.data(), offset.data(), scale.data(), bias.data(), 6, 1.0f, q.data());
  // 5, 3, ReLU -> 0, clamp -> 127, 2.5 -> 2 (ties to even), 3.5 -> 4.
  EXPECT_EQ(std::vector<int>(q.begin(), q.end()), (std::vector<int>{5, 3, 0, 127, 2, 4}));
  const std::vector<float> x = {0.0f, 1.0f, -1.0f, 100.0f, -100.0f, 0.26f};
  k.quantize_input(x.data(), 6, 4.0f, q.data());
  // 64 + round(4x) within +-63: 64, 68, 60, 127, 1, 65 (1.04 -> 1).
  EXPECT_EQ(std::vector<int>(q.begin(), q.end()), (std::vector<int>{64, 68, 60, 127, 1, 65}));
  std::vector<float> y(2);
  k.dequantize(c.data(), offset.data(), scale.data(), bias.data(), 2, y.data());
  EXPECT_EQ(y[0], 5.0f);
  EXPECT_EQ(y[1], 3.0f);
}

TEST(ScalarInt8Kernels, TheInputInTwoBytes) {
  // Inverse scale 1: x in steps. coarse = 64 + round(x) within +-63, fine = 64 +
  // round(126 (x - round(x))), nearest even both: 2.3 -> 66 and 64 + 37.8 -> 102; 0.5 -> 0
  // and 63 -> 127; -0.5 -> 0 and -63 -> 1; 1.5 -> 2 and -63 -> 1; 2.5 -> 2 and 63 -> 127;
  // 100 and -63.7 are clamped to +-63 first: 127 / 1 and a fine byte of 64 each.
  const std::vector<float> x = {2.3f, 0.5f, -0.5f, 1.5f, 2.5f, 100.0f, -63.7f};
  std::vector<std::uint8_t> coarse(x.size()), fine(x.size());
  quantize_input_two_steps(x.data(), x.size(), 1.0f, coarse.data(), fine.data());
  EXPECT_EQ(std::vector<int>(coarse.begin(), coarse.end()),
            (std::vector<int>{66, 64, 64, 66, 66, 127, 1}));
  EXPECT_EQ(std::vector<int>(fine.begin(), fine.end()),
            (std::vector<int>{102, 127, 1, 1, 127, 64, 64}));

  // The coarse byte is quantize_input's on every ISA, and the two bytes together hold x
  // within half a step of s / 126 (the fine step), over the whole +-63 range.
  std::mt19937 random(29);
  std::uniform_real_distribution<float> value(-70.0f, 70.0f);
  std::vector<float> many(1000);
  for (float& v : many) v = value(random);
  const float inverse_scale = 1.0f / 0.75f;
  coarse.resize(many.size());
  fine.resize(many.size());
  quantize_input_two_steps(many.data(), many.size(), inverse_scale, coarse.data(), fine.data());
  std::vector<std::uint8_t> one_byte(many.size());
  for (Isa isa : usable_isas()) {
    int8_kernels(isa).quantize_input(many.data(), many.size(), inverse_scale, one_byte.data());
    EXPECT_EQ(one_byte, coarse) << to_string(isa);
  }
  for (std::size_t i = 0; i < many.size(); ++i) {
    const double steps = std::clamp(static_cast<double>(many[i]) / 0.75, -63.0, 63.0);
    const int fine_steps = kFineInputSteps * (coarse[i] - kInputZeroPoint) + (fine[i] - 64);
    ASSERT_LE(std::abs(fine_steps - steps * kFineInputSteps), 0.5 + 1e-3)
        << many[i] << ": coarse " << int{coarse[i]} << ", fine " << int{fine[i]};
  }
}

TEST_P(SimdKernels, Int8GemmIsBitIdenticalToTheReference) {
  check_gemm_shapes(int8_kernels(GetParam()), 8);
}

TEST_P(SimdKernels, Int8ElementwiseKernelsAreBitIdenticalToScalar) {
  const Int8Kernels& simd = int8_kernels(GetParam());
  const Int8Kernels& scalar = scalar_int8_kernels();
  std::mt19937 rng = testing::seeded_rng(9);
  std::uniform_int_distribution<std::int32_t> acc(-2000000, 2000000);
  std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
  for (std::size_t n : {1u, 3u, 4u, 7u, 8u, 15u, 16u, 17u, 500u, 1021u}) {
    std::vector<std::int32_t> c(n), offset(n);
    std::vector<float> scale(n), bias(n), x(n);
    for (std::size_t i = 0; i < n; ++i) {
      c[i] = acc(rng);
      offset[i] = acc(rng) / 16;
      scale[i] = 1e-4f * (1.5f + uniform(rng));
      bias[i] = 20.0f * uniform(rng);
      x[i] = 2.0f * uniform(rng);
    }
    x[0] = 0.125f;  // exactly half a step at inverse scale 4: the tie must round to even
    std::vector<std::uint8_t> q(n), q_ref(n);
    simd.requantize(c.data(), offset.data(), scale.data(), bias.data(), n, 0.7f, q.data());
    scalar.requantize(c.data(), offset.data(), scale.data(), bias.data(), n, 0.7f, q_ref.data());
    EXPECT_EQ(q, q_ref) << "requantize, n " << n;
    std::vector<float> y(n), y_ref(n);
    simd.dequantize(c.data(), offset.data(), scale.data(), bias.data(), n, y.data());
    scalar.dequantize(c.data(), offset.data(), scale.data(), bias.data(), n, y_ref.data());
    EXPECT_EQ(y, y_ref) << "dequantize, n " << n;
    for (float inverse : {4.0f, 40.0f}) {
      simd.quantize_input(x.data(), n, inverse, q.data());
      scalar.quantize_input(x.data(), n, inverse, q_ref.data());
      EXPECT_EQ(q, q_ref) << "quantize_input, n " << n << ", inverse scale " << inverse;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryIsa, SimdKernels, ::testing::ValuesIn(kSimdIsas), isa_name);

TEST(Isa, NamesRoundTripAndBadNamesAreRefused) {
  for (Isa isa : {Isa::scalar, Isa::sse41, Isa::avx2, Isa::avx512, Isa::neon, Isa::neon_dotprod}) {
    EXPECT_EQ(isa_from_string(to_string(isa)), isa);
  }
  EXPECT_THROW(isa_from_string("avx3"), std::invalid_argument);
  EXPECT_TRUE(isa_runs_here(Isa::scalar));
  EXPECT_EQ(usable_isas().front(), Isa::scalar);
  EXPECT_EQ(usable_isas().back(), best_isa());
#if defined(__x86_64__) || defined(__i386__)
  EXPECT_FALSE(isa_compiled(Isa::neon));
  EXPECT_TRUE(isa_runs_here(Isa::sse41));  // every CPU this project targets has SSE4.1
#elif defined(__aarch64__)
  EXPECT_TRUE(isa_runs_here(Isa::neon));
  EXPECT_FALSE(isa_compiled(Isa::avx2));
#endif
}

}  // namespace
}  // namespace earshot
