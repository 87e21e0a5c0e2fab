// The frame pipeline, the one owner of chunks -> hops -> windows: frames from chunks of
// any size, frame indices and times by docs/DESIGN.md, gaps, skips and restarts
// restarting the window on the hop grid, and a real baseline on a stream.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <utility>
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
std::vector<float> frames_from(std::uint64_t first, std::size_t count) {
  std::vector<float> chunk(count * 2);
  for (std::size_t n = 0; n < count; ++n) {
    chunk[2 * n] = chunk[2 * n + 1] = static_cast<float>(first + n);
  }
  return chunk;
}

// What a caller does with a chunk: append until it is used up, processing every window.
std::vector<FrameResult> push(FramePipeline& pipeline, std::uint64_t first, std::size_t count) {
  const std::vector<float> chunk = frames_from(first, count);
  std::vector<FrameResult> frames;
  std::size_t used = 0;
  while (used < count) {
    const std::size_t taken =
        pipeline.append(std::span<const float>(chunk).subspan(used * 2), first + used);
    EXPECT_GT(taken, 0u) << "append() must make progress";
    if (taken == 0) break;
    used += taken;
    if (pipeline.window_ready()) {
      EXPECT_LE(pipeline.ready_last_frame() + 1 - first, used);  // it ends in this chunk
      pipeline.process(frames.emplace_back());
    }
  }
  return frames;
}

std::vector<std::uint64_t> indices(const std::vector<FrameResult>& frames) {
  std::vector<std::uint64_t> k;
  for (const FrameResult& f : frames) k.push_back(f.frame_index);
  return k;
}

TEST(FramePipeline, ConsecutiveHopsMakeFramesWithTheirIndexAndTime) {
  auto probe = std::make_unique<WindowProbe>();
  WindowProbe* seen = probe.get();
  FramePipeline pipeline(std::move(probe), 2);
  EXPECT_TRUE(push(pipeline, 0, kHop).empty());  // half a window
  for (std::uint64_t k = 0; k < 5; ++k) {
    const std::uint64_t first = (k + 1) * kHop;
    const std::vector<FrameResult> frames = push(pipeline, first, kHop);
    ASSERT_EQ(frames.size(), 1u);
    const FrameResult& result = frames[0];
    EXPECT_EQ(result.frame_index, k);
    EXPECT_EQ(result.last_sample_index, k * kHop + 8191);  // frame k ends at k*4096 + 8191
    ASSERT_EQ(result.count, 1u);
    EXPECT_EQ(result.predictions[0].bin, (k * kHop) % 360);  // the window starts at k*4096
    EXPECT_EQ(seen->last_sample_seen, static_cast<float>(k * kHop + 8191));
  }
  EXPECT_EQ(pipeline.restarts(), 0u);
}

TEST(FramePipeline, ChunksOfAnySizeGiveTheSameFramesAsWholeHops) {
  // 24 hops of stream in chunks of 1, 7, 1000, 1024, 4095, 4097 and 12288 frames: the
  // frames (and the audio each one saw) are those of whole hops.
  for (const std::size_t chunk :
       {std::size_t{1}, std::size_t{7}, std::size_t{1000}, std::size_t{1024}, std::size_t{4095},
        std::size_t{4097}, std::size_t{12288}}) {
    SCOPED_TRACE(chunk);
    auto probe = std::make_unique<WindowProbe>();
    WindowProbe* seen = probe.get();
    FramePipeline pipeline(std::move(probe), 2);
    std::vector<FrameResult> frames;
    for (std::uint64_t first = 0; first < 24 * kHop; first += chunk) {
      const auto n = static_cast<std::size_t>(std::min<std::uint64_t>(chunk, 24 * kHop - first));
      for (const FrameResult& f : push(pipeline, first, n)) frames.push_back(f);
    }
    ASSERT_EQ(frames.size(), 23u);
    for (std::size_t k = 0; k < frames.size(); ++k) {
      EXPECT_EQ(frames[k].frame_index, k);
      EXPECT_EQ(frames[k].last_sample_index, k * kHop + 8191);
      EXPECT_EQ(frames[k].predictions[0].bin, (k * kHop) % 360);
    }
    EXPECT_EQ(seen->last_sample_seen, static_cast<float>(22 * kHop + 8191));
    EXPECT_EQ(pipeline.restarts(), 0u);
  }
}

