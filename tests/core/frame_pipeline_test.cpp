// The hop-by-hop pipeline: windows assembled from consecutive hops, frame indices and
// times by DESIGN.md, gaps restarting the window, and a real baseline on a stream.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "earshot/core/baselines.hpp"
#include "earshot/core/frame_pipeline.hpp"
#include "earshot/core/latency_histogram.hpp"
#include "support/test_support.hpp"

namespace earshot {
namespace {

constexpr std::size_t kHop = 4096;

// Reports, as the score of bin 0..359, nothing but a peak at bin (first sample of the
// window mod 360), so the test can see which audio each frame was given.
class WindowProbe final : public Localizer {
 public:
  std::string name() const override { return "probe"; }
  std::size_t input_size() const override { return 8192 * 2; }
  void localize(std::span<const float> window, std::span<float> scores) override {
    for (float& s : scores) s = 0.0f;
    scores[static_cast<std::size_t>(window[0]) % kAzimuthBins] = 1.0f;
    last_sample_seen = window[window.size() - 1];
  }
  float last_sample_seen = -1.0f;
};

// Two channels; every sample holds its own stream index.
std::vector<float> hop_of(std::uint64_t first) {
  std::vector<float> hop(kHop * 2);
  for (std::size_t n = 0; n < kHop; ++n) {
    hop[2 * n] = hop[2 * n + 1] = static_cast<float>(first + n);
  }
  return hop;
}

TEST(FramePipeline, ConsecutiveHopsMakeFramesWithTheirIndexAndTime) {
  auto probe = std::make_unique<WindowProbe>();
  WindowProbe* seen = probe.get();
  FramePipeline pipeline(std::move(probe), 2);
  FrameResult result;
  EXPECT_FALSE(pipeline.push_hop(hop_of(0), 0, result));  // half a window
  for (std::uint64_t k = 0; k < 5; ++k) {
    const std::uint64_t first = (k + 1) * kHop;
    ASSERT_TRUE(pipeline.push_hop(hop_of(first), first, result));
    EXPECT_EQ(result.frame_index, k);
    EXPECT_EQ(result.last_sample_index, k * kHop + 8191);  // frame k ends at k*4096 + 8191
    ASSERT_EQ(result.count, 1u);
    EXPECT_EQ(result.predictions[0].bin, (k * kHop) % 360);  // the window starts at k*4096
    EXPECT_EQ(seen->last_sample_seen, static_cast<float>(k * kHop + 8191));
  }
}

TEST(FramePipeline, AGapRestartsTheWindow) {
  FramePipeline pipeline(std::make_unique<WindowProbe>(), 2);
  FrameResult result;
  EXPECT_FALSE(pipeline.push_hop(hop_of(0), 0, result));
  EXPECT_TRUE(pipeline.push_hop(hop_of(kHop), kHop, result));
  // Hops 2..4 were dropped: hop 5 alone is no window; 5 + 6 is frame 5.
  EXPECT_FALSE(pipeline.push_hop(hop_of(5 * kHop), 5 * kHop, result));
  ASSERT_TRUE(pipeline.push_hop(hop_of(6 * kHop), 6 * kHop, result));
  EXPECT_EQ(result.frame_index, 5u);
  EXPECT_EQ(result.predictions[0].bin, (5 * kHop) % 360);
  pipeline.reset();
  EXPECT_FALSE(pipeline.push_hop(hop_of(7 * kHop), 7 * kHop, result));
}

TEST(FramePipeline, RejectsMisfitHopsAndMethods) {
  FramePipeline pipeline(std::make_unique<WindowProbe>(), 2);
  FrameResult result;
  EXPECT_THROW(pipeline.push_hop(std::vector<float>(10), 0, result), std::invalid_argument);
  EXPECT_THROW(pipeline.push_hop(hop_of(0), 7, result), std::invalid_argument);
  EXPECT_THROW(FramePipeline(std::make_unique<WindowProbe>(), 4), std::invalid_argument);
}

TEST(FramePipeline, SrpPhatOnAStreamFindsTheSource) {
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  const double azimuth = -60.0;
  const std::vector<float> stream = testing::plane_wave(
      pepper, direction_from_angles(azimuth * std::numbers::pi / 180.0, 0.0), 3u, 6 * kHop);
  FramePipeline pipeline(make_baseline(BaselineMethod::srp_phat, pepper), 4);
  FrameResult result;
  std::size_t frames = 0;
  for (std::size_t h = 0; h < 6; ++h) {
    const std::span<const float> hop(stream.data() + h * kHop * 4, kHop * 4);
    if (!pipeline.push_hop(hop, h * kHop, result)) continue;
    ++frames;
    ASSERT_GE(result.count, 1u);
    EXPECT_LE(angular_distance_deg(result.predictions[0].azimuth_deg, azimuth), 2.0);
  }
  EXPECT_EQ(frames, 5u);
}

TEST(LatencyHistogram, PercentilesWithinTwoPercent) {
  LatencyHistogram h;
  EXPECT_EQ(h.percentile_seconds(0.5), 0.0);
  // 1..1000 ms: p50 = 500 ms, p99 = 990 ms, max 1 s.
  for (int ms = 1; ms <= 1000; ++ms) h.record(ms * 1e-3);
  EXPECT_EQ(h.count(), 1000u);
  EXPECT_NEAR(h.percentile_seconds(0.5), 0.500, 0.500 * 0.021);
  EXPECT_NEAR(h.percentile_seconds(0.99), 0.990, 0.990 * 0.021);
  EXPECT_DOUBLE_EQ(h.max_seconds(), 1.0);
  EXPECT_LE(h.percentile_seconds(1.0), 1.0);
  h.record(1e4);  // beyond the buckets: still counted, reported as the max
  EXPECT_DOUBLE_EQ(h.percentile_seconds(1.0), 1e4);
}

}  // namespace
}  // namespace earshot
