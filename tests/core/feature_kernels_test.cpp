// The scalar kernels against hand-computed values and a direct double-precision
// evaluation of the formulas of docs/DESIGN.md; every SIMD kernel will face the same tests.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <random>
#include <vector>

#include "earshot/core/feature_kernels.hpp"
#include "support/test_support.hpp"

namespace earshot {
namespace {

TEST(PhatCrossSpectrum, HandComputedBins) {
  const std::vector<std::complex<float>> x_i = {{3, 4}, {0, 0}, {0, 2}, {1e-3f, 0}};
  const std::vector<std::complex<float>> x_j = {{1, 0}, {5, 5}, {0, 1}, {0, -1e-3f}};
  std::vector<float> re(4), im(4);
  scalar_feature_kernels().phat_cross_spectrum(x_i.data(), x_j.data(), 4, re.data(), im.data());
  // (3+4i)(1) = 3+4i -> 0.6+0.8i; 0 -> 0; (2i)(-i) = 2 -> 1; (1e-3)(1e-3 i) -> i.
  EXPECT_NEAR(re[0], 0.6f, 1e-6f);
  EXPECT_NEAR(im[0], 0.8f, 1e-6f);
  EXPECT_EQ(re[1], 0.0f);
  EXPECT_EQ(im[1], 0.0f);
  EXPECT_NEAR(re[2], 1.0f, 1e-6f);
  EXPECT_NEAR(im[2], 0.0f, 1e-6f);
  EXPECT_NEAR(re[3], 0.0f, 1e-6f);
  EXPECT_NEAR(im[3], 1.0f, 1e-6f);
}

TEST(GccfbSteeredSums, MatchDirectEvaluation) {
  const FeatureConfig config;
  const MelFilterbank bank(config);
  const SteeringTable steering(config);
  const std::size_t bins = config.gccfb_bins();
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    std::mt19937 rng = testing::seeded_rng(seed);
    std::uniform_real_distribution<float> angle(-3.14159f, 3.14159f);
    std::vector<float> re(bins), im(bins);
    for (std::size_t k = 0; k < bins; ++k) {
      const float a = angle(rng);
      re[k] = std::cos(a);
      im[k] = std::sin(a);
    }
    std::vector<float> out(40 * 51);
    scalar_feature_kernels().gccfb_steered_sums(re.data(), im.data(), bank, steering, out.data());
    const std::vector<float> w = bank.dense();
    for (std::size_t b = 0; b < 40; ++b) {
      for (int tau = -25; tau <= 25; ++tau) {
        double expected = 0.0;
        for (std::size_t k = 0; k < bins; ++k) {
          const std::complex<double> p(re[k], im[k]);
          const double phase = -2.0 * std::numbers::pi * double(k) * tau / 8192.0;
          expected += w[b * bins + k] * (p * std::polar(1.0, phase)).real();
        }
        const float got = out[b * 51 + static_cast<std::size_t>(tau + 25)];
        ASSERT_NEAR(got, expected, 2e-6) << "seed " << seed << " band " << b << " tau " << tau;
      }
    }
  }
}

}  // namespace
}  // namespace earshot