TEST(FramePipeline, AGapRestartsTheWindowOnTheHopGrid) {
  FramePipeline pipeline(std::make_unique<WindowProbe>(), 2);
  EXPECT_TRUE(push(pipeline, 0, kHop).empty());
  EXPECT_EQ(indices(push(pipeline, kHop, kHop)), std::vector<std::uint64_t>{0});
  // Hops 2..4 were dropped: hop 5 alone is no window; 5 + 6 is frame 5.
  EXPECT_TRUE(push(pipeline, 5 * kHop, kHop).empty());
  const std::vector<FrameResult> after = push(pipeline, 6 * kHop, kHop);
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].frame_index, 5u);
  EXPECT_EQ(after[0].predictions[0].bin, (5 * kHop) % 360);
  EXPECT_EQ(pipeline.restarts(), 1u);
  // A gap that lands off the grid (an xrun lost 100 frames): the frames before the next
  // hop boundary are dropped, the window starts at 8 * 4096.
  EXPECT_TRUE(push(pipeline, 7 * kHop + 100, kHop - 100).empty());
  EXPECT_TRUE(push(pipeline, 8 * kHop, kHop).empty());
  const std::vector<FrameResult> off_grid = push(pipeline, 9 * kHop, kHop);
  ASSERT_EQ(off_grid.size(), 1u);
  EXPECT_EQ(off_grid[0].frame_index, 8u);
  EXPECT_EQ(off_grid[0].predictions[0].bin, (8 * kHop) % 360);
  EXPECT_EQ(pipeline.restarts(), 2u);
}

TEST(FramePipeline, AStreamThatStepsBackOrSkipsAFewFramesRestarts) {
  FramePipeline pipeline(std::make_unique<WindowProbe>(), 2);
  EXPECT_TRUE(push(pipeline, 0, kHop).empty());
  // The stream restarts from 0 (a re-opened device): no frame glues the two together.
  EXPECT_TRUE(push(pipeline, 0, kHop).empty());
  EXPECT_EQ(indices(push(pipeline, kHop, kHop)), std::vector<std::uint64_t>{0});
  // One frame missing in the middle of a window (a skipped chunk of 1 frame).
  EXPECT_TRUE(push(pipeline, 2 * kHop, 10).empty());
  EXPECT_TRUE(push(pipeline, 2 * kHop + 11, kHop - 11).empty());
  EXPECT_TRUE(push(pipeline, 3 * kHop, kHop).empty());
  EXPECT_EQ(indices(push(pipeline, 4 * kHop, kHop)), std::vector<std::uint64_t>{3});
  EXPECT_EQ(pipeline.restarts(), 2u);
}

TEST(FramePipeline, ResetForgetsTheWindowAndWaitingIsForTheNextHop) {
  FramePipeline pipeline(std::make_unique<WindowProbe>(), 2);
  EXPECT_EQ(pipeline.frames_to_next_hop(), 1u);  // nothing yet: any frame helps
  EXPECT_TRUE(push(pipeline, 0, 1000).empty());
  EXPECT_EQ(pipeline.frames_to_next_hop(), kHop - 1000);
  EXPECT_TRUE(push(pipeline, 1000, kHop - 1000).empty());
  EXPECT_EQ(pipeline.frames_to_next_hop(), kHop);
  pipeline.reset();
  EXPECT_TRUE(push(pipeline, kHop, kHop).empty());  // a new window, not frame 0
  EXPECT_EQ(indices(push(pipeline, 2 * kHop, kHop)), std::vector<std::uint64_t>{1});
  EXPECT_EQ(pipeline.restarts(), 0u);  // a reset is asked for, not a gap
}

TEST(FramePipeline, RejectsMisfitChunksAndMethods) {
  FramePipeline pipeline(std::make_unique<WindowProbe>(), 2);
  EXPECT_THROW(pipeline.append(std::vector<float>(11), 0), std::invalid_argument);
  FrameResult result;
  EXPECT_THROW(pipeline.process(result), std::logic_error);  // no window yet
  EXPECT_THROW(FramePipeline(std::make_unique<WindowProbe>(), 4), std::invalid_argument);
  EXPECT_THROW(FramePipeline(std::make_unique<WindowProbe>(), 0), std::invalid_argument);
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
    ASSERT_EQ(pipeline.append(hop, h * kHop), kHop);
    if (!pipeline.window_ready()) continue;
    pipeline.process(result);
    ++frames;
    ASSERT_GE(result.count, 1u);
    EXPECT_LE(angular_distance_deg(result.predictions[0].azimuth_deg, azimuth), 2.0);
  }
  EXPECT_EQ(frames, 5u);
}

