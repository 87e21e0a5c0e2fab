// Channel health on hand-made streams: one source heard by four microphones at small
// delays (the healthy case), then each fault made by hand on one channel — digital zero,
// a constant, saturation, an independent noise — and an all-silent input. Checked: the
// measured levels against the RMS the signal was made with, that each fault is named on
// its channel only, that it begins after the onset time and ends after the release time
// (not a block earlier), and that silence holds the channels' state.

#include "earshot/core/channel_health.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace earshot {
namespace {

constexpr std::size_t kChannels = 4;
constexpr int kRate = 16000;
constexpr std::size_t kBlock = 4000;  // 0.25 s at kRate
constexpr std::size_t kDelays[kChannels] = {0, 3, 7, 5};

ChannelHealthOptions options() {
  ChannelHealthOptions o;
  o.channels = kChannels;
  o.sample_rate_hz = kRate;
  o.max_lag_frames = 10;
  return o;  // blocks of 0.25 s: onset 4 blocks, release 8
}

// `blocks` blocks of interleaved audio: a low-passed noise source at `rms` reaching
// channel c kDelays[c] samples late, plus independent sensor noise 30 dB below it.
std::vector<float> healthy(std::size_t blocks, double rms, unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  const std::size_t frames = blocks * kBlock, pad = 16;
  std::vector<double> source(frames + pad);
  double state = 0;
  for (double& v : source) v = state = 0.9 * state + normal(rng);
  double power = 0;
  for (double v : source) power += v * v;
  const double scale = rms / std::sqrt(power / static_cast<double>(source.size()));
  std::vector<float> out(frames * kChannels);
  for (std::size_t k = 0; k < frames; ++k) {
    for (std::size_t c = 0; c < kChannels; ++c) {
      const double sensor = normal(rng) * rms * std::pow(10.0, -30.0 / 20.0);
      out[k * kChannels + c] = static_cast<float>(source[k + pad - kDelays[c]] * scale + sensor);
    }
  }
  return out;
}

double amplitude(double dbfs) { return std::pow(10.0, dbfs / 20.0); }

void set_channel(std::vector<float>& audio, std::size_t channel, float value) {
  for (std::size_t k = channel; k < audio.size(); k += kChannels) audio[k] = value;
}

// Feeds `audio` block by block; returns the fault set of `channel` after each block.
std::vector<std::uint8_t> faults_per_block(ChannelHealth& health, const std::vector<float>& audio,
                                           std::size_t channel, std::uint64_t& frame) {
  std::vector<std::uint8_t> seen;
  const std::size_t step = kBlock * kChannels;
  for (std::size_t at = 0; at + step <= audio.size(); at += step) {
    EXPECT_TRUE(health.observe(std::span(audio).subspan(at, step), frame));
    frame += kBlock;
    seen.push_back(health.faults(channel));
  }
  return seen;
}

TEST(ChannelHealth, AHealthyArrayHasNoFaultAndIsMeasuredAsMade) {
  ChannelHealth health(options());
  const std::vector<float> audio = healthy(20, amplitude(-30));
  std::uint64_t frame = 0;
  for (std::size_t c = 0; c < kChannels; ++c) {
    for (std::uint8_t f : faults_per_block(health, audio, c, frame)) EXPECT_EQ(f, 0) << c;
  }
  EXPECT_FALSE(health.any_fault());
  for (std::size_t c = 0; c < kChannels; ++c) {
    const ChannelMeasurement& m = health.measurement(c);
    EXPECT_NEAR(m.level_dbfs, -30.0, 1.0) << c;  // the source's RMS, sensor noise 30 dB down
    EXPECT_NEAR(m.dc, 0.0, 3e-3) << c;
    EXPECT_EQ(m.clip_fraction, 0.0f) << c;
    EXPECT_GT(m.correlation, 0.95f) << c;  // the delays are within the lags searched
  }
  EXPECT_NEAR(health.input_level_dbfs(), -30.0, 1.0);
  EXPECT_EQ(describe_health(health.input_silent(), {}), "ok");
}

TEST(ChannelHealth, ADeadChannelBeginsAfterTheOnsetAndEndsAfterTheRelease) {
  ChannelHealth health(options());
  std::uint64_t frame = 0;
  std::vector<float> dead = healthy(6, amplitude(-30));
  set_channel(dead, 2, 0.0f);
  const std::vector<std::uint8_t> during = faults_per_block(health, dead, 2, frame);
  // One second is four blocks: not after three, from the fourth on.
  EXPECT_EQ(during, (std::vector<std::uint8_t>{0, 0, 0, kChannelDead, kChannelDead, kChannelDead}));
  for (std::size_t c : {0, 1, 3}) EXPECT_EQ(health.faults(c), 0) << c;
  EXPECT_TRUE(std::isinf(health.measurement(2).level_dbfs));
  const std::vector<std::uint8_t> after =
      faults_per_block(health, healthy(9, amplitude(-30), 8), 2, frame);
  // Two seconds of release are eight blocks.
  EXPECT_EQ(after,
            (std::vector<std::uint8_t>{kChannelDead, kChannelDead, kChannelDead, kChannelDead,
                                       kChannelDead, kChannelDead, kChannelDead, 0, 0}));
}

TEST(ChannelHealth, AConstantChannelIsStuckNotDead) {
  ChannelHealth health(options());
  std::vector<float> audio = healthy(6, amplitude(-30));
  set_channel(audio, 0, 0.4f);
  std::uint64_t frame = 0;
  EXPECT_EQ(faults_per_block(health, audio, 0, frame).back(), kChannelStuck);
  EXPECT_NEAR(health.measurement(0).dc, 0.4, 1e-6);
  EXPECT_EQ(describe_health(false, std::vector<std::uint8_t>{kChannelStuck, 0, 0, 0}),
            "channel 0 stuck");
}

TEST(ChannelHealth, EveryChannelStuckIsStuckEvenWithNoSoundAnywhere) {
  ChannelHealth health(options());
  std::vector<float> audio(6 * kBlock * kChannels, -0.25f);
  std::uint64_t frame = 0;
  faults_per_block(health, audio, 0, frame);
  EXPECT_FALSE(health.input_silent());  // -12 dBFS of DC is not silence
  for (std::size_t c = 0; c < kChannels; ++c) EXPECT_EQ(health.faults(c), kChannelStuck) << c;
}

TEST(ChannelHealth, AChannelDrivenIntoSaturationClips) {
  ChannelHealth health(options());
  std::vector<float> audio = healthy(6, amplitude(-30));
  // Channel 3 amplified 40 dB too much by its preamplifier: about 1 % of it saturates.
  for (std::size_t k = 3; k < audio.size(); k += kChannels) {
    audio[k] = std::clamp(audio[k] * 100.0f, -1.0f, 32767.0f / 32768.0f);
  }
  std::uint64_t frame = 0;
  EXPECT_EQ(faults_per_block(health, audio, 3, frame).back(), kChannelClipping);
  EXPECT_GT(health.measurement(3).clip_fraction, 1e-3f);
  for (std::size_t c : {0, 1, 2}) EXPECT_EQ(health.faults(c), 0) << c;
}

TEST(ChannelHealth, AChannelThatHearsOnlyItsOwnNoiseIsUncorrelated) {
  ChannelHealth health(options());
  std::vector<float> audio = healthy(6, amplitude(-30));
  const std::vector<float> other = healthy(6, amplitude(-30), 99);  // another source
  for (std::size_t k = 1; k < audio.size(); k += kChannels) audio[k] = other[k];
  std::uint64_t frame = 0;
  EXPECT_EQ(faults_per_block(health, audio, 1, frame).back(), kChannelUncorrelated);
  EXPECT_LT(health.measurement(1).correlation, 0.3f);
  for (std::size_t c : {0, 2, 3}) EXPECT_EQ(health.faults(c), 0) << c;
}

TEST(ChannelHealth, IndependentNoiseOnEveryChannelIsNoFault) {
  // A quiet room: each microphone hears only its own self-noise, none agree.
  ChannelHealth health(options());
  std::mt19937 rng(3);
  std::normal_distribution<float> normal(0.0f, 0.003f);
  std::vector<float> audio(6 * kBlock * kChannels);
  for (float& v : audio) v = normal(rng);
  std::uint64_t frame = 0;
  faults_per_block(health, audio, 0, frame);
  EXPECT_FALSE(health.any_fault());
  EXPECT_LT(health.measurement(0).correlation, 0.3f);
}

TEST(ChannelHealth, SilenceIsTheInputsFaultAndHoldsTheChannels) {
  ChannelHealth health(options());
  std::vector<float> dead = healthy(6, amplitude(-30));
  set_channel(dead, 2, 0.0f);
  std::uint64_t frame = 0;
  faults_per_block(health, dead, 2, frame);
  ASSERT_EQ(health.faults(2), kChannelDead);
  const std::vector<float> silence(12 * kBlock * kChannels, 0.0f);
  const std::vector<std::uint8_t> held = faults_per_block(health, silence, 2, frame);
  EXPECT_TRUE(std::all_of(held.begin(), held.end(), [](auto f) { return f == kChannelDead; }));
  EXPECT_TRUE(health.input_silent());
  EXPECT_EQ(describe_health(true, std::vector<std::uint8_t>{0, 0, kChannelDead, 0}),
            "input silent, channel 2 dead");
}

TEST(ChannelHealth, ChunksOfAnySizeMeasureTheSameAndAGapRestartsTheBlock) {
  const std::vector<float> audio = healthy(3, amplitude(-24));
  ChannelHealth whole(options()), chunked(options());
  whole.observe(audio, 0);
  const std::size_t chunk = 777 * kChannels;  // not a divisor of the block
  for (std::size_t at = 0; at < audio.size(); at += chunk) {
    const std::size_t n = std::min(chunk, audio.size() - at);
    chunked.observe(std::span(audio).subspan(at, n), at / kChannels);
  }
  EXPECT_EQ(whole.blocks(), 3u);
  EXPECT_EQ(chunked.blocks(), 3u);
  for (std::size_t c = 0; c < kChannels; ++c) {
    EXPECT_EQ(whole.measurement(c).level_dbfs, chunked.measurement(c).level_dbfs);
    EXPECT_EQ(whole.measurement(c).correlation, chunked.measurement(c).correlation);
  }
  // Half a block, then the stream jumps: the half is dropped, a block needs a whole again.
  ChannelHealth gapped(options());
  const auto half = std::span(audio).subspan(0, kBlock / 2 * kChannels);
  EXPECT_FALSE(gapped.observe(half, 0));
  EXPECT_FALSE(gapped.observe(half, 10 * kBlock));
  EXPECT_TRUE(gapped.observe(half, 10 * kBlock + kBlock / 2));
  EXPECT_EQ(gapped.blocks(), 1u);
}

TEST(ChannelHealth, BadOptionsAreRefusedByName) {
  const auto refused = [](auto change, const std::string& field) {
    ChannelHealthOptions o = options();
    change(o);
    try {
      ChannelHealth health(o);
      ADD_FAILURE() << field << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  refused([](auto& o) { o.channels = 0; }, "channels");
  refused([](auto& o) { o.channels = 65; }, "channels");
  refused([](auto& o) { o.block_seconds = std::nan(""); }, "block_seconds");
  refused([](auto& o) { o.clip_fraction = 0; }, "clip_fraction");
  refused([](auto& o) { o.silent_level_dbfs = std::nan(""); }, "silent_level_dbfs");
  refused([](auto& o) { o.max_lag_frames = 400; }, "too short");
  ChannelHealth health(options());
  EXPECT_THROW(health.observe(std::vector<float>(6, 0.0f), 0), std::invalid_argument);
}

}  // namespace
}  // namespace earshot
