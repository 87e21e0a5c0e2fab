// Degenerate inputs that real capture produces (muted inputs, clicks, DC offsets,
// clipping) must give finite, bounded features, and silence exactly zero.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "earshot/core/feature_extractor.hpp"
#include "support/test_support.hpp"

namespace earshot {
namespace {

constexpr std::size_t kWindow = 8192;
constexpr std::size_t kChannels = 4;

struct Case {
  std::string name;
  std::vector<float> frame;
};

std::vector<Case> degenerate_frames() {
  std::vector<Case> cases;
  cases.push_back({"digital silence", std::vector<float>(kWindow * kChannels, 0.0f)});
  std::vector<float> impulse(kWindow * kChannels, 0.0f);
  for (std::size_t c = 0; c < kChannels; ++c) impulse[4000 * kChannels + c] = 1.0f;
  cases.push_back({"single impulse", impulse});
  std::vector<float> one_channel_impulse(kWindow * kChannels, 0.0f);
  one_channel_impulse[100 * kChannels + 2] = 0.5f;
  cases.push_back({"impulse on one channel, others silent", one_channel_impulse});
  cases.push_back({"DC", std::vector<float>(kWindow * kChannels, 0.25f)});
  std::vector<float> clipped(kWindow * kChannels);
  for (std::size_t n = 0; n < kWindow; ++n) {
    for (std::size_t c = 0; c < kChannels; ++c) {
      clipped[n * kChannels + c] = ((n / (37 + c)) % 2 == 0) ? 1.0f : -1.0f;
    }
  }
  cases.push_back({"full-scale clipped square waves", clipped});
  std::vector<float> noise = testing::white_noise(kWindow * kChannels, 3u, 4.0f);
  for (float& s : noise) s = s > 1.0f ? 1.0f : (s < -1.0f ? -1.0f : s);
  cases.push_back({"full-scale clipped noise", noise});
  return cases;
}

class Robustness : public ::testing::TestWithParam<FeatureKind> {};

TEST_P(Robustness, DegenerateFramesGiveFiniteBoundedFeatures) {
  FeatureExtractor extractor(ArrayGeometry::pepper(), {}, GetParam());
  std::vector<float> out(extractor.output_size());
  for (const Case& c : degenerate_frames()) {
    extractor.compute(c.frame, out);
    for (std::size_t i = 0; i < out.size(); ++i) {
      ASSERT_TRUE(std::isfinite(out[i])) << c.name << ": value " << i << " is " << out[i];
      // |PHAT| <= 1 and weights sum to 1 (GCCFB) or 1/N per bin (GCC): |g| <= 1.
      ASSERT_LE(std::abs(out[i]), 1.0f + 1e-4f) << c.name << ": value " << i;
    }
  }
}

TEST_P(Robustness, DigitalSilenceGivesZeros) {
  FeatureExtractor extractor(ArrayGeometry::pepper(), {}, GetParam());
  std::vector<float> out(extractor.output_size(), 123.0f);
  extractor.compute(std::vector<float>(kWindow * kChannels, 0.0f), out);
  for (std::size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], 0.0f) << "value " << i;
}

TEST_P(Robustness, RejectsWrongSizes) {
  FeatureExtractor extractor(ArrayGeometry::pepper(), {}, GetParam());
  std::vector<float> out(extractor.output_size());
  EXPECT_THROW(extractor.compute(std::vector<float>(kWindow * 2), out), std::invalid_argument);
  std::vector<float> short_out(3);
  EXPECT_THROW(extractor.compute(std::vector<float>(kWindow * kChannels), short_out),
               std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(BothKinds, Robustness,
                         ::testing::Values(FeatureKind::gcc_phat, FeatureKind::gccfb),
                         [](const auto& param_info) {
                           return std::string(to_string(param_info.param));
                         });

}  // namespace
}  // namespace earshot