TEST(FramePipeline, TheSignalGateStopsSilenceAndADeadMicrophoneBeforeTheMethod) {
  // SRP-PHAT finds the plane wave; the same stream silent, or with microphone 2 at zero,
  // gives no prediction, an all-zero likelihood and the gate's verdict, and the method
  // does not run (a probe counts its calls).
  class CountingProbe final : public Localizer {
   public:
    explicit CountingProbe(int& calls) : calls_(calls) {}
    std::string name() const override { return "count"; }
    std::size_t input_size() const override { return 8192 * 4; }
    void localize(std::span<const float>, std::span<float> scores) override {
      ++calls_;
      for (float& s : scores) s = 1.0f;  // a peak everywhere: a phantom if it ever ran
    }

   private:
    int& calls_;
  };
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  std::vector<float> stream =
      testing::plane_wave(pepper, direction_from_angles(0.3, 0.0), 3u, 2 * kHop);
  auto run = [&](std::unique_ptr<Localizer> method) {
    FramePipeline pipeline(std::move(method), 4);
    EXPECT_EQ(pipeline.append(stream, 0), 2 * kHop);
    FrameResult result;
    pipeline.process(result);
    return result;
  };
  EXPECT_EQ(run(make_baseline(BaselineMethod::srp_phat, pepper)).gate.verdict, GateVerdict::open);
  for (std::size_t k = 2; k < stream.size(); k += 4) stream[k] = 0.0f;
  int calls = 0;
  FrameResult dead = run(std::make_unique<CountingProbe>(calls));
  EXPECT_EQ(dead.gate.verdict, GateVerdict::dead_channel);
  EXPECT_EQ(dead.gate.channel, 2u);
  EXPECT_EQ(dead.count, 0u);
  EXPECT_EQ(calls, 0);
  for (float v : dead.likelihood) ASSERT_EQ(v, 0.0f);
  std::fill(stream.begin(), stream.end(), 0.0f);
  const FrameResult silent = run(make_baseline(BaselineMethod::srp_phat, pepper));
  EXPECT_EQ(silent.gate.verdict, GateVerdict::quiet);
  EXPECT_EQ(silent.count, 0u);
}

TEST(FramePipeline, TrackingGivesTheSourceOneIdentityThroughASilence) {
  // SRP-PHAT on a plane wave from 50 deg for 8 hops, 1 s of digital silence (the gate
  // closes: no peaks, the track coasts), then the wave again: one track, id 1, confirmed
  // on the second frame, coasting through the silence, active again at once after it.
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  const double azimuth = 50.0;
  const std::vector<float> wave = testing::plane_wave(
      pepper, direction_from_angles(azimuth * std::numbers::pi / 180.0, 0.0), 5u, 8 * kHop);
  const std::size_t silent_hops = 12;  // 1.02 s, less than the default 3 s of silence
  std::vector<float> stream(wave);
  stream.resize(stream.size() + silent_hops * kHop * 4, 0.0f);
  stream.insert(stream.end(), wave.begin(), wave.end());
  DecodeOptions decode;
  decode.threshold = 0.0f;
  decode.max_predictions = 1;
  TrackerOptions tracking;
  tracking.report_coasting = true;
  FramePipeline pipeline(make_baseline(BaselineMethod::srp_phat, pepper), 4, {}, decode, {},
                         tracking);
  FrameResult result;
  std::vector<std::size_t> counts;
  std::vector<TrackState> states;
  for (std::size_t h = 0; h < stream.size() / (kHop * 4); ++h) {
    const std::span<const float> hop(stream.data() + h * kHop * 4, kHop * 4);
    ASSERT_EQ(pipeline.append(hop, h * kHop), kHop);
    if (!pipeline.window_ready()) continue;
    pipeline.process(result);
    ASSERT_TRUE(result.tracked);
    counts.push_back(result.track_count);
    if (result.track_count == 0) continue;
    ASSERT_EQ(result.track_count, 1u) << "frame " << result.frame_index;
    EXPECT_EQ(result.tracks[0].id, 1u) << "frame " << result.frame_index;
    EXPECT_LE(angular_distance_deg(result.tracks[0].azimuth_deg, azimuth), 2.0);
    states.push_back(result.tracks[0].state);
  }
  // Frame 0: a candidate; then active, but for the frames whose whole two-hop window
  // is silent (the gate closes on them): coasting.
  ASSERT_EQ(counts.size(), 8 + silent_hops + 8 - 1);
  EXPECT_EQ(counts[0], 0u);
  for (std::size_t f = 1; f < counts.size(); ++f) EXPECT_EQ(counts[f], 1u) << "frame " << f;
  EXPECT_EQ(states.front(), TrackState::active);
  EXPECT_EQ(std::count(states.begin(), states.end(), TrackState::coasting), silent_hops - 1)
      << "the frames whose window is all silence";
  EXPECT_EQ(states.back(), TrackState::active);
}

