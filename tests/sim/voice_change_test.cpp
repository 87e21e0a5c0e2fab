// The voice change of sources.speech_speed and speech_shelf_db: a speed change scales
// every frequency by the speed and the length by its inverse; each shelf has its full gain
// far on its side of the corner, half of it (in dB) at the corner, none far on the other
// side (the cookbook shelf's definition); the identity changes nothing.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "earshot/sim/voice_change.hpp"

namespace earshot::sim {
namespace {

constexpr double kFs = 48000.0;

std::vector<float> sine(double hz, double seconds, double amplitude = 0.5) {
  std::vector<float> x(static_cast<std::size_t>(seconds * kFs));
  for (std::size_t n = 0; n < x.size(); ++n) {
    x[n] = static_cast<float>(amplitude *
                              std::sin(2 * std::numbers::pi * hz * static_cast<double>(n) / kFs));
  }
  return x;
}

// RMS over [from, to) of the signal's length, in dB: past the filter's settling, before
// the resampler's tail.
double rms_db(const std::vector<float>& x, double from = 0.25, double to = 0.9) {
  const auto a = static_cast<std::size_t>(from * static_cast<double>(x.size()));
  const auto b = static_cast<std::size_t>(to * static_cast<double>(x.size()));
  double power = 0;
  for (std::size_t n = a; n < b; ++n) power += static_cast<double>(x[n]) * x[n];
  return 10 * std::log10(power / static_cast<double>(b - a));
}

double gain_db(double hz, double corner_hz, double gain, bool high) {
  std::vector<float> x = sine(hz, 1.0);
  const double before = rms_db(x);
  apply_shelf(x, kFs, corner_hz, gain, high);
  return rms_db(x) - before;
}

// Upward zero crossings per second over the middle of the signal.
double frequency_of(const std::vector<float>& x) {
  const std::size_t a = x.size() / 4, b = 3 * x.size() / 4;
  std::size_t first = 0, last = 0, count = 0;
  for (std::size_t n = a + 1; n < b; ++n) {
    if (x[n - 1] < 0 && x[n] >= 0) {
      if (count == 0) first = n;
      last = n;
      ++count;
    }
  }
  return static_cast<double>(count - 1) * kFs / static_cast<double>(last - first);
}

TEST(VoiceChange, EachShelfHasItsGainOnItsSideHalfAtItsCornerNoneBeyond) {
  for (const double g : {-8.0, 6.0, 12.0}) {
    EXPECT_NEAR(gain_db(30.0, kLowShelfHz, g, false), g, 0.05) << g;
    EXPECT_NEAR(gain_db(kLowShelfHz, kLowShelfHz, g, false), g / 2, 0.05) << g;
    EXPECT_NEAR(gain_db(12000.0, kLowShelfHz, g, false), 0.0, 0.05) << g;
    EXPECT_NEAR(gain_db(20000.0, kHighShelfHz, g, true), g, 0.1) << g;
    EXPECT_NEAR(gain_db(kHighShelfHz, kHighShelfHz, g, true), g / 2, 0.05) << g;
    EXPECT_NEAR(gain_db(50.0, kHighShelfHz, g, true), 0.0, 0.05) << g;
  }
}

TEST(VoiceChange, SpeedScalesFrequencyAndLength) {
  const std::vector<float> x = sine(500.0, 1.0);
  for (const double speed : {0.88, 1.12, 1.25}) {
    const std::vector<float> y = change_voice(x, kFs, {speed, 0.0, 0.0});
    EXPECT_NEAR(static_cast<double>(y.size()), static_cast<double>(x.size()) / speed, 2.0);
    EXPECT_NEAR(frequency_of(y), 500.0 * speed, 0.5) << speed;
    EXPECT_NEAR(rms_db(y), rms_db(x), 0.05) << speed;  // a pure tone keeps its level
  }
}

TEST(VoiceChange, SpeedAndShelvesTogether) {
  // A 100 Hz tone sped up by 1.1 is a 110 Hz tone, deep in the low shelf (+6 dB) and far
  // below the high one (-6 dB): its gain is the one the same shelves give a 110 Hz tone.
  const std::vector<float> y = change_voice(sine(100.0, 1.0), kFs, {1.1, 6.0, -6.0});
  EXPECT_NEAR(frequency_of(y), 110.0, 0.2);
  std::vector<float> reference = sine(110.0, 1.0);
  const double before = rms_db(reference);
  apply_shelf(reference, kFs, kLowShelfHz, 6.0, false);
  apply_shelf(reference, kFs, kHighShelfHz, -6.0, true);
  EXPECT_NEAR(rms_db(y) - rms_db(sine(110.0, 1.0 / 1.1)), rms_db(reference) - before, 0.05);
  EXPECT_GT(rms_db(reference) - before, 5.0);
}

TEST(VoiceChange, TheIdentityChangesNothingAndBadArgumentsAreRefused) {
  const std::vector<float> x = sine(300.0, 0.1);
  EXPECT_EQ(change_voice(x, kFs, {}), x);
  EXPECT_THROW(change_voice(x, kFs, {0.0, 0.0, 0.0}), std::invalid_argument);
  std::vector<float> y = x;
  EXPECT_THROW(apply_shelf(y, kFs, 30000.0, 3.0, true), std::invalid_argument);
}

}  // namespace
}  // namespace earshot::sim
