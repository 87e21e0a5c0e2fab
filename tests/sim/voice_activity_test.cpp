// The energy detector on hand-made signals, and the per-frame ground truth's
// half-of-the-frame rule of docs/DESIGN.md.

#include "earshot/sim/voice_activity.hpp"

#include <gtest/gtest.h>

#include "support/test_support.hpp"

namespace earshot::sim {
namespace {

constexpr double kFs = 48000;

TEST(VoiceActivity, FindsBurstsBridgesShortGapsAndDropsClicks) {
  std::vector<float> x(3 * 48000, 0.0f);
  auto burst = [&](double from_s, double to_s, float amplitude) {
    const std::vector<float> noise = testing::white_noise(x.size(), 4, amplitude);
    for (auto t = static_cast<std::size_t>(from_s * kFs); t < static_cast<std::size_t>(to_s * kFs);
         ++t)
      x[t] = noise[t];
  };
  burst(0.50, 1.00, 0.3f);
  burst(1.08, 1.40, 0.3f);  // 80 ms gap: bridged
  burst(2.00, 2.50, 0.1f);  // quieter but within 35 dB
  burst(2.80, 2.82, 0.3f);  // a 20 ms click: dropped
  const auto active = voice_activity(x, kFs);
  ASSERT_EQ(active.size(), 2u);
  EXPECT_NEAR(static_cast<double>(active[0].start) / kFs, 0.50, 0.011);
  EXPECT_NEAR(static_cast<double>(active[0].end) / kFs, 1.40, 0.011);
  EXPECT_NEAR(static_cast<double>(active[1].start) / kFs, 2.00, 0.011);
  EXPECT_NEAR(static_cast<double>(active[1].end) / kFs, 2.50, 0.011);
  EXPECT_TRUE(voice_activity(std::vector<float>(4800, 0.0f), kFs).empty());
}

TEST(FrameTruth, ASourceCountsWhenActiveForHalfTheFrame) {
  const FeatureConfig framing;  // 8192-sample frames every 4096
  // Active from 10000 to 20000: frame 1 covers [4096, 12288) -> 2288 samples, no;
  // frame 2 [8192, 16384) -> 6384, yes; frame 3 [12288, 20480) -> 7712, yes;
  // frame 4 [16384, 24576) -> 3616, no.
  const std::vector<SourceActivity> sources = {{0, 45.0, {{10000, 20000}}, {}},
                                               {1, -90.0, {{0, 40000}}, {}}};
  const auto rows = frame_truth(sources, 40000, framing);
  ASSERT_EQ(rows.size(), (40000 - 8192) / 4096 + 1);
  EXPECT_EQ(rows[1].azimuths_deg, (std::vector<double>{-90.0}));
  EXPECT_EQ(rows[1].speaker_ids, (std::vector<std::size_t>{1}));
  EXPECT_EQ(rows[2].azimuths_deg, (std::vector<double>{45.0, -90.0}));
  EXPECT_EQ(rows[2].speaker_ids, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(rows[3].azimuths_deg, (std::vector<double>{45.0, -90.0}));
  EXPECT_EQ(rows[4].azimuths_deg, (std::vector<double>{-90.0}));
  EXPECT_TRUE(frame_truth(sources, 8000, framing).empty());
}

TEST(FrameTruth, AMovingSourceHasItsAzimuthOfEachFrame) {
  const FeatureConfig framing;
  // Active throughout, walking 10 deg per frame; the table is one frame short: the last
  // frame keeps its last azimuth.
  const std::vector<SourceActivity> sources = {{3, 0.0, {{0, 40000}}, {10, 20, 30, 40, 50, 60}}};
  const auto rows = frame_truth(sources, 40000, framing);
  ASSERT_EQ(rows.size(), 8u);
  for (std::size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(rows[k].azimuths_deg, (std::vector<double>{10.0 * static_cast<double>(k + 1)}));
  }
  EXPECT_EQ(rows[7].azimuths_deg, (std::vector<double>{60.0}));
  EXPECT_EQ(rows[7].speaker_ids, (std::vector<std::size_t>{3}));
}

}  // namespace
}  // namespace earshot::sim