// Peaks at whatever bin the test sets before each frame.
class SteeredProbe final : public Localizer {
 public:
  std::string name() const override { return "steered"; }
  std::size_t input_size() const override { return 8192 * 2; }
  void localize(std::span<const float>, std::span<float> scores) override {
    for (float& s : scores) s = 0.0f;
    scores[bin] = 1.0f;
  }
  std::size_t bin = 0;
};

// Feeds hop h of a two-channel stream and processes the frame if one is ready.
bool next_frame(FramePipeline& pipeline, std::uint64_t h, FrameResult& result,
                const std::optional<HeadPose>& pose) {
  const std::vector<float> hop = frames_from(h * kHop, kHop);
  EXPECT_EQ(pipeline.append(hop, h * kHop), kHop);
  if (!pipeline.window_ready()) return false;
  pipeline.process(result, pose);
  return true;
}

TEST(FramePipeline, TheHeadsPoseTurnsPeaksAndTracksIntoTheBaseFrame) {
  // A speaker at base azimuth 70 deg while the head turns 3 deg per frame: the array hears
  // it at 70 - yaw, and the base-frame peaks and track stay at 70 with one identity.
  auto probe = std::make_unique<SteeredProbe>();
  SteeredProbe& steer = *probe;
  FramePipeline pipeline(std::move(probe), 2, {}, {}, {.min_level_dbfs = -200.0}, TrackerOptions{});
  FrameResult result;
  int frames = 0;
  for (std::uint64_t h = 0; h < 40; ++h) {
    const int yaw_deg = 3 * frames;
    steer.bin = static_cast<std::size_t>((70 - yaw_deg + 360) % 360);
    const HeadPose pose{yaw_deg * std::numbers::pi / 180.0, 0.0};
    if (!next_frame(pipeline, h, result, pose)) continue;
    ++frames;
    ASSERT_TRUE(result.base_frame);
    ASSERT_EQ(result.count, 1u);
    EXPECT_NEAR(result.predictions[0].azimuth_deg, 70.0, 1e-9) << "yaw " << yaw_deg;
    EXPECT_EQ(result.predictions[0].bin, steer.bin) << "the bin stays the array's";
    if (frames < 2) continue;  // confirmed on its second frame
    ASSERT_EQ(result.track_count, 1u) << "frame " << result.frame_index;
    EXPECT_EQ(result.tracks[0].id, 1u);
    EXPECT_NEAR(result.tracks[0].azimuth_deg, 70.0, 1e-6);
  }
  EXPECT_EQ(frames, 39);

  // The pose is lost: the head frame again, and the tracks start over with a new identity.
  steer.bin = 40;
  std::vector<std::size_t> track_counts;
  for (std::uint64_t h = 40; h < 45; ++h) {
    ASSERT_TRUE(next_frame(pipeline, h, result, std::nullopt));
    EXPECT_FALSE(result.base_frame);
    EXPECT_NEAR(result.predictions[0].azimuth_deg, 40.0, 1e-9);
    track_counts.push_back(result.track_count);
  }
  EXPECT_EQ(track_counts, (std::vector<std::size_t>{0, 1, 1, 1, 1}));
  EXPECT_EQ(result.tracks[0].id, 2u);
  EXPECT_NEAR(result.tracks[0].azimuth_deg, 40.0, 1e-6);
}

