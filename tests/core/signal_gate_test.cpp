// The signal gate on hand-made frames: digital silence and near-silence are quiet, a
// frame with one microphone dead (far quieter than the rest, or stuck at a constant) is a
// dead channel, real levels pass; the levels it reports are the RMS in dBFS; both limits can be
// turned off.

#include "earshot/core/signal_gate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "support/test_support.hpp"

namespace earshot {
namespace {

constexpr std::size_t kChannels = 4, kSamples = 8192;

// Interleaved white noise with channel c at rms[c].
std::vector<float> noise_frame(const std::vector<double>& rms, unsigned seed = 1) {
  std::vector<float> frame = testing::white_noise(kSamples * kChannels, seed, 1.0f);
  double power = 0;
  for (float v : frame) power += static_cast<double>(v) * v;
  const double unit = std::sqrt(power / static_cast<double>(frame.size()));
  for (std::size_t k = 0; k < frame.size(); ++k) {
    frame[k] = static_cast<float>(frame[k] / unit * rms[k % kChannels]);
  }
  return frame;
}

double dbfs(double rms) { return std::pow(10.0, rms / 20.0); }

TEST(SignalGate, DigitalSilenceAndNearSilenceAreQuiet) {
  const std::vector<float> zeros(kSamples * kChannels, 0.0f);
  const GateResult silence = gate_frame(zeros, kChannels, {});
  EXPECT_EQ(silence.verdict, GateVerdict::quiet);
  EXPECT_TRUE(std::isinf(silence.level_dbfs) && silence.level_dbfs < 0);
  const GateResult faint =
      gate_frame(noise_frame(std::vector<double>(4, dbfs(-90))), kChannels, {});
  EXPECT_EQ(faint.verdict, GateVerdict::quiet);
  EXPECT_NEAR(faint.level_dbfs, -90.0, 0.1);
}

TEST(SignalGate, RealLevelsPassAndAreMeasuredInDbfs) {
  for (const double level : {-80.0, -60.0, -20.0, -3.0}) {
    const GateResult r =
        gate_frame(noise_frame(std::vector<double>(4, dbfs(level))), kChannels, {});
    EXPECT_EQ(r.verdict, GateVerdict::open) << level;
    EXPECT_NEAR(r.level_dbfs, level, 0.1) << level;
  }
  // Microphones differing by 30 dB are still an array (the limit is 40 dB).
  const GateResult uneven =
      gate_frame(noise_frame({dbfs(-20), dbfs(-50), dbfs(-25), dbfs(-22)}), kChannels, {});
  EXPECT_EQ(uneven.verdict, GateVerdict::open);
}

TEST(SignalGate, ADeadMicrophoneClosesItAndIsNamed) {
  for (std::size_t dead = 0; dead < kChannels; ++dead) {
    std::vector<double> rms(4, dbfs(-30));
    rms[dead] = 0.0;  // digital zero on one channel
    const GateResult r = gate_frame(noise_frame(rms), kChannels, {});
    EXPECT_EQ(r.verdict, GateVerdict::dead_channel) << dead;
    EXPECT_EQ(r.channel, dead);
    EXPECT_STREQ(to_string(r.verdict), "dead channel");
  }
  // 45 dB below the others: a microphone that only hears its own noise.
  const GateResult faint =
      gate_frame(noise_frame({dbfs(-30), dbfs(-30), dbfs(-75), dbfs(-30)}), kChannels, {});
  EXPECT_EQ(faint.verdict, GateVerdict::dead_channel);
  EXPECT_EQ(faint.channel, 2u);
}

TEST(SignalGate, AChannelStuckAtAConstantIsADeadChannel) {
  // A converter stuck at +0.4 has far more energy than the -30 dBFS talkers, but no sound.
  std::vector<float> frame = noise_frame(std::vector<double>(4, dbfs(-30)));
  for (std::size_t k = 1; k < frame.size(); k += kChannels) frame[k] = 0.4f;
  const GateResult r = gate_frame(frame, kChannels, {});
  EXPECT_EQ(r.verdict, GateVerdict::dead_channel);
  EXPECT_EQ(r.channel, 1u);
  // A working channel with a DC offset is not: what varies is at the others' level.
  std::vector<float> offset = noise_frame(std::vector<double>(4, dbfs(-30)));
  for (std::size_t k = 1; k < offset.size(); k += kChannels) offset[k] += 0.4f;
  EXPECT_EQ(gate_frame(offset, kChannels, {}).verdict, GateVerdict::open);
}

TEST(SignalGate, EachLimitCanBeTurnedOff) {
  SignalGateOptions never;
  never.min_level_dbfs = kGateNeverDbfs;
  never.dead_channel_db = 0;
  const std::vector<float> zeros(kSamples * kChannels, 0.0f);
  EXPECT_EQ(gate_frame(zeros, kChannels, never).verdict, GateVerdict::open);
  EXPECT_EQ(gate_frame(noise_frame({dbfs(-30), 0, dbfs(-30), dbfs(-30)}), kChannels, never).verdict,
            GateVerdict::open);
  EXPECT_THROW(gate_frame(std::vector<float>(7, 1.0f), kChannels, {}), std::invalid_argument);
}

}  // namespace
}  // namespace earshot
