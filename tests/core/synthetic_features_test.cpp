// Features of signals whose delays are known by construction: the GCC-PHAT and GCCFB
// peaks must sit where the reference convention and the geometry put them.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <ostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "earshot/core/feature_extractor.hpp"
#include "earshot/core/mel_filterbank.hpp"
#include "support/test_support.hpp"

namespace earshot {
namespace {

using testing::argmax;

constexpr std::size_t kWindow = 8192;
constexpr int kMaxDelay = 25;
constexpr std::size_t kDelays = 51;
constexpr std::size_t kBands = 40;

ArrayGeometry two_microphones() {
  return ArrayGeometry("pair", {{{0.0, 0.0, 0.0}, {}}, {{0.1, 0.0, 0.0}, {}}});
}

// Channel 1 hears channel 0's noise d samples later: x1[n] = x0[n - d].
std::vector<float> delayed_pair(int d, std::uint32_t seed) {
  const std::size_t margin = 64;
  const std::vector<float> noise = testing::white_noise(kWindow + 2 * margin, seed);
  std::vector<float> frame(2 * kWindow);
  for (std::size_t n = 0; n < kWindow; ++n) {
    frame[2 * n] = noise[n + margin];
    frame[2 * n + 1] = noise[n + margin - static_cast<std::size_t>(d)];
  }
  return frame;
}

class IntegerDelay : public ::testing::TestWithParam<int> {};

TEST_P(IntegerDelay, GccPhatPeaksAtTheDelay) {
  const int d = GetParam();
  FeatureExtractor gcc(two_microphones(), {}, FeatureKind::gcc_phat);
  std::vector<float> out(gcc.output_size());
  gcc.compute(delayed_pair(d, 17u + static_cast<std::uint32_t>(d + 100)), out);
  const int peak = static_cast<int>(argmax(out.data(), kDelays)) - kMaxDelay;
  EXPECT_EQ(peak, d);
  // An exact delay of white noise makes a near-perfect PHAT peak.
  EXPECT_GT(out[static_cast<std::size_t>(d + kMaxDelay)], 0.9f);
}

TEST_P(IntegerDelay, GccfbPeaksAtTheDelayInEveryBand) {
  const int d = GetParam();
  FeatureExtractor gccfb(two_microphones(), {}, FeatureKind::gccfb);
  std::vector<float> out(gccfb.output_size());
  gccfb.compute(delayed_pair(d, 23u + static_cast<std::uint32_t>(d + 100)), out);
  for (std::size_t b = 0; b < kBands; ++b) {
    const int peak = static_cast<int>(argmax(out.data() + b * kDelays, kDelays)) - kMaxDelay;
    EXPECT_EQ(peak, d) << "band " << b;
  }
}

INSTANTIATE_TEST_SUITE_P(PositiveAndNegative, IntegerDelay,
                         ::testing::Values(-25, -11, -3, -1, 0, 1, 4, 9, 25));

using testing::plane_wave;

struct Direction {
  double azimuth_deg;
  double elevation_deg;
};

void PrintTo(const Direction& d, std::ostream* os) {
  *os << "azimuth " << d.azimuth_deg << " deg, elevation " << d.elevation_deg << " deg";
}

// Test names such as "az_m97p3_el_m14p5" for azimuth -97.3, elevation -14.5.
std::string direction_name(const ::testing::TestParamInfo<Direction>& param_info) {
  std::ostringstream text;
  text << "az_" << param_info.param.azimuth_deg << "_el_" << param_info.param.elevation_deg;
  std::string name;
  for (char ch : text.str()) name += ch == '-' ? 'm' : (ch == '.' ? 'p' : ch);
  return name;
}

class PlaneWave : public ::testing::TestWithParam<Direction> {};

// Within one narrow mel band the correlation is a carrier of the band's centre
// frequency under a broad envelope, so its crests repeat every fs / f_c samples and,
// sampled at integer delays, a neighbouring crest can come out a hair higher than the
// true one. What must hold: the band-summed peak sits at the rounded TDOA; in every
// band the peak sits on a crest of the true delay (within one sample); in most bands
// it is the true crest itself.
TEST_P(PlaneWave, GccfbPeaksAtGeometricTdoaOnEveryPair) {
  const Direction dir = GetParam();
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  const Vec3 u = direction_from_angles(dir.azimuth_deg * std::numbers::pi / 180.0,
                                       dir.elevation_deg * std::numbers::pi / 180.0);
  const FeatureConfig config;
  FeatureExtractor gccfb(pepper, config, FeatureKind::gccfb);
  std::vector<float> out(gccfb.output_size());
  gccfb.compute(plane_wave(pepper, u, 5u), out);
  const double mel_lo = hz_to_mel(config.mel_min_hz), mel_hi = hz_to_mel(config.mel_max_hz);
  for (std::size_t p = 0; p < pepper.pairs().size(); ++p) {
    const double tdoa = pepper.far_field_tdoa(pepper.pairs()[p], u, 343.0) * 48000.0;
    // Half-way between two integers the rounding is a coin toss: skip such pairs.
    if (std::abs(std::abs(tdoa - std::floor(tdoa)) - 0.5) < 0.1) continue;
    const int expected = static_cast<int>(std::lround(tdoa));
    std::vector<float> summed(kDelays, 0.0f);
    std::size_t on_true_crest = 0;
    for (std::size_t b = 0; b < kBands; ++b) {
      const float* row = out.data() + (p * kBands + b) * kDelays;
      for (std::size_t d = 0; d < kDelays; ++d) summed[d] += row[d];
      const int peak = static_cast<int>(argmax(row, kDelays)) - kMaxDelay;
      const double centre_hz = mel_to_hz(mel_lo + (mel_hi - mel_lo) * double(b + 1) / 41.0);
      const double crest_spacing = 48000.0 / centre_hz;
      const double crests_away = std::round((peak - tdoa) / crest_spacing);
      EXPECT_LE(std::abs(peak - tdoa - crests_away * crest_spacing), 1.0)
          << "pair " << p << " band " << b << ": peak " << peak << ", tdoa " << tdoa;
      on_true_crest += peak == expected ? 1 : 0;
    }
    EXPECT_EQ(static_cast<int>(argmax(summed.data(), kDelays)) - kMaxDelay, expected)
        << "pair " << p << " tdoa " << tdoa;
    EXPECT_GT(on_true_crest, kBands / 2) << "pair " << p << " tdoa " << tdoa;
  }
}

TEST_P(PlaneWave, GccPhatPeaksAtGeometricTdoaOnEveryPair) {
  const Direction dir = GetParam();
  const ArrayGeometry pepper = ArrayGeometry::pepper();
  const Vec3 u = direction_from_angles(dir.azimuth_deg * std::numbers::pi / 180.0,
                                       dir.elevation_deg * std::numbers::pi / 180.0);
  FeatureExtractor gcc(pepper, {}, FeatureKind::gcc_phat);
  std::vector<float> out(gcc.output_size());
  gcc.compute(plane_wave(pepper, u, 9u), out);
  for (std::size_t p = 0; p < pepper.pairs().size(); ++p) {
    const double tdoa = pepper.far_field_tdoa(pepper.pairs()[p], u, 343.0) * 48000.0;
    if (std::abs(std::abs(tdoa - std::floor(tdoa)) - 0.5) < 0.1) continue;
    const int peak = static_cast<int>(argmax(out.data() + p * kDelays, kDelays)) - kMaxDelay;
    EXPECT_EQ(peak, static_cast<int>(std::lround(tdoa))) << "pair " << p << " tdoa " << tdoa;
  }
}

INSTANTIATE_TEST_SUITE_P(AroundTheRobot, PlaneWave,
                         ::testing::Values(Direction{0, 0}, Direction{38.7, 24.7}, Direction{90, 0},
                                           Direction{-97.3, -14.5}, Direction{135, 10},
                                           Direction{180, 0}, Direction{-45, 40}),
                         direction_name);

}  // namespace
}  // namespace earshot