TEST(FramePipeline, AveragedMapsAreEmptiedByAGatedFrameAGapAndReset) {
  // Two frames averaged: each frame's one peak (score 1) shares its frame with the peak
  // before it (0.5 each), except right after the gate closed, a gap or reset().
  auto probe = std::make_unique<SteeredProbe>();
  SteeredProbe& steer = *probe;
  FramePipeline pipeline(std::move(probe), 2, {}, {.threshold = 0.4f}, {}, std::nullopt, 2);
  EXPECT_EQ(pipeline.average_frames(), 2u);
  FrameResult result;
  const auto scores = [&] {
    std::vector<std::pair<std::size_t, float>> found;
    for (std::size_t k = 0; k < result.count; ++k)
      found.emplace_back(result.predictions[k].bin, result.predictions[k].score);
    return found;
  };
  using Found = std::vector<std::pair<std::size_t, float>>;
  const std::vector<float> silence(2 * kHop, 0.0f);
  EXPECT_FALSE(next_frame(pipeline, 0, result, std::nullopt));
  steer.bin = 10;
  ASSERT_TRUE(next_frame(pipeline, 1, result, std::nullopt));
  EXPECT_EQ(scores(), (Found{{10, 1.0f}}));
  steer.bin = 20;
  ASSERT_TRUE(next_frame(pipeline, 2, result, std::nullopt));
  EXPECT_EQ(scores(), (Found{{10, 0.5f}, {20, 0.5f}}));  // equal scores: the lower bin first
  EXPECT_FLOAT_EQ(result.likelihood[20], 0.5f);          // the map decoded is the average
  // Two hops of silence: the frame of both is gated, and the average starts again.
  steer.bin = 30;
  ASSERT_EQ(pipeline.append(silence, 3 * kHop), kHop);
  pipeline.process(result);
  EXPECT_EQ(scores(), (Found{{20, 0.5f}, {30, 0.5f}}));  // half silent: still open
  ASSERT_EQ(pipeline.append(silence, 4 * kHop), kHop);
  pipeline.process(result);
  EXPECT_EQ(result.gate.verdict, GateVerdict::quiet);
  steer.bin = 40;
  ASSERT_TRUE(next_frame(pipeline, 5, result, std::nullopt));
  EXPECT_EQ(scores(), (Found{{40, 1.0f}}));
  // Hop 6 lost: the window restarts at hop 7, and the average with it.
  EXPECT_FALSE(next_frame(pipeline, 7, result, std::nullopt));
  steer.bin = 50;
  ASSERT_TRUE(next_frame(pipeline, 8, result, std::nullopt));
  EXPECT_EQ(scores(), (Found{{50, 1.0f}}));
  pipeline.reset();
  EXPECT_FALSE(next_frame(pipeline, 9, result, std::nullopt));
  steer.bin = 60;
  ASSERT_TRUE(next_frame(pipeline, 10, result, std::nullopt));
  EXPECT_EQ(scores(), (Found{{60, 1.0f}}));
}

TEST(FramePipeline, TheAverageFollowsTheRoomWhileTheHeadTurns) {
  // A speaker at base azimuth 70 while the head turns 3 deg per frame, three frames
  // averaged: turned by the pose, the three maps agree and the peak keeps its score; in
  // the array's frame (no pose) it is smeared over three bins a third each, below 0.5.
  for (const bool posed : {true, false}) {
    SCOPED_TRACE(posed ? "with the pose" : "without");
    auto probe = std::make_unique<SteeredProbe>();
    SteeredProbe& steer = *probe;
    FramePipeline pipeline(std::move(probe), 2, {}, {}, {}, std::nullopt, 3);
    FrameResult result;
    int frames = 0;
    for (std::uint64_t h = 0; h < 10; ++h) {
      const int yaw_deg = 3 * frames;
      steer.bin = static_cast<std::size_t>(70 - yaw_deg);
      std::optional<HeadPose> pose;
      if (posed) pose = HeadPose{yaw_deg * std::numbers::pi / 180.0, 0.0};
      if (!next_frame(pipeline, h, result, pose)) continue;
      if (++frames < 3) continue;
      if (posed) {
        ASSERT_EQ(result.count, 1u) << "frame " << result.frame_index;
        EXPECT_NEAR(result.predictions[0].azimuth_deg, 70.0, 1e-9);
        EXPECT_NEAR(result.predictions[0].score, 1.0f, 1e-5f);
      } else {
        EXPECT_EQ(result.count, 0u) << "frame " << result.frame_index;
        EXPECT_NEAR(result.likelihood[steer.bin], 1.0f / 3, 1e-6f);
      }
    }
    EXPECT_EQ(frames, 9);
  }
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
